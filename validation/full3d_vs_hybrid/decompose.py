#!/usr/bin/env python3
"""From the project's default hybrid to the hybrid of run.sh (the full 3-D model's set-up), one
change at a time: the head deflection at 4 and 8 kN of each step over several packing seeds, and
of the full 3-D models given (standard library only).

    decompose.py DEMBEAM OUT [--seeds 1,2,3] [--jobs 2] [--steps S0,S1,...] [--full DIR,DIR]
                             [--reference-y4 M --reference-y8 M]

Each step is a `kind = "hybrid"` case (validation/hybrid_case.py) loaded by head shear to 8 kN in
8 steps (the default hybrid's loading), Scheme A, the cells on one thread; a step changes one knob
of the step before it (STEPS below). OUT/runs/<step>/s<seed>/ holds each run; a run whose
head.csv is there is not run again. --full DIR: a full 3-D model's output folder (kind
full_dem_pile, head-deflection control): its deflections at 4 and 8 kN are read from head.csv by
linear interpolation. --reference-y4/-y8: the x1 hybrid reference's deflections [m] (the errors
column). Writes OUT/decomposition.csv (one row per step and per full model: mean and sd over the
seeds, the change from the step before, the error against the reference) and prints the table.
"""
import csv
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from hybrid_case import write_case  # noqa: E402
from stats import mean_sd  # noqa: E402

P_REF = 24230.7  # the full body's Eq 2 stress (1 + 2 K0)/3 * gamma * L/2 of the 5 m pile (compare.p_ref)
LOADS = (4000.0, 8000.0)

# the default hybrid (cases/hybrid_seed_126: grains x3, segment 0.1875 m, wall zone one grain, eq3,
# per-depth Eq 2), as hybrid_case knobs
BASE = dict(mult="3", height_m="0.1875", wall_zone_m="0.04275", size_correction="eq3", H_N="8000", steps="8",
            limit_D="0.8", threads="1")
# (name, what the step changes, the knobs changed from the step before)
STEPS = [
    ("S0", "default hybrid: grains x3, segment 0.1875 m, wall zone one grain, eq3, per-depth Eq 2", {}),
    ("S1", "eq3 off (read as measured)", dict(size_correction="none")),
    ("S2", "wall zone off (whole cell)", dict(wall_zone_m="0")),
    ("S3", "segment 0.1 m", dict(height_m="0.1")),
    ("S4", "grains x4 (run.sh --own-stiffness)", dict(mult="4")),
    ("S5", "one Eq 2 stiffness at p_ref = 24.2 kPa (run.sh's hybrid)", dict(stiffness_stress_Pa=repr(P_REF))),
    ("S6", "S5 with the consolidated porosity 0.406 (the body's with its wall layers)",
     dict(porosity="0.406", porosity_state="consolidated")),
    # single changes from the default
    ("X1", "S0 with one Eq 2 stiffness at p_ref (only the stiffness rule)", dict(stiffness_stress_Pa=repr(P_REF))),
    ("X2", "S4 with the consolidated porosity 0.394 (the body's interior), per-depth Eq 2",
     dict(porosity="0.394", porosity_state="consolidated")),
    # the converged set-up at grains x4 (segment 4.4 grains, wall zone one grain, as S1 at x3)
    ("Y1", "S1 at grains x4: segment 0.25 m (4.4 grains), wall zone 0.057 m (one grain), read as measured",
     dict(mult="4", height_m="0.25", wall_zone_m="0.057")),
    ("Y2", "Y1 with one Eq 2 stiffness at p_ref (the full model's set-up in slice cells)",
     dict(stiffness_stress_Pa=repr(P_REF))),
    ("Y3", "Y1 read at the true grain size (eq3)", dict(size_correction="eq3")),
]
PARENT = {"X1": "S0", "X2": "S4", "Y1": "S1", "Y2": "Y1", "Y3": "Y1"}


