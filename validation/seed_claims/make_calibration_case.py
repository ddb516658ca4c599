#!/usr/bin/env python3
"""Calibration self-check case (run.sh calls it after tri_126 finished).

usage: make_calibration_case.py RESULTS_DIR

The seed's lab targets (Stahl & Konietzky 2011, Fig. 1) are lost, so the check is a round trip:
the targets are the initial moduli and peak deviators that tri_126 measured with Table 1's
kn and f, and the calibration starts from kn x 2 and f = 0.35. It must come back to
Table 1 (4e5 / 1e6 N/m, f 0.25) within its tolerance and give a = 1.32 (seed: 1.33).
"""
import json
import os
import sys

res = sys.argv[1]
with open(os.path.join(res, "tri_126", "summary.json")) as f:
    s = json.load(f)
with open(os.path.join(res, "cases", "tri_126.toml")) as f:
    tri = f.read()
E = [t["initial_modulus_Pa"] for t in s["tests"]]
q = [t["peak_deviator_Pa"] for t in s["tests"]]
text = tri.replace('name = "tri_126"', 'name = "cal_126"') + f"""
[calibration]
target_modulus_Pa = {E}
target_peak_deviator_Pa = {q}
kn_start_N_m = 8.0e5
friction_start = 0.35
max_iterations = 6
tolerance = 0.05
"""
with open(os.path.join(res, "cases", "cal_126.toml"), "w") as f:
    f.write(text)
print("cal_126.toml written")
