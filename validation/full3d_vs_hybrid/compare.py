#!/usr/bin/env python3
"""The full 3-D DEM pile against the hybrid with 3, 5 and 7 slice cells of the same grains
(driven by run.sh; standard library, matplotlib for the chart when present).

    compare.py DEMBEAM OUT [--quick | --medium] [--seeds 1,2,3] [--mult 4] [--cells 3,5,7] [--jobs 2]
                         [--full-threads 1] [--porosity-parameter X] [--own-stiffness] [--surface-block DEPTH] [--reuse]
                         [--cell-porosity N] [--cell-porosity-profile Z:N,Z:N] [--cell-wall-zone W]
                         [--only RUN,RUN]
                         [--report-only]

Per packing seed: one `kind = "full_dem_pile"` run (the pile in one DEM body) and one hybrid
run per cell count (cases by validation/hybrid_case.py), all displacement-controlled to a head
deflection of 0.1 D. Same grains (gravel 126 x mult), porosity target 0.43 and coarse-graining
law. Same contact stiffness: the body has one (Eq 2 at its mid-embedment mean stress p_ref), so
the hybrid cells get that one stiffness too (`[cell] stiffness_stress_Pa = p_ref`); with
--own-stiffness each cell keeps its depth's Eq 2 stiffness instead (the hybrid as used).
--surface-block DEPTH adds, per cell count, a hybrid with a near-surface block DEPTH m deep
([hybrid] surface_block_*: the body's extents, porosity-control parameter, compaction stress and
stiffness; segments of D) whose curves replace the slice cells above DEPTH - D; the slice cells
of that count below it stay (runs hybridN_block_sS).
Writes OUT/REPORT.md, OUT/results.csv, OUT/head.csv (all curves) and OUT/comparison.png.
REPORT.md also gives per run kind the head shear at 0.02, 0.04 and 0.1 D over the seeds (mean
± sd, and its difference from the full model of the same seed) and each body's settled ground
against the pile's ground level.
--porosity-parameter X: the full body and the block one trial of the porosity control at x = X
(no search; e.g. the x a search kept on one seed, reused: the body is then the searched one bit
for bit).
--cell-porosity N: the slice cells' porosity target N instead of 0.43 (the block keeps 0.43: its
own surface_block_porosity); the hybrid runs are named hybridN[_block]_nN_sS.
--cell-porosity-profile Z:N,Z:N,...: the slice cells' target per depth, of the cell consolidated
at its depth ([cell] porosity_target_state = "consolidated", porosity_profile: linear in depth
between the points, the end values beyond), e.g. the full body's interior porosity per depth band
(its summary.json body.porosity_by_depth; the block keeps 0.43); runs hybridN[_block]_np_sS.
--cell-wall-zone W: the slice cells measured clear of their top and bottom walls' loose layers
([cell] wall_zone_m = W, the cells' height raised to 2 W + 1.5 d_max when that is taller, so the
window keeps 1.5 largest grains): their porosity is then an interior's, as the body's; adds _wzW.
--reuse: the runs OUT already holds finished (in OUT/cost.json, summary.json written) are not run
again (e.g. the block hybrids added to an earlier run of the same seeds); a full model is reused
under --porosity-parameter X only if its porosity control kept X.
--only RUN,RUN: run only these of the runs (names as in results.csv, e.g. hybrid3_block_s2); the
report covers the runs of the options that OUT holds. One invocation on an OUT at a time (each
writes its cases).
--full-threads N: the full model's engine threads (results do not depend on it; the hybrids
run on one thread each).
Every run's wall time and the CPU time of its process (user + system, os.wait4) are reported:
on a shared machine the CPU time is the figure that does not depend on the other users.
"""
import csv
import hashlib
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from hybrid_case import write_case  # noqa: E402

D = 0.25
RHO, G, N_TARGET, K0 = 2600.0, 9.81, 0.43, 0.5

