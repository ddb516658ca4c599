#!/usr/bin/env python3
"""Adaptive against uniform cell fidelity on the seed's pile (cases/hybrid_seed_126: 0.25 m x 5 m,
gravel 126, cells at 0.75, 1.5 and 2.5 m, 8 kN in 8 steps): hybrid runs (`dembeam run` of cases
written by validation/hybrid_case.py) with [hybrid] fidelity = "adaptive" and "uniform" over the
ladder of grain multipliers, per packing seed, each run fresh (no cell cache: its CPU time is the
cost of its fidelities), and one fixed run at the finest multiplier as the reference of the actual
error.

    python3 study.py OUT DEMBEAM [--seeds 1,2,3] [--tol 0.02] [--ladder 4,3,2.5,2] [--depths 0.75,1.5,2.5] [--resume]

Writes OUT/runs/<mode>/s<seed>/ (each run; fidelity.csv has every pass), OUT/passes.csv (one row
per run and pass: the estimate and the work so far), OUT/fidelity_study.csv (per seed and
tolerance: the first pass of each mode whose estimate is within the tolerance, its cost, and its
head deflection against the finest run) and prints the table. A run with a small --tol goes
through the larger tolerances on its way, so one run per mode gives every tolerance above it.
Standard library only.
"""
import csv
import json
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from hybrid_case import write_case  # noqa: E402

# the cells of cases/hybrid_seed_126/fidelity_cells.toml: segment 0.1 m at grains x2.5, so at
# equal height in grains a rung's segment is 0.04 m x s
BASE = dict(H_N="8000", steps="8", depths="0.75,1.5,2.5", mult="2.5", height_m="0.1", threads="2")
TOLS = [0.2, 0.15, 0.1, 0.075, 0.05, 0.03, 0.02]


