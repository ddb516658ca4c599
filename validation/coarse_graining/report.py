#!/usr/bin/env python3
"""Report of the coarse-graining convergence study (run.sh): per grain multiplier s and
stiffness law, the mean and sample standard deviation over packing seeds of K (initial slope,
p0 removed), p_u (p at 0.1 m) and the consolidated porosity, the ratio of each mean to the
s = 1 mean with its standard error, and a plot.

Rows of law "scaled_eq3" are the kn ∝ s cells read at the true grain size ([gravel]
size_correction = "eq3", docs/gravel_py.md A21): each run's K × a(s) and p_u × b(s) with Eq 3's
a = β(d)/β(s d), b = μ(d)/μ(s d) (soil 126, d = 14.25 mm). The correction is a map of the
measured curve, so it is applied here to the uncorrected runs; runs made with
size_correction = "eq3" (make_cases.py --size-correction eq3: cg_s<s>_scaled_eq3_seed<n>) are
checked against it (REPORT.md, "eq3 runs").

    report.py OUT                       # reads OUT/runs/*/summary.csv
    report.py --table TABLE.csv OUT     # redraws OUT/convergence.png from a table
    report.py --wall-zone OUT           # the cells with a wall zone (cg_s<s>_<law>[_h<H>]_wz<G>_seed<n>):
                                        # OUT/wall_zone_convergence.csv, _table.csv, .png, WALL_ZONE_REPORT.md
    report.py --wall-zone --table TABLE.csv OUT   # redraws OUT/wall_zone_convergence.png
    report.py --wall-zone --stem STEM [--reference STATE:TARGET] [--reference-csv RUNS.csv] OUT

--stem names the files (STEM.csv, STEM_table.csv, STEM.png, STEM.md). --reference STATE:TARGET
is the s = 1 point the ratios are against (default packed:0.40); --reference-csv takes that
point's runs (packed to TARGET) from a committed per-run CSV (wall_zone_convergence.csv) instead
of OUT/runs. Cells made with make_cases.py --porosity-target-state
consolidated (_nc<target> in the names) are points of state "consolidated"; each run's CPU time
is read from OUT/cpu/<run>.txt ("user U sys S wall W", /usr/bin/time -f) when it is there, and
the consolidated control's packings and outcome from its summary.json.

With --wall-zone a point is an (s, law, porosity target) and must be one cell (one height, one
zone); its table has the height, the height in grains, the zone and the target (other than 0.40:
make_cases.py --porosity, _n<target> in the names), every point against the s = 1 cell at 0.40,
and how many standard errors each ratio lies inside (> 0) or outside (< 0) the goal
|ratio - 1| <= 10 %.
"""
import csv
import glob
import math
import os
import re
import sys

FIELDS = ["K_slope_N_m2", "p_u_N_m", "porosity"]
D_MM = 0.5 * (12.5 + 16.0)  # soil 126, docs/gravel_py.md A3


def eq3_factors(s):
    """a = β(d)/β(s d), b = μ(d)/μ(s d) of Eq 3 (dense branch, homogeneous: soil 126)."""
    beta = lambda d: 0.00526 * d + 0.925
    mu = lambda d: 0.00935 * d + 0.867
    return beta(D_MM) / beta(s * D_MM), mu(D_MM) / mu(s * D_MM)


def stats(v):
    n = len(v)
    m = sum(v) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1)) if n > 1 else float("nan")
    return m, sd


def complete_runs(out, pattern):
    """(run folder, name match, summary row) of every py-cell run under OUT/runs whose folder name
    matches `pattern` (a compiled regex) and whose curve is complete, in name order."""
    for f in sorted(glob.glob(os.path.join(out, "runs", "*", "summary.csv"))):
        run = os.path.dirname(f)
        m = pattern.match(os.path.basename(run))
        if not m:
            continue
        with open(f) as fh:
            r = next(csv.DictReader(fh))
        if r.get("curve_complete") not in ("1", "1.0") or not r.get("K_slope_N_m2"):
            continue  # a curve cut short
        yield run, m, r


