#!/usr/bin/env python3
"""Tables and charts of fitted_vs_dem from the CSV files run.sh writes.

    python3 report.py OUT [KEY=VALUE ...]

Reads OUT/hybrid/s<seed>/ (`dembeam run` of a hybrid case, one per packing seed: head.csv,
profiles.csv, cell_curves.csv, cell_monitors.csv, phases.csv, hybrid_summary.json, fitted/ = the
fitted equations at the cells' consolidated porosity), OUT/runs/{fitted,api40,api45}/ (dembeam run, the
hybrid's load path), OUT/py/<set>/py_curves.csv (dembeam py-curves at the cell depths; fitted_np_s<seed>:
the fitted equations at that seed's packing porosity, the band's other edge).
KEY=VALUE arguments are the hybrid_case.py knobs run.sh used (mult, height_m, wall_zone_m).
Writes OUT/head_table.csv, OUT/profile_table.csv, OUT/py_table.csv, OUT/REPORT.md and
OUT/plots/*.png (matplotlib when importable).
"""
import csv
import json
import math
import os
import sys

D = 0.25
SETS = [("hybrid", "hybrid (DEM cells, seed mean)", "C3"), ("fitted_nc", "fitted at the cells' porosity", "C4"),
        ("fitted_np", "fitted at the packing's porosity", "C5"),
        ("fitted", "fitted equations (n = 0.43)", "C0"), ("api40", "API sand 40°", "C2"), ("api45", "API sand 45°", "C1")]