def run(db, case, out, log):
    """dembeam run, fresh (no cache); returns (exit, wall s, CPU s of the process)."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    with open(log, "w") as fh:
        rc = subprocess.run(["nice", "-n", "5", db, "run", case, "-o", out, "-q", "--no-plots", "--force",
                             "--no-cache"], stdout=fh, stderr=subprocess.STDOUT).returncode
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return rc, time.time() - t0, cpu


def one(db, out, mode, seed, knobs, resume):
    d = os.path.join(out, "runs", mode, "s%d" % seed)
    meta = d + ".json"
    if resume and os.path.exists(meta):
        return json.load(open(meta))
    case = write_case(os.path.join(out, "cases", mode, "s%d" % seed), dict(knobs, seed=str(seed)))
    os.makedirs(os.path.dirname(d), exist_ok=True)
    rc, wall, cpu = run(db, case, d, d + ".log")
    m = dict(mode=mode, seed=seed, exit=rc, wall_s=wall, cpu_s=cpu)
    try:
        s = json.load(open(os.path.join(d, "hybrid_summary.json")))
        m["y_head_m"] = s.get("head_deflection_hybrid_m", float("nan"))
        m["fidelity"] = s.get("fidelity", {})
    except (OSError, ValueError):
        m["y_head_m"] = float("nan")
    json.dump(m, open(meta, "w"))
    return m


def passes(out, mode, seed):
    """Per pass: rungs, multipliers, estimate, y_head, work so far."""
    f = os.path.join(out, "runs", mode, "s%d" % seed, "fidelity.csv")
    rows = list(csv.DictReader(open(f, newline="")))
    by = {}
    for r in rows:
        by.setdefault(int(float(r["pass"])), []).append(r)
    res = []
    for p in sorted(by):
        rs = by[p]
        res.append(dict(mode=mode, seed=seed, pass_=p, multipliers=" ".join("%g" % float(r["grain_multiplier"]) for r in rs),
                        estimate_rel=float(rs[0]["estimate_m"]) / abs(float(rs[0]["y_head_m"])),
                        y_head_m=float(rs[0]["y_head_m"]), cells_made=int(float(rs[0]["cells_made"])),
                        cell_moves=int(float(rs[0]["cell_moves"])), cells_work_s=float(rs[0]["cells_work_s"]),
                        cpu_s=float(rs[0]["cpu_s"])))
    return res


def main(argv):
    if len(argv) < 3 or argv[1] in ("-h", "--help"):  # usage, not a traceback
        print(__doc__.strip() if __doc__ else "usage: see the file's header", file=sys.stdout if len(argv) > 1 else sys.stderr)
        return 0 if len(argv) > 1 and argv[1] in ("-h", "--help") else 2
    out, db = argv[1], argv[2]
    seeds = [int(x) for x in argv[argv.index("--seeds") + 1].split(",")] if "--seeds" in argv else [1, 2, 3]
    tol = argv[argv.index("--tol") + 1] if "--tol" in argv else "0.02"
    ladder = argv[argv.index("--ladder") + 1] if "--ladder" in argv else "4,3,2.5,2"
    resume = "--resume" in argv
    if "--depths" in argv:
        BASE["depths"] = argv[argv.index("--depths") + 1]
    finest = ladder.split(",")[-1]
    os.makedirs(out, exist_ok=True)
    allp, table = [], []
    for seed in seeds:
        runs = {}
        for mode in ("adaptive", "uniform"):
            runs[mode] = one(db, out, mode, seed, dict(BASE, fidelity=mode, fidelity_s=ladder, fidelity_tol=tol), resume)
            print("  seed %d %-8s exit %d  %.0f s CPU  y %.3f mm  %s" % (seed, mode, runs[mode]["exit"], runs[mode]["cpu_s"],
                  runs[mode]["y_head_m"] * 1e3, runs[mode].get("fidelity", {}).get("message", "")), flush=True)
        h = 0.1 * float(finest) / float(BASE["mult"])
        runs["finest"] = one(db, out, "finest", seed, dict(BASE, mult=finest, height_m=repr(h)), resume)
        y_ref = runs["finest"]["y_head_m"]
        print("  seed %d finest   exit %d  %.0f s CPU  y %.3f mm (grains x%s everywhere)" % (
              seed, runs["finest"]["exit"], runs["finest"]["cpu_s"], y_ref * 1e3, finest), flush=True)
        ps = {m: passes(out, m, seed) for m in ("adaptive", "uniform")}
        for m in ps:
            for p in ps[m]:
                p["actual_rel"] = (p["y_head_m"] - y_ref) / y_ref
                allp.append(p)
        for t in TOLS:
            row = dict(seed=seed, tolerance=t, finest_y_m=y_ref, finest_cpu_s=runs["finest"]["cpu_s"])
            for m in ("adaptive", "uniform"):
                hit = next((p for p in ps[m] if p["estimate_rel"] <= t), None)
                for k in ("multipliers", "estimate_rel", "actual_rel", "cells_made", "cell_moves", "cells_work_s", "cpu_s"):
                    row["%s_%s" % (m, k)] = hit[k] if hit else ""
            table.append(row)
    with open(os.path.join(out, "passes.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(allp[0].keys()))
        w.writeheader()
        w.writerows(allp)
    with open(os.path.join(out, "fidelity_study.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(table[0].keys()))
        w.writeheader()
        w.writerows(table)
    print("seed  tol   | adaptive: s per cell, est, actual, cells, CPU s | uniform: s per cell, est, actual, cells, CPU s")
    for r in table:
        def f(m):
            if r["%s_cpu_s" % m] == "":
                return "not reached"
            return "%-11s %5.3f %+6.3f %2d %6.1f" % (r["%s_multipliers" % m], r["%s_estimate_rel" % m],
                                                    r["%s_actual_rel" % m], r["%s_cells_made" % m], r["%s_cpu_s" % m])
        print("%4d  %.3f | %s | %s" % (r["seed"], r["tolerance"], f("adaptive"), f("uniform")))


if __name__ == "__main__":
    sys.exit(main(sys.argv))
