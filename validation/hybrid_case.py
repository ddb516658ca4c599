#!/usr/bin/env python3
"""The seed's 0.25 m pile in gravel 126 as a `kind = "hybrid"` case with every fidelity knob
exposed: the case writer of validation/fitted_vs_dem and validation/speed_accuracy.

    from hybrid_case import KNOBS, write_case, run_case
    case = write_case(folder, dict(mult="3", seed="2"))   # writes case.toml + cells.toml
    rc, wall_s = run_case(dembeam, case, out_dir)         # dembeam run case -o out_dir

    python3 hybrid_case.py FOLDER [key=value ...]         # writes the two files, prints the path

The knobs and their defaults (the quick hybrid; height_m = auto is 0.1 m, or 1.53 d_max of
gravel 126 (16 mm) x mult when that is larger: the cell's floor of 1.5 largest grains):
  H_N=8000 steps=8 depths=0.75,1.5,2.5 mult=5 half=0 height_m=auto front_D=3 side_D=2 behind_D=1.5
  I=1e-3 relax=1 relax_steps=4000 scheme=A|B tol_d=1e-4 tol_f=1e-3 placement=explicit|adaptive
  adaptive_tol=0.02 max_cells=6 spacing_D=2 grid_first_D=0.004 grid_growth=1.35 grid_max_D=0.04
  limit_D=0.8 seed=1 threads=2 elements=50 L_m=5 y_head_D=0 stiffness_stress_Pa=0
  block_depth_m=0 block_front_D=8 block_behind_D=4 block_side_D=4 block_below_toe_D=2 block_x=search
  block_packing_stress_Pa=0 fidelity=fixed fidelity_s=4,3,2.5,2 fidelity_tol=0.05 fidelity_order=1
  fidelity_height=scaled wall_zone_m=0 size_correction=none porosity=0.43 porosity_state=packed
  porosity_tol=0.001 porosity_trials=4 porosity_profile=none block_porosity=cells
y_head_D > 0: head-deflection control to y_head_D x D in `steps` steps instead of H_N.
stiffness_stress_Pa > 0: every cell's contact stiffness from Eq 2 at this stress instead of its
depth's mean stress (the full 3-D body's one stiffness, for a like-with-like comparison).
block_depth_m > 0: a near-surface block of that depth ([hybrid] surface_block_*; its extents,
porosity-control parameter x (a number, or `search`) and compaction stress from the block_* knobs);
give `depths` below the block's used depths.
fidelity = adaptive|uniform: each cell's grain multiplier from the ladder fidelity_s ([hybrid] fidelity_*,
coupling/schemes/fidelity_refinement.hpp); the cells.toml multiplier stays `mult` (the segment height's
reference when fidelity_height = scaled).
porosity: the cells' porosity target ([cell] porosity); the block's too unless block_porosity is a
number ([hybrid] surface_block_porosity).
porosity_state = consolidated: the target is the consolidated cell's ([cell] porosity_target_state;
porosity_tol and porosity_trials its consolidated_porosity_tolerance and _trials).
porosity_profile = Z:N,Z:N,...: the cells' consolidated target per depth instead of `porosity`
([cell] porosity_profile_depths_m / porosity_profile, linear in depth between the points; needs
porosity_state = consolidated).
Every other key is the cases' default (cases/README.md). Standard library only.
"""
import os
import resource
import subprocess
import sys
import time

D = 0.25          # the seed's pile diameter [m]
D_MAX_126 = 0.016  # largest grain of gravel 126 [m]

KNOBS = {"H_N": "8000", "steps": "8", "depths": "0.75,1.5,2.5", "mult": "5", "half": "0",
         "height_m": "auto", "front_D": "3", "side_D": "2", "behind_D": "1.5", "I": "1e-3",
         "relax": "1", "relax_steps": "4000", "scheme": "A", "tol_d": "1e-4", "tol_f": "1e-3",
         "placement": "explicit", "adaptive_tol": "0.02", "max_cells": "6", "spacing_D": "2",
         "grid_first_D": "0.004", "grid_growth": "1.35", "grid_max_D": "0.04", "limit_D": "0.8",
         "seed": "1", "threads": "2", "elements": "50", "L_m": "5.0", "y_head_D": "0",
         "stiffness_stress_Pa": "0", "block_depth_m": "0", "block_front_D": "8", "block_behind_D": "4",
         "block_side_D": "4", "block_below_toe_D": "2", "block_x": "search", "block_packing_stress_Pa": "0",
         "fidelity": "fixed", "fidelity_s": "4,3,2.5,2", "fidelity_tol": "0.05", "fidelity_order": "1",
         "fidelity_height": "scaled", "wall_zone_m": "0", "size_correction": "none",
         "porosity": "0.43", "porosity_state": "packed", "porosity_tol": "0.001", "porosity_trials": "4",
         "porosity_profile": "none", "block_porosity": "cells"}


