#!/usr/bin/env python3
"""The DEM cell cases of run_dem.sh: one copy of CASE per packing seed.

    python3 make_cases.py CASE OUTDIR SEEDS [--no-wall-zone]

Writes OUTDIR/s<seed>.toml for each seed of SEEDS (e.g. 1,2,3): CASE with `seed` set.
--no-wall-zone: the cells measured over the whole 0.2 m segment (no `wall_zone_m`), the reading of
the earlier tables (RESULTS.md, "Without the wall zone").
"""
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from cases import set_key  # noqa: E402


def main(argv):
    if len(argv) < 4:
        print(__doc__)
        return 2
    case, out, seeds = argv[1], argv[2], [int(s) for s in argv[3].split(",")]
    text = open(case, encoding="utf-8").read()
    if "--no-wall-zone" in argv[4:]:
        text = "\n".join(l for l in text.split("\n") if not l.lstrip().startswith("wall_zone_m"))
        text = re.sub(r"^height_m\s*=.*$", "height_m = 0.2                     # the whole segment (2113 grains)", text,
                      flags=re.M)
    os.makedirs(out, exist_ok=True)
    for s in seeds:
        with open(os.path.join(out, "s%d.toml" % s), "w", encoding="utf-8") as f:
            f.write(set_key(text, "seed", str(s)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
