#!/usr/bin/env python3
"""Case variants of the Chiou et al. (2012) caisson, made from cases/chiou2012/case.toml by
editing its keys (the case file stays the single source of the base values; every edit must
match exactly once, or the script stops).

    python3 cases.py OUTDIR [--full]     writes OUTDIR/cases/<name>.toml and OUTDIR/manifest.csv

Each row of the manifest: name, group (springs | sensitivity | reading | numerics), assumption
(the name in cases/chiou2012/README.md), level (low | high | base | set), value (what it is set
to) and a description. Standard library only.
"""
import csv
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
BASE = os.path.join(ROOT, "cases", "chiou2012", "case.toml")

# Toe springs for the A-toe sensitivity: a rigid circular base (R = 2 m) on an elastic half-space
# with G = 150 MPa, nu = 0.3 (dense gravel, Vs ~ 250-300 m/s; an estimate, not a measured value):
# K_h = 8 G R / (2 - nu), K_theta = 8 G R^3 / (3 (1 - nu)).
G_TOE, NU_TOE, R_TOE = 150e6, 0.3, 2.0
K_TOE_H = 8 * G_TOE * R_TOE / (2 - NU_TOE)
K_TOE_M = 8 * G_TOE * R_TOE ** 3 / (3 * (1 - NU_TOE))


class EditError(RuntimeError):
    pass


def set_key(text, key, value, nth=None, section=None):
    """Set `key = value` (value as TOML text). nth: which occurrence (0-based) when the key
    appears several times; section: insert the key after this header line when it is missing."""
    pat = re.compile(r"^(\s*" + re.escape(key) + r"\s*=\s*)([^#\n]*?)(\s*(#.*)?)$", re.M)
    hits = list(pat.finditer(text))
    if not hits:
        if section is None:
            raise EditError("key %s not in the case file" % key)
        hdr = re.compile(r"^" + re.escape(section) + r"\s*$", re.M)
        h = list(hdr.finditer(text))
        if len(h) != 1:
            raise EditError("section %s found %d times" % (section, len(h)))
        pos = h[0].end()
        return text[:pos] + "\n%s = %s" % (key, value) + text[pos:]
    if nth is None:
        if len(hits) != 1:
            raise EditError("key %s appears %d times; give nth" % (key, len(hits)))
        m = hits[0]
    else:
        m = hits[nth]
    return text[:m.start(2)] + value + text[m.end(2):]


def insert_after(text, anchor_line_regex, line):
    pat = re.compile(anchor_line_regex, re.M)
    hits = list(pat.finditer(text))
    if len(hits) != 1:
        raise EditError("anchor %r found %d times" % (anchor_line_regex, len(hits)))
    pos = text.index("\n", hits[0].end()) if "\n" in text[hits[0].end():] else len(text)
    return text[:pos] + "\n" + line + text[pos:]


def replace_soil(text, layer_block):
    """Replace everything from the first [[soil.layers]] to [loading] by `layer_block`."""
    i = text.index("[[soil.layers]]")
    j = text.index("[loading]")
    return text[:i] + layer_block.strip() + "\n\n" + text[j:]


def api_block(phi, gamma=22.66e3, bottom=12.0):
    return ("[[soil.layers]]\ntop_m = 0.0\nbottom_m = %s\nmodel = \"api_sand\"\n"
            "friction_angle_deg = %s\nunit_weight_N_m3 = %s   # above the water table (gravel_py.md A11)\n"
            % (repr(bottom), repr(float(phi)), repr(gamma)))


def common(text, name, steps):
    text = set_key(text, "name", '"%s"' % name)
    text = set_key(text, "max_head_shear_N", "20.0e6")
    text = set_key(text, "steps", str(steps))
    text += "\n[output]\nplots = false\ncritical_length = false\n"
    return text


