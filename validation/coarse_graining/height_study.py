#!/usr/bin/env python3
"""Cell-height study of the coarse-graining convergence: K and p_u of the kn ∝ s cells (read at
the true grain size by Eq 3, size_correction = "eq3") against the height of the segment counted
in grains, h / (s d).

A pile-segment cell is periodic in the vertical, so its p per metre should not depend on the
segment height h once h spans enough grains. The study asks how many: the s = 1 reference of the
convergence table is 0.125 m = 8.8 grains high, a cell of grains x 3 of the same height only
2.9 grains.

    height_study.py OUT [--table convergence.csv]

OUT/runs holds the runs of make_cases.py --height H (cg_s<s>_scaled_h<H>_seed<n>); the rows of
height 0.125 m (the s = 1 reference among them) come from the committed per-run table
convergence.csv beside this script (--table another). Writes OUT/heights.csv (one row per run),
OUT/heights_table.csv (mean ± sd per s and h, eq3 ratios to the s = 1 mean with their standard
error) and OUT/heights.png, and prints the table as Markdown.
"""
import argparse
import csv
import math
import os
import re

from report import complete_runs, eq3_factors, stats, write_csv, D_MM

HERE = os.path.dirname(os.path.abspath(__file__))


def committed_rows(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["law"] != "scaled":
                continue
            rows.append({"run": r["run"], "s": float(r["s"]), "h": 0.125, "seed": int(r["seed"]),
                         "particles": float(r["particles"]), "porosity": float(r["porosity"]),
                         "K": float(r["K_slope_N_m2"]), "p_u": float(r["p_u_N_m"])})
    return rows


def height_rows(out):
    rows = []
    for run, m, r in complete_runs(out, re.compile(r"cg_s([0-9.]+)_scaled_h([0-9.]+)_seed(\d+)$")):
        rows.append({"run": os.path.basename(run), "s": float(m.group(1)), "h": float(m.group(2)), "seed": int(m.group(3)),
                     "particles": float(r["particles"]), "porosity": float(r["porosity"]),
                     "K": float(r["K_slope_N_m2"]), "p_u": float(r["p_u_N_m"])})
    return rows


def table(rows):
    groups = {}
    for r in rows:
        groups.setdefault((r["s"], r["h"]), []).append(r)
    ref = groups[(1.0, 0.125)]
    ref_m = {k: stats([r[k] for r in ref])[0] for k in ("K", "p_u")}
    ref_se2 = {k: (stats([r[k] for r in ref])[1] / ref_m[k]) ** 2 / len(ref) for k in ("K", "p_u")}
    out = []
    for (s, h), g in sorted(groups.items()):
        a, b = eq3_factors(s)
        t = {"s": s, "h_m": h, "grains_high": h / (s * D_MM * 1e-3), "seeds": len(g),
             "particles": stats([r["particles"] for r in g])[0]}
        t["porosity_mean"], t["porosity_sd"] = stats([r["porosity"] for r in g])
        for k, f in (("K", a), ("p_u", b)):
            m, sd = stats([f * r[k] for r in g])
            t[k + "_eq3_mean"], t[k + "_eq3_sd"] = m, sd
            t[k + "_ratio"] = m / ref_m[k]
            se2 = (sd / m) ** 2 / len(g) if len(g) > 1 else float("nan")
            t[k + "_ratio_se"] = 0.0 if (s, h) == (1.0, 0.125) else t[k + "_ratio"] * math.sqrt(se2 + ref_se2[k])
        out.append(t)
    return out


def plot(tab, png):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("height_study.py: matplotlib missing, no plot")
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, k, lab in ((axes[0], "K", "K (eq3) / K(s = 1)"), (axes[1], "p_u", "p_u (eq3) / p_u(s = 1)")):
        for s, mk, col in ((1.0, "*", "k"), (1.5, "D", "C1"), (2.0, "o", "C0"), (3.0, "s", "C3"), (4.0, "^", "C4")):
            g = sorted([t for t in tab if t["s"] == s], key=lambda t: t["grains_high"])
            if not g:
                continue
            ax.errorbar([t["grains_high"] for t in g], [t[k + "_ratio"] for t in g],
                        yerr=[t[k + "_ratio_se"] for t in g], fmt=mk + "-", color=col, capsize=3,
                        label="s = %g" % s)
        ax.axhspan(0.9, 1.1, color="0.85", zorder=0, label="±10 %")
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.set_xlabel("segment height in grains, h / (s d)")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Cell at 1.5 m, soil 126, kn ∝ s, read at the true grain size (eq3): ratio to the s = 1 cell "
                 "(0.125 m, 8.8 grains) ± standard error")
    fig.tight_layout()
    fig.savefig(png, dpi=120)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--table", default=os.path.join(HERE, "convergence.csv"))
    a = ap.parse_args()
    rows = committed_rows(a.table) + height_rows(a.out)
    write_csv(os.path.join(a.out, "heights.csv"), rows, ["run", "s", "h", "seed", "particles", "porosity", "K", "p_u"])
    tab = table(rows)
    keys = ["s", "h_m", "grains_high", "seeds", "particles", "porosity_mean", "porosity_sd"]
    for k in ("K", "p_u"):
        keys += [k + "_eq3_mean", k + "_eq3_sd", k + "_ratio", k + "_ratio_se"]
    write_csv(os.path.join(a.out, "heights_table.csv"), tab, keys)
    plot(tab, os.path.join(a.out, "heights.png"))
    print("| s | h [m] | grains high | seeds | grains | porosity | K eq3 [kN/m²] | K / K(1) | p_u eq3 [kN/m] | p_u / p_u(1) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for t in tab:
        print("| %g | %g | %.1f | %d | %.0f | %.3f ± %.3f | %.0f ± %.0f | %.3f ± %.3f | %.2f ± %.2f | %.3f ± %.3f |" % (
            t["s"], t["h_m"], t["grains_high"], t["seeds"], t["particles"], t["porosity_mean"], t["porosity_sd"],
            t["K_eq3_mean"] / 1e3, t["K_eq3_sd"] / 1e3, t["K_ratio"], t["K_ratio_se"],
            t["p_u_eq3_mean"] / 1e3, t["p_u_eq3_sd"] / 1e3, t["p_u_ratio"], t["p_u_ratio_se"]))


if __name__ == "__main__":
    main()
