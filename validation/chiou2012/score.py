#!/usr/bin/env python3
"""Score model runs against measured field data of the Chiou et al. (2012) caisson.

    python3 score.py MEASURED_DIR RESULTS_DIR     writes RESULTS_DIR/score.csv, prints a table

MEASURED_DIR holds (header-only until field data are digitised; every row is scored, no code
change needed when rows are added):
  load_displacement.csv   load_kN,displacement_mm,where,source
      where: caisson_top (the pile head of the run, z = -stick_up), load_point (the head
      extrapolated rigidly to the load height, y + theta * arm; arm from the run's
      resolved_case.toml), or z=<depth_m> (deflection at that depth, from profiles.csv,
      interpolated in load between steps and in depth between nodes).
  py_curves.csv           depth_m,y_mm,p_kN_m,source
      compared with the backbone of each spring set at that depth (RESULTS_DIR/py/<set>/
      py_curves.csv from `dembeam py-curves`), interpolated in y; a depth must be one of the
      sampled depths (±1 mm).
RESULTS_DIR holds runs/<set>/ (dembeam run output folders) and py/<set>/.

Errors are relative, e = (model - measured) / measured, per point; per (set, file, source) the
score is RMS(e) and max|e| over the points that the model reaches (a load beyond the last
converged step is counted in `beyond`, not scored). Rows with measured value 0 are skipped
(relative error undefined) and counted. Standard library only.
"""
import csv
import math
import os
import re
import sys

LD_COLUMNS = ["load_kN", "displacement_mm", "where", "source"]
PY_COLUMNS = ["depth_m", "y_mm", "p_kN_m", "source"]


def read_rows(path, columns):
    with open(path, newline="", encoding="utf-8") as f:
        r = csv.DictReader(f)
        if r.fieldnames is None:
            raise ValueError("%s: empty file (needs the header %s)" % (path, ",".join(columns)))
        if [c.strip() for c in r.fieldnames] != columns:
            raise ValueError("%s: header %s, expected %s" % (path, r.fieldnames, columns))
        rows = []
        for i, row in enumerate(r, start=2):
            if not any((v or "").strip() for v in row.values()):
                continue
            rows.append((i, {k.strip(): (v or "").strip() for k, v in row.items()}))
        return rows


def interp(x, xs, ys):
    """Linear interpolation on increasing xs; None outside [xs[0], xs[-1]]."""
    if not xs or x < xs[0] - 1e-12 or x > xs[-1] + 1e-12:
        return None
    for i in range(1, len(xs)):
        if x <= xs[i] + 1e-12:
            x0, x1 = xs[i - 1], xs[i]
            if x1 == x0:
                return ys[i]
            t = (x - x0) / (x1 - x0)
            return ys[i - 1] + t * (ys[i] - ys[i - 1])
    return ys[-1]


def load_head(run_dir):
    rows = list(csv.DictReader(open(os.path.join(run_dir, "head.csv"), newline="")))
    H = [abs(float(r["head_shear_N"])) for r in rows]
    y = [float(r["y_head_m"]) for r in rows]
    th = [float(r["theta_head_rad"]) for r in rows]
    st = [int(float(r["step"])) for r in rows]
    return H, y, th, st


def moment_arm(run_dir):
    p = os.path.join(run_dir, "resolved_case.toml")
    if not os.path.exists(p):
        return 0.0
    m = re.search(r"^\s*moment_arm_m\s*=\s*([-+0-9.eE]+)", open(p).read(), re.M)
    return float(m.group(1)) if m else 0.0


def profile_at(run_dir, step, z):
    zs, ys = [], []
    with open(os.path.join(run_dir, "profiles.csv"), newline="") as f:
        for r in csv.DictReader(f):
            if int(float(r["step"])) == step:
                zs.append(float(r["z_m"]))
                ys.append(float(r["y_m"]))
    order = sorted(range(len(zs)), key=lambda i: zs[i])
    return interp(z, [zs[i] for i in order], [ys[i] for i in order])


def model_displacement(run_dir, load_N, where, cache):
    """Model displacement [m] at head shear load_N for `where`; None when beyond the run."""
    if run_dir not in cache:
        cache[run_dir] = load_head(run_dir)
    H, y, th, st = cache[run_dir]
    if load_N > H[-1] + 1e-9:
        return None
    if where == "caisson_top":
        return interp(load_N, H, y)
    if where == "load_point":
        arm = moment_arm(run_dir)
        return interp(load_N, H, [yy - tt * arm for yy, tt in zip(y, th)])
    m = re.fullmatch(r"z=([-+0-9.eE]+)", where)
    if m:
        z = float(m.group(1))
        # interpolate in load between the two bracketing steps
        for i in range(1, len(H)):
            if load_N <= H[i] + 1e-9:
                y0 = 0.0 if st[i - 1] == 0 else profile_at(run_dir, st[i - 1], z)
                y1 = profile_at(run_dir, st[i], z)
                if y0 is None or y1 is None:
                    return None
                t = 0.0 if H[i] == H[i - 1] else (load_N - H[i - 1]) / (H[i] - H[i - 1])
                return y0 + t * (y1 - y0)
        return None
    raise ValueError("where = %r: use caisson_top, load_point or z=<depth_m>" % where)


