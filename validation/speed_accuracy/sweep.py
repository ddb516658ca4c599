#!/usr/bin/env python3
"""Speed–accuracy sweep of the seed's pile (cases/seed_pile_126): one hybrid run per fidelity
knob setting (hybrid_knob_run), the fitted-equation beam as the cheapest point, errors of the
head deflection at a working and at a large load relative to the finest run of the sweep.

    python3 sweep.py OUT HYBRID_KNOB_RUN DEMBEAM [--quick|--full]

Writes OUT/runs/<name>/ (each run), OUT/speed_accuracy.csv (one row per run: knobs, wall time,
head deflections, errors, Pareto flag) and prints the table. plot.py draws the chart from the CSV.
Standard library only.
"""
import csv
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))

# the quick hybrid (seed_hybrid_run's defaults): every variant changes one knob from this
BASE = dict(H_N="8000", steps="8", depths="0.75,1.5,2.5", mult="5", half="0", height_m="auto", I="1e-3",
            scheme="A", placement="explicit", tol_d="1e-4", tol_f="1e-3", max_cells="3")
W_FRAC, L_FRAC = 0.5, 1.0   # working load = half the largest load; large load = the largest


def variants(full):
    """(name, knob, description, overrides). The first is the reference (finest affordable)."""
    ref_mult = "1.5" if full else "3"
    v = [("reference", "reference", "grains x%s, 3 cells, segment 0.1 m, I 1e-3, Scheme A" % ref_mult, dict(mult=ref_mult)),
         ("base_m5", "grain multiplier", "grains x5, segment 0.122 m (the quick hybrid)", {}),
         ("mult4", "grain multiplier", "grains x4", dict(mult="4")),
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
         ("schemeB_1e-4", "coupling tolerance", "Scheme B, tol 1e-4/1e-3, x5", dict(scheme="B")),
         # not a fidelity knob: another packing of the same cell, the noise floor of the comparison
         ("seed2", "packing seed (noise)", "x5, packing seed 2", dict(seed="2")),
         ("seed3", "packing seed (noise)", "x5, packing seed 3", dict(seed="3"))]
    if full:
        v += [("mult3", "grain multiplier", "grains x3", dict(mult="3")),
              ("mult2.5", "grain multiplier", "grains x2.5", dict(mult="2.5")),
              ("mult2", "grain multiplier", "grains x2", dict(mult="2")),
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


def main(argv):
    out, hk, db = argv[1], argv[2], argv[3]
    full = "--full" in argv
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    Hmax = float(BASE["H_N"])
    W, L = W_FRAC * Hmax, L_FRAC * Hmax
    rows = []
    # the fitted-equation beam: the cheapest point (dembeam run of the seed case on the same path)
    sys.path.insert(0, os.path.join(HERE, "..", "fitted_vs_dem"))
    import make_cases  # noqa: E402
    cdir = os.path.join(out, "cases")
    make_cases.main(["", cdir, BASE["H_N"], BASE["steps"]])
    fdir = os.path.join(out, "runs", "fitted_beam")
    t0 = time.time()
    subprocess.run(["nice", "-n", "10", db, "run", os.path.join(cdir, "fitted.toml"), "-o", fdir, "-q", "--no-plots",
                    "--force"], check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall_fit = time.time() - t0
    s = json.load(open(os.path.join(fdir, "summary.json")))
    H, y = head(fdir)
    rows.append(dict(name="fitted_beam", knob="fitted equations", description="beam on fitted springs (no cells)",
                     wall_s=s.get("wall_time_s", wall_fit), exit=0, y_W_m=y_at(H, y, W), y_L_m=y_at(H, y, L)))
    for name, knob, desc, ov in variants(full):
        k = dict(BASE)
        k.update(ov)
        d = os.path.join(out, "runs", name)
        args = ["nice", "-n", "10", hk, d] + ["%s=%s" % (a, b) for a, b in k.items()]
        t0 = time.time()
        r = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        wall = time.time() - t0
        with open(d + ".log", "w") as f:
            f.write(" ".join(args) + "\n" + r.stdout)
        row = dict(name=name, knob=knob, description=desc, wall_s=wall, exit=r.returncode,
                   y_W_m=float("nan"), y_L_m=float("nan"))
        if os.path.exists(os.path.join(d, "head.csv")):
            H, y = head(d)
            row["y_W_m"], row["y_L_m"] = y_at(H, y, W), y_at(H, y, L)
        rows.append(row)
        print("  %-14s %-20s %7.1f s  exit %d  y(W) %.3f mm  y(L) %.3f mm" % (name, knob, wall, r.returncode,
                                                                             row["y_W_m"] * 1e3, row["y_L_m"] * 1e3),
              flush=True)
    ref = next(r for r in rows if r["name"] == "reference")
    for r in rows:
        r["err_W"] = abs(r["y_W_m"] / ref["y_W_m"] - 1.0)
        r["err_L"] = abs(r["y_L_m"] / ref["y_L_m"] - 1.0)
        r["err_max"] = max(r["err_W"], r["err_L"])
    cand = [i for i, r in enumerate(rows) if r["name"] != "reference" and not r["knob"].startswith("packing seed")]
    front = pareto([(rows[i]["wall_s"], rows[i]["err_max"]) for i in cand])
    for j, i in enumerate(cand):
        rows[i]["pareto"] = 1 if j in front else 0
    for r in rows:
        r.setdefault("pareto", 0)
    cols = ["name", "knob", "description", "wall_s", "exit", "y_W_m", "y_L_m", "err_W", "err_L", "err_max", "pareto"]
    with open(os.path.join(out, "speed_accuracy.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({c: ("%.6g" % r[c] if isinstance(r[c], float) else r[c]) for c in cols})
    meta = dict(working_load_N=W, large_load_N=L, base=BASE, reference=next(v for v in variants(full))[3],
                mode="full" if full else "quick")
    json.dump(meta, open(os.path.join(out, "speed_accuracy_meta.json"), "w"), indent=2)
    print("speed_accuracy.csv written (%d runs)" % len(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