def rd(p):
    with open(p, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def fnum(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def interp(x, xs, ys):
    for i in range(1, len(xs)):
        if xs[i - 1] <= x <= xs[i]:
            return ys[i - 1] if xs[i] == xs[i - 1] else ys[i - 1] + (ys[i] - ys[i - 1]) * (x - xs[i - 1]) / (xs[i] - xs[i - 1])
    return float("nan")


def head(d):
    rows = rd(os.path.join(d, "head.csv"))
    return ([fnum(r["head_shear_N"]) for r in rows], [fnum(r["y_head_m"]) for r in rows],
            [int(fnum(r["step"])) for r in rows], [fnum(r["max_abs_M_Nm"]) for r in rows],
            [fnum(r["z_max_M_m"]) for r in rows], [fnum(r["y_ground_m"]) for r in rows])


def profile(d, step):
    out = dict(z=[], y=[], M=[], p=[])
    for r in rd(os.path.join(d, "profiles.csv")):
        if int(fnum(r["step"])) == step:
            for k, c in (("z", "z_m"), ("y", "y_m"), ("M", "M_Nm"), ("p", "p_N_m")):
                out[k].append(fnum(r[c]))
    return out


def md(header, rows):
    s = "| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n"
    return s + "".join("| " + " | ".join(r) + " |\n" for r in rows)


def g(x, f="%.3g"):
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f % x


def wcsv(p, header, rows):
    with open(p, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))  # validation/
from stats import mean_sd  # noqa: E402


def seed_mean(heads):
    """The head() of several runs on the same load path: y columns averaged (NaN where a run
    stopped early), plus the sd of y_head per step."""
    n = max(len(h[0]) for h in heads)
    base = [list(c) + [float("nan")] * (n - len(c)) for c in max(heads, key=lambda h: len(h[0]))]
    sd = []
    for col in (1, 3, 5):
        for i in range(n):
            m, d = mean_sd([h[col][i] if i < len(h[col]) else float("nan") for h in heads])
            base[col][i] = m
            if col == 1:
                sd.append(d)
    return tuple(base), sd


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):  # usage, not a traceback
        print(__doc__.strip() if __doc__ else "usage: see the file's header", file=sys.stdout if len(argv) > 1 else sys.stderr)
        return 0 if len(argv) > 1 and argv[1] in ("-h", "--help") else 2
    out = argv[1]
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    from hybrid_case import resolve, height_m  # noqa: E402
    knobs = resolve(dict(a.split("=", 1) for a in argv[2:]))
    knobs["height_m"] = "%.4g" % height_m(knobs)
    wz = float(knobs.get("wall_zone_m", "0"))
    window = ("measured on the window clear of the flat walls' loose layers (wall_zone_m %.4g m, one mean grain "
              "diameter, at each wall)" % wz) if wz > 0 else "measured over the whole segment (no wall zone)"
    hroot = os.path.join(out, "hybrid")
    seed_dirs = sorted(os.path.join(hroot, d) for d in os.listdir(hroot)) if os.path.isdir(hroot) else []
    seed_dirs = [d for d in seed_dirs if os.path.exists(os.path.join(d, "head.csv"))]
    dirs = {"hybrid": seed_dirs[0]} if seed_dirs else {}
    for s in ("fitted", "api40", "api45"):
        dirs[s] = os.path.join(out, "runs", s)
    dirs = {s: d for s, d in dirs.items() if os.path.exists(os.path.join(d, "head.csv"))}
    H = {s: head(d) for s, d in dirs.items()}
    y_sd = []
    if seed_dirs:
        H["hybrid"], y_sd = seed_mean([head(d) for d in seed_dirs])
        fits = [head(os.path.join(d, "fitted")) for d in seed_dirs if os.path.exists(os.path.join(d, "fitted", "head.csv"))]
        if fits:
            H["fitted_nc"], _ = seed_mean(fits)
            dirs["fitted_nc"] = os.path.join(seed_dirs[0], "fitted")
    hsums = [json.load(open(os.path.join(d, "hybrid_summary.json"))) for d in seed_dirs
             if os.path.exists(os.path.join(d, "hybrid_summary.json"))]
    # the fitted equations at each seed's packing porosity (the band's other edge): the hybrid's
    # fitted_at_packing_porosity, one head deflection per converged step of the fitted load path
    bands = []
    for d, hs in zip(seed_dirs, hsums):
        b = hs.get("fitted_at_packing_porosity", {}).get("head_deflection_m")
        fd = os.path.join(d, "fitted", "head.csv")
        if b is None or not os.path.exists(fd):
            continue
        loads = head(os.path.join(d, "fitted"))[0]
        k = min(len(b), len(loads) - 1)
        nan = [float("nan")] * (k + 1)
        bands.append((loads[:k + 1], [0.0] + [fnum(v) for v in b[:k]], list(range(k + 1)), nan, nan, nan))
    if bands:
        H["fitted_np"], _ = seed_mean(bands)
    hsum = hsums[0] if hsums else {}
    phases = {r["phase"]: fnum(r["wall_s"]) for r in rd(os.path.join(seed_dirs[0], "phases.csv"))} if seed_dirs and \
        os.path.exists(os.path.join(seed_dirs[0], "phases.csv")) else {}
    rep = ["# fitted_vs_dem — the seed's pile with DEM cells against the fitted equations and API sand\n",
           "Generated by `validation/fitted_vs_dem/report.py` from `%s`. Pile: cases/seed_pile_126 (D = 0.25 m, "
           "5 m, steel pipe EI = 1.142e7 N·m², free head, load at the ground), 50 elements. Hybrid: Scheme A "
           "(monotonic cached cell curves), DEM cells of gravel 126 at %s m, grains ×%s, segment %s m, %s, "
           "front/side/behind %s/%s/%s D, I ≤ %s, %d packing seeds (hybrid/s*/). Cells between the cell depths are interpolated; "
           "above the first cell and below the last the hybrid's own rule applies (coupling/schemes/curve_interpolation)."
           "\n" % (out, knobs.get("depths", "?"), knobs.get("mult", "?"), knobs.get("height_m", "?"), window,
                   knobs.get("front_D", "?"), knobs.get("side_D", "?"), knobs.get("behind_D", "?"), knobs.get("I", "?"), len(seed_dirs))]
    if hsums:
        grains = [h.get("dem_packing", {}).get("grains", float("nan")) for h in hsums]
        npk = [h.get("dem_packing", {}).get("porosity", float("nan")) for h in hsums]
        nc = [h.get("fitted_porosity", float("nan")) for h in hsums]
        rep.append("Packing: %s grains; porosity of the packing %s, after the cells' consolidation (their mean) %s "
                   "(target 0.43; per seed). The fitted equations are evaluated at the nominal 0.43 (`fitted`) and at "
                   "each seed's consolidated porosity (`fitted_nc`, the like-with-like comparison); their K(n) = 2.5 + "
                   "1500 (0.43 − n) kN/m³ (docs/gravel_py.md A6) is zero for n ≥ 0.4317, where the fitted pile has no "
                   "initial stiffness and its run stops at the first step. Wall time (seed 1): %s.\n" % (
                       " / ".join("%d" % x for x in grains), " / ".join("%.4f" % x for x in npk),
                       " / ".join("%.4f" % x for x in nc), ", ".join("%s %.1f s" % (k, v) for k, v in phases.items())))
    # per seed: the porosities and the fitted equations there
    if seed_dirs:
        seed_rows = []
        for i, sdir in enumerate(seed_dirs):
            hs = hsums[i] if i < len(hsums) else {}
            nc = hs.get("fitted_porosity", float("nan"))
            hh = head(sdir)
            fd = os.path.join(sdir, "fitted")
            hf = head(fd) if os.path.exists(os.path.join(fd, "head.csv")) else ([0.0], [float("nan")])
            yl = interp(hh[0][-1], hf[0], hf[1]) if len(hf[0]) > 1 else float("nan")
            npk = hs.get("dem_packing", {}).get("porosity", float("nan"))
            b = hs.get("fitted_at_packing_porosity", {}).get("head_deflection_m") or []
            yb = fnum(b[len(hh[0]) - 2]) if len(hf[0]) > 1 and len(b) >= len(hh[0]) - 1 else float("nan")
            seed_rows.append([os.path.basename(sdir), npk, nc,
                              max(2.5 + 1500.0 * (0.43 - nc), 0.0), hh[1][-1] * 1e3, yl * 1e3,
                              max(2.5 + 1500.0 * (0.43 - npk), 0.0), yb * 1e3])
        rep.append("Per packing seed, at the last load (H = %.1f kN):\n" % (H["hybrid"][0][-1] / 1e3))
        rep.append(md(["seed", "n packing", "n consolidated (n_c)", "fitted K(n_c) (kN/m³)", "y hybrid (mm)",
                       "y fitted at n_c (mm)", "fitted K(n packing) (kN/m³)", "y fitted at n packing (mm)"],
                      [[r[0], g(r[1], "%.4f"), g(r[2], "%.4f"), g(r[3], "%.2f"), g(r[4], "%.2f"),
                        g(r[5], "%.2f") if r[5] == r[5] else "no resistance (run stops)", g(r[6], "%.2f"),
                        g(r[7], "%.2f") if r[7] == r[7] else "no resistance (run stops)"] for r in seed_rows]))
        parts = ["y hybrid %s ± %s mm" % tuple(g(v, "%.2f") for v in mean_sd([r[4] for r in seed_rows]))]
        for col, lab in ((5, "fitted at n_c"), (7, "fitted at n packing")):
            m, sd = mean_sd([r[col] for r in seed_rows])
            k = sum(1 for r in seed_rows if r[col] == r[col])
            parts.append("%s %s ± %s mm (%d of %d seeds with resistance)" % (lab, g(m, "%.2f"), g(sd, "%.2f"), k,
                                                                           len(seed_rows)))
        rep.append("At the last load, mean ± sd over the seeds: " + "; ".join(parts) + ".\n")
        n_np = sum(1 for r in seed_rows if r[7] == r[7])
        SETS[2] = ("fitted_np", "fitted at n packing (%d of %d seeds)" % (n_np, len(seed_rows)), "C5")
        n_ok = sum(1 for r in seed_rows if r[5] == r[5])
        SETS[1] = ("fitted_nc", "fitted at n_c (%d of %d seeds)" % (n_ok, len(seed_rows)), "C4")
    # head table
    if "hybrid" in H:
        Hh = H["hybrid"][0]
        rows = []
        for i, h in enumerate(Hh):
            if i == 0:
                continue
            r = [h / 1e3] + [interp(h, H[s][0], H[s][1]) * 1e3 if s in H else float("nan") for s, _, _ in SETS]
            rows.append(r)
        for i, r in enumerate(rows):
            r.insert(2, y_sd[i + 1] * 1e3 if i + 1 < len(y_sd) else float("nan"))
        names = ["y_head_%s_mm" % s for s, _, _ in SETS]
        wcsv(os.path.join(out, "head_table.csv"), ["head_shear_kN", names[0], "y_head_hybrid_sd_mm"] + names[1:], rows)
        rep.append("## 1. Head load–deflection\n")
        rep.append(md(["H (kN)", "y hybrid (mm, mean ± sd)"] + ["y %s (mm)" % (lab if s.startswith("fitted_n") else s) for s, lab, _ in SETS[1:]] +
                      ["hybrid / fitted_nc", "hybrid / fitted", "hybrid / API 40°"],
                      [[g(r[0], "%.1f"), g(r[1], "%.2f") + " ± " + g(r[2], "%.2f")] + [g(v, "%.2f") for v in r[3:]] +
                       [g(r[1] / r[3], "%.2f"), g(r[1] / r[5], "%.2f"), g(r[1] / r[6], "%.2f")] for r in rows]))
    # profiles at the last hybrid step
    prof_rows = []
    if "hybrid" in H:
        last = H["hybrid"][2][-1]
        Hlast = H["hybrid"][0][-1]
        profs = {}
        for s, lab, c in SETS:
            if s not in H or s not in dirs:
                continue
            hh = head(dirs[s])  # one run (the hybrid's and fitted_nc's: packing seed 1)
            try:
                k = [abs(h - Hlast) < 1e-6 * Hlast for h in hh[0]].index(True)
            except ValueError:
                continue
            profs[s] = profile(dirs[s], hh[2][k])
            pr = profs[s]
            zero = next((pr["z"][i] for i in range(1, len(pr["y"])) if pr["y"][i - 1] > 0 >= pr["y"][i]), float("nan"))
            prof_rows.append([s, hh[1][k] * 1e3, hh[5][k] * 1e3, hh[3][k] / 1e3, hh[4][k], zero])
        wcsv(os.path.join(out, "profile_table.csv"),
             ["set", "y_head_mm", "y_ground_mm", "max_M_kNm", "z_max_M_m", "z_first_zero_y_m"], prof_rows)
        rep.append("\n## 2. Profiles at the last load (H = %.1f kN; hybrid and fitted_nc: packing seed 1)\n" % (Hlast / 1e3))
        rep.append(md(["set", "y head (mm)", "max M (kN·m)", "z of max M (m)", "first zero of y (m)"],
                      [[r[0], g(r[1], "%.2f"), g(r[3], "%.2f"), g(r[4], "%.2f"), g(r[5], "%.2f")] for r in prof_rows]))
    # p–y at the cell depths: every seed's cached points (p fitted = at that seed's consolidated porosity)
    cells = {}       # z -> (y, p, p_fitted) of seed 1 (plots)
    seeds_py = []    # per seed: z -> (y, p, p_fitted), sorted by y
    for sdir in seed_dirs:
        cc = os.path.join(sdir, "cell_curves.csv")
        if not os.path.exists(cc):
            continue
        one = {}
        for r in rd(cc):
            c = one.setdefault(fnum(r["z_m"]), ([], [], []))
            c[0].append(fnum(r["y_m"]))
            c[1].append(fnum(r["p_N_m"]))
            c[2].append(fnum(r["p_fitted_N_m"]))
        for z, (ys, ps, fs) in list(one.items()):
            order = sorted(range(len(ys)), key=lambda i: ys[i])
            one[z] = ([ys[i] for i in order], [ps[i] for i in order], [fs[i] for i in order])
        seeds_py.append(one)
    if seeds_py:
        cells = seeds_py[0]
    pyc = {}
    for s in ("fitted", "api40", "api45"):
        p = os.path.join(out, "py", s, "py_curves.csv")
        if os.path.exists(p):
            for r in rd(p):
                c = pyc.setdefault((s, fnum(r["depth_m"])), ([], []))
                c[0].append(fnum(r["y_m"]))
                c[1].append(fnum(r["p_N_m"]))
    # the fitted curves at each seed's packing porosity (run.sh: py/fitted_np_s<seed>/)
    pynp = []
    for sdir in seed_dirs:
        p = os.path.join(out, "py", "fitted_np_" + os.path.basename(sdir), "py_curves.csv")
        if os.path.exists(p):
            one = {}
            for r in rd(p):
                c = one.setdefault(fnum(r["depth_m"]), ([], []))
                c[0].append(fnum(r["y_m"]))
                c[1].append(fnum(r["p_N_m"]))
            pynp.append(one)
    py_rows = []
    for z in sorted(cells):
        for yD in (0.01, 0.04, 0.1, 0.2, 0.4):
            y = yD * D
            pd, pd_sd = mean_sd([interp(y, one[z][0], one[z][1]) for one in seeds_py if z in one])
            pnc, _ = mean_sd([interp(y, one[z][0], one[z][2]) for one in seeds_py if z in one])
            pnp, _ = mean_sd([interp(y, *one[z]) for one in pynp if z in one])
            pf = interp(y, *pyc[("fitted", z)]) if ("fitted", z) in pyc else float("nan")
            pa = interp(y, *pyc[("api40", z)]) if ("api40", z) in pyc else float("nan")
            py_rows.append([z, yD, y * 1e3, pd / 1e3, pd_sd / 1e3, pnc / 1e3, pf / 1e3, pa / 1e3,
                            pd / pnc if pnc else float("nan"), pd / pf if pf else float("nan"),
                            pd / pa if pa else float("nan"), pnp / 1e3, pd / pnp if pnp else float("nan")])
    wcsv(os.path.join(out, "py_table.csv"),
         ["depth_m", "y_over_D", "y_mm", "p_dem_kN_m", "p_dem_sd_kN_m", "p_fitted_nc_kN_m", "p_fitted_kN_m",
          "p_api40_kN_m", "dem_over_fitted_nc", "dem_over_fitted", "dem_over_api40", "p_fitted_np_kN_m",
          "dem_over_fitted_np"], py_rows)
    rep.append("\n## 3. p–y at the cell depths\n")
    rep.append("DEM: the cell's cached curve points (cell_curves.csv), linearly interpolated; \"–\" = beyond the "
               "points the run needed.\n")
    rep.append(md(["z (m)", "y/D", "p DEM (kN/m, mean ± sd)", "p fitted at n_c", "p fitted at n packing",
                   "p fitted (0.43)", "p API 40°", "DEM / fitted n_c", "DEM / fitted n packing", "DEM / fitted",
                   "DEM / API 40°"],
                  [["%g" % r[0], "%g" % r[1], g(r[3]) + " ± " + g(r[4]), g(r[5]), g(r[11]), g(r[6]), g(r[7]),
                    g(r[8], "%.2f"), g(r[12], "%.2f"), g(r[9], "%.2f"), g(r[10], "%.2f")] for r in py_rows]))
    mons = [(i + 1, r) for i, sdir in enumerate(seed_dirs) if os.path.exists(os.path.join(sdir, "cell_monitors.csv"))
            for r in rd(os.path.join(sdir, "cell_monitors.csv"))]
    if mons:
        rep.append("\nCell monitors (cell_monitors.csv of each seed; p0 = the locked-in lateral force removed from p):\n")
        rep.append(md(["seed", "z (m)", "porosity", "coordination", "ufr", "inertial number", "moves", "p0 (N/m)",
                       "work (s)"],
                      [[str(k), "%g" % fnum(r["z_m"]), g(fnum(r["porosity"]), "%.4f"), g(fnum(r["coordination"]), "%.2f"),
                        g(fnum(r["ufr"]), "%.1e"), g(fnum(r["inertial_number"]), "%.1e"), r["moves"],
                        g(fnum(r.get("p0_N_m")), "%.0f"), g(fnum(r["work_s"]), "%.1f")] for k, r in mons]))
    rep.append("\n## 4. What this does and does not show\n")
    rep.append("- The DEM cells here are **coarse-grained** (grains ×%s: a few hundred to a few thousand grains, "
               "segment %s m) so that a run takes minutes; the seed's cell has ≈ 1.8e5 grains. By the seed's own "
               "Eq 3/4 a grain-size multiplier changes K and p_u (gravel_py.md §5 item 8), so the DEM/fitted "
               "ratios above measure this fast cell, not the seed's DEM. speed_accuracy/ shows how they move "
               "with the knobs.\n"
               "- The fitted equations are themselves a fit to the seed's DEM at paper fidelity; agreement or "
               "disagreement here is not a field validation.\n" % (knobs.get("mult", "?"), knobs.get("height_m", "?")))
    with open(os.path.join(out, "REPORT.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(rep))

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("report.py: no matplotlib; tables only")
        return 0
    pdir = os.path.join(out, "plots")
    os.makedirs(pdir, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for s, lab, c in SETS:
        if s in H:
            pts = [(y * 1e3, h / 1e3, (y_sd[i] * 1e3 if s == "hybrid" and i < len(y_sd) else float("nan")))
                   for i, (y, h) in enumerate(zip(H[s][1], H[s][0])) if y > 0]
            if s == "hybrid" and len(seed_dirs) > 1:
                lab = "%s, ± sd of %d seeds" % (lab, len(seed_dirs))
                ax.errorbar([p[0] for p in pts], [p[1] for p in pts], xerr=[p[2] if p[2] == p[2] else 0 for p in pts],
                            fmt="-o", ms=3, color=c, capsize=2, label=lab)
            else:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], "-o", ms=3, color=c, label=lab)
    ax.set_xscale("log")
    ax.set_xlabel("head deflection (mm, log scale)")
    ax.set_ylabel("head shear H (kN)")
    ax.set_title("Seed pile (D = 0.25 m, gravel 126): head load–deflection")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(pdir, "head_load_deflection.png"), dpi=110)
    plt.close(fig)
    if prof_rows:
        fig, axs = plt.subplots(1, 3, figsize=(12, 5), sharey=True)
        for s, lab, c in SETS:
            if s in profs:
                pr = profs[s]
                axs[0].plot([v * 1e3 for v in pr["y"]], pr["z"], color=c, label=lab)
                axs[1].plot([v / 1e3 for v in pr["M"]], pr["z"], color=c)
                axs[2].plot([v / 1e3 for v in pr["p"]], pr["z"], color=c)
        for z in cells:
            for ax in axs:
                ax.axhline(z, color="C3", lw=0.5, ls=":")
        for ax, xl in zip(axs, ["deflection y (mm)", "moment M (kN·m)", "soil reaction p (kN/m)"]):
            ax.set_xlabel(xl)
            ax.axvline(0, color="k", lw=0.6)
            ax.grid(alpha=0.3)
        axs[0].set_ylabel("depth z (m)  (dotted: cell depths)")
        axs[0].invert_yaxis()
        axs[0].legend(fontsize=8)
        fig.suptitle("Seed pile: profiles at H = %.1f kN" % (Hlast / 1e3))
        fig.tight_layout()
        fig.savefig(os.path.join(pdir, "profiles.png"), dpi=110)
        plt.close(fig)
    if cells:
        n = len(cells)
        fig, axs = plt.subplots(2, n, figsize=(4 * n, 7.5), squeeze=False)
        for j, z in enumerate(sorted(cells)):
            ys, ps, _ = cells[z]
            order = sorted(range(len(ys)), key=lambda i: ys[i])
            ymax = max(ys) * 1e3
            fitted_sets = [t for t in SETS if t[0] == "fitted"]
            api_sets = [t for t in SETS if t[0].startswith("api")]
            for row, sets in ((0, fitted_sets), (1, fitted_sets + api_sets)):
                ax = axs[row][j]
                for k, one in enumerate(seeds_py):
                    if z not in one:
                        continue
                    yk, pk = one[z][0], one[z][1]
                    keep = [i for i in range(len(yk)) if row == 0 or (yk[i] > 0 and pk[i] > 0)]
                    ax.plot([yk[i] * 1e3 for i in keep], [pk[i] / 1e3 for i in keep], "o-", ms=3, lw=0.8,
                            color="C3", alpha=1.0 if k == 0 else 0.5,
                            label="DEM cell (%d seeds)" % len(seeds_py) if k == 0 else None)
                if row == 0:
                    for k, one in enumerate(seeds_py):
                        if z in one:
                            ax.plot([v * 1e3 for v in one[z][0]], [v / 1e3 for v in one[z][2]], "--", color="C4",
                                    lw=0.9, label="fitted at each seed's n_c" if k == 0 else None)
                    for k, one in enumerate(pynp):
                        if z in one:
                            kk = [i for i, y in enumerate(one[z][0]) if y * 1e3 <= ymax * 1.05]
                            ax.plot([one[z][0][i] * 1e3 for i in kk], [one[z][1][i] / 1e3 for i in kk], ":",
                                    color="C5", lw=0.9, label="fitted at each seed's packing n" if k == 0 else None)
                for s, lab, c in sets:
                    if (s, z) in pyc:
                        yy, pp = pyc[(s, z)]
                        k = [i for i, y in enumerate(yy) if y * 1e3 <= ymax * 1.05 and (row == 0 or y > 0)]
                        ax.plot([yy[i] * 1e3 for i in k], [pp[i] / 1e3 for i in k], color=c, label=lab)
                ax.set_xlabel("y (mm)")
                ax.grid(alpha=0.3, which="both")
            axs[0][j].set_title("z = %g m: DEM vs fitted" % z)
            axs[1][j].set_title("z = %g m: with API sand (log p)" % z)
            axs[1][j].set_yscale("log")
        axs[0][0].set_ylabel("p (kN/m)")
        axs[1][0].set_ylabel("p (kN/m), log scale")
        axs[0][0].legend(fontsize=8)
        axs[1][0].legend(fontsize=8)
        fig.suptitle("Seed pile: p–y at the cell depths (DEM cell points, fitted equations, API sand)")
        fig.tight_layout()
        fig.savefig(os.path.join(pdir, "py_at_cells.png"), dpi=110)
        plt.close(fig)
    print("report: %s" % os.path.join(out, "REPORT.md"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
