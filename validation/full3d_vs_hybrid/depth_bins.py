#!/usr/bin/env python3
"""Where the hybrid's head shear differs from the full 3-D model's: the reaction per depth bin.

    depth_bins.py OUT RUN [RUN ...] [-o CSV] [--ranges Z0,Z1,...] [--ranges-csv CSV]

OUT is a run.sh output folder (full_sN and RUN_sN for the seeds it holds; RUN e.g.
hybrid3_block). Per seed, load step and depth bin (the full model's pile segments, z_k to
z_k + h) it writes:

- F_full: the segment's grain reaction p h (p_curves.csv) [N/m · m = N], at its offset y_full;
- F_hyb: the hybrid's reaction over the same bin, the integral of its stations' p (py_visited.csv,
  trapezoid in z), at its own deflection y_hyb (the bin centre's, interpolated);
- F_hyb_at_y_full: the hybrid's springs there evaluated at the full model's offset (its cell curves,
  cell_curves.csv, interpolated in depth as Scheme A does: p/(σv D) linear in z between the cells'
  depths, the nearest cell's above the first and below the last, σv ∝ z); so
  F_hyb − F_full = (F_hyb − F_hyb_at_y_full) [the deflected shape] + (F_hyb_at_y_full − F_full)
  [the curves at the same offset].

--ranges sums the bins into depth ranges (a bin by its centre), per seed and step: printed, and
with --ranges-csv written (run, seed, step, z_top_m, z_bottom_m, F_full_N, F_hyb_N,
F_hyb_at_y_full_N).

The sums over the bins are the head shear of each model (free head; a check: the columns
sum_F_full and head_shear_full, sum_F_hyb and head_shear_hyb). Prints per run the bins' mean over
the seeds at every step. Standard library only.
"""
import csv
import math
import os
import sys


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def interp(xs, ys, x):
    """Linear in sorted xs; constant beyond the ends."""
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    for i in range(1, len(xs)):
        if x <= xs[i]:
            t = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
            return ys[i - 1] + t * (ys[i] - ys[i - 1])
    return ys[-1]


def curve_at(curve, y):
    """A cell curve (sorted (y, p), y >= 0, odd in y) at y; the end slope beyond the last point.
    Linear between the points where Scheme A's is PCHIP: with the interpolation in depth below it
    gives the hybrid's own visited p (py_visited.csv) within 0.21 kN/m, 1 % of the largest p
    (the medium body's hybrid3 and hybrid3_block, seed 1)."""
    s = -1.0 if y < 0 else 1.0
    y = abs(y)
    ys = [a for a, _ in curve]
    ps = [b for _, b in curve]
    if y >= ys[-1]:
        slope = (ps[-1] - ps[-2]) / (ys[-1] - ys[-2])
        return s * (ps[-1] + slope * (y - ys[-1]))
    return s * interp(ys, ps, y)


def hybrid_curve(cells, z, y):
    """p(y; z) of Scheme A's interpolation: p/z (σv ∝ z) linear in z between the cells."""
    zs = [c[0] for c in cells]
    if z <= zs[0]:
        return z / zs[0] * curve_at(cells[0][1], y)
    if z >= zs[-1]:
        return z / zs[-1] * curve_at(cells[-1][1], y)
    for i in range(1, len(zs)):
        if z <= zs[i]:
            t = (z - zs[i - 1]) / (zs[i] - zs[i - 1])
            return z * ((1 - t) * curve_at(cells[i - 1][1], y) / zs[i - 1] + t * curve_at(cells[i][1], y) / zs[i])
    return 0.0


def integrate(zs, ps, a, b):
    """The integral of the piecewise-linear p(z) through (zs, ps) over [a, b] (constant beyond the
    ends)."""
    pts = [a] + [z for z in zs if a < z < b] + [b]
    return sum(0.5 * (interp(zs, ps, z0) + interp(zs, ps, z1)) * (z1 - z0) for z0, z1 in zip(pts, pts[1:]))


