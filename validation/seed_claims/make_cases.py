#!/usr/bin/env python3
"""Writes the case files of the seed-claims validation (run.sh calls it).

usage: make_cases.py quick|full|fine|paper OUTDIR [--no-wall-zone] [--seeds 1,2,3]

Every pile-segment cell is measured on the window clear of the flat walls' loose layers
(`[cell] wall_zone_m` = one mean grain diameter of its grains, s d_mean; validation/coarse_graining),
its segment at least 4.4 mean grain diameters high and its window at least 1.5 largest grains
(the thin variants: only the latter), so a cell of coarse grains is taller than the height asked.
--no-wall-zone: the cells measured over the whole segment at the heights asked (the earlier
reading). --seeds: the packing seeds of the depth cells (the DEM-against-fitted claims; default
1,2,3 in quick and full mode; the first is the plain name, the others `_s<seed>`).

fine: only the fidelity/cost set at grains x2 (fine_<variant>, reference fine_ref: the finest
full cell affordable on the shared 2-core machine; about 25 min in all).
paper: the fidelity/cost set at the seed's fidelity (paper_<variant>, reference full_126_H1 =
cases/full_126_H1.toml: true grain sizes, ~1.9e5 grains, I = 2.5e-3); the variants push at the
same I = 2.5e-3 (the push-rate error is measured at grains x2, fine mode).

Every case is a plain dembeam cell case (cases/README.md); the names encode the role:
  tri_<soil>              triaxial porosity / modulus / peak (Table 1, claim "porosity constant")
  sweep_<soil>_n<NN>      porosity sweep at the sweep depth (K, p_u linear in n; 126 vs 532)
  depth_<soil>_n<NN>      base porosities (126 at 0.43, 532 at 0.40) at several depths
  fid_<variant>           soil 126 at 1 m: reference and the approximations (fidelity/cost)

Porosities are targets met by the packing's porosity control (dem/cells/packing.hpp; an
unreachable target is reported in the case's summary.json, packing.porosity_control). Soil 532
uses diameters uniform by number (PFC's `generate` default): uniform by volume cannot be
packed looser than ≈ 0.38 with f = 0.24 (Table 1: 0.408), see RESULTS.md.
"""
import math
import os
import sys

mode, out = sys.argv[1], sys.argv[2]
quick = mode == "quick"
WALL_ZONE = "--no-wall-zone" not in sys.argv[3:]
SEEDS = [1, 2, 3]
if "--seeds" in sys.argv[3:]:
    SEEDS = [int(v) for v in sys.argv[sys.argv.index("--seeds") + 1].split(",")]
os.makedirs(out, exist_ok=True)

M = 4.0 if quick else 1.0          # grain multiplier of the claim cells
I = 5e-3 if quick else 1e-3        # push inertial number of the claim cells
HALF = quick                       # half symmetry for the claim cells (quick only)
SWEEP_H = 3.0
DEPTHS = [1.0, 3.0, 5.0] if quick else [1.0, 2.0, 3.0, 4.0, 5.0]


DIST = {"126": "uniform_by_volume", "532": "uniform_by_number"}
SIZES_MM = {"126": (12.5, 16.0), "532": (5.0, 32.0)}   # d_min, d_max; d_mean = their mean (packing.hpp)


def cell_height(soil, mult, height, thin=False):
    """(segment height, wall zone) [m] of a cell asked at `height`: with the wall zone, one mean
    grain diameter s d_mean at each wall, the segment raised to the next mm above 4.4 s d_mean
    (not for the thin variants) and above a window of 1.5 s d_max, the loader's floor."""
    if not WALL_ZONE:
        return height, 0.0
    d_mean = 0.5 * sum(SIZES_MM[soil]) * mult / 1e3
    d_max = SIZES_MM[soil][1] * mult / 1e3
    floor = 2 * d_mean + 1.5 * d_max
    if not thin:
        floor = max(floor, 4.4 * d_mean)
    return max(height, (math.floor(floor * 1e3 + 1e-9) + 1) / 1e3), round(d_mean, 6)  # the next mm above


def py_case(name, soil, n, depths, mult=M, half=HALF, inertial=I, height=0.2, y_max=0.1,
            every=0.002, seed=1, thin=False):
    win = max(3 * every, 0.005)
    height, zone = cell_height(soil, mult, height, thin)
    wz = f"wall_zone_m = {zone}\n" if zone > 0 else ""
    return f'''[case]
name = "{name}"
question = "seed-claims validation cell ({mode})"
kind = "py_cell"
seed = {seed}
[gravel]
name = "{soil}"
distribution = "{DIST[soil]}"
grain_multiplier = {mult}
[cell]
porosity = {n}
depths_m = {depths}
half_symmetry = {"true" if half else "false"}
height_m = {height}
{wz}[push]
y_max_m = {y_max}
sample_every_m = {every}
inertial_number_max = {inertial}
k_window_m = {win}
pu_band_m = {win}
checkpoint_every = 10
[numerics]
consolidation_criterion = "equilibrium"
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
distribution = "{DIST[soil]}"
[triaxial]
size_m = {size}
porosity = {porosity}
confining_Pa = {conf}
max_axial_strain = {strain}
samples = 100
[output]
plots = false
'''


