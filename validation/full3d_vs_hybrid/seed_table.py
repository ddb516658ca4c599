#!/usr/bin/env python3
"""The full model and the hybrids over the packing seeds: head shear at the load steps, largest
moment, CPU time; per seed the difference from the full model of that seed, and its mean ± se
over the seeds.

    seed_table.py OUT RUN [RUN ...] [--keep CSV] [-o CSV]

OUT holds full_sN and RUN_sN (run.sh output folders, or a folder of links to several of them)
and OUT/cost.json (run.sh's: run -> [exit, wall s, CPU s, ...]). RUN e.g. hybrid3_block; `full`
lists the full model's rows. A run is taken only when it reached the last load step.
--keep CSV: rows of an earlier CSV of this script for the runs whose folders OUT does not hold
(their moment columns may be empty). -o CSV: every row written (run, seed, H_5mm_N ... H_25mm_N,
M_max_Nm, z_M_max_m, cpu_s). Prints a markdown table: per seed the head shear [kN] and in
brackets its difference from the full model's, then per RUN the mean ± standard error (sd/sqrt n)
of the differences over the seeds both hold, and their sd. Standard library only.
"""
import csv
import json
import math
import os
import sys

Y_MM = [5, 10, 15, 20, 25]
COLS = ["run", "seed"] + ["H_%dmm_N" % y for y in Y_MM] + ["M_max_Nm", "z_M_max_m", "cpu_s"]


def usage(msg):
    print("seed_table.py: %s\n%s" % (msg, __doc__), file=sys.stderr)
    return 2


def from_folder(out, name, cost):
    """(H list [N], M [N m] or None, z [m] or None, cpu [s]) of OUT/name, None when absent or short."""
    path = os.path.join(out, name, "head.csv")
    if not os.path.exists(path):
        return None
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    at = {round(float(r["y_head_m"]) * 1000, 6): r for r in rows}
    if any(float(y) not in at for y in Y_MM):
        return None
    last = at[float(Y_MM[-1])]
    cpu = cost.get(name, [None, None, float("nan")])[2]
    return ([float(at[float(y)]["head_shear_N"]) for y in Y_MM], float(last["max_abs_M_Nm"]),
            float(last["z_max_M_m"]), cpu)


def mean_sd(v):
    n = len(v)
    m = sum(v) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1)) if n > 1 else float("nan")
    return m, sd


def main(argv):
    args, keep, out_csv = [], None, None
    i = 1
    while i < len(argv):
        a = argv[i]
        if a in ("-h", "--help"):
            print(__doc__)
            return 0
        if a in ("--keep", "-o"):
            if i + 1 >= len(argv):
                return usage("no value after %s" % a)
            if a == "--keep":
                keep = argv[i + 1]
            else:
                out_csv = argv[i + 1]
            i += 2
            continue
        if a.startswith("-"):
            return usage("unknown option %s" % a)
        args.append(a)
        i += 1
    if len(args) < 2:
        return usage("needs OUT and at least one RUN")
    out, runs = args[0], args[1:]
    if not os.path.isdir(out):
        return usage("%s is not a folder" % out)
    cost = {}
    if os.path.exists(os.path.join(out, "cost.json")):
        with open(os.path.join(out, "cost.json"), encoding="utf-8") as fh:
            cost = json.load(fh)
    kept = {}
    if keep:
        with open(keep, newline="", encoding="utf-8") as fh:
            for r in csv.DictReader(fh):
                num = lambda k: float(r[k]) if r.get(k) not in (None, "") else None  # noqa: E731
                kept[(r["run"], int(r["seed"]))] = ([num("H_%dmm_N" % y) for y in Y_MM], num("M_max_Nm"),
                                                    num("z_M_max_m"), num("cpu_s"))
    seeds = sorted({int(n.rsplit("_s", 1)[1]) for n in os.listdir(out) if n.startswith("full_s")} |
                   {s for (_, s) in kept})

    def get(run, s):
        return from_folder(out, "%s_s%d" % (run, s), cost) or kept.get((run, s))

    full = {s: get("full", s) for s in seeds}
    rows = []
    print("| run | seed | " + " | ".join("%d mm" % y for y in Y_MM) + " | M_max [kN m] at z [m] | CPU [s] |")
    print("|---|---|" + "---|" * len(Y_MM) + "---|---|")
    for run in ["full"] + [r for r in runs if r != "full"]:
        if run == "full" and "full" not in runs:
            continue
        d = {k: [] for k in range(len(Y_MM))}
        dm, cpus, used = [], [], []
        for s in seeds:
            r, f = get(run, s), full.get(s)
            if r is None or f is None:
                continue
            H, M, z, cpu = r
            rows.append([run, s] + H + [M if M is not None else "", z if z is not None else "",
                                        cpu if cpu is not None else ""])
            used.append(s)
            cells = []
            for k in range(len(Y_MM)):
                if run == "full":
                    cells.append("%.2f" % (H[k] / 1000))
                else:
                    d[k].append(100 * (H[k] / f[0][k] - 1))
                    cells.append("%.2f (%+.1f %%)" % (H[k] / 1000, d[k][-1]))
            mt = ""
            if M is not None:
                mt = "%.2f at %.2f" % (M / 1000, z)
                if run != "full" and f[1] is not None:
                    dm.append(100 * (M / f[1] - 1))
                    mt += " (%+.1f %%)" % dm[-1]
            if cpu is not None and not math.isnan(cpu):
                cpus.append(cpu)
            print("| %s | %d | %s | %s | %s |" % (run, s, " | ".join(cells), mt,
                                                 "%.0f" % cpu if cpu is not None else ""))
        if len(used) < 2:
            continue
        sl = ",".join(map(str, used))
        if run == "full":
            hs = [mean_sd([full[s][0][k] for s in used]) for k in range(len(Y_MM))]
            print("| full, seeds %s | mean ± sd | %s | | %s |" % (
                sl, " | ".join("%.2f ± %.2f" % (m / 1000, sd / 1000) for m, sd in hs),
                "%.0f ± %.0f" % mean_sd(cpus) if len(cpus) > 1 else ""))
            continue
        ms = [mean_sd(d[k]) for k in range(len(Y_MM))]
        n = len(used)
        mtxt = ""
        if len(dm) > 1:
            m, sd = mean_sd(dm)
            mtxt = "%+.1f ± %.1f %%" % (m, sd / math.sqrt(len(dm)))
        print("| %s, seeds %s | mean ± se (sd) | %s | %s | %s |" % (
            run, sl, " | ".join("%+.1f ± %.1f (%.1f) %%" % (m, sd / math.sqrt(n), sd) for m, sd in ms), mtxt,
            "%.0f ± %.0f" % mean_sd(cpus) if len(cpus) > 1 else ""))
    if out_csv:
        with open(out_csv, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(COLS)
            for r in rows:
                w.writerow([("%.1f" % v) if isinstance(v, float) and c.startswith(("H_", "M_", "cpu")) else
                            (("%.2f" % v) if isinstance(v, float) else v) for c, v in zip(COLS, r)])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