# the seed's pile (full) and the quick one (a short pile in a small body: the machinery on a
# problem that runs in minutes, not a physical answer)
MODES = {
    "full": dict(L=5.0, elements=20, steps=10, extents=dict(front_D=8, behind_D=4, side_D=4, below_toe_D=2),
                 depths={3: [0.75, 1.5, 2.5], 5: [0.5, 0.75, 1.5, 2.5, 3.5],
                         7: [0.25, 0.5, 0.75, 1.5, 2.5, 3.5, 4.5]},
                 py_depths=[0.75, 1.5, 2.5], porosity_parameter=None),
    # the seed's pile in a body of the quick extents (4D, 2D, 2D, 1D): below the reference's
    # minimum extents, 5 steps, one trial of the porosity control at its loosest
    "medium": dict(L=5.0, elements=20, steps=5, extents=dict(front_D=4, behind_D=2, side_D=2, below_toe_D=1),
                   depths={3: [0.75, 1.5, 2.5], 5: [0.5, 0.75, 1.5, 2.5, 3.5],
                           7: [0.25, 0.5, 0.75, 1.5, 2.5, 3.5, 4.5]},
                   py_depths=[0.75, 1.5, 2.5], porosity_parameter=1.0),
    "quick": dict(L=1.0, elements=5, steps=4, extents=dict(front_D=4, behind_D=2, side_D=2, below_toe_D=1),
                  depths={3: [0.2, 0.5, 0.8], 5: [0.1, 0.3, 0.5, 0.7, 0.9],
                          7: [0.1, 0.2, 0.3, 0.5, 0.6, 0.7, 0.9]},
                  py_depths=[0.1, 0.5, 0.9], porosity_parameter=1.0),
}


def p_ref(L):
    """The body's stiffness stress: (1 + 2 K0)/3 * gamma * L/2 (dem/full3d/soil_body.hpp)."""
    return (1 + 2 * K0) / 3 * RHO * G * (1 - N_TARGET) * 0.5 * L


def packing_stress(m):
    """The body's compaction stress gamma H / 2, H = L + below_toe (dem/full3d/soil_body.hpp)."""
    return RHO * G * (1 - N_TARGET) * 0.5 * (m["L"] + m["extents"]["below_toe_D"] * D)


def full_case(folder, m, mult, seed, threads):
    os.makedirs(folder, exist_ok=True)
    e = m["extents"]
    lines = [
        "# written by validation/full3d_vs_hybrid/compare.py",
        "[case]", 'name = "full3d_126_x%g_s%d"' % (mult, seed), 'kind = "full_dem_pile"',
        'question = "The pile in one full 3-D DEM body: the reference of the hybrid"', "",
        "[pile]", "elements = %d" % m["elements"], "",
        "[[pile.sections]]", "length_m = %r" % m["L"], "diameter_m = %r" % D, "youngs_modulus_Pa = 2.1e11",
        "wall_thickness_m = 0.010", "",
        "[loading]", 'control = "displacement"', "max_head_deflection_m = %r" % (0.1 * D),
        "steps = %d" % m["steps"], "",
        "[gravel]", 'name = "126"', "grain_multiplier = %r" % float(mult), "",
        "[full_dem]", "seed = %d" % seed, "threads = %d" % threads, "porosity = %r" % N_TARGET,
    ] + ["%s = %r" % (k, float(v)) for k, v in e.items()]
    if m["porosity_parameter"] is not None:
        lines.append("porosity_parameter = %r" % m["porosity_parameter"])
    lines += ["", "[output]", "plots = false", ""]
    path = os.path.join(folder, "case.toml")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines))
    return path


def start(dembeam, case, out, log):
    args = ["nice", "-n", "5", dembeam, "run", case, "-o", out, "-q", "--no-plots", "--force"]
    if "hybrid" in case:
        args.append("--no-cache")
    fh = open(log, "w", encoding="utf-8")
    fh.write(" ".join(args) + "\n")
    fh.flush()
    return subprocess.Popen(args, stdout=fh, stderr=subprocess.STDOUT), fh, time.time()


