#!/usr/bin/env python3
"""Why the pile-segment cell's K and p_u depend on its segment height, and the cell measured on a
window that leaves the walls' zones out ([cell] wall_zone_m).

    wall_zone_study.py OUT [--profile build/tools/dem/cell_profile]

OUT/runs holds py-cell runs of make_cases.py --height H [--wall-zone G] [--lateral-wall-friction
F] (cg_s<s>_scaled_h<H>[_wz<G>][_lw<F>]_seed<n>). For every run the tool cell_profile
re-consolidates the run's packing (its first depth, y = 0) and gives the state in slabs of a
quarter grain: the porosity of the whole segment and of its interior (one mean grain diameter
s d left out at each wall), and the vertical stress on the bottom wall against the top wall's.
K and p_u are the run's own (its summary.csv; not read at the true grain size: every row has the
same s, or is compared with rows of its own s). Writes OUT/wall_zone.csv (one row per run) and
OUT/wall_zone_table.csv (mean ± sd per variant and height, ratios to the variant's
8.8-grain cell with their standard error) and prints the table as Markdown.
"""
import argparse
import csv
import math
import os
import re
import subprocess

from report import complete_runs, stats, write_csv, D_MM

NAME = re.compile(r"cg_s([0-9.]+)_scaled_h([0-9.]+)(?:_wz([0-9.]+))?(?:_lw([0-9.]+))?_seed(\d+)$")


def profile(tool, run, s, h):
    """Whole and interior porosity and sigma_bottom / sigma_top of the run's consolidated cell."""
    d = s * D_MM * 1e-3
    bins = max(4, round(h / (0.25 * d)))
    out = subprocess.run([tool, run, str(bins), "push", "-"], check=True, capture_output=True, text=True).stdout
    rows = list(csv.DictReader(out.splitlines()))
    H = float(rows[0]["h_m"])
    por = [float(r["porosity"]) for r in rows]
    # the interior z in [d, H - d]: each slab by its part in it
    w = [max(0.0, min(float(r["z_hi_m"]), H - d) - max(float(r["z_lo_m"]), d)) for r in rows]
    inner = sum(wk * n for wk, n in zip(w, por)) / sum(w)
    return {"porosity_whole": sum(por) / len(por), "porosity_interior": inner,
            "sigma_bottom_over_top": float(rows[0]["sigma_bottom_Pa"]) / float(rows[0]["sigma_top_Pa"])}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--profile", default="build/tools/dem/cell_profile")
    a = ap.parse_args()
    rows = []
    for run, m, r in complete_runs(a.out, NAME):
        s, h = float(m.group(1)), float(m.group(2))
        row = {"run": os.path.basename(run), "s": s, "h": h, "grains_high": h / (s * D_MM * 1e-3),
               "wall_zone_m": float(m.group(3) or 0), "lateral_wall_friction": float(m.group(4) or -1),
               "seed": int(m.group(5)), "particles": float(r["particles"]), "porosity": float(r["porosity"]),
               "K": float(r["K_slope_N_m2"]), "p_u": float(r["p_u_N_m"])}
        row.update(profile(a.profile, run, s, h))
        rows.append(row)
    keys = ["run", "s", "h", "grains_high", "wall_zone_m", "lateral_wall_friction", "seed", "particles", "porosity",
            "porosity_whole", "porosity_interior", "sigma_bottom_over_top", "K", "p_u"]
    write_csv(os.path.join(a.out, "wall_zone.csv"), rows, keys)
    groups = {}
    for r in rows:
        groups.setdefault((r["s"], r["wall_zone_m"], r["lateral_wall_friction"], r["h"]), []).append(r)
    tab = []
    for (s, g, f, h), grp in sorted(groups.items()):
        ref = groups.get((s, g, f, min((k[3] for k in groups if k[:3] == (s, g, f)),
                                       key=lambda x: abs(x / (s * D_MM * 1e-3) - 8.77))))
        t = {"s": s, "wall_zone_m": g, "lateral_wall_friction": f, "h_m": h, "grains_high": grp[0]["grains_high"],
             "seeds": len(grp)}
        for k in ("porosity", "porosity_whole", "porosity_interior", "sigma_bottom_over_top", "K", "p_u"):
            t[k + "_mean"], t[k + "_sd"] = stats([r[k] for r in grp])
        for k in ("K", "p_u"):
            m, sd = t[k + "_mean"], t[k + "_sd"]
            rm, rsd = stats([r[k] for r in ref])
            t[k + "_ratio"] = m / rm
            t[k + "_ratio_se"] = 0.0 if grp is ref else t[k + "_ratio"] * math.sqrt(
                (sd / m) ** 2 / len(grp) + (rsd / rm) ** 2 / len(ref))
        tab.append(t)
    tkeys = ["s", "wall_zone_m", "lateral_wall_friction", "h_m", "grains_high", "seeds"]
    for k in ("porosity", "porosity_whole", "porosity_interior", "sigma_bottom_over_top", "K", "p_u"):
        tkeys += [k + "_mean", k + "_sd"]
    tkeys += ["K_ratio", "K_ratio_se", "p_u_ratio", "p_u_ratio_se"]
    write_csv(os.path.join(a.out, "wall_zone_table.csv"), tab, tkeys)
    print("| s | wall_zone_m | lateral f | h [m] | grains high | seeds | porosity (measured) | whole | interior | "
          "σ_bottom/σ_top | K [kN/m²] | K / K(8.8) | p_u [kN/m] | p_u / p_u(8.8) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for t in tab:
        print("| %g | %g | %s | %g | %.1f | %d | %.4f | %.4f | %.4f | %.3f | %.0f ± %.0f | %.3f ± %.3f | %.2f ± %.2f | "
              "%.3f ± %.3f |" % (
                  t["s"], t["wall_zone_m"], "gravel's" if t["lateral_wall_friction"] < 0 else "%g" % t["lateral_wall_friction"],
                  t["h_m"], t["grains_high"], t["seeds"], t["porosity_mean"], t["porosity_whole_mean"],
                  t["porosity_interior_mean"], t["sigma_bottom_over_top_mean"], t["K_mean"] / 1e3, t["K_sd"] / 1e3,
                  t["K_ratio"], t["K_ratio_se"], t["p_u_mean"] / 1e3, t["p_u_sd"] / 1e3, t["p_u_ratio"],
                  t["p_u_ratio_se"]))


if __name__ == "__main__":
    main()
