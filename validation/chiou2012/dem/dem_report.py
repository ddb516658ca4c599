#!/usr/bin/env python3
"""DEM p–y curves of the Chiou field gravel (scaled model cell, one or more packing seeds) next to
the fitted equations and API sand: table of p_u and initial-slope ratios, and a chart.

    python3 dem_report.py DEM_OUT [DEM_OUT ...] [--report DIR] [--title TEXT] [--dembeam PATH]

Each DEM_OUT is a `dembeam py-cell` folder of case_quick.toml or case_gravel42.toml (summary.csv,
summary.json, depth_<H>m/curve.csv), one per packing seed; TEXT names the material in the chart's
title; DIR (default: the first DEM_OUT) receives dem_table.csv, dem_table.md, dem_py_curves.png
(matplotlib if importable). With --dembeam, the fitted equations of cases/chiou2012 are evaluated
by `dembeam py-curves` at each cell's consolidated porosity (`porosity_dem` = the cell's, A12: the
like-with-like comparison) and at its packing porosity (the band's other edge), as well as at the
case's 0.386; without it only at 0.386 (the tabulated values below).
Scaling (README.md): lambda = D_field / D_model; y_field = lambda y_model, p_field = lambda
p_model, so the initial slope dp/dy is the same in model and field. D_field = 5 m at every depth
(the fitted default) and 4 m at 4 m (the lower section; the fitted "D = 4 m" set).
Ratios are per seed, then mean ± sd over the seeds.
"""
import csv
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from cases import BASE, set_key  # noqa: E402

args = sys.argv[1:]


def opt(name, default=None):
    if name in args:
        i = args.index(name)
        v = args[i + 1]
        del args[i:i + 2]
        return v
    return default


title = opt("--title", "grains ×3 of 532, quick")
rep = opt("--report")
dembeam = opt("--dembeam")
outs = args
if not outs:
    print(__doc__)
    sys.exit(2)
rep = rep or outs[0]
os.makedirs(rep, exist_ok=True)
D_MODEL = 0.25
N_CASE = 0.386  # cases/chiou2012 porosity_dem
# fitted gravel equations at porosity_dem 0.386 (docs/gravel_py.md §3b) and API sand
# (validation/chiou2012/report.py REF)
FIT = {(1.0, 5.0): (1146.9, 21631.0), (2.0, 5.0): (2280.6, 43262.0), (4.0, 5.0): (4011.2, 86523.0),
       (4.0, 4.0): (3194.7, 72018.0)}                       # p_u kN/m, E0 kN/m2
API = {("40", 1.0): (1707.0, 7.9e4), ("40", 2.0): (3784.0, 1.58e5), ("40", 4.0): (8643.0, 3.15e5),
       ("45", 1.0): (2289.0, 1.29e5), ("45", 2.0): (5205.0, 2.58e5), ("45", 4.0): (12285.0, 5.17e5)}  # A p_u, kH (D = 5 m)
Y_FIELD = 0.1   # the field displacement of the p comparison [m]


def rd(p):
    with open(p, newline="") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def interp(x, xs, ys):
    for i in range(1, len(xs)):
        if xs[i - 1] <= x <= xs[i]:
            return ys[i - 1] + (ys[i] - ys[i - 1]) * (x - xs[i - 1]) / (xs[i] - xs[i - 1]) if xs[i] > xs[i - 1] else ys[i]
    return float("nan")


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))  # validation/
from stats import mean_sd  # noqa: E402


_fit_cache = {}