def load_py(py_dir):
    curves = {}
    with open(os.path.join(py_dir, "py_curves.csv"), newline="") as f:
        for r in csv.DictReader(f):
            d = float(r["depth_m"])
            curves.setdefault(d, ([], []))
            curves[d][0].append(float(r["y_m"]))
            curves[d][1].append(float(r["p_N_m"]))
    return curves


def model_p(py_dir, depth, y_m, cache):
    if py_dir not in cache:
        cache[py_dir] = load_py(py_dir)
    for d, (ys, ps) in cache[py_dir].items():
        if abs(d - depth) <= 1e-3:
            return interp(y_m, ys, ps)
    return None


def summarise(errs):
    if not errs:
        return float("nan"), float("nan")
    return math.sqrt(sum(e * e for e in errs) / len(errs)), max(abs(e) for e in errs)


def score(measured_dir, results_dir):
    """Return a list of score rows (dicts)."""
    out = []
    ld_path = os.path.join(measured_dir, "load_displacement.csv")
    py_path = os.path.join(measured_dir, "py_curves.csv")
    ld = read_rows(ld_path, LD_COLUMNS) if os.path.exists(ld_path) else []
    py = read_rows(py_path, PY_COLUMNS) if os.path.exists(py_path) else []
    runs_root = os.path.join(results_dir, "runs")
    py_root = os.path.join(results_dir, "py")
    head_cache, py_cache = {}, {}
    if ld and os.path.isdir(runs_root):
        for s in sorted(os.listdir(runs_root)):
            run = os.path.join(runs_root, s)
            if not os.path.exists(os.path.join(run, "head.csv")):
                continue
            groups = {}
            for line, r in ld:
                key = (r["where"], r["source"])
                g = groups.setdefault(key, dict(errs=[], beyond=0, zero=0))
                meas = float(r["displacement_mm"]) * 1e-3
                if meas == 0.0:
                    g["zero"] += 1
                    continue
                mod = model_displacement(run, float(r["load_kN"]) * 1e3, r["where"], head_cache)
                if mod is None:
                    g["beyond"] += 1
                    continue
                g["errs"].append((mod - meas) / meas)
            for (where, src), g in sorted(groups.items()):
                rms, mx = summarise(g["errs"])
                out.append(dict(set=s, data="load_displacement", where=where, source=src, points=len(g["errs"]),
                                beyond=g["beyond"], zero=g["zero"], rms_rel=rms, max_rel=mx))
    if py and os.path.isdir(py_root):
        for s in sorted(os.listdir(py_root)):
            pdir = os.path.join(py_root, s)
            if not os.path.exists(os.path.join(pdir, "py_curves.csv")):
                continue
            groups = {}
            for line, r in py:
                key = ("z=%g" % float(r["depth_m"]), r["source"])
                g = groups.setdefault(key, dict(errs=[], beyond=0, zero=0))
                meas = float(r["p_kN_m"]) * 1e3
                if meas == 0.0:
                    g["zero"] += 1
                    continue
                mod = model_p(pdir, float(r["depth_m"]), float(r["y_mm"]) * 1e-3, py_cache)
                if mod is None:
                    g["beyond"] += 1
                    continue
                g["errs"].append((mod - meas) / meas)
            for (where, src), g in sorted(groups.items()):
                rms, mx = summarise(g["errs"])
                out.append(dict(set=s, data="py_curves", where=where, source=src, points=len(g["errs"]),
                                beyond=g["beyond"], zero=g["zero"], rms_rel=rms, max_rel=mx))
    return out, len(ld), len(py)


def write_score(rows, path):
    cols = ["set", "data", "where", "source", "points", "beyond", "zero", "rms_rel", "max_rel"]
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow(r)


def main(argv):
    if len(argv) != 3:
        print(__doc__)
        return 2
    rows, n_ld, n_py = score(argv[1], argv[2])
    write_score(rows, os.path.join(argv[2], "score.csv"))
    if n_ld + n_py == 0:
        print("measured/: no data rows yet (header-only files); nothing scored. Add digitised rows to "
              "load_displacement.csv / py_curves.csv and rerun.")
        return 0
    print("%-14s %-18s %-14s %-20s %6s %6s %9s %9s" % ("set", "data", "where", "source", "points", "beyond",
                                                      "RMS rel", "max rel"))
    for r in rows:
        print("%-14s %-18s %-14s %-20s %6d %6d %9.3f %9.3f" % (r["set"], r["data"], r["where"], r["source"][:20],
                                                                r["points"], r["beyond"], r["rms_rel"], r["max_rel"]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