def run_all(dembeam, jobs, parallel):
    """jobs: list of (name, case, out, log). At most `parallel` at once. name -> (rc, wall, cpu,
    digest of the case texts)."""
    pending, running, done = list(jobs), {}, {}
    cases = {j[0]: j[1] for j in jobs}
    while pending or running:
        while pending and len(running) < parallel:
            name, case, out, log = pending.pop(0)
            p, fh, t0 = start(dembeam, case, out, log)
            running[p.pid] = (name, p, fh, t0)
            print("  started %s" % name, flush=True)
        pid, status, ru = os.wait4(-1, 0)
        if pid not in running:
            continue
        name, p, fh, t0 = running.pop(pid)
        fh.close()
        rc = os.waitstatus_to_exitcode(status)
        done[name] = (rc, time.time() - t0, ru.ru_utime + ru.ru_stime, case_digest(cases[name]))
        print("  %s: exit %d, wall %.0f s, CPU %.0f s" % ((name,) + done[name][:3]), flush=True)
    return done


def case_digest(case):
    """The case texts of a run (case.toml and, for a hybrid, cells.toml) as one digest; a full
    model's without its porosity_parameter line (checked on the run's kept x instead)."""
    h = hashlib.sha256()
    folder = os.path.dirname(case)
    for f in ("case.toml", "cells.toml"):
        path = os.path.join(folder, f)
        if os.path.exists(path):
            text = open(path, encoding="utf-8").read()
            h.update("".join(l for l in text.splitlines(True) if not l.startswith("porosity_parameter")).encode())
    return h.hexdigest()


def reusable(name, cost, case, out, m):
    """--reuse: a finished run (exit 0 or 4, summary.json written) of the same case texts; a full
    model under a given porosity parameter only if its control kept that x (one trial at the kept
    x is the searched body bit for bit)."""
    try:
        s = json.load(open(os.path.join(out, "summary.json"), encoding="utf-8"))
    except (OSError, ValueError):
        return False
    if cost[0] not in (0, 4) or len(cost) < 4 or cost[3] != case_digest(case):
        return False
    if name.startswith("full") and m["porosity_parameter"] is not None:
        kept = s.get("body", {}).get("porosity_control", {}).get("compaction_parameter")
        return kept is not None and float(kept) == float(m["porosity_parameter"])
    return True


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def head_curve(out):
    rows = read_csv(os.path.join(out, "head.csv"))
    return [(float(r["y_head_m"]), float(r["head_shear_N"])) for r in rows]


def max_moment(out):
    rows = read_csv(os.path.join(out, "profiles.csv"))
    last = max(int(float(r["step"])) for r in rows)
    best = max((r for r in rows if int(float(r["step"])) == last), key=lambda r: abs(float(r["M_Nm"])))
    return abs(float(best["M_Nm"])), float(best["z_m"])


def py_at(out, depth, full):
    """(z, [(y, p)]) on the load path nearest `depth`: the body's segment (p_curves.csv) or the
    hybrid's beam station (py_visited.csv, the points its spring visited, step > 0)."""
    rows = read_csv(os.path.join(out, "p_curves.csv" if full else "py_visited.csv"))
    key = "segment" if full else "station"
    zs = sorted({(float(r["z_m"]), r[key]) for r in rows})
    z, k = min(zs, key=lambda t: abs(t[0] - depth))
    pts = [(float(r["y_m"]), float(r["p_N_m"])) for r in rows if r[key] == k and float(r["step"]) > 0]
    return z, sorted(pts)


def cell_curve(out, depth):
    """(z, [(y, p)]) of the hybrid's cell curve nearest `depth` (cell_curves.csv, step 0)."""
    rows = read_csv(os.path.join(out, "cell_curves.csv"))
    zs = sorted({(float(r["z_m"]), r["cell"]) for r in rows})
    z, k = min(zs, key=lambda t: abs(t[0] - depth))
    return z, sorted((float(r["y_m"]), float(r["p_N_m"])) for r in rows if r["cell"] == k and float(r["step"]) == 0)