def variants(full):
    """(name, group, assumption, level, value, description, edit(text) -> text)."""
    v = []
    add = lambda *a: v.append(a)
    ident = lambda t: t
    add("fitted", "springs", "-", "base", "K anchor 2.5", "fitted gravel equations, low K anchor (the case as it is)", ident)
    add("fitted_Khigh", "springs", "K-anchor", "high", "K anchor 50 kN/m3",
        "fitted equations, high K anchor (gravel_py.md A2)",
        lambda t: insert_after(t, r'^model = "gravel_fitted".*$', "K_anchor_kN_m3 = 50.0"))
    for phi in (40, 45):
        add("api%d" % phi, "springs", "-", "set", "phi = %d deg" % phi,
            "API RP 2A sand, phi = %d deg, gamma = 22.66 kN/m3, static, above water" % phi,
            lambda t, phi=phi: replace_soil(t, api_block(phi)))
    # sensitivities of the named assumptions (cases/chiou2012/README.md), all on the fitted springs
    split = lambda a, b: (lambda t: set_key(set_key(t, "length_m", a, nth=0), "length_m", b, nth=1))
    add("split_4_8", "sensitivity", "A-split", "low", "4 m of 5 m over 8 m of 4 m", "upper (5 m) section 4 m long", split("4.0", "8.0"))
    add("split_8_4", "sensitivity", "A-split", "high", "8 m of 5 m over 4 m of 4 m", "upper (5 m) section 8 m long", split("8.0", "4.0"))
    E = lambda e: (lambda t: set_key(set_key(t, "youngs_modulus_Pa", e, nth=0), "youngs_modulus_Pa", e, nth=1))
    add("E_14GPa", "sensitivity", "A-E", "low", "E = 14 GPa", "cracked concrete, 0.5 x 28 GPa", E("1.4e10"))
    add("E_35GPa", "sensitivity", "A-E", "high", "E = 35 GPa", "stiff concrete (C50 class)", E("3.5e10"))

    def stick(s):
        return lambda t: set_key(set_key(t, "stick_up_m", s), "bottom_m", repr(12.0 - float(s)))
    add("embed_11m", "sensitivity", "A-embed", "low", "1 m above ground, 11 m embedded", "caisson top 1 m above ground (scour)", stick("1.0"))
    add("embed_10m", "sensitivity", "A-embed", "low2", "2 m above ground, 10 m embedded", "caisson top 2 m above ground (scour)", stick("2.0"))
    add("toe_springs", "sensitivity", "A-toe", "high",
        "K_h = %.3g N/m, K_theta = %.3g N m/rad" % (K_TOE_H, K_TOE_M),
        "base springs of a rigid disc R = 2 m on G = 150 MPa, nu = 0.3",
        lambda t: set_key(set_key(t, "toe_shear_spring_N_m", "%.6g" % K_TOE_H), "toe_moment_spring_Nm_rad", "%.6g" % K_TOE_M))
    add("height_0m", "sensitivity", "A-height", "low", "load at the caisson top", "moment arm 0 m", lambda t: set_key(t, "moment_arm_m", "0.0"))
    add("height_6m", "sensitivity", "A-height", "high", "load 6 m above the caisson top", "moment arm 6 m", lambda t: set_key(t, "moment_arm_m", "6.0"))
    add("K_high", "sensitivity", "K-anchor", "high", "K anchor 50 kN/m3 (K = 71 at n = 0.386)",
        "high K anchor (gravel_py.md A2); the base is the low anchor 2.5",
        lambda t: insert_after(t, r'^model = "gravel_fitted".*$', "K_anchor_kN_m3 = 50.0"))
    if full:
        add("K_low_x0.5", "sensitivity", "K-anchor", "low", "K = 11.75 kN/m3 (0.5 x default)", "half the low-anchor K",
            lambda t: insert_after(t, r'^model = "gravel_fitted".*$', "K_kN_m3 = 11.75"))
        add("no_size_effect", "reading", "A3/A4 (beta, mu)", "low", "beta = mu = 1", "no grain-size amplification",
            lambda t: insert_after(t, r'^model = "gravel_fitted".*$', "beta = 1.0\nmu = 1.0"))
        add("eq78_continuity", "reading", "A9 (Eq 7/8 at 4 m)", "high", "Eq 8 continues Eq 7", "no p_u drop at 4 m",
            lambda t: insert_after(t, r'^model = "gravel_fitted".*$', "eq78_continuity = true"))
        add("const_stress", "reading", "A8 (constants)", "high", "constants scaled as stresses", "Eq 6-8 constants x D/0.25",
            lambda t: insert_after(t, r'^model = "gravel_fitted".*$', 'const_scaling = "stress"'))
        add("mesh_60", "numerics", "mesh", "low", "60 elements", "half the base mesh", lambda t: set_key(t, "elements", "60"))
        add("mesh_240", "numerics", "mesh", "high", "240 elements", "double the base mesh", lambda t: set_key(t, "elements", "240"))
    return v


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    out = argv[1]
    full = "--full" in argv
    steps = 40 if full else 20
    base = open(BASE, encoding="utf-8").read()
    os.makedirs(os.path.join(out, "cases"), exist_ok=True)
    rows = []
    for name, group, assumption, level, value, desc, edit in variants(full):
        try:
            text = common(edit(base), "chiou2012_" + name, steps)
        except EditError as e:
            sys.stderr.write("cases.py: variant %s: %s (cases/chiou2012/case.toml changed?)\n" % (name, e))
            return 1
        path = os.path.join(out, "cases", name + ".toml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        rows.append(dict(name=name, group=group, assumption=assumption, level=level, value=value,
                         description=desc, case=os.path.relpath(path, out)))
    with open(os.path.join(out, "manifest.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    print("%d case variants in %s" % (len(rows), os.path.join(out, "cases")))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
