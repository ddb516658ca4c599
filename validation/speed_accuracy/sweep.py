#!/usr/bin/env python3
"""Speed–accuracy sweep of the seed's pile (cases/seed_pile_126): hybrid runs (`dembeam run` of
cases written by validation/hybrid_case.py) over the fidelity knobs, each point over several
packing seeds, the fitted-equation beam as the cheapest point; errors of the mean head
deflection at a working and at a large load relative to the mean of the finest point.

    python3 sweep.py OUT DEMBEAM [--quick|--full|--wall-zone [--reference-mult S]] [--seeds 1,2,3] [--resume]
                     [--points NAME,...] [--skip NAME,...]

Writes OUT/runs/<point>/s<seed>/ (each run), OUT/speed_accuracy_runs.csv (one row per run),
OUT/speed_accuracy.csv (one row per point: mean and sd over the seeds, errors with their
standard error, the fitted equations at the cells' consolidated porosity, Pareto flag) and
prints the table. plot.py draws the chart and writes the recommendation from the CSV.
--resume keeps the complete runs of an earlier sweep into OUT (so several sweeps into one OUT, e.g.
with --points splitting the points between machines or processes, combine into one table when a
last --resume run finds every run complete); --points runs only the named points (without
`reference` among them the error columns stay empty); --skip leaves the named points out (e.g. an eq3
reading a named point would bring).
--wall-zone: the cells measured on a window clear of the flat walls' loose layers (`[cell]
wall_zone_m` = one mean grain diameter s d), against the true grains (grains x1, 8.8 grains high;
--reference-mult S: grains x S at 8.8 grains high, the points finer than S left out, the
reference's own cells read by Eq 3 a point);
the candidates keep the segment height in grains (h proportional to s), each read as measured
(`size_correction = "none"`) and at the true grain size (`"eq3"`). These runs share one cell
cache (OUT/cell_cache): an eq3 point has the cells of its `none` twin (the correction maps the
pushed curve and is not in the cache key), so its runs take the twin's cells from the cache and
push them only where the beam asks for more; its cost is the twin's fresh run plus its own.
The points wz_m3_h4.4_nc(_eq3) are the default hybrid's cells (grains x3, 4.4 grains high) made at
the reference's consolidated porosity (`porosity_target_state = "consolidated"`, NC_REF);
wz_m3_h8.8_nc(_eq3) and wz_m2_h8.8_nc(_eq3) the same at 8.8 grains high.
Standard library only.
"""
import csv
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from hybrid_case import write_case, run_case_cpu  # noqa: E402

# the quick hybrid: every variant changes one knob from this
BASE = dict(H_N="8000", steps="8", depths="0.75,1.5,2.5", mult="5", half="0", height_m="auto", I="1e-3",
            scheme="A", placement="explicit", tol_d="1e-4", tol_f="1e-3", max_cells="3")
W_FRAC, L_FRAC = 0.5, 1.0   # working load = half the largest load; large load = the largest


D_MEAN_126 = 0.01425  # mean grain diameter of gravel 126 [m]
# the consolidated porosity of the wall-zone reference's cells (grains x1, 8.8 grains high): the mean
# over its 3 seeds and 3 cells, speed_accuracy_wall_zone.csv `reference` fitted_porosity 0.393505
NC_REF = 0.3935