# the cells of the table: 0.125 m, measured over the whole segment
NAME = re.compile(r"cg_s(?P<s>[0-9.]+)_(?P<law>scaled|constant)(?P<eq3>_eq3)?_seed(?P<seed>\d+)$")
# the cells with a wall zone (make_cases.py --height H --wall-zone G): height and zone from the name
WZ_NAME = re.compile(r"cg_s(?P<s>[0-9.]+)_(?P<law>scaled|constant)(?P<eq3>_eq3)?(?:_h(?P<h>[0-9.]+))?"
                     r"_wz(?P<wz>[0-9.]+)(?:_n(?P<n>[0-9.]+))?(?:_nc(?P<nc>[0-9.]+))?_seed(?P<seed>\d+)$")
TARGET = 0.40  # make_cases.py's porosity target; another adds _n<target> to the names


def collect(out, pattern=NAME):
    """The complete runs under OUT/runs whose names match `pattern`: (uncorrected rows, rows of runs
    made with size_correction = eq3). With WZ_NAME each row also has its height h, wall_zone_m and
    porosity_target."""
    rows, eq3_runs = [], []
    for run, m, r in complete_runs(out, pattern):
        row = {"run": os.path.basename(run), "s": float(m["s"]), "law": m["law"], "seed": int(m["seed"])}
        if "wz" in pattern.groupindex:
            row["h"], row["wall_zone_m"] = float(m["h"] or 0.125), float(m["wz"])
            row["porosity_target"] = float(m["nc"] or m["n"] or TARGET)
            row["target_state"] = "consolidated" if m["nc"] else "packed"
            row.update(run_costs(out, run))
        for k in FIELDS + ["particles", "wall_s", "kn_N_m", "push_steps"]:
            row[k] = float(r[k])
        (eq3_runs if m["eq3"] else rows).append(row)
    return rows, eq3_runs


def run_costs(out, run):
    """CPU seconds of a run (OUT/cpu/<run>.txt, /usr/bin/time -f "user %U sys %S wall %e") and its
    consolidated porosity control (summary.json): packings made, target reached (1/0)."""
    import json
    name = os.path.basename(run)
    c = {"cpu_s": float("nan"), "packings": 1.0, "target_reached": float("nan")}
    try:
        with open(os.path.join(out, "cpu", name + ".txt")) as f:
            w = f.read().split()
        c["cpu_s"] = float(w[w.index("user") + 1]) + float(w[w.index("sys") + 1])
    except (OSError, ValueError, IndexError):
        pass
    try:
        with open(os.path.join(run, "summary.json")) as f:
            pk = json.load(f).get("packing", {})
        cc = pk.get("consolidated_porosity_control", {})
        if cc.get("active"):
            c["packings"], c["target_reached"] = float(len(cc["trials"])), float(bool(cc["reached"]))
        elif "porosity_control" in pk:
            c["target_reached"] = float(bool(pk["porosity_control"].get("reached", True)))
    except (OSError, ValueError, KeyError):
        pass
    return c


def reference_rows(path, target):
    """The s = 1 kn ∝ s runs at packing target `target` of a committed per-run CSV."""
    out = []
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["law"] != "scaled" or float(r["s"]) != 1.0 or abs(float(r["porosity_target"]) - target) > 1e-9:
                continue
            row = {"run": r["run"], "s": 1.0, "law": "scaled", "seed": int(r["seed"]), "h": float(r["h"]),
                   "wall_zone_m": float(r["wall_zone_m"]), "porosity_target": target,
                   "cpu_s": float("nan"), "packings": 1.0, "target_reached": float("nan")}
            for k in FIELDS + ["particles", "wall_s", "kn_N_m", "push_steps"]:
                row[k] = float(r[k])
            out.append(row)
    return out


def corrected(rows):
    """The kn ∝ s runs with Eq 3's size correction applied (law "scaled_eq3")."""
    out = []
    for r in rows:
        if r["law"] != "scaled":
            continue
        a, b = eq3_factors(r["s"])
        c = dict(r, law="scaled_eq3", K_slope_N_m2=a * r["K_slope_N_m2"], p_u_N_m=b * r["p_u_N_m"])
        out.append(c)
    return out


