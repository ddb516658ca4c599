#!/usr/bin/env python3
"""Cases of the coarse-graining convergence study: one py-cell case per grain multiplier s,
stiffness law and packing seed, all at 1.5 m with the hybrid's cell geometry and one target
porosity, so that only the coarse graining differs.

    make_cases.py OUTDIR [--multipliers 4,3,2,1.5,1] [--seeds 1,2,3] [--laws scaled_stiffness,constant_stiffness]
                         [--size-correction none|eq3] [--height 0.125] [--wall-zone 0]
                         [--lateral-wall-friction -1] [--porosity 0.40]
                         [--porosity-target-state packed|consolidated] [--consolidated-tolerance T]

--size-correction eq3 names the cases cg_s<s>_<law>_eq3_seed<n>: the same cells with their curves
mapped to the true grain size by Eq 3 ([gravel] size_correction; report.py checks them against
the post-mapped uncorrected runs). --height H (m) other than 0.125 names them
cg_s<s>_<law>_h<H>_seed<n> (the cell-height study of README.md); --wall-zone G (m) > 0 and
--lateral-wall-friction F other than -1 set [cell] wall_zone_m and lateral_wall_friction and add
_wz<G> and _lw<F> to the names; --porosity P other than 0.40 adds _n<P>.
--porosity-target-state consolidated makes P the porosity of the cell consolidated at 1.5 m
([cell] porosity_target_state; the packing is re-targeted until it is met) and adds _nc<P>
instead; --consolidated-tolerance sets its consolidated_porosity_tolerance.
"""
import argparse
import os

CELL = """[case]
name = "{name}"
question = "K and p_u at 1.5 m for grains x{s} ({law}), packing seed {seed}"
kind = "py_cell"
seed = {seed}

[gravel]
name = "126"
grain_multiplier = {s}
coarse_graining = "{law}"
{sc}
[cell]
pile_diameter_m = 0.25
front_m = 0.75
side_m = 0.5
behind_m = 0.375
height_m = {height}
half_symmetry = true
porosity = {porosity}
depths_m = [1.5]
{extra}
[push]
y_max_m = 0.1
sample_every_m = 0.002
inertial_number_max = 2.5e-3
k_window_m = 0.006
pu_band_m = 0.006
checkpoint_every = 10

[numerics]
consolidation_criterion = "equilibrium"
threads = {threads}

[output]
plots = false
vtk = false
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("outdir")
    ap.add_argument("--multipliers", default="4,3,2,1.5,1")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--laws", default="scaled_stiffness,constant_stiffness")
    ap.add_argument("--porosity", type=float, default=0.40)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--size-correction", default="none", choices=["none", "eq3"])
    ap.add_argument("--wall-zone", type=float, default=0.0,
                    help="[cell] wall_zone_m in m; > 0 adds _wz<g> to the names")
    ap.add_argument("--lateral-wall-friction", type=float, default=-1.0,
                    help="[cell] lateral_wall_friction; other than -1 adds _lw<f> to the names")
    ap.add_argument("--height", type=float, default=0.125,
                    help="cell (segment) height in m; other than 0.125 adds _h<height> to the names")
    ap.add_argument("--porosity-target-state", default="packed", choices=["packed", "consolidated"],
                    help="[cell] porosity_target_state; consolidated adds _nc<porosity> to the names")
    ap.add_argument("--consolidated-tolerance", type=float, default=None,
                    help="[cell] consolidated_porosity_tolerance (with --porosity-target-state consolidated)")
    a = ap.parse_args()
    consolidated = a.porosity_target_state == "consolidated"
    os.makedirs(a.outdir, exist_ok=True)
    names = []
    for s in [float(x) for x in a.multipliers.split(",")]:
        for law in a.laws.split(","):
            if s == 1.0 and law != "scaled_stiffness":
                continue  # s = 1: both laws are the same cell
            for seed in [int(x) for x in a.seeds.split(",")]:
                tag = "" if a.size_correction == "none" else "_" + a.size_correction
                htag = "" if a.height == 0.125 else "_h%g" % a.height
                htag += "" if a.wall_zone == 0 else "_wz%g" % a.wall_zone
                htag += "" if a.lateral_wall_friction == -1 else "_lw%g" % a.lateral_wall_friction
                if consolidated:
                    htag += "_nc%g" % a.porosity
                else:
                    htag += "" if a.porosity == 0.40 else "_n%g" % a.porosity
                extra = ("wall_zone_m = %r\n" % a.wall_zone if a.wall_zone else "") + \
                        ("lateral_wall_friction = %r\n" % a.lateral_wall_friction if a.lateral_wall_friction != -1 else "")
                if consolidated:
                    extra += 'porosity_target_state = "consolidated"\n'
                    if a.consolidated_tolerance is not None:
                        extra += "consolidated_porosity_tolerance = %r\n" % a.consolidated_tolerance
                name = "cg_s%g_%s%s%s_seed%d" % (s, law.split("_")[0], tag, htag, seed)
                with open(os.path.join(a.outdir, name + ".toml"), "w") as f:
                    f.write(CELL.format(name=name, s=s, law=law, seed=seed, sc=('size_correction = "%s"\n' % a.size_correction) if tag else "",
                                        porosity=a.porosity, threads=a.threads, height=a.height,
                                        extra=extra))
                names.append(name)
    print("\n".join(names))


if __name__ == "__main__":
    main()