def wall_zone_variants(ref_mult=1.0):
    """The wall-zone mode's points: grains x ref_mult (1: the true grains) at 8.8 grains high
    against grains x s at the same and at half that height in grains. An eq3 point names its
    `none` twin in `_cells_of`."""
    def cell(s, h1):
        return dict(mult=repr(s), height_m=repr(h1 * s), wall_zone_m=repr(round(D_MEAN_126 * s, 6)))
    v = [("reference", "reference", "grains x%g, segment %.4g m (8.8 grains), wall zone 1 grain"
          % (ref_mult, 0.125 * ref_mult), dict(cell(ref_mult, 0.125)))]
    # h1: the segment at grains x1 (0.0625 m = 4.4 grains, 0.125 m = 8.8 grains), the height x s
    for s, h1 in ((1.5, 0.0625), (2.0, 0.0625), (2.5, 0.0625), (3.0, 0.0625), (1.5, 0.125), (2.0, 0.125), (3.0, 0.125)):
        if s < ref_mult:
            continue
        is_ref = s == ref_mult and h1 == 0.125  # the reference's cells, read by Eq 3
        name = "wz_m%g_h%.1f" % (s, h1 / D_MEAN_126)
        desc = "grains x%g, segment %.4g m (%.1f grains), wall zone 1 grain" % (s, h1 * s, h1 / D_MEAN_126)
        if not is_ref:
            v.append((name, "grain multiplier (wall zone)", desc, cell(s, h1)))
        v.append((name + "_eq3", "grain multiplier (wall zone, eq3)", desc + ", eq3",
                  dict(cell(s, h1), size_correction="eq3", _cells_of="reference" if is_ref else name)))
    if ref_mult == 1.0:
        # the default hybrid's cells (cases/hybrid_seed_126) at the reference's consolidated porosity:
        # packed until each cell's consolidated porosity is within 0.001 of it
        name, desc = "wz_m3_h4.4_nc", "grains x3, segment 0.1875 m (4.4 grains), wall zone 1 grain, consolidated n %g" % NC_REF
        nc = dict(cell(3.0, 0.0625), porosity=repr(NC_REF), porosity_state="consolidated")
        v.append((name, "grain multiplier (wall zone, consolidated n)", desc, nc))
        v.append((name + "_eq3", "grain multiplier (wall zone, consolidated n, eq3)", desc + ", eq3",
                  dict(nc, size_correction="eq3", _cells_of=name)))
        # the same at 8.8 grains high, grains x3 and x2
        for s8 in (3.0, 2.0):
            name = "wz_m%g_h8.8_nc" % s8
            desc = ("grains x%g, segment %.4g m (8.8 grains), wall zone 1 grain, consolidated n %g"
                    % (s8, 0.125 * s8, NC_REF))
            nc = dict(cell(s8, 0.125), porosity=repr(NC_REF), porosity_state="consolidated")
            v.append((name, "grain multiplier (wall zone, consolidated n)", desc, nc))
            v.append((name + "_eq3", "grain multiplier (wall zone, consolidated n, eq3)", desc + ", eq3",
                      dict(nc, size_correction="eq3", _cells_of=name)))
    return v


def variants(full, ref_mult=1.0):
    """(name, knob, description, overrides). The first is the reference (finest affordable)."""
    if full == "wall_zone":
        return wall_zone_variants(ref_mult)
    ref_mult = "1.5" if full else "3"
    v = [("reference", "reference", "grains x%s, 3 cells, segment auto, I 1e-3, Scheme A" % ref_mult,
          dict(mult=ref_mult)),
         ("base_m5", "grain multiplier", "grains x5, segment 0.122 m (the quick hybrid)", {}),
         ("mult4", "grain multiplier", "grains x4, segment 0.1 m", dict(mult="4")),
         ("default_case", "grain multiplier", "grains x4, segment 0.125 m (cases/hybrid_seed_126)",
          dict(mult="4", height_m="0.125")),
         ("mult6", "grain multiplier", "grains x6 (segment 0.147 m)", dict(mult="6")),
         ("half", "half symmetry", "mirror plane, x5", dict(half="1")),
         ("height_0.16", "segment height", "segment 0.16 m, x5", dict(height_m="0.16")),
         ("height_0.20", "segment height", "segment 0.20 m, x5", dict(height_m="0.20")),
         ("cells2", "number of cells", "2 cells (0.75, 2.0 m), x5", dict(depths="0.75,2.0")),
         ("cells1", "number of cells", "1 cell (1.0 m), x5", dict(depths="1.0")),
         ("adaptive3", "adaptive placement", "adaptive, <= 3 cells, tol 2 %, x5", dict(placement="adaptive")),
         ("I_3e-3", "push rate", "I <= 3e-3, x5", dict(I="3e-3")),
         ("I_1e-2", "push rate", "I <= 1e-2, x5", dict(I="1e-2")),
         ("schemeB_1e-2", "coupling tolerance", "Scheme B, tol 1e-2, x5", dict(scheme="B", tol_d="1e-2", tol_f="1e-2")),
         ("schemeB_1e-4", "coupling tolerance", "Scheme B, tol 1e-4/1e-3, x5", dict(scheme="B"))]
    if full:
        v += [("mult3", "grain multiplier", "grains x3", dict(mult="3")),
              ("mult2.5", "grain multiplier", "grains x2.5", dict(mult="2.5")),
              ("mult2", "grain multiplier", "grains x2", dict(mult="2")),
              ("mult2_h0.125", "grain multiplier", "grains x2, segment 0.125 m", dict(mult="2", height_m="0.125")),
              ("mult3_h0.125", "grain multiplier", "grains x3, segment 0.125 m", dict(mult="3", height_m="0.125")),
              ("cells5", "number of cells", "5 cells, x5", dict(depths="0.5,1,1.5,2.5,3.5")),
              ("adaptive5", "adaptive placement", "adaptive, <= 5 cells, x5", dict(placement="adaptive", max_cells="5"))]
    return v