def knobs_of(name):
    """The hybrid_case knobs of a step: its parent's (the step before it in the chain, or PARENT)
    with its own changes."""
    chain = [s[0] for s in STEPS if s[0] not in PARENT]
    change = {s[0]: s[2] for s in STEPS}
    if name in PARENT:
        k = knobs_of(PARENT[name])
    elif chain.index(name) > 0:
        k = knobs_of(chain[chain.index(name) - 1])
    else:
        k = dict(BASE)
    k.update(change[name])
    return k


def y_at_loads(head_csv):
    """Head deflection [m] at each load of LOADS, interpolated linearly in head.csv (nan beyond)."""
    rows = list(csv.DictReader(open(head_csv, encoding="utf-8")))
    pts = [(abs(float(r["head_shear_N"])), abs(float(r["y_head_m"]))) for r in rows]
    out = []
    for H in LOADS:
        y = float("nan")
        for (h0, y0), (h1, y1) in zip(pts, pts[1:]):
            if h0 <= H <= h1 and h1 > h0:
                y = y0 + (y1 - y0) * (H - h0) / (h1 - h0)
                break
        out.append(y)
    return out


def run_jobs(dembeam, jobs, parallel):
    """jobs: (case, out, log); runs them, at most `parallel` at once (nice -n 5); returns
    {out: (rc, wall, cpu)} with the CPU of each process (os.wait4)."""
    pending, running, done = list(jobs), {}, {}
    while pending or running:
        while pending and len(running) < parallel:
            case, out, log = pending.pop(0)
            fh = open(log, "w", encoding="utf-8")
            args = ["nice", "-n", "5", dembeam, "run", case, "-o", out, "-q", "--no-plots", "--force", "--no-cache"]
            fh.write(" ".join(args) + "\n")
            fh.flush()
            p = subprocess.Popen(args, stdout=fh, stderr=subprocess.STDOUT)
            running[p.pid] = (out, fh, time.time())
        pid, status, ru = os.wait4(-1, 0)
        if pid not in running:
            continue
        out, fh, t0 = running.pop(pid)
        fh.close()
        rc = os.waitstatus_to_exitcode(status)
        done[out] = (rc, time.time() - t0, ru.ru_utime + ru.ru_stime)
        with open(out + ".cpu", "w", encoding="utf-8") as f:
            f.write("%d %.3f %.3f\n" % done[out])
        print("  %s: exit %d, %.0f s wall, %.0f CPU-s" % (out, *done[out]), flush=True)
    return done


def porosity_of(out):
    """The cells' mean consolidated porosity (hybrid_summary.json `fitted_porosity`)."""
    import json
    try:
        return float(json.load(open(os.path.join(out, "hybrid_summary.json"), encoding="utf-8"))["fitted_porosity"])
    except (OSError, ValueError, KeyError):
        return float("nan")