def resolve(knobs):
    """The knobs with the defaults filled in; unknown keys are an error."""
    bad = sorted(set(knobs) - set(KNOBS))
    if bad:
        raise ValueError("unknown hybrid knob(s): %s (known: %s)" % (", ".join(bad), ", ".join(KNOBS)))
    k = dict(KNOBS)
    k.update({a: str(b) for a, b in knobs.items()})
    if k["scheme"] not in ("A", "B"):
        raise ValueError("scheme must be A or B, not %r" % k["scheme"])
    if k["placement"] not in ("explicit", "adaptive"):
        raise ValueError("placement must be explicit or adaptive, not %r" % k["placement"])
    if k["size_correction"] not in ("none", "eq3"):
        raise ValueError("size_correction must be none or eq3, not %r" % k["size_correction"])
    if k["porosity_state"] not in ("packed", "consolidated"):
        raise ValueError("porosity_state must be packed or consolidated, not %r" % k["porosity_state"])
    if k["porosity_profile"] != "none" and k["porosity_state"] != "consolidated":
        raise ValueError("porosity_profile needs porosity_state=consolidated")
    if k["fidelity"] not in ("fixed", "adaptive", "uniform"):
        raise ValueError("fidelity must be fixed, adaptive or uniform, not %r" % k["fidelity"])
    return k


def height_m(k):
    if k["height_m"] == "auto":
        return max(0.1, 1.53 * D_MAX_126 * float(k["mult"]))
    return float(k["height_m"])


def case_texts(knobs):
    """(case.toml, cells.toml) of the knobs."""
    k = resolve(knobs)
    f = lambda key: repr(float(k[key]))  # noqa: E731
    b = lambda key: "true" if float(k[key]) != 0.0 else "false"  # noqa: E731
    depths = ", ".join(repr(float(x)) for x in k["depths"].split(","))
    hybrid = ['scheme = "%s"' % ("monotonic" if k["scheme"] == "A" else "partitioned"),
              'placement = "%s"' % k["placement"]]
    if k["placement"] == "explicit":
        hybrid.append("cell_depths_m = [%s]" % depths)
    else:
        hybrid += ["adaptive_tolerance = %s" % f("adaptive_tol"),
                   "adaptive_max_cells = %d" % int(k["max_cells"]),
                   "adaptive_min_spacing_D = %s" % f("spacing_D")]
    hybrid += ['cells = "dem"', 'cell_case = "cells.toml"',
               "grid_first_step_D = %s" % f("grid_first_D"), "grid_growth = %s" % f("grid_growth"),
               "grid_max_step_D = %s" % f("grid_max_D"), "grid_limit_D = %s" % f("limit_D"),
               'acceleration = "iqn_ils"',
               "tol_displacement = %s" % f("tol_d"), "tol_force = %s" % f("tol_f"),
               "threads = %d" % int(k["threads"])]
    if k["fidelity"] != "fixed":
        hybrid += ['fidelity = "%s"' % k["fidelity"],
                   "fidelity_multipliers = [%s]" % ", ".join(repr(float(x)) for x in k["fidelity_s"].split(",")),
                   "fidelity_tolerance = %s" % f("fidelity_tol"), "fidelity_order = %s" % f("fidelity_order"),
                   'fidelity_height = "%s"' % k["fidelity_height"]]
    if float(k["block_depth_m"]) > 0:
        hybrid += ["surface_block_depth_m = %s" % f("block_depth_m"),
                   "surface_block_front_D = %s" % f("block_front_D"),
                   "surface_block_behind_D = %s" % f("block_behind_D"),
                   "surface_block_side_D = %s" % f("block_side_D"),
                   "surface_block_below_toe_D = %s" % f("block_below_toe_D"),
                   "surface_block_packing_stress_Pa = %s" % f("block_packing_stress_Pa")]
        if k["block_x"] != "search":
            hybrid.append("surface_block_porosity_parameter = %s" % f("block_x"))
        if k["block_porosity"] != "cells":
            hybrid.append("surface_block_porosity = %s" % f("block_porosity"))
    if float(k["y_head_D"]) > 0:
        loading = ['control = "displacement"', "max_head_deflection_m = %r" % (float(k["y_head_D"]) * D),
                   "steps = %d" % int(k["steps"])]
    else:
        loading = ["max_head_shear_N = %s" % f("H_N"), "steps = %d" % int(k["steps"])]
    case = "\n".join([
        "# written by validation/hybrid_case.py: " + " ".join("%s=%s" % kv for kv in sorted(knobs.items())),
        "[case]", 'name = "seed_pile_126_hybrid"', 'kind = "hybrid"',
        'question = "The seed\'s 0.25 m pile in gravel 126 on DEM-cell springs (fidelity study)"', "",
        "[pile]", "elements = %d" % int(k["elements"]), "",
        "[[pile.sections]]", "length_m = %s" % f("L_m"), "diameter_m = %r" % D, "youngs_modulus_Pa = 2.1e11",
        "wall_thickness_m = 0.010", "",
        "[soil]", "[[soil.layers]]", "top_m = 0.0", "bottom_m = %s" % f("L_m"), 'model = "gravel_fitted"',
        'gravel = "126"', "",
        "[loading]"] + loading + ["",
        "[hybrid]"] + hybrid + ["", "[output]", "plots = false", "critical_length = false", ""])
    cells = "\n".join([
        "# written by validation/hybrid_case.py (the cells of case.toml)",
        "[case]", 'name = "seed_pile_126_hybrid_cells"', 'kind = "py_cell"', "seed = %d" % int(k["seed"]), "",
        "[gravel]", 'name = "126"', "grain_multiplier = %s" % f("mult")] +
        (['size_correction = "%s"' % k["size_correction"]] if k["size_correction"] != "none" else []) + ["",
        "[cell]", "pile_diameter_m = %r" % D,
        "front_m = %r" % (float(k["front_D"]) * D), "side_m = %r" % (float(k["side_D"]) * D),
        "behind_m = %r" % (float(k["behind_D"]) * D), "height_m = %r" % height_m(k),
        "half_symmetry = %s" % b("half")] + porosity_lines(k) + ["depths_m = [1.0]"] +
        (["wall_zone_m = %s" % f("wall_zone_m")] if float(k["wall_zone_m"]) > 0 else []) +
        (['porosity_target_state = "consolidated"', "consolidated_porosity_tolerance = %s" % f("porosity_tol"),
          "consolidated_porosity_trials = %d" % int(k["porosity_trials"])]
         if k["porosity_state"] == "consolidated" else []) +
        (["stiffness_stress_Pa = %s" % f("stiffness_stress_Pa")] if float(k["stiffness_stress_Pa"]) > 0 else []) + ["",
        "[push]", "inertial_number_max = %s" % f("I"), "relax = %s" % b("relax"),
        "relax_max_steps = %d" % int(k["relax_steps"]), "",
        "[numerics]", "threads = 1", "packing_stages = 8", "packing_steps_per_stage = 200",
        "packing_relax_steps = 2000", "consolidation_max_steps = 40000",
        # the criterion of the committed speed_accuracy and fitted_vs_dem numbers
        'consolidation_criterion = "equilibrium"', "",
        "[output]", "plots = false", "vtk = false", ""])
    return case, cells