def head(d):
    rows = list(csv.DictReader(open(os.path.join(d, "head.csv"), newline="")))
    return [float(r["head_shear_N"]) for r in rows], [float(r["y_head_m"]) for r in rows]


def y_at(H, y, h):
    for i in range(1, len(H)):
        if H[i - 1] <= h <= H[i] + 1e-9:
            return y[i - 1] + (y[i] - y[i - 1]) * (h - H[i - 1]) / (H[i] - H[i - 1])
    return float("nan")


def pareto(points):
    """Indices of the non-dominated points of (cost, error) (both minimised)."""
    idx = []
    for i, (c, e) in enumerate(points):
        if e != e:
            continue
        dominated = any((c2 <= c and e2 <= e) and (c2 < c or e2 < e) for j, (c2, e2) in enumerate(points)
                        if j != i and e2 == e2)
        if not dominated:
            idx.append(i)
    return idx


def mean_sd(xs):
    xs = [x for x in xs if x == x]
    if not xs:
        return float("nan"), float("nan"), 0
    m = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else float("nan")
    return m, sd, len(xs)


def complete(d):
    try:
        return json.load(open(os.path.join(d, "summary.json"))).get("status") == "complete"
    except (OSError, ValueError):
        return False


def one_run(db, out, name, seed, knobs, W, L, resume, cache=False):
    """One run of a point: its row. `cache` = a folder runs it with that cell cache (else fresh,
    --no-cache); the CPU time is measured when the run is (nan for a kept run that has none)."""
    d = os.path.join(out, "runs", name, "s%d" % seed)
    cdir = os.path.join(out, "cases", name, "s%d" % seed)
    k = dict(knobs, seed=str(seed))
    k.pop("_cells_of", None)
    if resume and complete(d) and os.path.exists(d + ".wall"):
        rc, wall = 0, float(open(d + ".wall").read())
        cpu = float(open(d + ".cpu").read()) if os.path.exists(d + ".cpu") else float("nan")
    else:
        case = write_case(cdir, k)
        rc, wall, cpu = run_case_cpu(db, case, d, log=d + ".log", cache=cache)
        with open(d + ".wall", "w") as fh:
            fh.write("%.6g\n" % wall)
        with open(d + ".cpu", "w") as fh:
            fh.write("%.6g\n" % cpu)
    row = dict(name=name, seed=seed, exit=rc, wall_s=wall, cpu_s=cpu, y_W_m=float("nan"), y_L_m=float("nan"),
               fitted_porosity=float("nan"), yfit_W_m=float("nan"), yfit_L_m=float("nan"), grains=float("nan"))
    if os.path.exists(os.path.join(d, "head.csv")):
        H, y = head(d)
        row["y_W_m"], row["y_L_m"] = y_at(H, y, W), y_at(H, y, L)
    try:
        hs = json.load(open(os.path.join(d, "hybrid_summary.json")))
        row["fitted_porosity"] = hs.get("fitted_porosity", float("nan"))
        row["grains"] = hs.get("dem_packing", {}).get("grains", float("nan"))
        fd = os.path.join(d, "fitted")
        if os.path.exists(os.path.join(fd, "head.csv")):
            H, y = head(fd)
            row["yfit_W_m"], row["yfit_L_m"] = y_at(H, y, W), y_at(H, y, L)
    except (OSError, ValueError):
        pass
    return row