def table(rows, reference=("packed", TARGET)):
    groups = {}
    for r in rows:
        groups.setdefault((r["s"], r["law"], r.get("porosity_target", TARGET), r.get("target_state", "packed")),
                          []).append(r)
    # every point against the s = 1 cell of the reference state and target
    ref = groups.get((1.0, "scaled", reference[1], reference[0]), [])
    ref_mean = {k: stats([r[k] for r in ref])[0] for k in FIELDS} if ref else {}
    ref_se2 = {k: (stats([r[k] for r in ref])[1] / ref_mean[k]) ** 2 / len(ref) if len(ref) > 1 else float("nan")
               for k in FIELDS} if ref else {}
    out = []
    order = {"constant": 0, "scaled": 1, "scaled_eq3": 2}
    for (s, law, target, state), g in sorted(groups.items(),
                                             key=lambda t: (order[t[0][1]], t[0][3], -t[0][2], -t[0][0])):
        t = {"s": s, "law": law, "seeds": len(g), "particles": stats([r["particles"] for r in g])[0],
             "wall_s": stats([r["wall_s"] for r in g])[0]}
        if "porosity_target" in g[0]:
            t["porosity_target"] = target
            t["target_state"] = state
            t["cpu_s"] = stats([r.get("cpu_s", float("nan")) for r in g])[0]
            t["packings"] = stats([r.get("packings", 1.0) for r in g])[0]
            t["targets_reached"] = sum(1 for r in g if r.get("target_reached") == 1.0)
        if "h" in g[0]:  # cells with a wall zone: one height and one zone per point
            cells = sorted({(r["h"], r["wall_zone_m"]) for r in g})
            if len(cells) > 1:
                sys.exit("report.py: s = %g, %s: runs of %d heights or wall zones %s; one point is one cell"
                         % (s, law, len(cells), cells))
            t["h_m"], t["wall_zone_m"] = cells[0]
            t["grains_high"] = t["h_m"] / (s * D_MM * 1e-3)
        for k in FIELDS:
            m, sd = stats([r[k] for r in g])
            t[k + "_mean"], t[k + "_sd"] = m, sd
            if k in ("K_slope_N_m2", "p_u_N_m") and ref_mean:
                t[k + "_ratio"] = m / ref_mean[k]
                # standard error of the ratio of two independent means (first order); 0 at s = 1
                if s == 1.0 and (target, state) == (reference[1], reference[0]):
                    t[k + "_ratio_se"] = 0.0
                else:
                    se2 = (sd / m) ** 2 / len(g) if len(g) > 1 else float("nan")
                    t[k + "_ratio_se"] = t[k + "_ratio"] * math.sqrt(se2 + ref_se2[k])
                    # standard errors inside (> 0) or outside (< 0) the goal |ratio - 1| <= 10 %
                    t[k + "_edge_se"] = (0.1 - abs(t[k + "_ratio"] - 1)) / t[k + "_ratio_se"]
        out.append(t)
    return out


def write_csv(path, rows, keys):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("%.6g" % r[k]) if isinstance(r.get(k), float) else r.get(k, "") for k in keys})