def interp(curve, y):
    """Linear interpolation in a curve of (y, value); a curve of y >= 0 only (a cell's) is odd
    in y (the push backwards mirrors it); NaN beyond its last point."""
    c = sorted(curve)
    if y < 0 and c and c[0][0] >= 0:
        return -interp(c, -y)
    if not c or y > c[-1][0] * (1 + 1e-9):
        return float("nan")
    for (y0, h0), (y1, h1) in zip(c, c[1:]):
        if y0 <= y <= y1:
            return h0 + (h1 - h0) * (y - y0) / (y1 - y0) if y1 > y0 else h1
    return c[0][1]


def main(argv):
    if len(argv) < 3 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 2
    dembeam, out = argv[1], argv[2]
    opts = dict(mode="full", seeds="1,2,3", mult="4", cells="3,5,7", jobs="2", own="0", block="0", full_threads="1")
    # flags (option -> (key, value)) and options with a value (option -> key)
    flags = {"--quick": ("mode", "quick"), "--medium": ("mode", "medium"), "--report-only": ("report_only", "1"),
             "--reuse": ("reuse", "1"), "--own-stiffness": ("own", "1")}
    valued = {"--cell-porosity": "cell_porosity", "--cell-porosity-profile": "profile",
              "--cell-wall-zone": "wall_zone", "--only": "only", "--seeds": "seeds", "--mult": "mult",
              "--cells": "cells", "--jobs": "jobs", "--surface-block": "block", "--porosity-parameter": "x",
              "--full-threads": "full_threads"}
    i = 3
    while i < len(argv):
        a = argv[i]
        if a in flags:
            k, v = flags[a]
            opts[k] = v
        elif a in valued and i + 1 < len(argv):
            opts[valued[a]] = argv[i + 1]
            i += 1
        else:
            print("compare.py: %s %s" % ("no value after" if a in valued else "unknown argument", a), file=sys.stderr)
            return 2
        i += 1
    m = dict(MODES[opts["mode"]])
    if "x" in opts:
        m["porosity_parameter"] = float(opts["x"])
    seeds = [int(s) for s in opts["seeds"].split(",")]
    ncells = [int(c) for c in opts["cells"].split(",")]
    mult = float(opts["mult"])
    parallel = int(opts["jobs"])
    os.makedirs(out, exist_ok=True)
    pr = p_ref(m["L"])
    cell_n = float(opts["cell_porosity"]) if "cell_porosity" in opts else None
    profile = opts.get("profile")
    if profile is not None and cell_n is not None:
        print("compare.py: give --cell-porosity or --cell-porosity-profile, not both", file=sys.stderr)
        return 2
    try:
        pts = [tuple(float(v) for v in q.split(":")) for q in profile.split(",")] if profile else []
        if any(len(q) != 2 for q in pts):
            raise ValueError
        wz = float(opts.get("wall_zone", 0))
    except ValueError:
        print("compare.py: --cell-porosity-profile needs Z:N,Z:N,... (depth m : porosity) and --cell-wall-zone "
              "a number, not %r / %r" % (profile, opts.get("wall_zone")), file=sys.stderr)
        return 2
    tag = "_n%g" % cell_n if cell_n is not None else ("_np" if profile else "")
    tag += "_wz%g" % wz if wz > 0 else ""

    def cell_knobs(knobs, block):
        """The slice cells' porosity target and window of the options."""
        if cell_n is not None:
            knobs["porosity"] = cell_n
        if profile:
            knobs["porosity_state"], knobs["porosity_profile"] = "consolidated", profile
        if (cell_n is not None or profile) and block:
            knobs["block_porosity"] = N_TARGET
        if wz > 0:
            knobs["wall_zone_m"] = wz
            knobs["height_m"] = max(0.1, 1.53 * 0.016 * mult, 2 * wz + 1.5 * 0.016 * mult + 1e-6)
    jobs = []
    for sd in seeds:
        c = full_case(os.path.join(out, "cases", "full_s%d" % sd), m, mult, sd, threads=int(opts["full_threads"]))
        jobs.append(("full_s%d" % sd, c, os.path.join(out, "full_s%d" % sd), os.path.join(out, "full_s%d.log" % sd)))
        for n in ncells:
            knobs = dict(mult=mult, seed=sd, L_m=m["L"], y_head_D=0.1, steps=m["steps"],
                         depths=",".join(str(z) for z in m["depths"][n]), limit_D=0.3, threads=1)
            if opts["own"] != "1":
                knobs["stiffness_stress_Pa"] = pr
            cell_knobs(knobs, False)
            name = "hybrid%d%s_s%d" % (n, tag, sd)
            c = write_case(os.path.join(out, "cases", name), knobs)
            jobs.append((name, c, os.path.join(out, name), os.path.join(out, name + ".log")))
        block = float(opts["block"])
        for n in ncells if block > 0 else []:
            # the block's segments of D; its lowest (the toe) is not used: slice cells below block - D
            segs = max(2, int(round(block / D)))
            below = [z for z in m["depths"][n] if z > block - block / segs + 1e-9]
            e = m["extents"]
            knobs = dict(mult=mult, seed=sd, L_m=m["L"], y_head_D=0.1, steps=m["steps"],
                         depths=",".join(str(z) for z in below), limit_D=0.3, threads=1,
                         block_depth_m=block, block_front_D=e["front_D"], block_behind_D=e["behind_D"],
                         block_side_D=e["side_D"], block_below_toe_D=e["below_toe_D"],
                         block_packing_stress_Pa=packing_stress(m))
            if m["porosity_parameter"] is not None:
                knobs["block_x"] = m["porosity_parameter"]
            if opts["own"] != "1":
                knobs["stiffness_stress_Pa"] = pr
            cell_knobs(knobs, True)
            name = "hybrid%d_block%s_s%d" % (n, tag, sd)
            c = write_case(os.path.join(out, "cases", name), knobs)
            jobs.append((name, c, os.path.join(out, name), os.path.join(out, name + ".log")))
    print("full3d_vs_hybrid (%s): %d runs, at most %d at once -> %s" % (opts["mode"], len(jobs), parallel, out),
          flush=True)
    cost_file = os.path.join(out, "cost.json")
    if opts.get("report_only") == "1":  # the runs are there: tables and chart again
        cost = {k: tuple(v) for k, v in json.load(open(cost_file, encoding="utf-8")).items()}
        jobs = [j for j in jobs if j[0] in cost]
    else:
        cost = {}
        if opts.get("reuse") == "1" and os.path.exists(cost_file):
            old = {k: tuple(v) for k, v in json.load(open(cost_file, encoding="utf-8")).items()}
            cases = {j[0]: j[1] for j in jobs}
            # the runs of other options stay in cost.json (a later --reuse with them finds them)
            cost = {k: v for k, v in old.items() if k not in cases or reusable(k, v, cases[k], os.path.join(out, k), m)}
            for k in sorted(set(cost) & set(cases)):
                print("  reused %s" % k, flush=True)
        only = set(opts["only"].split(",")) if opts.get("only") else None
        cost.update(run_all(dembeam, [j for j in jobs if j[0] not in cost and (only is None or j[0] in only)],
                            parallel))
        current = set(cost)  # run now or reused: the report's runs
        # merged with the runs of other options OUT holds (--reuse keeps them in cost.json)
        if os.path.exists(cost_file):
            merged = json.load(open(cost_file, encoding="utf-8"))
            merged.update(cost)
            cost = {k: tuple(v) for k, v in merged.items()}
        with open(cost_file, "w", encoding="utf-8") as fh:
            json.dump(cost, fh)
        jobs = [j for j in jobs if j[0] in current]  # --only, --reuse: the runs there are of these options
    # results
    rows, curves = [], []
    y_eval = 0.1 * D
    for name, _, o, _ in jobs:
        rc, wall, cpu = cost[name][:3]
        row = dict(run=name, exit=rc, wall_s=round(wall, 1), cpu_s=round(cpu, 1))
        try:
            hc = head_curve(o)
            row["y_head_last_m"] = hc[-1][0]
            row["H_last_N"] = hc[-1][1]
            row["H_at_0.1D_N"] = interp(hc, y_eval)
            row["H_at_0.05D_N"] = interp(hc, 0.5 * y_eval)
            row["H_at_0.025D_N"] = interp(hc, 0.25 * y_eval)
            row["H_at_0.02D_N"] = interp(hc, 0.2 * y_eval)   # 5 mm (--medium: its first load step)
            row["H_at_0.04D_N"] = interp(hc, 0.4 * y_eval)   # 10 mm
            mm, mz = max_moment(o)
            row["M_max_Nm"], row["M_max_depth_m"] = mm, mz
            for z in m["py_depths"]:
                zz, pts = py_at(o, z, name.startswith("full"))
                row["py_z%g_depth_m" % z] = zz
                row["py_z%g_p_at_ymax_N_m" % z] = pts[-1][1] if pts else float("nan")
                row["py_z%g_ymax_m" % z] = pts[-1][0] if pts else float("nan")
            if not name.startswith("full"):
                full_out = os.path.join(out, "full_s%d" % int(name.split("_s")[1]))
                for z in m["py_depths"]:
                    try:
                        _, fp = py_at(full_out, z, True)
                        cz, cc = cell_curve(o, z)
                        row["cell_z%g_depth_m" % z] = cz
                        row["cell_z%g_p_at_full_y_N_m" % z] = interp(cc, fp[-1][0]) if fp else float("nan")
                    except (OSError, ValueError):
                        pass
            for y, h in hc:
                curves.append(dict(run=name, y_head_m=y, head_shear_N=h))
            s = json.load(open(os.path.join(o, "summary.json"), encoding="utf-8"))
            if name.startswith("full"):
                b = s.get("body", {})
                row["porosity_interior"] = b.get("porosity_interior")
                row["porosity_with_walls"] = b.get("porosity_with_walls")
                row["grains"] = b.get("grains")
                row["body_prep_wall_s"] = b.get("wall_s")
                row["body_prep_cpu_s"] = b.get("cpu_s")
                c = b.get("cost", {})
                for part in ("first_preparation", "fill_preparation", "levelled_settling"):
                    if part in c:
                        row[part + "_cpu_s"] = c[part].get("cpu_s")
                        row[part + "_steps"] = c[part].get("steps")
                row["porosity_trials"] = len(c.get("trials", []))
                row["coupled_run_cpu_s"] = s.get("cpu_s", {}).get("coupled_run")
                row["coupled_run_wall_s"] = s.get("wall_s", {}).get("coupled_run")
                row["coupling_iterations"] = s.get("coupling_iterations")
                dm = s.get("coupled_run_dem", {})
                row["coupled_run_dem_steps"] = (dm.get("push_steps") or 0) + (dm.get("relax_steps") or 0)
                # the settled ground against the pile's ground level (0 when levelled)
                if "ground_level_m" in b:
                    row["ground_offset_m"] = b.get("ground_z_m") - b["ground_level_m"]
                    if "grain_tops_in_front_z_m" in b:
                        row["grain_tops_offset_m"] = b["grain_tops_in_front_z_m"] - b["ground_level_m"]
            else:
                row["porosity_cells"] = s.get("fitted_porosity")
                row["porosity_packing"] = s.get("dem_packing", {}).get("porosity")
                if "surface_block" in s:
                    row["block_porosity_interior"] = s["surface_block"].get("porosity_interior")
                    row["block_grains"] = s["surface_block"].get("grains")
                    sb = s["surface_block"]
                    if "body_height_m" in sb:
                        row["block_ground_offset_m"] = sb.get("ground_z_m") - sb["body_height_m"]
                        if "grain_tops_in_front_z_m" in sb:
                            row["block_grain_tops_offset_m"] = sb["grain_tops_in_front_z_m"] - sb["body_height_m"]
        except (OSError, ValueError, KeyError, IndexError) as e:
            row["error"] = str(e)
        rows.append(row)
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(os.path.join(out, "results.csv"), "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(out, "head.csv"), "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=["run", "y_head_m", "head_shear_N"])
        w.writeheader()
        w.writerows(curves)
    # report
    lines = ["# full3d_vs_hybrid (%s), gravel 126 x %g, seeds %s" % (opts["mode"], mult, opts["seeds"]), "",
             "Pile D = %g m, L = %g m, head deflection to 0.1 D in %d steps; hybrid cell stiffness: %s." %
             (D, m["L"], m["steps"], "each depth's own Eq 2" if opts["own"] == "1" else
              "the body's one Eq 2 stiffness at p_ref = %.0f Pa" % pr), "",
             "| run | exit | H at 0.025D [N] | H at 0.05D [N] | H at 0.1D [N] | M_max [kN m] at z [m] | porosity | wall [s] | CPU [s] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        por = r.get("porosity_interior") if r["run"].startswith("full") else r.get("porosity_cells")
        por_s = ("%.3f" % por) if isinstance(por, (int, float)) else "-"
        if r["run"].startswith("full") and isinstance(r.get("porosity_with_walls"), (int, float)):
            por_s += " (with walls %.3f)" % r["porosity_with_walls"]
        if isinstance(r.get("block_porosity_interior"), (int, float)):
            por_s += " (block %.3f, %d grains)" % (r["block_porosity_interior"], r.get("block_grains") or 0)
        f = lambda k, s=1.0, fmt="%.0f": (fmt % (r[k] * s)) if isinstance(r.get(k), (int, float)) and not math.isnan(r[k]) else "-"  # noqa: E731
        lines.append("| %s | %d | %s | %s | %s | %s at %s | %s | %.0f | %.0f |" %
                     (r["run"], r["exit"], f("H_at_0.025D_N"), f("H_at_0.05D_N"), f("H_at_0.1D_N"),
                      f("M_max_Nm", 1e-3, "%.2f"),
                      f("M_max_depth_m", 1.0, "%.2f"), por_s, r["wall_s"], r["cpu_s"]))
    lines += ["", "p-y: the last visited point (y [mm], p [kN/m]) of the curve nearest each depth:", "",
              "| run | " + " | ".join("z = %g m" % z for z in m["py_depths"]) + " |",
              "|---|" + "---|" * len(m["py_depths"])]
    for r in rows:
        cells = []
        for z in m["py_depths"]:
            k = "py_z%g" % z
            if isinstance(r.get(k + "_ymax_m"), (int, float)):
                cells.append("%.1f mm, %.2f (at %.2f m)" % (r[k + "_ymax_m"] * 1e3, r[k + "_p_at_ymax_N_m"] * 1e-3,
                                                             r[k + "_depth_m"]))
            else:
                cells.append("-")
        lines.append("| %s | %s |" % (r["run"], " | ".join(cells)))
    lines += ["", "The hybrid's cell curve nearest each depth, p [kN/m] at the body's last y there:", "",
              "| run | " + " | ".join("z = %g m" % z for z in m["py_depths"]) + " |",
              "|---|" + "---|" * len(m["py_depths"])]
    for r in rows:
        if r["run"].startswith("full"):
            continue
        cells = []
        for z in m["py_depths"]:
            v = r.get("cell_z%g_p_at_full_y_N_m" % z)
            cells.append("%.2f (cell at %.2f m)" % (v * 1e-3, r["cell_z%g_depth_m" % z])
                         if isinstance(v, float) and not math.isnan(v) else "-")
        lines.append("| %s | %s |" % (r["run"], " | ".join(cells)))
    # over the packing seeds: per run kind the mean and sd of the head shear, and of its
    # difference from the full model of the same seed
    by_seed = {(r["run"].rsplit("_s", 1)[0], r["run"].rsplit("_s", 1)[1]): r for r in rows if "_s" in r["run"]}
    kinds = []
    for r in rows:
        k = r["run"].rsplit("_s", 1)[0]
        if k not in kinds:
            kinds.append(k)
    seeds = sorted({sd for _, sd in by_seed}, key=int)

    def mean_sd(v):
        v = [x for x in v if isinstance(x, (int, float)) and not math.isnan(x)]
        if not v:
            return float("nan"), float("nan"), 0
        mu = sum(v) / len(v)
        sd = math.sqrt(sum((x - mu) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")
        return mu, sd, len(v)

    lines += ["", "Over the seeds (%s): head shear mean ± sd [kN] (difference from the full model of the same "
              "seed, mean ± sd [%%]):" % ",".join(seeds), "",
              "| run | H at 0.02D | H at 0.04D | H at 0.1D | CPU [s] |", "|---|---|---|---|---|"]
    for k in kinds:
        cells = []
        for key in ("H_at_0.02D_N", "H_at_0.04D_N", "H_at_0.1D_N"):
            mu, sd, n = mean_sd([by_seed[(k, sd_)].get(key) for sd_ in seeds if (k, sd_) in by_seed])
            txt = "%.2f ± %.2f" % (mu * 1e-3, sd * 1e-3) if n > 1 else "%.2f" % (mu * 1e-3)
            if not k.startswith("full"):
                d = [by_seed[(k, sd_)].get(key) / by_seed[("full", sd_)].get(key) * 100 - 100
                     for sd_ in seeds if (k, sd_) in by_seed and ("full", sd_) in by_seed
                     and isinstance(by_seed[(k, sd_)].get(key), (int, float))
                     and isinstance(by_seed[("full", sd_)].get(key), (int, float))]
                dm, dsd, dn = mean_sd(d)
                txt += " (%+.1f ± %.1f %%)" % (dm, dsd) if dn > 1 else " (%+.1f %%)" % dm
            cells.append(txt)
        cmu, csd, cn = mean_sd([by_seed[(k, sd_)].get("cpu_s") for sd_ in seeds if (k, sd_) in by_seed])
        cells.append("%.0f ± %.0f" % (cmu, csd) if cn > 1 else "%.0f" % cmu)
        lines.append("| %s | %s |" % (k, " | ".join(cells)))
    lines += ["", "The settled ground against the pile's ground level (measured ground and grain tops in front "
              "of the pile, at rest) [m]:", ""]
    for r in rows:
        for pre, what in (("", "body"), ("block_", "block")):
            if isinstance(r.get(pre + "ground_offset_m"), (int, float)):
                lines.append("- %s (%s): ground %+.3f, grain tops %+.3f" %
                             (r["run"], what, r[pre + "ground_offset_m"], r.get(pre + "grain_tops_offset_m", float("nan"))))
    with open(os.path.join(out, "REPORT.md"), "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 1 + len(m["py_depths"]), figsize=(4.2 * (1 + len(m["py_depths"])), 3.6))
        for name, _, o, _ in jobs:
            try:
                hc = head_curve(o)
            except OSError:
                continue
            full = name.startswith("full")
            st = dict(color="k", lw=2) if full else dict(lw=1, ls="--")
            ax[0].plot([y / D for y, _ in hc], [h * 1e-3 for _, h in hc], label=name, **st)
            for j, z in enumerate(m["py_depths"]):
                zz, pts = py_at(o, z, full)
                ax[j + 1].plot([y / D for y, _ in pts], [p * 1e-3 for _, p in pts], marker="o", ms=3,
                               label="%s (z %.2f m)" % (name, zz), **st)
        ax[0].set_xlabel("head deflection y / D")
        ax[0].set_ylabel("head shear H [kN]")
        ax[0].legend(fontsize=7)
        for j, z in enumerate(m["py_depths"]):
            ax[j + 1].set_title("p-y near z = %g m" % z, fontsize=9)
            ax[j + 1].set_xlabel("y / D")
            ax[j + 1].set_ylabel("p [kN/m]")
            ax[j + 1].legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "comparison.png"), dpi=80)
    except ImportError:
        pass
    return 0 if all(c[0] in (0, 4) for c in cost.values()) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