def main(argv):
    if len(argv) < 3 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 2
    dembeam, out = argv[1], argv[2]
    opts = dict(seeds="1,2,3", jobs="2", steps=",".join(s[0] for s in STEPS), full="", y4="nan", y8="nan")
    valued = {"--seeds": "seeds", "--jobs": "jobs", "--steps": "steps", "--full": "full",
              "--reference-y4": "y4", "--reference-y8": "y8"}
    i = 3
    while i < len(argv):
        if argv[i] in valued and i + 1 < len(argv):
            opts[valued[argv[i]]] = argv[i + 1]
            i += 2
        else:
            print("decompose.py: %s %s" % ("no value after" if argv[i] in valued else "unknown argument", argv[i]),
                  file=sys.stderr)
            return 2
    seeds = [int(s) for s in opts["seeds"].split(",")]
    names = opts["steps"].split(",")
    known = [s[0] for s in STEPS]
    for n in names:
        if n not in known:
            print("decompose.py: unknown step %s (known: %s)" % (n, ",".join(known)), file=sys.stderr)
            return 2
    jobs = []
    for n in names:
        for sd in seeds:
            k = dict(knobs_of(n), seed=str(sd))
            run = os.path.join(out, "runs", n, "s%d" % sd)
            if os.path.exists(os.path.join(run, "head.csv")) and os.path.exists(run + ".cpu"):
                continue
            case = write_case(os.path.join(out, "cases", n, "s%d" % sd), k)
            os.makedirs(os.path.dirname(run), exist_ok=True)
            jobs.append((case, run, run + ".log"))
    print("decompose: %d runs to do, at most %s at once -> %s" % (len(jobs), opts["jobs"], out), flush=True)
    run_jobs(dembeam, jobs, int(opts["jobs"]))
    ref = (float(opts["y4"]), float(opts["y8"]))
    rows, prev = [], {}
    desc = {s[0]: s[1] for s in STEPS}
    for n in names:
        ys, cpu, por = [], [], []
        for sd in seeds:
            run = os.path.join(out, "runs", n, "s%d" % sd)
            rc, _, c = open(run + ".cpu").read().split()
            ys.append(y_at_loads(os.path.join(run, "head.csv")) if rc == "0" else [float("nan")] * 2)
            cpu.append(float(c))
            por.append(porosity_of(run))
        rows.append((n, desc[n], ys, cpu, por))
    for d in [x for x in opts["full"].split(",") if x]:
        ys = [y_at_loads(os.path.join(d, "head.csv"))]
        import json
        j = json.load(open(os.path.join(d, "summary.json"), encoding="utf-8"))
        body = j.get("body", {})
        rule = body.get("stiffness_rule", "mid_embedment")
        rows.append(("full:" + os.path.basename(os.path.normpath(d)),
                     "full 3-D model (%d grains, interior porosity %.3f, stiffness rule %s)"
                     % (body.get("grains", 0), body.get("porosity_interior", float("nan")), rule), ys,
                     [j.get("cpu_s", {}).get("total", float("nan"))], [body.get("porosity_interior", float("nan"))]))
    path = os.path.join(out, "decomposition.csv")
    hdr = ["step", "what", "seeds", "y4_mm", "y4_sd_mm", "y8_mm", "y8_sd_mm", "d_y4_pct", "d_y4_se_pct", "d_y8_pct",
           "d_y8_se_pct", "err4_pct", "err8_pct", "porosity_cells", "cpu_s", "y4_mm_per_seed", "y8_mm_per_seed"]
    out_rows = []
    for n, what, ys, cpu, por in rows:
        m4, s4 = mean_sd([y[0] for y in ys])
        m8, s8 = mean_sd([y[1] for y in ys])
        parent = PARENT.get(n) or (names[names.index(n) - 1] if n in names and names.index(n) > 0 else None)
        d4 = d8 = e4 = e8 = float("nan")
        if parent in prev and n in known:
            (pm4, ps4, pn), (pm8, ps8, _) = prev[parent]
            d4 = 100 * (m4 / pm4 - 1)
            d8 = 100 * (m8 / pm8 - 1)
            # the standard error of a ratio of two independent means, first order
            e4 = 100 * (m4 / pm4) * math.sqrt((s4 / m4) ** 2 / len(ys) + (ps4 / pm4) ** 2 / pn)
            e8 = 100 * (m8 / pm8) * math.sqrt((s8 / m8) ** 2 / len(ys) + (ps8 / pm8) ** 2 / pn)
        prev[n] = ((m4, s4, len(ys)), (m8, s8, len(ys)))
        out_rows.append([n, what, len(ys), "%.3f" % (1e3 * m4), "%.3f" % (1e3 * s4), "%.3f" % (1e3 * m8),
                         "%.3f" % (1e3 * s8), "%.1f" % d4, "%.1f" % e4, "%.1f" % d8, "%.1f" % e8,
                         "%.1f" % (100 * (m4 / ref[0] - 1)), "%.1f" % (100 * (m8 / ref[1] - 1)),
                         "%.4f" % mean_sd(por)[0], "%.0f" % mean_sd(cpu)[0],
                         " ".join("%.3f" % (1e3 * y[0]) for y in ys), " ".join("%.3f" % (1e3 * y[1]) for y in ys)])
    with open(path, "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(hdr)
        w.writerows(out_rows)
    for r in [hdr] + out_rows:
        print(" | ".join(str(x) for x in r))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