def fitted(n, H, Df):
    """(p_u kN/m, E0 kN/m2, y [m], p [kN/m]) of the Chiou fitted spring at porosity_dem n, depth H,
    diameter Df (field), by dembeam py-curves; at n = 0.386 without a binary: the table, tanh curve."""
    key = (round(n, 6), H, Df)
    if key in _fit_cache:
        return _fit_cache[key]
    if not dembeam:
        if abs(n - N_CASE) > 1e-9:
            return None
        pu, E0 = FIT[(H, Df)]
        ys = [2.0 * i / 2000 for i in range(2001)]
        r = (pu, E0, ys, [pu * math.tanh(E0 * y / pu) for y in ys])
    else:
        d = os.path.join(rep, "fitted", "n%.6f" % n)
        os.makedirs(d, exist_ok=True)
        case = os.path.join(d, "case.toml")
        if not os.path.exists(case):
            t = set_key(open(BASE, encoding="utf-8").read(), "porosity_dem", repr(n))
            t = set_key(t, "name", '"chiou_fitted_n%.6f"' % n)
            open(case, "w", encoding="utf-8").write(t)
        o = os.path.join(d, "H%g_D%g" % (H, Df))
        if not os.path.exists(os.path.join(o, "py_curve_summary.csv")):
            subprocess.run([dembeam, "py-curves", case, "--depths", "%g" % H, "--diameter", "%g" % Df, "--y-max", "2.0",
                            "--points", "2001", "-q", "-o", o], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(os.path.join(o, "py_curve_summary.csv"), newline="") as f:
            s = next(csv.DictReader(f))
        with open(os.path.join(o, "py_curves.csv"), newline="") as f:
            c = list(csv.DictReader(f))
        r = (float(s["p_u_N_m"]) / 1e3, float(s["E0_N_m2"]) / 1e3, [float(q["y_m"]) for q in c],
             [float(q["p_N_m"]) / 1e3 for q in c])
    _fit_cache[key] = r
    return r


# --- the cells, per seed
seeds = []   # per seed: dict H -> (summary row, curve [(y, p)], packing porosity)
for out in outs:
    with open(os.path.join(out, "summary.json")) as f:
        sj = json.load(f)
    n_pack = sj.get("packing", {}).get("porosity", sj.get("packing_porosity", float("nan")))
    one = {}
    for r in rd(os.path.join(out, "summary.csv")):
        H = r["depth_m"]
        c = rd(os.path.join(out, "depth_%gm" % H, "curve.csv"))
        with open(os.path.join(out, "depth_%gm" % H, "initial.json")) as f:
            p0 = json.load(f)["p0_N_m"]
        one[H] = (r, [(0.0, p0)] + [(q["y_m"], q["p_N_m"]) for q in c], n_pack)   # y = 0: the consolidated state
    seeds.append(one)
depths = sorted(set.intersection(*[set(s) for s in seeds]))

rows = []
for H in depths:
    for Df in ((5.0, 4.0) if H == 4.0 else (5.0,)):
        lam = Df / D_MODEL
        per = []
        for one in seeds:
            r, c, n_pack = one[H]
            n_c = r["porosity"]
            pu = lam * r["p_u_N_m"] / 1e3            # kN/m field
            E0 = r["K_slope_N_m2"] / 1e3             # kN/m2 (invariant)
            p01 = interp(Y_FIELD, [lam * q[0] for q in c], [lam * q[1] / 1e3 for q in c])
            q = dict(n_pack=n_pack, n_c=n_c, pu=pu, E0=E0, p01=p01, p0=lam * r["p0_N_m"] / 1e3,
                     p0_noise=lam * r["p0_noise_sigma_N_m"] / 1e3, particles=r["particles"])
            for tag, n in (("nc", n_c), ("np", n_pack), ("case", N_CASE)):
                f = fitted(n, H, Df)
                if f is None:
                    continue
                fpu, fE0, fy, fp = f
                q["f_pu_" + tag], q["f_E0_" + tag], q["f_p01_" + tag] = fpu, fE0, interp(Y_FIELD, fy, fp)
                q["r_pu_" + tag] = pu / fpu if fpu > 0 else float("nan")
                q["r_E0_" + tag] = E0 / fE0 if fE0 > 0 else float("nan")
                q["r_p01_" + tag] = p01 / q["f_p01_" + tag] if q["f_p01_" + tag] > 0 else float("nan")
            if Df == 5.0:
                for phi in ("40", "45"):
                    apu, aE0 = API[(phi, H)]
                    q["r_pu_api" + phi], q["r_E0_api" + phi] = pu / apu, E0 / aE0
            per.append(q)
        row = dict(depth_m=H, D_field_m=Df, lam=lam, seeds=len(per), particles=int(per[0]["particles"]),
                   y_max_field_m=lam * seeds[0][H][1][-1][0], K_window_field_m=lam * seeds[0][H][0]["K_window_m"],
                   pu_band_field_m=lam * seeds[0][H][0]["p_u_band_m"])
        for k in sorted(set().union(*[set(q) for q in per]) - {"particles"}):
            m, sd = mean_sd([q.get(k, float("nan")) for q in per])
            row[k], row[k + "_sd"] = m, sd
        rows.append(row)

cols = list(rows[0].keys())
with open(os.path.join(rep, "dem_table.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow(r)


def ms(r, k, fmt="%.3g", sdfmt="%.2g"):
    """mean ± sd over the seeds (the sd to two significant digits, or in fmt when that is fixed-point)."""
    if k not in r or r[k] != r[k]:
        return "–"
    sd = r[k + "_sd"]
    return (fmt % r[k]) + ("" if sd != sd else " ± " + ((fmt if "f" in fmt else sdfmt) % sd))


def band(r, k, fmt="%.0f"):
    """The fitted value at n_c [at the packing porosity]."""
    if k + "_nc" not in r:
        return "–"
    return (fmt % r[k + "_nc"]) + " [" + (fmt % r[k + "_np"]) + "]"


md = ["%d packing seed(s); mean ± sd over the seeds. Fitted: the equations at each cell's consolidated porosity n_c "
      "[at its packing porosity: the band], and at the case's 0.386." % len(seeds), "",
      "| H (m) | D field (m) | λ | n packing | n_c | DEM p_u (kN/m) | fitted p_u at n_c [n packing] | DEM/fitted p_u at n_c | at n packing | at 0.386 | "
      "DEM E0 (kN/m²) | fitted E0 at n_c [n packing] | DEM/fitted E0 at n_c | at n packing | at 0.386 | "
      "DEM p at y = 0.1 m (kN/m) | fitted p at 0.1 m, n_c [n packing] | DEM/fitted p at 0.1 m, n_c | at 0.386 | DEM/API40 p_u | DEM/API45 p_u |",
      "|" + "---|" * 21]
for r in rows:
    md.append("| %g | %g | %g | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
        r["depth_m"], r["D_field_m"], r["lam"], ms(r, "n_pack", "%.3f"), ms(r, "n_c", "%.4f"), ms(r, "pu", "%.0f"),
        band(r, "f_pu"), ms(r, "r_pu_nc"), ms(r, "r_pu_np"), ms(r, "r_pu_case"),
        ms(r, "E0", "%.0f"), band(r, "f_E0", "%.0f"), ms(r, "r_E0_nc"), ms(r, "r_E0_np"), ms(r, "r_E0_case"),
        ms(r, "p01", "%.0f"), band(r, "f_p01"), ms(r, "r_p01_nc"), ms(r, "r_p01_case"),
        ms(r, "r_pu_api40"), ms(r, "r_pu_api45")))
md.append("")
md.append("p at y = 0 (discreteness noise 1σ), field kN/m, seed mean: " + "; ".join(
    "H %g m (D %g): %.0f (%.0f)" % (r["depth_m"], r["D_field_m"], r["p0"], r["p0_noise"]) for r in rows) + ".")
md.append("")
md.append("DEM E0: least-squares slope over the first %.0f mm of field displacement (model window × λ); "
          "p_u: mean p over the last %.0f mm (field) of the push to %.2f m (field)." % (
              1e3 * rows[0]["K_window_field_m"], 1e3 * rows[0]["pu_band_field_m"], rows[0]["y_max_field_m"]))
with open(os.path.join(rep, "dem_table.md"), "w") as f:
    f.write("\n".join(md) + "\n")
print("\n".join(md))
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except Exception:  # noqa: BLE001
    sys.exit(0)
fig, axg = plt.subplots(2, len(depths), figsize=(5 * len(depths), 8.6), squeeze=False)
for col, H in enumerate(depths):
    for ax, xmax in ((axg[0][col], None), (axg[1][col], 0.2)):
        lam = 5.0 / D_MODEL
        ymax = 0.0
        pmin = 0.0
        for k, one in enumerate(seeds):
            c = one[H][1]
            y = [lam * q[0] for q in c]
            p = [lam * q[1] / 1e3 for q in c]
            ymax, pmin = max(ymax, y[-1]), min(pmin, min(p))
            ax.plot(y, p, "k-", lw=1.0, alpha=1.0 if k == 0 else 0.55,
                    label="DEM cell, %d seeds (D = 5 m scaling)" % len(seeds) if k == 0 else None)
        r5 = next(r for r in rows if r["depth_m"] == H and r["D_field_m"] == 5.0)
        fc, fp = fitted(r5["n_c"], H, 5.0), fitted(r5["n_pack"], H, 5.0)
        if fc and fp:
            keep = [i for i, v in enumerate(fc[2]) if v <= ymax]
            yy = [fc[2][i] for i in keep]
            ax.fill_between(yy, [fp[3][i] for i in keep], [fc[3][i] for i in keep], color="C0", alpha=0.2, lw=0,
                            label="fitted, packing n %.3f to n_c %.3f" % (r5["n_pack"], r5["n_c"]))
            ax.plot(yy, [fc[3][i] for i in keep], "C0-", lw=1.2, label="fitted Eq 5a–8 at n_c (D = 5 m)")
        f0 = fitted(N_CASE, H, 5.0)
        keep = [i for i, v in enumerate(f0[2]) if v <= ymax]
        ax.plot([f0[2][i] for i in keep], [f0[3][i] for i in keep], "C0--", lw=1, label="fitted at the case's 0.386")
        ys = [ymax * i / 2000 for i in range(2001)]
        for phi, sty in (("40", "C3-"), ("45", "C3:")):
            pm, E0 = API[(phi, H)]
            ax.plot(ys, [pm * math.tanh(E0 * v / pm) for v in ys], sty, label=f"API sand φ = {phi}°")
        ax.set_title(f"H = {H:g} m" + ("" if xmax is None else " (first 0.2 m)"))
        ax.set_xlabel("y (m, field)")
        ax.set_ylabel("p (kN/m, field)")
        ax.grid(alpha=0.3)
        ax.set_xlim(0, ymax if xmax is None else xmax)
        ax.set_ylim(bottom=pmin)
axg[0][0].legend(fontsize=7, loc="upper left")
fig.suptitle(f"Chiou (2012) gravel: scaled DEM cell ({title}) vs fitted equations vs API sand")
fig.tight_layout()
fig.savefig(os.path.join(rep, "dem_py_curves.png"), dpi=110)
print("plot:", os.path.join(rep, "dem_py_curves.png"))
