#!/usr/bin/env python3
"""Chart and recommendation of the speed–accuracy sweep from speed_accuracy.csv alone
(so the committed CSV redraws the chart without rerunning).

    python3 plot.py CSV [OUTDIR]      writes OUTDIR/speed_accuracy.png and OUTDIR/REPORT.md
                                      (OUTDIR defaults to the CSV's folder)

The cell cache's effect: cache_effect.csv beside this script (a point, the CPU time of a fresh run
and of a run of the same cells served from the cache, measured one after the other) draws that
point again at its wall time × served / fresh, with an arrow (same answer, bit for bit).

The full 3-D DEM pile: full3d_points.csv beside this script (validation/full3d_vs_hybrid: its
head deflections at the two loads and its CPU time a run, per row a model) draws each model as
a diamond against this chart's reference when the reference is the true grains (grains x1),
with the caveat its row states (not like with like: the coarse grains read as measured and the
stiffness rule; validation/full3d_vs_hybrid/README.md).

Every point is the mean over its packing seeds; error = mean y_head / mean y_head(reference) − 1
(signed: + = softer than the reference), its error bar the standard error of that ratio.
"""
import csv
import math
import os
import sys

TARGETS = (0.05, 0.10)  # error budgets for the recommendation (max of working and large load)
FLOATS = ("wall_s", "wall_sd", "cpu_s", "cpu_sd", "y_W_m", "y_W_sd", "y_L_m", "y_L_sd", "err_W", "err_W_se", "err_L", "err_L_se",
          "err_max", "grains", "fitted_porosity", "yfit_W_m", "yfit_L_m")