def bins_of(out, run, seed):
    full = os.path.join(out, "full_s%d" % seed)
    hyb = os.path.join(out, "%s_s%d" % (run, seed))
    pc = read_csv(os.path.join(full, "p_curves.csv"))
    pv = read_csv(os.path.join(hyb, "py_visited.csv"))
    cc = read_csv(os.path.join(hyb, "cell_curves.csv"))
    hf = {int(float(r["step"])): float(r["head_shear_N"]) for r in read_csv(os.path.join(full, "head.csv"))}
    hh = {int(float(r["step"])): float(r["head_shear_N"]) for r in read_csv(os.path.join(hyb, "head.csv"))}
    cells = {}
    for r in cc:
        if float(r["step"]) == 0:
            cells.setdefault((float(r["z_m"]), r["cell"]), []).append((float(r["y_m"]), float(r["p_N_m"])))
    cells = sorted((z, sorted(c)) for (z, _), c in cells.items())
    rows = []
    for step in sorted({int(float(r["step"])) for r in pc}):
        if step == 0:
            continue
        st = sorted((float(r["z_m"]), float(r["y_m"]), float(r["p_N_m"])) for r in pv if int(float(r["step"])) == step)
        if not st:
            continue
        zs, ys, ps = [s[0] for s in st], [s[1] for s in st], [s[2] for s in st]
        segs = sorted((float(r["z_m"]), float(r["height_m"]), float(r["y_m"]), float(r["p_N_m"]))
                      for r in pc if int(float(r["step"])) == step)
        sum_full = sum(h * p for _, h, _, p in segs)
        sum_hyb = integrate(zs, ps, 0.0, max(zs[-1], segs[-1][0] + segs[-1][1] / 2))
        for zc, h, yf, pf in segs:
            a, b = zc - h / 2, zc + h / 2
            f_hyb = integrate(zs, ps, a, min(b, zs[-1]) if a < zs[-1] else a)
            # the hybrid's springs at the full model's offset: two-point Gauss over the bin
            g = [zc - h / (2 * math.sqrt(3)), zc + h / (2 * math.sqrt(3))]
            f_at = 0.5 * h * sum(hybrid_curve(cells, z, yf) for z in g)
            rows.append(dict(seed=seed, run=run, step=step, z_m=zc, height_m=h, y_full_m=yf,
                             y_hyb_m=interp(zs, ys, zc), F_full_N=pf * h, F_hyb_N=f_hyb, F_hyb_at_y_full_N=f_at,
                             sum_F_full_N=sum_full, head_shear_full_N=hf.get(step, float("nan")),
                             sum_F_hyb_N=sum_hyb, head_shear_hyb_N=hh.get(step, float("nan"))))
    return rows


