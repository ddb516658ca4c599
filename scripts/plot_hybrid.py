#!/usr/bin/env python3
"""Plots of a hybrid run folder (dembeam run on a kind = "hybrid" case).

Usage: python3 scripts/plot_hybrid.py RUN_DIR [--title TEXT]

Reads comparison.csv (head deflection, hybrid and fitted springs), cell_curves.csv (p-y points
each DEM cell made, with the fitted-equation p at the same depth and y) and cell_monitors.csv,
coupling_steps.csv and phases.csv, and writes RUN_DIR/plots/hybrid_head.png, hybrid_cells.png,
hybrid_coupling.png (effort per step, wall time per phase) and hybrid_monitors.png. The
profiles and the head curve of the hybrid itself are drawn by scripts/plot_pile.py from the same folder.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    run = argv[1]
    title = argv[argv.index("--title") + 1] if "--title" in argv else os.path.basename(run.rstrip("/"))
    out = os.path.join(run, "plots")
    os.makedirs(out, exist_ok=True)

    comp = read(os.path.join(run, "comparison.csv"))
    H = [0.0] + [float(r["head_shear_N"]) / 1e3 for r in comp]
    yh = [0.0] + [float(r["y_head_hybrid_m"]) * 1e3 for r in comp]
    yf = [0.0] + [float(r["y_head_fitted_m"]) * 1e3 for r in comp]
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    ax.plot(yh, H, "o-", label="hybrid (DEM cells)")
    n_fit = None
    try:  # the porosity the fitted reference was evaluated at (the cells' consolidated one, or the case's)
        import json
        n_fit = json.load(open(os.path.join(run, "hybrid_summary.json"))).get("fitted_porosity")
    except (OSError, ValueError):
        pass
    ax.plot(yf, H, "s--", label="fitted equations (seed Eq 5-8)" + (" at n = %.3f" % n_fit if n_fit else ""))
    ax.set_xlabel("head deflection y [mm]")
    ax.set_ylabel("head shear H [kN]")
    ax.set_title(f"{title}: head load-deflection")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "hybrid_head.png"), dpi=110)
    plt.close(fig)

    cells = {}
    for r in read(os.path.join(run, "cell_curves.csv")):
        cells.setdefault((int(r["cell"]), float(r["z_m"])), []).append(
            (float(r["y_m"]), float(r["p_N_m"]), float(r["p_fitted_N_m"])))
    n = max(len(cells), 1)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.8), squeeze=False)
    for ax, ((c, z), pts) in zip(axes[0], sorted(cells.items())):
        # The cell's points in the order they were made (a load path: unloading branches and
        # loops stay as they are); the fitted curve is a backbone, drawn sorted in y.
        y = [p[0] * 1e3 for p in pts]
        ax.plot(y, [p[1] / 1e3 for p in pts], "o-", ms=3, label="DEM cell")
        fit = sorted((p[0], p[2]) for p in pts)
        ax.plot([f[0] * 1e3 for f in fit], [f[1] / 1e3 for f in fit], "--", label="fitted equations")
        ax.set_title(f"cell {c}: z = {z:g} m")
        ax.set_xlabel("y [mm]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("p [kN/m]")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"{title}: p-y curves made by the cells")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "hybrid_cells.png"), dpi=110)
    plt.close(fig)

    # Coupling effort per load step and wall time per phase.
    steps = read(os.path.join(run, "coupling_steps.csv"))
    phases = read(os.path.join(run, "phases.csv"))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10.5, 3.8))
    st = [int(float(r["step"])) for r in steps]
    a1.bar([s - 0.2 for s in st], [float(r["iterations"]) for r in steps], width=0.4,
           label="iterations (Scheme B: coupling; A: beam Newton)")
    a1.bar([s + 0.2 for s in st], [float(r["cell_moves"]) for r in steps], width=0.4, label="cell moves (Scheme A)")
    a1.set_xlabel("load step")
    a1.set_ylabel("count")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    a1.set_title("coupling effort per step")
    names = [r["phase"] for r in phases if r["phase"] != "total"]
    a2.barh(names, [float(r["wall_s"]) for r in phases if r["phase"] != "total"])
    a2.set_xlabel("wall time [s]")
    a2.set_title("wall time per phase")
    a2.grid(alpha=0.3, axis="x")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "hybrid_coupling.png"), dpi=110)
    plt.close(fig)

    mons = read(os.path.join(run, "cell_monitors.csv"))
    if mons:
        fig, axes = plt.subplots(1, 3, figsize=(10.5, 3.4))
        z = [float(r["z_m"]) for r in mons]
        for ax, key, label in zip(axes, ["porosity", "coordination", "ufr"],
                                  ["porosity [-]", "coordination Z [-]", "unbalanced-force ratio [-]"]):
            ax.plot([float(r[key]) for r in mons], z, "o")
            ax.set_xlabel(label)
            ax.invert_yaxis()
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("cell depth z [m]")
        fig.suptitle(f"{title}: cell monitors at the end of the run")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "hybrid_monitors.png"), dpi=110)
        plt.close(fig)
    print(f"plots written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