def f(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def pm(m, sd, scale=1e3, fmt="%.2f"):
    return (fmt % (m * scale)) + ("" if sd != sd else (" ± " + fmt % (sd * scale)))


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):  # usage, not a traceback
        print(__doc__.strip() if __doc__ else "usage: see the file's header", file=sys.stdout if len(argv) > 1 else sys.stderr)
        return 0 if len(argv) > 1 and argv[1] in ("-h", "--help") else 2
    path = argv[1]
    out = argv[2] if len(argv) > 2 else os.path.dirname(os.path.abspath(path))
    os.makedirs(out, exist_ok=True)
    rows = list(csv.DictReader(open(path, newline="")))
    for r in rows:
        for k in FLOATS:
            r[k] = f(r.get(k))
        r["pareto"] = int(r["pareto"])
        r["seeds"] = int(r["seeds"])
    ref = next(r for r in rows if r["name"] == "reference")
    # the cost axis: the CPU time of a run where every point has one (a shared machine's wall time
    # depends on the other work), else the wall time
    cost = "cpu_s" if all(r["cpu_s"] == r["cpu_s"] for r in rows) else "wall_s"
    cost_words = "CPU" if cost == "cpu_s" else "wall"
    front = sorted([r for r in rows if r["pareto"]], key=lambda r: r[cost])
    rec = {}
    for t in TARGETS:
        ok = [r for r in rows if r["name"] not in ("reference", "fitted_beam") and r["err_max"] <= t]
        rec[t] = min(ok, key=lambda r: r[cost]) if ok else None
    lines = ["# Speed–accuracy of the seed's pile (hybrid DEM–beam)\n",
             "From `%s`. Each point: the mean over %d packing seeds (± their sd). Error = mean y_head / mean "
             "y_head(reference) − 1 at the working load (W) and the large load (L), ± its standard error; "
             "reference = the finest point of the sweep (`reference`: %.0f s %s a run, y(W) = %s mm, y(L) = %s mm). "
             "Pareto front on (mean %s time, max |error|), excluding the reference. The fitted columns are the "
             "fitted equations at the cells' mean consolidated porosity (n_c), the comparison at matched "
             "porosity, averaged over the seeds whose K(n_c) > 0 (gravel 126's K(n) is zero for n ≥ 0.4317, docs/gravel_py.md A6); "
             "`fitted_beam` is the fitted beam at the nominal n = 0.43.\n"
             % (os.path.basename(path), ref["seeds"], ref[cost], cost_words, pm(ref["y_W_m"], ref["y_W_sd"]),
                pm(ref["y_L_m"], ref["y_L_sd"]), cost_words),
             "| point | knob | setting | grains | wall (s) | CPU (s) | y(W) mm | y(L) mm | err W | err L | n_c | fitted at n_c: y(W) / y(L) mm (seeds) | Pareto |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: r[cost]):
        lines.append("| %s | %s | %s | %s | %.1f | %s | %s | %s | %+.0f ± %.0f %% | %+.0f ± %.0f %% | %.3f | %s | %s |" % (
            r["name"], r["knob"], r["description"], "–" if not r["grains"] else "%.0f" % r["grains"], r["wall_s"],
            "–" if r["cpu_s"] != r["cpu_s"] else "%.1f" % r["cpu_s"], pm(r["y_W_m"], r["y_W_sd"]), pm(r["y_L_m"], r["y_L_sd"]), 100 * r["err_W"],
            100 * (r["err_W_se"] if r["err_W_se"] == r["err_W_se"] else 0), 100 * r["err_L"],
            100 * (r["err_L_se"] if r["err_L_se"] == r["err_L_se"] else 0), r["fitted_porosity"],
            ("%.2f / %.2f (%s)" % (r["yfit_W_m"] * 1e3, r["yfit_L_m"] * 1e3, r.get("yfit_seeds", "?"))
             if r["yfit_L_m"] == r["yfit_L_m"] else "no stiffness (K(n_c) = 0)"), "yes" if r["pareto"] else ""))
    lines.append("\n**Cheapest point within each error budget** (|mean error| at both loads):\n")
    for t, r in rec.items():
        lines.append("- ≤ %.0f %%: %s" % (100 * t, ("`%s` — %s, %.0f s %s (%+.1f ± %.1f %% / %+.1f ± %.1f %%)" % (
            r["name"], r["description"], r[cost], cost_words, 100 * r["err_W"], 100 * r["err_W_se"], 100 * r["err_L"],
            100 * r["err_L_se"])) if r else "no point of the sweep; use the reference settings or finer"))
    sds = [(r["name"], r["y_W_sd"] / r["y_W_m"], r["y_L_sd"] / r["y_L_m"]) for r in rows
           if r["seeds"] > 1 and r["y_W_m"] == r["y_W_m"]]
    if sds:
        lines.append("\n**Seed-to-seed scatter** (sd / mean of y_head over the packings, W / L): " +
                     ", ".join("%s %.0f / %.0f %%" % (n, 100 * a, 100 * b) for n, a, b in sds) +
                     ". An error below about twice its standard error is not resolved by this sweep.")
    cache_rows = []
    cache_csv = os.path.join(os.path.dirname(os.path.abspath(__file__)), "cache_effect.csv")
    if os.path.exists(cache_csv):
        by_name = {r["name"]: r for r in rows}
        for c in csv.DictReader(open(cache_csv, newline="")):
            if c["point"] in by_name:
                ratio = f(c["served_cpu_s"]) / f(c["fresh_cpu_s"])
                cache_rows.append((by_name[c["point"]], ratio, c))
                lines.append("\n**Cell cache** (`cache_effect.csv`): `%s` served from the cache (another load path of "
                             "the same cells, %s points served, %s pushed) costs %.3f of a fresh run (CPU %.2f s "
                             "against %.2f s, measured one after the other: %s); the answer is the same bit for bit."
                             % (c["point"], c["points_served"], c["points_pushed"], ratio, f(c["served_cpu_s"]),
                                f(c["fresh_cpu_s"]), c["command"]))
    full3d = []
    full_csv = os.path.join(os.path.dirname(os.path.abspath(__file__)), "full3d_points.csv")
    if os.path.exists(full_csv) and "grains x1," in ref["description"]:
        for c in csv.DictReader(open(full_csv, newline="")):
            yw, yl, cpu = f(c["y_W_m"]), f(c["y_L_m"]), f(c["cpu_s"])
            full3d.append(dict(c, eW=yw / ref["y_W_m"] - 1, eL=yl / ref["y_L_m"] - 1, cpu=cpu))
            lines.append("\n**Full 3-D model** (`full3d_points.csv`) `%s` — %s: %.0f s CPU a run, y(W) = %.2f mm, "
                         "y(L) = %.2f mm, %+.1f / %+.1f %% against the reference. %s"
                         % (c["name"], c["description"], cpu, 1e3 * yw, 1e3 * yl, 100 * full3d[-1]["eW"],
                            100 * full3d[-1]["eL"], c["caveat"]))
    if "grains x1," in ref["description"]:
        lines.append("\nCaveat: the reference has the true grains but the hybrid's cells (%.0f grains a cell, a "
                     "segment 8.8 grains high); errors are relative to it, not to a paper-fidelity cell (≈ 1.8e5 "
                     "grains)." % ref["grains"])
    else:
        lines.append("\nCaveat: the reference is itself coarse-grained; errors are relative to it, not to a "
                     "paper-fidelity cell (≈ 1.8e5 grains).")
    with open(os.path.join(out, "REPORT.md"), "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot.py: no matplotlib; table only")
        return 0
    floor = 3e-3
    fig, ax = plt.subplots(figsize=(11, 6))
    knobs = sorted({r["knob"] for r in rows if r["name"] != "reference"})
    colors = {k: "C%d" % (i % 10) for i, k in enumerate(knobs)}
    for r in rows:
        if r["name"] == "reference":
            continue
        c = colors[r["knob"]]
        for e, se, m, dx in ((r["err_W"], r["err_W_se"], "o", 0.97), (r["err_L"], r["err_L_se"], "^", 1.03)):
            if math.isnan(e):
                continue
            x = r[cost] * dx
            y = max(abs(e), floor)
            if se == se and se > 0:
                lo = max(abs(e) - se, floor)
                ax.errorbar([x], [y], yerr=[[y - lo], [abs(e) + se - y]], color=c, lw=0.8, capsize=2, zorder=2)
            ax.scatter(x, y, marker=m, s=36, zorder=3, edgecolors="k" if r["pareto"] else c,
                       linewidths=1.4, facecolors=c if e >= 0 else "white")
        if not math.isnan(r["err_max"]):
            ax.annotate(r["name"], (r[cost], max(r["err_max"], floor)), fontsize=6, xytext=(5, 3),
                        textcoords="offset points")
    for r, ratio, _ in cache_rows:
        y = max(r["err_max"], floor)
        ax.annotate("", xy=(r[cost] * ratio, y), xytext=(r[cost], y),
                    arrowprops=dict(arrowstyle="->", color="k", lw=0.9))
        ax.scatter([r[cost] * ratio], [y], marker="*", s=110, color=colors[r["knob"]], edgecolors="k", zorder=4)
        ax.annotate("%s, cells from the cache" % r["name"], (r[cost] * ratio, y), fontsize=6, xytext=(5, -9),
                    textcoords="offset points")
    for k, c in enumerate(full3d):
        col = "C%d" % ((len(knobs) + k) % 10)
        for e, dx in ((c["eW"], 0.97), (c["eL"], 1.03)):
            ax.scatter([c["cpu"] * dx], [max(abs(e), floor)], marker="D", s=46, zorder=4, edgecolors=col,
                       linewidths=1.4, facecolors=col if e >= 0 else "white")
        ax.annotate(c["name"], (c["cpu"], max(abs(c["eW"]), abs(c["eL"]))), fontsize=6, xytext=(5, 3),
                    textcoords="offset points")
        ax.scatter([], [], marker="D", color=col, label="%s (%s)" % (c["name"], c["legend"]))
    if cache_rows:
        ax.scatter([], [], marker="*", s=80, color="grey", edgecolors="k", label="served from the cell cache (same answer)")
    if front:
        ax.step([r[cost] for r in front], [max(r["err_max"], floor) for r in front], where="post", color="k",
                lw=1.2, ls="--", label="Pareto front (max of W, L errors)")
    ax.axhline(0.10, color="grey", lw=0.8, ls="-.", label="10 % budget")
    ax.axvline(ref[cost], color="grey", lw=0.8, ls=":")
    ax.annotate("reference (%.0f s %s a run)" % (ref[cost], cost_words), (ref[cost], 0.02), xycoords=("data", "axes fraction"),
                fontsize=7, color="grey", rotation=90, ha="right", va="bottom")
    for k in knobs:
        ax.scatter([], [], color=colors[k], marker="s", label=k)
    ax.scatter([], [], color="grey", marker="o", label="working load (open: stiffer than ref)")
    ax.scatter([], [], color="grey", marker="^", label="large load")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("mean %s time of one run (s)%s" % (cost_words, ", 2 shared cores" if cost == "wall_s" else ""))
    ax.set_ylabel("|mean head deflection / reference − 1|  (bars: standard error)")
    ax.set_title("Seed pile: error vs " + cost_words + " time over the fidelity knobs, %d packing seeds a point" % ref["seeds"])
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "speed_accuracy.png"), dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