def main(argv):
    if len(argv) < 3 or argv[1] in ("-h", "--help"):  # usage, not a traceback
        print(__doc__.strip() if __doc__ else "usage: see the file's header", file=sys.stdout if len(argv) > 1 else sys.stderr)
        return 0 if len(argv) > 1 and argv[1] in ("-h", "--help") else 2
    out, db = argv[1], argv[2]
    full = "wall_zone" if "--wall-zone" in argv else "--full" in argv
    # the wall-zone mode's eq3 points take their twins' cells from one cache of the sweep's own
    cache = os.path.join(out, "cell_cache") if full == "wall_zone" else False
    resume = "--resume" in argv
    ref_mult = float(argv[argv.index("--reference-mult") + 1]) if "--reference-mult" in argv else 1.0
    seeds = [1, 2, 3]
    if "--seeds" in argv:
        seeds = [int(s) for s in argv[argv.index("--seeds") + 1].split(",")]
    only = None
    if "--points" in argv:
        only = set(argv[argv.index("--points") + 1].split(","))
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    Hmax = float(BASE["H_N"])
    W, L = W_FRAC * Hmax, L_FRAC * Hmax
    # the fitted-equation beam at the nominal porosity: the cheapest point (dembeam run of the seed case)
    sys.path.insert(0, os.path.join(HERE, "..", "fitted_vs_dem"))
    import make_cases  # noqa: E402
    cdir = os.path.join(out, "cases")
    make_cases.main(["", cdir, BASE["H_N"], BASE["steps"]])
    fdir = os.path.join(out, "runs", "fitted_beam")
    rc, wall_fit, cpu_fit = run_case_cpu(db, os.path.join(cdir, "fitted.toml"), fdir)
    H, y = head(fdir)
    points = [dict(name="fitted_beam", knob="fitted equations", description="beam on fitted springs, n = 0.43 (no cells)",
                   seeds=1, wall_s=wall_fit, wall_sd=float("nan"), cpu_s=cpu_fit, exits="%d" % rc, y_W_m=y_at(H, y, W), y_W_sd=float("nan"),
                   y_L_m=y_at(H, y, L), y_L_sd=float("nan"), grains=0, fitted_porosity=0.43, yfit_seeds=1,
                   yfit_W_m=y_at(H, y, W), yfit_L_m=y_at(H, y, L))]
    skip = set(argv[argv.index("--skip") + 1].split(",")) if "--skip" in argv else set()
    if only is not None:  # an eq3 point's cost needs its twin's runs
        only |= {ov["_cells_of"] for name, _, _, ov in variants(full, ref_mult) if name in only and "_cells_of" in ov}
    runs = []
    by_name = {}
    for name, knob, desc, ov in variants(full, ref_mult):
        # a named point brings its eq3 reading; the reference's only when named itself
        if only is not None and name not in only and ov.get("_cells_of") in (None, "reference", *[
                n for n, _, _, _ in variants(full, ref_mult) if n not in only]):
            continue
        if name in skip:
            continue
        k = dict(BASE)
        k.update(ov)
        rs = [one_run(db, out, name, s, k, W, L, resume, cache) for s in seeds]
        twin = by_name.get(ov.get("_cells_of"))
        if twin:
            # the twin's fresh run made these cells: a fresh run of this point costs at most both
            for r, t in zip(rs, twin):
                r["wall_s"] += t["wall_s"]
                r["cpu_s"] += t["cpu_s"]
        by_name[name] = rs
        runs += rs
        p = dict(name=name, knob=knob, description=desc, seeds=len(rs), exits=" ".join(str(r["exit"]) for r in rs))
        # the fitted equations at n_c have no initial stiffness where K(n_c) = 0 (n_c >= 0.4317 for gravel
        # 126, docs/gravel_py.md A6): their run stops, and the mean is over the seeds that have one
        p["yfit_seeds"] = sum(1 for r in rs if r["yfit_L_m"] == r["yfit_L_m"])
        for key in ("wall_s", "cpu_s", "y_W_m", "y_L_m", "grains", "fitted_porosity", "yfit_W_m", "yfit_L_m"):
            m, sd, _ = mean_sd([r[key] for r in rs])
            p[key] = m
            if key in ("wall_s", "cpu_s", "y_W_m", "y_L_m"):
                p[key.replace("_m", "_sd") if key not in ("wall_s", "cpu_s") else key[:-2] + "_sd"] = sd
        points.append(p)
        print("  %-14s %-20s %7.1f s (CPU %.1f s)  exits %s  y(W) %.3f ± %.3f mm  y(L) %.3f ± %.3f mm  (fitted at n %.3f: %.2f / %.2f,"
              " %d seeds)" % (name, knob, p["wall_s"], p["cpu_s"], p["exits"], p["y_W_m"] * 1e3, p["y_W_sd"] * 1e3, p["y_L_m"] * 1e3,
                              p["y_L_sd"] * 1e3, p["fitted_porosity"], p["yfit_W_m"] * 1e3, p["yfit_L_m"] * 1e3,
                              p["yfit_seeds"]), flush=True)
    ref = next((p for p in points if p["name"] == "reference"), None)
    for p in points if ref else []:
        for ld in ("W", "L"):
            m, sd, n = p["y_%s_m" % ld], p["y_%s_sd" % ld], p["seeds"]
            rm, rsd, rn = ref["y_%s_m" % ld], ref["y_%s_sd" % ld], ref["seeds"]
            ratio = m / rm
            p["err_%s" % ld] = ratio - 1.0  # signed: + softer than the reference
            # standard error of the ratio of two means (independent packings)
            rel = (sd / m) ** 2 / n if sd == sd else 0.0
            if p is not ref:
                rel += (rsd / rm) ** 2 / rn if rsd == rsd else 0.0
            p["err_%s_se" % ld] = abs(ratio) * math.sqrt(rel)
        p["err_max"] = max(abs(p["err_W"]), abs(p["err_L"]))
    cand = [i for i, p in enumerate(points) if p["name"] != "reference"]
    cost = "cpu_s" if full == "wall_zone" else "wall_s"  # the wall-zone mode measures every run's CPU
    front = pareto([(points[i][cost], points[i]["err_max"]) for i in cand]) if ref else []
    for j, i in enumerate(cand):
        points[i]["pareto"] = 1 if j in front else 0
    if ref:
        ref["pareto"] = 0
    cols = ["name", "knob", "description", "seeds", "exits", "grains", "wall_s", "wall_sd", "cpu_s", "cpu_sd", "y_W_m", "y_W_sd", "y_L_m",
            "y_L_sd", "err_W", "err_W_se", "err_L", "err_L_se", "err_max", "fitted_porosity", "yfit_seeds", "yfit_W_m", "yfit_L_m",
            "pareto"]
    fmt = lambda v: ("%.6g" % v) if isinstance(v, float) else v  # noqa: E731
    with open(os.path.join(out, "speed_accuracy.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for p in points:
            w.writerow({c: fmt(p.get(c, "")) for c in cols})
    rcols = ["name", "seed", "exit", "grains", "wall_s", "cpu_s", "y_W_m", "y_L_m", "fitted_porosity", "yfit_W_m", "yfit_L_m"]
    with open(os.path.join(out, "speed_accuracy_runs.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=rcols, extrasaction="ignore")
        w.writeheader()
        for r in runs:
            w.writerow({c: fmt(r.get(c, "")) for c in rcols})
    meta = dict(working_load_N=W, large_load_N=L, base=BASE, reference=variants(full, ref_mult)[0][3],
                seeds=seeds, mode=full if full == "wall_zone" else ("full" if full else "quick"))
    json.dump(meta, open(os.path.join(out, "speed_accuracy_meta.json"), "w"), indent=2)
    print("speed_accuracy.csv written (%d points, %d runs)" % (len(points), len(runs)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
