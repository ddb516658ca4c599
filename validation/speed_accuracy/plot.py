#!/usr/bin/env python3
"""Chart and recommendation of the speed–accuracy sweep from speed_accuracy.csv alone
(so the committed CSV redraws the chart without rerunning).

    python3 plot.py CSV [OUTDIR]      writes OUTDIR/speed_accuracy.png and OUTDIR/REPORT.md
                                      (OUTDIR defaults to the CSV's folder)
"""
import csv
import math
import os
import sys

TARGETS = (0.05, 0.10)  # error budgets for the recommendation (max of working and large load)


def main(argv):
    path = argv[1]
    out = argv[2] if len(argv) > 2 else os.path.dirname(os.path.abspath(path))
    os.makedirs(out, exist_ok=True)
    rows = list(csv.DictReader(open(path, newline="")))
    for r in rows:
        for k in ("wall_s", "y_W_m", "y_L_m", "err_W", "err_L", "err_max"):
            r[k] = float(r[k])
        r["pareto"] = int(r["pareto"])
    ref = next(r for r in rows if r["name"] == "reference")
    front = sorted([r for r in rows if r["pareto"]], key=lambda r: r["wall_s"])
    rec = {}
    for t in TARGETS:
        ok = [r for r in front if r["err_max"] <= t]
        rec[t] = min(ok, key=lambda r: r["wall_s"]) if ok else None
    lines = ["# Speed–accuracy of the seed's pile (hybrid DEM–beam)\n",
             "From `%s`. Error = |y_head / y_head(reference) − 1| at the working load (W) and the large load "
             "(L); reference = the finest run of the sweep (`reference`: %.0f s, y(W) = %.3f mm, y(L) = %.3f mm). "
             "Pareto front on (wall time, max of the two errors), excluding the reference.\n"
             % (os.path.basename(path), ref["wall_s"], ref["y_W_m"] * 1e3, ref["y_L_m"] * 1e3),
             "Paired = change against `base_m5` (x5): meaningful only for the knobs that keep its packing "
             "(push rate, number of cells, adaptive placement, coupling scheme/tolerance); multiplier, "
             "segment height, half symmetry and seed make a new packing.\n",
             "| run | knob | setting | wall (s) | y(W) mm | y(L) mm | err W | err L | paired W / L | Pareto |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    base0 = next((r for r in rows if r["name"] == "base_m5"), None)
    same = ("push rate", "number of cells", "adaptive placement", "coupling tolerance")
    for r in sorted(rows, key=lambda r: r["wall_s"]):
        paired = ("%+.1f / %+.1f %%" % (100 * (r["y_W_m"] / base0["y_W_m"] - 1), 100 * (r["y_L_m"] / base0["y_L_m"] - 1))
                  if base0 and r["knob"] in same else "")
        lines.append("| %s | %s | %s | %.1f | %.3f | %.3f | %.1f %% | %.1f %% | %s | %s |" % (
            r["name"], r["knob"], r["description"], r["wall_s"], r["y_W_m"] * 1e3, r["y_L_m"] * 1e3,
            100 * r["err_W"], 100 * r["err_L"], paired, "yes" if r["pareto"] else ""))
    lines.append("\n**Recommended defaults** (cheapest Pareto run within each error budget):\n")
    for t, r in rec.items():
        lines.append("- error ≤ %.0f %%: %s" % (100 * t, ("`%s` — %s, %.0f s (%.1f %% / %.1f %%)" % (
            r["name"], r["description"], r["wall_s"], 100 * r["err_W"], 100 * r["err_L"])) if r else
            "no run of the sweep; use the reference settings or finer"))
    noise = [r for r in rows if r["knob"].startswith("packing seed")]
    base = next((r for r in rows if r["name"] == "base_m5"), None)
    if noise and base:
        ys = [base["y_W_m"]] + [r["y_W_m"] for r in noise]
        yl = [base["y_L_m"]] + [r["y_L_m"] for r in noise]
        spread_W = (max(ys) - min(ys)) / (sum(ys) / len(ys))
        spread_L = (max(yl) - min(yl)) / (sum(yl) / len(yl))
        lines.append("\n**Noise floor:** %d packings of the base cell (x5) give head deflections spread over "
                     "%.0f %% (W) and %.0f %% (L) of their mean. A knob's error below this spread is not "
                     "resolved by this sweep; a point that beats the base by less than that is luck, not "
                     "accuracy." % (len(ys), 100 * spread_W, 100 * spread_L))
    lines.append("\nCaveat: the reference is itself coarse-grained; errors are relative to it, not to a "
                 "paper-fidelity cell (≈ 1.8e5 grains, not affordable here).")
    with open(os.path.join(out, "REPORT.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot.py: no matplotlib; table only")
        return 0
    floor = 1e-4
    fig, ax = plt.subplots(figsize=(11, 6))
    knobs = sorted({r["knob"] for r in rows if r["name"] != "reference"})
    colors = {k: "C%d" % (i % 10) for i, k in enumerate(knobs)}
    for r in rows:
        if r["name"] == "reference":
            continue
        c = colors[r["knob"]]
        for e, m in ((r["err_W"], "o"), (r["err_L"], "^")):
            if not math.isnan(e):
                ax.scatter(r["wall_s"], max(e, floor), marker=m, color=c, s=36, zorder=3,
                           edgecolors="k" if r["pareto"] else "none", linewidths=1.2)
        if not math.isnan(r["err_max"]):
            ax.annotate(r["name"], (r["wall_s"], max(r["err_max"], floor)), fontsize=7, xytext=(5, 3),
                        textcoords="offset points")
    if front:
        ax.step([r["wall_s"] for r in front], [max(r["err_max"], floor) for r in front], where="post", color="k",
                lw=1.2, ls="--", label="Pareto front (max of W, L errors)")
    ax.axvline(ref["wall_s"], color="grey", lw=0.8, ls=":")
    ax.annotate("reference run (%.0f s)" % ref["wall_s"], (ref["wall_s"], 0.02), xycoords=("data", "axes fraction"),
                fontsize=7, color="grey", rotation=90, ha="right", va="bottom")
    for k in knobs:
        ax.scatter([], [], color=colors[k], marker="s", label=k)
    ax.scatter([], [], color="grey", marker="o", label="error at working load")
    ax.scatter([], [], color="grey", marker="^", label="error at large load")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time of the run (s), 2 shared cores")
    ax.set_ylabel("relative error of head deflection vs reference")
    ax.set_title("Seed pile: error vs wall time over the fidelity knobs (black edge = Pareto)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "speed_accuracy.png"), dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
