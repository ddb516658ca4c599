#!/usr/bin/env python3
"""Plots of a dembeam pile run: reads the CSVs in OUTDIR, writes PNGs to OUTDIR/plots/.

usage: plot_pile.py OUTDIR [--title TEXT]

  profiles.png            y, θ, M, V, p against depth (downward) for every converged load step
  head_load_deflection.png  head shear against head deflection and head rotation
  py_curves.png           p–y backbones at up to 8 depths with the points the solution visited
  critical_length.png     head deflection against embedded length for one load
  solver_steps.png        Newton iterations, cut-backs and final residual per load step
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    """Columns of a CSV as numpy float arrays (text columns kept as lists of str)."""
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 1:
        return None
    head, body = rows[0], rows[1:]
    cols = {}
    for j, name in enumerate(head):
        vals = [r[j] for r in body]
        try:
            cols[name] = np.array([float(v) for v in vals])
        except ValueError:
            cols[name] = vals
    cols["_n"] = len(body)
    return cols


def step_colors(steps):
    cmap = plt.get_cmap("viridis")
    smax = max(steps.max(), 1)
    return lambda s: cmap(s / smax)


def plot_profiles(d, outdir, title):
    p = read_csv(os.path.join(d, "profiles.csv"))
    if p is None or p["_n"] == 0:
        return
    steps = np.unique(p["step"])
    color = step_colors(steps)
    panels = [("y_m", 1e3, "deflection y [mm]"), ("theta_rad", 1e3, "rotation θ = dy/dz [mrad]"),
              ("M_Nm", 1e-3, "bending moment M [kN·m]"), ("V_N", 1e-3, "shear V [kN]"),
              ("p_N_m", 1e-3, "soil resistance p [kN/m]")]
    fig, axes = plt.subplots(1, len(panels), figsize=(17, 7), sharey=True)
    for ax, (col, scale, label) in zip(axes, panels):
        for s in steps:
            m = p["step"] == s
            ax.plot(p[col][m] * scale, p["z_m"][m], color=color(s), lw=1.2)
        ax.axhline(0.0, color="saddlebrown", ls="--", lw=1.0)
        ax.axvline(0.0, color="0.6", lw=0.6)
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("depth below ground z [m]")
    axes[0].invert_yaxis()  # depth downward (sharey: applies to all)
    sm = plt.cm.ScalarMappable(cmap="viridis", norm=plt.Normalize(vmin=steps.min(), vmax=steps.max()))
    fig.colorbar(sm, ax=axes, label="load step", shrink=0.8, pad=0.01)
    fig.suptitle(f"{title}: profiles for {len(steps)} load steps (ground dashed)")
    fig.savefig(os.path.join(outdir, "profiles.png"), dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_head(d, outdir, title):
    h = read_csv(os.path.join(d, "head.csv"))
    if h is None or h["_n"] == 0:
        return
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5))
    a1.plot(h["y_head_m"] * 1e3, h["head_shear_N"] * 1e-3, "o-", ms=3)
    a1.set_xlabel("head deflection y [mm]")
    a1.set_ylabel("head shear H [kN]")
    a1.set_title("load – deflection")
    a2.plot(-h["theta_head_rad"] * 1e3, h["head_shear_N"] * 1e-3, "s-", ms=3, color="tab:red")
    a2.set_xlabel("head rotation −dy/dz [mrad]")
    a2.set_ylabel("head shear H [kN]")
    a2.set_title("load – rotation")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.axhline(0, color="0.6", lw=0.6)
        a.axvline(0, color="0.6", lw=0.6)
    fig.suptitle(f"{title}: pile head")
    fig.savefig(os.path.join(outdir, "head_load_deflection.png"), dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_py(d, outdir, title):
    c = read_csv(os.path.join(d, "py_curves.csv"))
    v = read_csv(os.path.join(d, "py_visited.csv"))
    if c is None or c["_n"] == 0:
        return
    stations = np.unique(c["station"]).astype(int)
    z_of = {int(s): c["z_m"][c["station"] == s][0] for s in stations}
    zs = np.array([z_of[s] for s in stations])
    # Up to 8 stations evenly spread over the embedded depth.
    targets = np.linspace(zs.min(), zs.min() + 0.8 * (zs.max() - zs.min()), min(8, len(stations)))
    chosen = []
    for t in targets:
        s = int(stations[np.argmin(np.abs(zs - t))])
        if s not in chosen:
            chosen.append(s)
    n = len(chosen)
    ncol = min(4, n)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.6 * nrow), squeeze=False)
    for k, s in enumerate(chosen):
        ax = axes[k // ncol][k % ncol]
        m = c["station"] == s
        ax.plot(c["y_m"][m] * 1e3, c["p_N_m"][m] * 1e-3, "-", color="0.3", lw=1.3, label="backbone")
        if v is not None and v["_n"] > 0:
            mv = v["station"] == s
            ax.plot(v["y_m"][mv] * 1e3, v["p_N_m"][mv] * 1e-3, "o", ms=3.5, color="tab:orange",
                    label="visited")
        model = c["model"][int(np.argmax(m))] if isinstance(c["model"], list) else ""
        ax.set_title(f"z = {z_of[s]:.2f} m ({model})", fontsize=9)
        ax.grid(alpha=0.3)
        ax.axhline(0, color="0.6", lw=0.6)
        ax.axvline(0, color="0.6", lw=0.6)
        if k % ncol == 0:
            ax.set_ylabel("p [kN/m]")
        if k // ncol == nrow - 1:
            ax.set_xlabel("y [mm]")
        if k == 0:
            ax.legend(fontsize=8)
    for k in range(n, nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    fig.suptitle(f"{title}: p–y curves and visited points")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "py_curves.png"), dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_critical(d, outdir, title):
    c = read_csv(os.path.join(d, "critical_length.csv"))
    p = read_csv(os.path.join(d, "profiles.csv"))
    if c is None or c["_n"] == 0:
        return
    ok = c["converged"] > 0.5
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.plot(c["embedded_length_m"][ok], c["y_head_m"][ok] * 1e3, "o-", label="converged")
    if (~ok).any():
        for L in c["embedded_length_m"][~ok]:
            ax.axvline(L, color="tab:red", alpha=0.25, lw=4)
        ax.plot([], [], color="tab:red", alpha=0.4, lw=4, label="not converged (capacity exceeded)")
    if p is not None and p["_n"] > 0:
        ax.axvline(p["z_m"].max(), color="k", ls="--", lw=1, label=f"analysed pile L = {p['z_m'].max():.2f} m")
    if ok.any() and ok[-1]:
        y_long = c["y_head_m"][-1]
        crit = None
        for k in range(c["_n"] - 1, -1, -1):
            if not ok[k] or abs(c["y_head_m"][k] - y_long) > 0.05 * abs(y_long):
                break
            crit = c["embedded_length_m"][k]
        if crit is not None:
            ax.axvline(crit, color="tab:green", ls=":", lw=1.5, label=f"critical length ≈ {crit:.2f} m (5 % rule)")
    H = c["head_shear_N"][0] * 1e-3
    M = c["head_moment_Nm"][0] * 1e-3
    ax.set_xlabel("embedded length L [m]")
    ax.set_ylabel("head deflection y [mm]")
    ax.set_title(f"{title}: H = {H:.1f} kN, M = {M:.1f} kN·m")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(os.path.join(outdir, "critical_length.png"), dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_solver(d, outdir, title):
    s = read_csv(os.path.join(d, "solver_steps.csv"))
    if s is None or s["_n"] == 0:
        return
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    a1.bar(s["step"], s["iterations"], color=["tab:blue" if c > 0.5 else "tab:red" for c in s["converged"]])
    a1.set_xlabel("load step")
    a1.set_ylabel("Newton iterations (red: not converged)")
    cut = s["cutbacks"] > 0
    if cut.any():
        a1b = a1.twinx()
        a1b.plot(s["step"][cut], s["cutbacks"][cut], "k^", label="cut-backs")
        a1b.set_ylabel("cut-backs (▲)")
        a1b.set_ylim(bottom=0)
    a2.semilogy(s["step"], np.maximum(s["residual_final"], 1e-17), "o-")
    a2.set_xlabel("load step")
    a2.set_ylabel("final scaled residual (max-norm)")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.suptitle(f"{title}: solver")
    fig.subplots_adjust(wspace=0.4)
    fig.savefig(os.path.join(outdir, "solver_steps.png"), dpi=110, bbox_inches="tight")
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--title", default=None)
    a = ap.parse_args()
    title = a.title or os.path.basename(os.path.abspath(a.outdir))
    plots = os.path.join(a.outdir, "plots")
    os.makedirs(plots, exist_ok=True)
    for fn in (plot_profiles, plot_head, plot_py, plot_critical, plot_solver):
        fn(a.outdir, plots, title)
    print("plots written to", plots)
    return 0


if __name__ == "__main__":
    sys.exit(main())