def read_table(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in list(r):
            if k != "law":
                try:
                    r[k] = float(r[k])
                except ValueError:
                    pass
    return rows


TITLE = "Pile-segment cell at 1.5 m, soil 126, target porosity 0.40"
WZ_TITLE = ("Cell at 1.5 m, soil 126, height 8.8 grains, wall zone of one grain, porosity 0.40 in the window")


def plot(tab, png, title=TITLE, reference=("packed", TARGET)):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("report.py: matplotlib missing, no plot")
        return
    # the points at another porosity target (the consolidated porosity matched): ratios only, open markers
    is_ref = lambda t: (t.get("target_state", "packed") or "packed", t.get("porosity_target", TARGET)) == reference
    matched = [t for t in tab if not is_ref(t)]
    tab = [t for t in tab if is_ref(t)]
    if matched and all(t["s"] == 1.0 for t in tab):  # only the reference is at its target: the ratios alone
        return plot_ratios(matched, png, "Cell at 1.5 m, soil 126, %.1f grains high, wall zone of one grain"
                           % matched[0].get("grains_high", float("nan")),
                           tab[0]["porosity_mean"] if tab else float("nan"))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for ax, k, lab, scale in ((axes[0], "K_slope_N_m2", "K (initial slope) [kN/m²]", 1e-3),
                              (axes[1], "p_u_N_m", "p_u = p(0.1 m) [kN/m]", 1e-3)):
        labels = {"scaled": "kn ∝ s (default)", "constant": "kn constant",
                  "scaled_eq3": "kn ∝ s, size_correction = \"eq3\""}
        for law, mk, col, dx in (("constant", "s--", "C3", 0.0), ("scaled", "o-", "C0", 0.0),
                                 ("scaled_eq3", "^-", "C2", 0.04)):
            g = sorted([t for t in tab if t["law"] == law or (t["s"] == 1.0 and t["law"] == "scaled")],
                       key=lambda t: t["s"])
            g = [t for t in g if not (law == "scaled_eq3" and t["s"] == 1.0)]  # s = 1: the same cell
            if not g:
                continue
            ax.errorbar([t["s"] + dx for t in g], [t[k + "_mean"] * scale for t in g],
                        yerr=[(t[k + "_sd"] if t[k + "_sd"] == t[k + "_sd"] else 0) * scale for t in g],
                        fmt=mk, color=col, capsize=3, label=labels[law])
        ref = [t for t in tab if t["s"] == 1.0]
        if ref:
            m = ref[0][k + "_mean"] * scale
            ax.axhspan(0.9 * m, 1.1 * m, color="0.85", zorder=0, label="s = 1 mean ± 10 %")
        ax.set_xlabel("grain multiplier s")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    # the goal: mean / mean(s = 1) within ±10 %, with the standard error of the ratio
    ax = axes[2]
    for law, k, mk, col, dx, lab in (("scaled", "K_slope_N_m2", "o", "C0", -0.03, "K, kn ∝ s"),
                                     ("scaled", "p_u_N_m", "s", "C9", -0.01, "p_u, kn ∝ s"),
                                     ("scaled_eq3", "K_slope_N_m2", "^", "C2", 0.01, "K, eq3"),
                                     ("scaled_eq3", "p_u_N_m", "v", "C8", 0.03, "p_u, eq3")):
        g = sorted([t for t in tab if t["law"] == law and t["s"] != 1.0 and k + "_ratio_se" in t
                    and t[k + "_ratio_se"] == t[k + "_ratio_se"]], key=lambda t: t["s"])
        if g:
            ax.errorbar([t["s"] + dx for t in g], [t[k + "_ratio"] for t in g],
                        yerr=[t[k + "_ratio_se"] for t in g], fmt=mk, color=col, capsize=3, label=lab,
                        linestyle="-" if law == "scaled_eq3" else ":")
    for k, mk, col, dx, lab in (("K_slope_N_m2", "^", "C2", 0.07, "K, eq3, porosity matched"),
                                ("p_u_N_m", "v", "C8", 0.09, "p_u, eq3, porosity matched")):
        g = sorted([t for t in matched if t["law"] == "scaled_eq3" and t["s"] != 1.0], key=lambda t: t["s"])
        if g:
            ax.errorbar([t["s"] + dx for t in g], [t[k + "_ratio"] for t in g], yerr=[t[k + "_ratio_se"] for t in g],
                        fmt=mk, color=col, mfc="none", capsize=3, linestyle="none", label=lab)
    ax.axhspan(0.9, 1.1, color="0.85", zorder=0, label="±10 %")
    ax.axhline(1.0, color="0.5", lw=0.8)
    ax.set_xlabel("grain multiplier s")
    ax.set_ylabel("mean / mean at s = 1 (± standard error)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="best")
    fig.suptitle(title + ": mean ± sd over packing seeds (left, middle), ratio to s = 1 ± its standard error (right)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


def plot_ratios(tab, png, title, ref_porosity):
    """K / K(1) and p_u / p_u(1) against s (± the ratio's standard error), each law, the ±10 % band:
    the chart of a table whose points are all at another porosity target than the s = 1 reference."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, k, lab in ((axes[0], "K_slope_N_m2", "K / K(s = 1)"), (axes[1], "p_u_N_m", "p_u / p_u(s = 1)")):
        for law, mk, col, dx, name in (("scaled", "o", "C0", -0.02, "as measured (kn ∝ s)"),
                                       ("scaled_eq3", "^", "C2", 0.02, "size_correction = \"eq3\"")):
            g = sorted([t for t in tab if t["law"] == law and t["s"] != 1.0 and t.get(k + "_ratio") == t.get(k + "_ratio")],
                       key=lambda t: t["s"])
            if g:
                ax.errorbar([t["s"] + dx for t in g], [t[k + "_ratio"] for t in g], yerr=[t[k + "_ratio_se"] for t in g],
                            fmt=mk + "-", color=col, capsize=3,
                            label="%s (seeds %s)" % (name, "/".join("%d" % t["seeds"] for t in g)))
        ax.axhspan(0.9, 1.1, color="0.85", zorder=0, label="±10 %")
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.set_xlabel("grain multiplier s")
        ax.set_ylabel(lab + " (± standard error)")
        ax.set_title(lab, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    g = [t for t in tab if t["s"] != 1.0]
    fig.suptitle("%s:\neach cell consolidated to %g in the window, against s = 1 packed to %.2f (consolidated %.4f)"
                 % (title, g[0]["porosity_target"], TARGET, ref_porosity), fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=100)


def write_report(path, tab, rows, eq3_runs, wall_zone):
    with open(path, "w") as f:
        cell = "h [m] | grains high | target | " if wall_zone else ""
        f.write("| s | law | %sseeds | grains | porosity | K [kN/m²] | K / K(s=1) | p_u [kN/m] | p_u / p_u(s=1) "
                "| wall [s] |%s\n" % (cell, " packings | CPU [s] |" if wall_zone else ""))
        f.write("|---|---|%s---|---|---|---|---|---|---|---|%s\n" % ("---|---|---|" if wall_zone else "",
                                                                    "---|---|" if wall_zone else ""))
        ratio = lambda t, k: ("%.3f ± %.3f" % (t[k + "_ratio"], t[k + "_ratio_se"])) if k + "_ratio" in t else "-"
        for t in tab:
            f.write("| %g | %s | %s%d | %.0f | %.3f ± %.3f | %.0f ± %.0f | %s | %.2f ± %.2f | %s | %.0f |" % (
                t["s"], t["law"],
                ("%g | %.1f | %g%s | " % (t["h_m"], t["grains_high"], t["porosity_target"],
                                          " consolidated" if t.get("target_state") == "consolidated" else ""))
                if wall_zone else "",
                t["seeds"], t["particles"], t["porosity_mean"], t["porosity_sd"],
                t["K_slope_N_m2_mean"] / 1e3, t["K_slope_N_m2_sd"] / 1e3, ratio(t, "K_slope_N_m2"),
                t["p_u_N_m_mean"] / 1e3, t["p_u_N_m_sd"] / 1e3, ratio(t, "p_u_N_m"),
                t["wall_s"]) + (" %.1f | %.0f |" % (t.get("packings", 1.0), t.get("cpu_s", float("nan")))
                                if wall_zone else "") + "\n")
        f.write("\n(ratio ± its standard error: the two means' relative standard errors added in quadrature)\n")
        if wall_zone:
            f.write("\nStandard errors inside (+) or outside (-) |ratio - 1| <= 10 %:\n\n| s | law | target | K | p_u |\n"
                    "|---|---|---|---|---|\n")
            for t in tab:
                if "K_slope_N_m2_edge_se" in t:
                    f.write("| %g | %s | %g%s | %+.1f | %+.1f |\n" % (t["s"], t["law"], t["porosity_target"],
                                                                   " consolidated" if t.get("target_state") == "consolidated" else "",
                                                                   t["K_slope_N_m2_edge_se"], t["p_u_N_m_edge_se"]))
        if eq3_runs:
            by_run = {(r["s"], r["law"], r["seed"]): r for r in rows if r["law"] != "scaled_eq3"}
            f.write("\neq3 runs (size_correction = \"eq3\") against a(s) K and b(s) p_u of the same cell run "
                    "without it:\n\n| run | K | a K | rel. diff | p_u | b p_u | rel. diff |\n|---|---|---|---|---|---|---|\n")
            for r in eq3_runs:
                u = by_run.get((r["s"], r["law"], r["seed"]))
                if not u:
                    continue
                a, b = eq3_factors(r["s"])
                f.write("| %s | %.10g | %.10g | %.1e | %.10g | %.10g | %.1e |\n" % (
                    r["run"], r["K_slope_N_m2"], a * u["K_slope_N_m2"], r["K_slope_N_m2"] / (a * u["K_slope_N_m2"]) - 1,
                    r["p_u_N_m"], b * u["p_u_N_m"], r["p_u_N_m"] / (b * u["p_u_N_m"]) - 1))


def main():
    args = sys.argv[1:]
    # --wall-zone: the cells with a wall zone (WZ_NAME), files wall_zone_convergence*.csv/png
    wall_zone = "--wall-zone" in args
    args = [a for a in args if a != "--wall-zone"]
    stem = "wall_zone_convergence" if wall_zone else "convergence"
    reference, reference_csv = ("packed", TARGET), None
    for opt in ("--stem", "--reference", "--reference-csv"):
        if opt in args:
            i = args.index(opt)
            v = args[i + 1]
            del args[i:i + 2]
            if opt == "--stem":
                stem = v
            elif opt == "--reference":
                st, tg = v.split(":")
                reference = (st, float(tg))
            else:
                reference_csv = v
    title = WZ_TITLE if wall_zone else TITLE
    if args and args[0] == "--table":
        tab = read_table(args[1])
        out = args[2]
        os.makedirs(out, exist_ok=True)
        plot(tab, os.path.join(out, stem + ".png"), title)
        return
    out = args[0]
    rows, eq3_runs = collect(out, WZ_NAME if wall_zone else NAME)
    if reference_csv:
        if reference[0] != "packed":
            sys.exit("report.py: --reference-csv reads cells packed to the reference target (--reference packed:T)")
        for r in reference_rows(reference_csv, reference[1]):
            r["target_state"] = "packed"
            rows.append(r)
    if not rows:
        sys.exit("report.py: no runs under " + out)
    rows += corrected(rows)
    cell = ["h", "wall_zone_m", "porosity_target", "target_state", "packings", "target_reached", "cpu_s"] if wall_zone else []
    write_csv(os.path.join(out, stem + ".csv"), rows,
              ["run", "s", "law"] + cell + ["seed", "particles", "kn_N_m"] + FIELDS + ["push_steps", "wall_s"])
    tab = table(rows, reference)
    keys = ["s", "law"] + (["h_m", "grains_high", "wall_zone_m", "porosity_target", "target_state", "targets_reached",
                            "packings", "cpu_s"] if wall_zone else []) + ["seeds", "particles", "wall_s"]
    for k in FIELDS:
        keys += [k + "_mean", k + "_sd"] + ([k + "_ratio", k + "_ratio_se"] if k in ("K_slope_N_m2", "p_u_N_m") else [])
    if wall_zone:
        keys += ["K_slope_N_m2_edge_se", "p_u_N_m_edge_se"]
    write_csv(os.path.join(out, stem + "_table.csv"), tab, keys)
    plot(tab, os.path.join(out, stem + ".png"), title, reference)
    report = os.path.join(out, ("WALL_ZONE_REPORT.md" if stem == "wall_zone_convergence" else stem + ".md")
                          if wall_zone else "REPORT.md")
    write_report(report, tab, rows, eq3_runs, wall_zone)
    print(open(report).read())


if __name__ == "__main__":
    main()