def main(argv):
    if len(argv) >= 2 and argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0
    if len(argv) < 3:
        print(__doc__)
        return 2
    out, runs, csv_out, ranges, ranges_csv = argv[1], [], None, None, None
    i = 2
    while i < len(argv):
        if argv[i] in ("-o", "--ranges", "--ranges-csv"):
            if argv[i] == "-o":
                csv_out = argv[i + 1]
            elif argv[i] == "--ranges":
                ranges = [float(z) for z in argv[i + 1].split(",")]
            else:
                ranges_csv = argv[i + 1]
            i += 2
            continue
        runs.append(argv[i])
        i += 1
    seeds = sorted(int(d.split("_s")[1]) for d in os.listdir(out) if d.startswith("full_s") and
                   os.path.exists(os.path.join(out, d, "p_curves.csv")))
    rows = []
    for run in runs:
        for sd in seeds:
            if os.path.exists(os.path.join(out, "%s_s%d" % (run, sd), "py_visited.csv")):
                rows += bins_of(out, run, sd)
    if not rows:
        print("depth_bins.py: no full_sN with %s_sN in %s" % (" / ".join(runs), out), file=sys.stderr)
        return 1
    if csv_out:
        with open(csv_out, "w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    if ranges:
        agg = []
        for run in runs:
            rr = [r for r in rows if r["run"] == run]
            for sd in sorted({r["seed"] for r in rr}):
                for step in sorted({r["step"] for r in rr if r["seed"] == sd}):
                    sr = [r for r in rr if r["seed"] == sd and r["step"] == step]
                    for a, b in zip(ranges, ranges[1:]):
                        br = [r for r in sr if a <= r["z_m"] < b]
                        agg.append(dict(run=run, seed=sd, step=step, z_top_m=a, z_bottom_m=b,
                                        **{k: round(sum(r[k] for r in br), 1)
                                           for k in ("F_full_N", "F_hyb_N", "F_hyb_at_y_full_N")}))
        for run in runs:
            print("\n%s: per depth range F_hyb - F_full (of it the curves at the full model's offset) [kN], "
                  "mean over the seeds" % run)
            ar = [a for a in agg if a["run"] == run]
            n = len({a["seed"] for a in ar})
            for step in sorted({a["step"] for a in ar}):
                cells = []
                for a, b in zip(ranges, ranges[1:]):
                    g = [x for x in ar if x["step"] == step and x["z_top_m"] == a]
                    d = sum(x["F_hyb_N"] - x["F_full_N"] for x in g) / n
                    c = sum(x["F_hyb_at_y_full_N"] - x["F_full_N"] for x in g) / n
                    f = sum(x["F_full_N"] for x in g) / n
                    cells.append("%g-%g m %+.2f (%+.2f) of %.2f" % (a, b, d * 1e-3, c * 1e-3, f * 1e-3))
                print(" step %d: %s" % (step, " | ".join(cells)))
        if ranges_csv:
            with open(ranges_csv, "w", newline="", encoding="utf-8") as fh:
                w = csv.DictWriter(fh, fieldnames=list(agg[0]))
                w.writeheader()
                w.writerows(agg)
        return 0
    for run in runs:
        rr = [r for r in rows if r["run"] == run]
        sds = sorted({r["seed"] for r in rr})
        print("\n%s, seeds %s: per bin F_hyb - F_full [N] = shape + curve (mean over the seeds)" %
              (run, ",".join(map(str, sds))))
        for step in sorted({r["step"] for r in rr}):
            sr = [r for r in rr if r["step"] == step]
            n = len(sds)
            hf = sum({r["seed"]: r["head_shear_full_N"] for r in sr}.values()) / n
            hh = sum({r["seed"]: r["head_shear_hyb_N"] for r in sr}.values()) / n
            sf = sum({r["seed"]: r["sum_F_full_N"] for r in sr}.values()) / n
            sh = sum({r["seed"]: r["sum_F_hyb_N"] for r in sr}.values()) / n
            print(" step %d: H full %.0f (sum of bins %.0f), hybrid %.0f (%.0f): %+.1f %%" %
                  (step, hf, sf, hh, sh, (hh / hf - 1) * 100))
            for z in sorted({r["z_m"] for r in sr}):
                b = [r for r in sr if r["z_m"] == z]
                m = lambda k: sum(r[k] for r in b) / len(b)  # noqa: E731
                d, shape, crv = m("F_hyb_N") - m("F_full_N"), m("F_hyb_N") - m("F_hyb_at_y_full_N"), \
                    m("F_hyb_at_y_full_N") - m("F_full_N")
                print("   z %.3f: y full %.1f hyb %.1f mm; F full %7.0f hyb %7.0f (at y full %7.0f): "
                      "diff %+6.0f = shape %+6.0f + curve %+6.0f" %
                      (z, m("y_full_m") * 1e3, m("y_hyb_m") * 1e3, m("F_full_N"), m("F_hyb_N"),
                       m("F_hyb_at_y_full_N"), d, shape, crv))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
