#!/usr/bin/env python3
"""Pile cases of the seed's pile for fitted_vs_dem: cases/seed_pile_126 on the hybrid's load
path (fitted), and the same pile with API sand at phi = 40 and 45 deg (gamma of gravel 126,
above water).   python3 make_cases.py OUTDIR MAX_SHEAR_N STEPS
python3 make_cases.py --porosity N FILE: the fitted case at porosity N (both readings, A12; gamma
kept at the nominal 0.43's), as the hybrid's fitted reference is evaluated at its cells' porosity."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "chiou2012"))
from cases import ROOT, set_key, replace_soil, api_block  # noqa: E402

GAMMA_126 = 2600 * 9.81 * (1 - 0.43)  # docs/gravel_py.md A10: 14.54 kN/m3


def main(argv):
    if len(argv) < 4 or argv[1] in ("-h", "--help"):  # usage, not a traceback
        print(__doc__.strip() if __doc__ else "usage: see the file's header", file=sys.stdout if len(argv) > 1 else sys.stderr)
        return 0 if len(argv) > 1 and argv[1] in ("-h", "--help") else 2
    base = open(os.path.join(ROOT, "cases", "seed_pile_126", "case.toml"), encoding="utf-8").read()
    if argv[1] == "--porosity":
        n, path = float(argv[2]), argv[3]
        t = set_key(base, "name", '"seed_pile_126_fitted_n%.4f"' % n)
        for key, v in (("unit_weight_N_m3", GAMMA_126), ("porosity_dem", n), ("porosity", n)):
            t = set_key(t, key, repr(v), section="[[soil.layers]]")
        t += "\n[output]\nplots = false\ncritical_length = false\n"
        open(path, "w", encoding="utf-8").write(t)
        return 0
    out, H, steps = argv[1], argv[2], argv[3]
    os.makedirs(out, exist_ok=True)
    sets = {"fitted": lambda t: t}
    for phi in (40, 45):
        sets["api%d" % phi] = lambda t, phi=phi: replace_soil(t, api_block(phi, gamma=GAMMA_126, bottom=5.0))
    for name, edit in sets.items():
        t = edit(base)
        t = set_key(t, "name", '"seed_pile_126_%s"' % name)
        t = set_key(t, "max_head_shear_N", repr(float(H)))
        t = set_key(t, "steps", str(int(steps)))
        t = set_key(t, "elements", "50")  # the hybrid's mesh (validation/hybrid_case.py elements=50)
        t += "\n[output]\nplots = false\ncritical_length = false\n"
        open(os.path.join(out, name + ".toml"), "w", encoding="utf-8").write(t)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