def write_and_exit(cases):
    for name, text in cases.items():
        with open(os.path.join(out, name + ".toml"), "w") as f:
            f.write(text)
    print(f"{len(cases)} cases in {out}")
    sys.exit(0)


cases = {}
if mode == "paper":
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "cases", "full_126_H1.toml")) as f:
        full = f.read()
    if WALL_ZONE:  # the committed case is the whole-segment cell (RESULTS.md); here its window
        full = full.replace("depths_m = [1.0]\n", "depths_m = [1.0]\nheight_m = 0.2\nwall_zone_m = %r\n"
                            % cell_height("126", 1.0, 0.2)[1])
    cases["full_126_H1"] = full
    paper = {
        "paper_half": dict(mult=1.0, half=True, inertial=2.5e-3),
        "paper_mult_x1.5": dict(mult=1.5, half=False, inertial=2.5e-3),
        "paper_mult_x2": dict(mult=2.0, half=False, inertial=2.5e-3),
        "paper_thin": dict(mult=1.0, half=False, inertial=2.5e-3, height=0.1, thin=True),
    }
    for name, kw in paper.items():
        cases[name] = py_case(name, "126", 0.41, [1.0], every=0.002, **kw)
    write_and_exit(cases)
if mode == "fine":
    # target 0.41: the seed's 0.43 is out of reach for these f = 0.25 spheres (the loosest
    # packing reached is 0.41; quick report), so the reachable porosity nearest to it is asked
    fine = {
        "fine_ref": dict(mult=2.0, half=False, inertial=1e-3),
        "fine_half": dict(mult=2.0, half=True, inertial=1e-3),
        "fine_mult_x1.5": dict(mult=3.0, half=False, inertial=1e-3),
        "fine_mult_x2": dict(mult=4.0, half=False, inertial=1e-3),
        "fine_thin": dict(mult=2.0, half=False, inertial=1e-3, height=0.1, thin=True),
        "fine_fast_I2.5e-3": dict(mult=2.0, half=False, inertial=2.5e-3),
    }
    for name, kw in fine.items():
        cases[name] = py_case(name, "126", 0.41, [1.0], every=0.002, **kw)
    write_and_exit(cases)
if quick:
    # targets: Table 1 at the first stress (0.436, 0.408); the others are predictions
    cases["tri_126"] = tri_case("tri_126", "126", 0.15, [50e3, 100e3], 0.436, 0.05)
    cases["tri_532"] = tri_case("tri_532", "532", 0.20, [50e3, 100e3, 200e3], 0.408, 0.03)
else:
    cases["tri_126"] = tri_case("tri_126", "126", 0.25, [50e3, 100e3], 0.436, 0.10)
    cases["tri_532"] = tri_case("tri_532", "532", 0.30, [50e3, 100e3, 200e3], 0.408, 0.10)
base = {"126": 0.43, "532": 0.40}
for soil in ("126", "532"):
    for n in (0.43, 0.40, 0.37):
        tag = f"{soil}_n{int(round(n * 100))}"
        if abs(n - base[soil]) < 1e-9:
            for i, sd in enumerate(SEEDS):  # DEM against the fitted equations: several packings
                nm = "depth_" + tag + ("" if i == 0 else "_s%d" % sd)
                cases[nm] = py_case(nm, soil, n, DEPTHS, seed=sd)
        else:
            cases["sweep_" + tag] = py_case("sweep_" + tag, soil, n, [SWEEP_H])
# fidelity / cost: soil 126, porosity 0.43, H = 1 m
FM = 4.0 if quick else 1.0
fid = {
    "fid_ref": dict(mult=FM, half=False, inertial=1e-3),
    "fid_half": dict(mult=FM, half=True, inertial=1e-3),
    "fid_mult_x1.5": dict(mult=FM * 1.5, half=False, inertial=1e-3),
    "fid_mult_x2": dict(mult=FM * 2.0, half=False, inertial=1e-3),
    "fid_thin": dict(mult=FM, half=False, inertial=1e-3, height=0.1, thin=True),
    "fid_fast_I2.5e-3": dict(mult=FM, half=False, inertial=2.5e-3),
    "fid_fast_I1e-2": dict(mult=FM, half=False, inertial=1e-2),
}
for name, kw in fid.items():
    cases[name] = py_case(name, "126", 0.43, [1.0], every=0.002, **kw)
write_and_exit(cases)
