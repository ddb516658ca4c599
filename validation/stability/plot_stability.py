#!/usr/bin/env python3
"""Plots of the stability study (data from build/tools/hybrid/hybrid_stability_study DATA).

usage: plot_stability.py DATA_DIR [SEED_RUN_DIR]   -> PNGs next to the CSVs
"""
import csv
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def fnum(s):
    try:
        return float(s)
    except ValueError:
        return math.nan


def softening(d):
    rows = read(os.path.join(d, "softening.csv"))
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for ctrl, style, label in [("displacement", "-o", "head-displacement control"), ("load", "-s", "load control")]:
        pts = [(fnum(r["y_head_m"]), fnum(r["head_shear_N"]) / 1e3) for r in rows if r["control"] == ctrl and r["converged"] == "1"]
        ax.plot([p[0] * 1e3 for p in pts], [p[1] for p in pts], style, ms=3, label=label)
    fail = [r for r in rows if r["control"] == "load" and r["converged"] == "0"]
    for r in fail:
        ax.axhline(fnum(r["head_shear_N"]) / 1e3, color="C1", ls=":", lw=1)
        ax.text(38, fnum(r["head_shear_N"]) / 1e3 + 0.4,
                "load control, step %s (%.0f kN): no solution past the peak" % (r["step"], fnum(r["head_shear_N"]) / 1e3),
                color="C1", fontsize=8)
    ax.set_xlabel("head deflection [mm]")
    ax.set_ylabel("head shear [kN]")
    ax.set_title("Softening soil (peak then decline): load vs displacement control")
    ax.set_ylim(0, 30)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "softening.png"), dpi=120)


def partitioned(d):
    rows = read(os.path.join(d, "partitioned.csv"))
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    labels = {"none": "no relaxation", "constant": "constant ω = 0.5", "aitken": "Aitken", "iqn_ils": "IQN-ILS"}
    for m in ["none", "constant", "aitken", "iqn_ils"]:
        pts = [(int(r["iteration"]), fnum(r["displacement_residual"])) for r in rows if r["method"] == m]
        ax.semilogy([p[0] for p in pts], [p[1] for p in pts], "-o", ms=3, label=labels[m])
    ax.axhline(1e-9, color="k", ls=":", lw=1)
    ax.text(1, 2e-9, "tolerance", fontsize=8)
    ax.set_xlabel("coupling iteration")
    ax.set_ylabel("interface displacement residual ‖H(x) − x‖∞ / ‖x‖∞")
    ax.set_title("Partitioned beam–cell coupling, interface stiffness 0.3 k0")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "partitioned.png"), dpi=120)


def dem_dt(d):
    rows = read(os.path.join(d, "dem_dt.csv"))
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    acc = [(fnum(r["dt_over_critical"]), fnum(r["kinetic_energy_J"])) for r in rows if r["accepted"] == "1"]
    ref = [fnum(r["dt_over_critical"]) for r in rows if r["accepted"] == "0"]
    ax.semilogy([a[0] for a in acc], [max(a[1], 1e-300) for a in acc], "o-", label="accepted: KE after the same physical time")
    top = max([a[1] for a in acc] + [1e-12]) * 10
    ax.semilogy(ref, [top] * len(ref), "rx", ms=10, mew=2, label="refused by the guard (StepReport kFatal)")
    safety = fnum(rows[0]["dt_safety"])
    ax.axvline(safety, color="r", ls=":", lw=1)
    ax.text(safety + 0.03, 2.0 * min(a[1] for a in acc), "limit: dt_safety = %.2f" % safety, color="r", fontsize=8)
    ax.set_xlabel("requested time step / critical time step sqrt(m_min/k_max)")
    ax.set_ylabel("kinetic energy [J]")
    ax.set_title("DEM time-step guard of a pile-segment cell")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "dem_dt.png"), dpi=120)


def dem_speed(d):
    rows = read(os.path.join(d, "dem_speed.csv"))
    f = [fnum(r["speed_factor"]) for r in rows]
    inum = [fnum(r["inertial_number"]) for r in rows]
    p = [fnum(r["p_N_m"]) for r in rows]
    flag = [r["flagged"] == "1" for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.loglog(f, inum, "o-", label="inertial number I (engine)")
    ax.loglog([x for x, g in zip(f, flag) if g], [y for y, g in zip(inum, flag) if g], "rx", ms=10, mew=2, label="flagged: not quasi-static")
    ax.axhline(1e-2, color="r", ls=":", lw=1)
    ax.text(f[0], 1.2e-2, "flag: I > 10 × 1e-3", color="r", fontsize=8)
    ax.set_xlabel("pile speed / speed for I = 1e-3")
    ax.set_ylabel("inertial number I [-]")
    ax2 = ax.twinx()
    ax2.semilogx(f, [v / 1e3 for v in p], "s--", color="C2", label="p at y = 3 mm")
    ax2.set_ylabel("p at y = 3 mm [kN/m]", color="C2")
    ax.set_title("Pile segment pushed too fast")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="upper left", fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "dem_speed.png"), dpi=120)


def seed_run(run, d):
    cur = read(os.path.join(run, "cell_curves.csv"))
    cmp_ = read(os.path.join(run, "comparison.csv"))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.4))
    cells = sorted(set(int(r["cell"]) for r in cur))
    for c in cells:
        rr = [r for r in cur if int(r["cell"]) == c]
        z = fnum(rr[0]["z_m"])
        y = [fnum(r["y_m"]) * 1e3 for r in rr]
        a1.plot(y, [fnum(r["p_N_m"]) / 1e3 for r in rr], "o-", ms=3, color="C%d" % c, label="DEM cell z = %.2f m" % z)
        a1.plot(y, [fnum(r["p_fitted_N_m"]) / 1e3 for r in rr], "--", color="C%d" % c, label="fitted Eq 5a, z = %.2f m" % z)
    a1.set_xlabel("y [mm]")
    a1.set_ylabel("p [kN/m]")
    a1.set_title("p–y: DEM cells vs fitted equations (same depth)")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=7)
    a2.plot([0] + [fnum(r["y_head_hybrid_m"]) * 1e3 for r in cmp_], [0] + [fnum(r["head_shear_N"]) / 1e3 for r in cmp_], "o-", label="hybrid (DEM cells, Scheme A)")
    a2.plot([0] + [fnum(r["y_head_fitted_m"]) * 1e3 for r in cmp_], [0] + [fnum(r["head_shear_N"]) / 1e3 for r in cmp_], "s--", label="fitted equations")
    a2.set_xlabel("head deflection [mm]")
    a2.set_ylabel("head shear [kN]")
    a2.set_title("Seed pile D = 0.25 m in gravel 126")
    a2.grid(alpha=0.3)
    a2.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "seed_hybrid.png"), dpi=120)


if __name__ == "__main__":
    d = sys.argv[1]
    for fn, name in [(softening, "softening.csv"), (partitioned, "partitioned.csv"), (dem_dt, "dem_dt.csv"), (dem_speed, "dem_speed.csv")]:
        if os.path.exists(os.path.join(d, name)):
            fn(d)
    if len(sys.argv) > 2:
        seed_run(sys.argv[2], d)
