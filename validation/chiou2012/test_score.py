#!/usr/bin/env python3
"""Tests of score.py on synthetic data: a synthetic run folder and py-curve folder with known
answers, measured values made from them with known relative errors.

    python3 -m unittest validation/chiou2012/test_score.py      (or: python3 test_score.py)
"""
import csv
import math
import os
import shutil
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import score  # noqa: E402


def write_csv(path, header, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


class SyntheticRun:
    """Linear pile: y_head = H / k_h (k_h = 1e8 N/m), theta = -H / k_t, y(z) = y_head (1 - z/6)."""

    def __init__(self, root, name="synthetic", arm=3.0, steps=10, H_max=10e6):
        self.dir = os.path.join(root, "runs", name)
        self.k_h, self.k_t = 1e8, 1e9
        head, prof = [], []
        for s in range(steps + 1):
            H = H_max * s / steps
            y, th = H / self.k_h, -H / self.k_t
            head.append([s, s / steps, H, H * arm, y, th, y, 0, 0])
            if s > 0:
                for i in range(13):
                    z = 0.5 * i
                    prof.append([s, z, y * (1 - z / 6.0), th, 0, 0, 0])
        write_csv(os.path.join(self.dir, "head.csv"),
                  ["step", "load_factor", "head_shear_N", "head_moment_Nm", "y_head_m", "theta_head_rad",
                   "y_ground_m", "max_abs_M_Nm", "z_max_M_m"], head)
        write_csv(os.path.join(self.dir, "profiles.csv"),
                  ["step", "z_m", "y_m", "theta_rad", "M_Nm", "V_N", "p_N_m"], prof)
        with open(os.path.join(self.dir, "resolved_case.toml"), "w") as f:
            f.write("[loading]\nmoment_arm_m = %r\n" % arm)
        self.arm = arm

    def y(self, H):
        return H / self.k_h

    def y_load_point(self, H):
        return H / self.k_h + H / self.k_t * self.arm


def synthetic_py(root, name="synthetic"):
    """p = 1e6 * z * tanh(y / 0.05) [N/m] at z = 1, 2, 4 m, sampled on 0..0.1 m."""
    rows = []
    for z in (1.0, 2.0, 4.0):
        for i in range(201):
            y = 0.1 * i / 200
            rows.append(["x", "gravel_fitted", z, 5.0, y, 1e6 * z * math.tanh(y / 0.05), 0])
    write_csv(os.path.join(root, "py", name, "py_curves.csv"),
              ["label", "model", "depth_m", "diameter_m", "y_m", "p_N_m", "dp_dy_N_m2"], rows)
    return lambda z, y: 1e6 * z * math.tanh(y / 0.05)


class ScoreTests(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp()
        self.res = os.path.join(self.tmp, "results")
        self.meas = os.path.join(self.tmp, "measured")
        os.makedirs(self.meas)
        self.run = SyntheticRun(self.res)
        self.p = synthetic_py(self.res)

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def test_header_only_scores_nothing(self):
        here = os.path.dirname(os.path.abspath(__file__))
        rows, n_ld, n_py = score.score(os.path.join(here, "measured"), self.res)
        self.assertEqual((rows, n_ld, n_py), ([], 0, 0))

    def test_exact_data_scores_zero(self):
        write_csv(os.path.join(self.meas, "load_displacement.csv"), score.LD_COLUMNS,
                  [[H / 1e3, self.run.y(H) * 1e3, "caisson_top", "synthetic"] for H in (1e6, 2.5e6, 7e6)])
        rows, _, _ = score.score(self.meas, self.res)
        self.assertEqual(len(rows), 1)
        self.assertEqual(rows[0]["points"], 3)
        self.assertLess(rows[0]["rms_rel"], 1e-12)

    def test_known_relative_errors(self):
        # measured = model / (1 + e)  ->  (model - measured) / measured = e
        es = [0.1, -0.2, 0.05]
        loads = [1.5e6, 4e6, 9e6]
        write_csv(os.path.join(self.meas, "load_displacement.csv"), score.LD_COLUMNS,
                  [[H / 1e3, self.run.y(H) / (1 + e) * 1e3, "caisson_top", "fig X"] for H, e in zip(loads, es)])
        rows, _, _ = score.score(self.meas, self.res)
        r = rows[0]
        self.assertAlmostEqual(r["rms_rel"], math.sqrt(sum(e * e for e in es) / 3), places=10)
        self.assertAlmostEqual(r["max_rel"], 0.2, places=10)

    def test_load_point_depth_beyond_and_zero(self):
        write_csv(os.path.join(self.meas, "load_displacement.csv"), score.LD_COLUMNS,
                  [[3e3, self.run.y_load_point(3e6) * 1e3 / 1.25, "load_point", "s"],
                   [5e3, self.run.y(5e6) * (1 - 3.0 / 6) * 1e3, "z=3", "s"],
                   [15e3, 100.0, "caisson_top", "s"],      # beyond the run's 10 MN
                   [0.0, 0.0, "caisson_top", "s"]])        # zero: relative error undefined
        rows, _, _ = score.score(self.meas, self.res)
        by = {r["where"]: r for r in rows}
        self.assertAlmostEqual(by["load_point"]["rms_rel"], 0.25, places=10)
        self.assertLess(abs(by["z=3"]["rms_rel"]), 1e-12)
        self.assertEqual(by["caisson_top"]["beyond"], 1)
        self.assertEqual(by["caisson_top"]["zero"], 1)
        self.assertEqual(by["caisson_top"]["points"], 0)

    def test_py_scores(self):
        pts = [(1.0, 0.01, 0.1), (2.0, 0.05, -0.1), (4.0, 0.0333, 0.0)]
        write_csv(os.path.join(self.meas, "py_curves.csv"), score.PY_COLUMNS,
                  [[z, y * 1e3, self.p(z, y) / (1 + e) / 1e3, "fig 16"] for z, y, e in pts])
        rows, _, n_py = score.score(self.meas, self.res)
        self.assertEqual(n_py, 3)
        by = {r["where"]: r for r in rows}
        # the backbone is sampled every 0.5 mm: linear interpolation error of tanh is < 1e-3
        self.assertAlmostEqual(by["z=1"]["max_rel"], 0.1, delta=2e-3)
        self.assertAlmostEqual(by["z=2"]["max_rel"], 0.1, delta=2e-3)
        self.assertLess(by["z=4"]["max_rel"], 2e-3)

    def test_bad_header_is_an_error(self):
        write_csv(os.path.join(self.meas, "load_displacement.csv"), ["load", "disp"], [[1, 2]])
        with self.assertRaises(ValueError):
            score.score(self.meas, self.res)


if __name__ == "__main__":
    unittest.main()