def porosity_lines(k):
    """[cell] porosity (or the profile's two keys, 'Z:N,Z:N' -> depths and porosities)."""
    if k["porosity_profile"] == "none":
        return ["porosity = %r" % float(k["porosity"])]
    pts = [tuple(float(v) for v in q.split(":")) for q in k["porosity_profile"].split(",")]
    return ["porosity_profile_depths_m = [%s]" % ", ".join(repr(z) for z, _ in pts),
            "porosity_profile = [%s]" % ", ".join(repr(n) for _, n in pts)]


def write_case(folder, knobs):
    """Writes folder/case.toml and folder/cells.toml; returns the case path."""
    os.makedirs(folder, exist_ok=True)
    case, cells = case_texts(knobs)
    with open(os.path.join(folder, "cells.toml"), "w", encoding="utf-8") as fh:
        fh.write(cells)
    path = os.path.join(folder, "case.toml")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(case)
    return path


def run_case(dembeam, case, out, log=None, nice=10, cache=False):
    """dembeam run CASE -o OUT -q; returns (exit code, wall time [s]). Without `cache` the run does
    not use the cell cache (a fresh run: the wall time is the cost of the fidelity); `cache` = a
    folder runs it with `--cache` that folder."""
    rc, wall, _ = run_case_cpu(dembeam, case, out, log=log, nice=nice, cache=cache)
    return rc, wall


def run_case_cpu(dembeam, case, out, log=None, nice=10, cache=False):
    """As run_case, and the CPU time of the run (user + system of the process, all its threads) [s]:
    returns (exit code, wall [s], cpu [s])."""
    cache_args = ["--no-cache"] if not cache else ([] if cache is True else ["--cache", str(cache)])
    args = (["nice", "-n", str(nice)] if nice else []) + [dembeam, "run", case, "-o", out, "-q", "--no-plots",
                                                          "--force"] + cache_args
    # the children's rusage grows by this run alone: a process runs its cases one after the other
    u0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    r = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.time() - t0
    u1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if log:
        with open(log, "w", encoding="utf-8") as fh:
            fh.write(" ".join(args) + "\n" + r.stdout)
    return r.returncode, wall, (u1.ru_utime - u0.ru_utime) + (u1.ru_stime - u0.ru_stime)


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    knobs = {}
    for a in argv[2:]:
        if "=" not in a:
            print("hybrid_case.py: expected key=value, got %r" % a, file=sys.stderr)
            return 2
        key, value = a.split("=", 1)
        knobs[key] = value
    try:
        print(write_case(argv[1], knobs))
    except ValueError as e:
        print("hybrid_case.py: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
