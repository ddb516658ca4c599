#!/usr/bin/env python3
"""Writes the case files of the seed-claims validation (run.sh calls it).

usage: make_cases.py quick|full OUTDIR

Every case is a plain dembeam cell case (cases/README_cells.md); the names encode the role:
  tri_<soil>              triaxial porosity / modulus / peak (Table 1, claim "porosity constant")
  sweep_<soil>_n<NN>      porosity sweep at the sweep depth (K, p_u linear in n; 126 vs 532)
  depth_<soil>_n<NN>      base porosities (126 at 0.43, 532 at 0.40) at several depths
  fid_<variant>           soil 126 at 1 m: reference and the approximations (fidelity/cost)
"""
import os
import sys

mode, out = sys.argv[1], sys.argv[2]
quick = mode == "quick"
os.makedirs(out, exist_ok=True)

M = 4.0 if quick else 1.0          # grain multiplier of the claim cells
I = 5e-3 if quick else 1e-3        # push inertial number of the claim cells
HALF = quick                       # half symmetry for the claim cells (quick only)
SWEEP_H = 3.0
DEPTHS = [1.0, 3.0, 5.0] if quick else [1.0, 2.0, 3.0, 4.0, 5.0]


def py_case(name, soil, n, depths, mult=M, half=HALF, inertial=I, height=0.2, y_max=0.1,
            every=0.002, seed=1):
    win = max(3 * every, 0.005)
    return f'''[case]
name = "{name}"
question = "seed-claims validation cell ({mode})"
kind = "py_cell"
seed = {seed}
[gravel]
name = "{soil}"
grain_multiplier = {mult}
[cell]
porosity = {n}
depths_m = {depths}
half_symmetry = {"true" if half else "false"}
height_m = {height}
[push]
y_max_m = {y_max}
sample_every_m = {every}
inertial_number_max = {inertial}
k_window_m = {win}
pu_band_m = {win}
checkpoint_every = 10
[output]
vtk = false
'''


def tri_case(name, soil, size, conf, porosity, strain):
    return f'''[case]
name = "{name}"
question = "seed-claims validation triaxial ({mode})"
kind = "triaxial"
seed = 1
[gravel]
name = "{soil}"
[triaxial]
size_m = {size}
porosity = {porosity}
confining_Pa = {conf}
max_axial_strain = {strain}
samples = 100
[output]
plots = false
'''


cases = {}
if quick:
    cases["tri_126"] = tri_case("tri_126", "126", 0.15, [50e3, 100e3], 0.44, 0.05)
    cases["tri_532"] = tri_case("tri_532", "532", 0.13, [50e3, 100e3, 200e3], 0.41, 0.05)
else:
    cases["tri_126"] = tri_case("tri_126", "126", 0.25, [50e3, 100e3], 0.44, 0.10)
    cases["tri_532"] = tri_case("tri_532", "532", 0.16, [50e3, 100e3, 200e3], 0.41, 0.10)
base = {"126": 0.43, "532": 0.40}
for soil in ("126", "532"):
    for n in (0.43, 0.40, 0.37):
        tag = f"{soil}_n{int(round(n * 100))}"
        if abs(n - base[soil]) < 1e-9:
            cases["depth_" + tag] = py_case("depth_" + tag, soil, n, DEPTHS)
        else:
            cases["sweep_" + tag] = py_case("sweep_" + tag, soil, n, [SWEEP_H])
# fidelity / cost: soil 126, porosity 0.43, H = 1 m
FM = 4.0 if quick else 1.0
fid = {
    "fid_ref": dict(mult=FM, half=False, inertial=1e-3),
    "fid_half": dict(mult=FM, half=True, inertial=1e-3),
    "fid_mult_x1.5": dict(mult=FM * 1.5, half=False, inertial=1e-3),
    "fid_mult_x2": dict(mult=FM * 2.0, half=False, inertial=1e-3),
    "fid_thin": dict(mult=FM, half=False, inertial=1e-3, height=0.1),
    "fid_fast_I2.5e-3": dict(mult=FM, half=False, inertial=2.5e-3),
    "fid_fast_I1e-2": dict(mult=FM, half=False, inertial=1e-2),
}
for name, kw in fid.items():
    cases[name] = py_case(name, "126", 0.43, [1.0], every=0.002, **kw)
for name, text in cases.items():
    with open(os.path.join(out, name + ".toml"), "w") as f:
        f.write(text)
print(f"{len(cases)} cases in {out}")
