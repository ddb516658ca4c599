// Central-difference checks of every p–y law's tangent (backbones and the history rule),
// GENERATE'd over y including points close to (but not on) the kinks. h = cbrt(eps)·scale; the
// tolerance is the error estimate of the central difference: truncation h²/6 |p'''| (p''' from
// differences of the analytic tangent) plus rounding eps·max|p|/h, with a safety factor 8.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "beam/py/factory.hpp"
#include "beam/py/py_curve.hpp"
#include "beam/py/py_history.hpp"

using namespace dembeam::beam::py;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

struct Case {
  std::string name;
  SpringCurve curve;
  double scale;               // characteristic displacement [m]
  std::vector<double> kinks;  // |y| of tangent or curvature discontinuities (0 included)
};

std::vector<Case> cases() {
  std::vector<Case> out;
  const double D = 0.61;
  {
    LinearPy s;
    s.modulus_N_m2 = 2e6;
    s.modulus_gradient_N_m3 = 5e6;
    out.push_back({"linear", make_spring_curve(linear_curve(s, 3.0), 1.0), 0.01, {}});
  }
  for (bool cyc : {false, true}) {
    ApiSandPy s;
    s.friction_angle_deg = 38;
    s.unit_weight_N_m3 = 10e3;
    s.cyclic = cyc;
    auto c = api_sand_curve(s, 4.0, D, 40e3, true);
    const double yr = c.A * c.p_u_N_m / c.E0_N_m2;
    out.push_back({cyc ? "api_cyclic" : "api_static", make_spring_curve(c, 0.8), yr, {}});
  }
  for (bool cyc : {false, true}) {
    ReeseSandPy s;
    s.friction_angle_deg = 35;
    s.unit_weight_N_m3 = 9e3;
    s.cyclic = cyc;
    auto c = reese_sand_curve(s, 2.0, D, 18e3, false);
    out.push_back({cyc ? "reese_cyclic" : "reese_static", make_spring_curve(c, 1.0), c.y_m_m,
                   {0.0, c.y_k_m, c.y_m_m, c.y_u_m}});
  }
  for (bool cyc : {false, true}) {
    MatlockClayPy s;
    s.undrained_strength_Pa = 25e3;
    s.strength_gradient_Pa_m = 1e3;
    s.unit_weight_N_m3 = 7e3;
    s.cyclic = cyc;
    auto c = matlock_clay_curve(s, 2.0, D, 14e3, 2.0);
    const double y50 = c.y50_m;
    out.push_back({cyc ? "matlock_cyclic" : "matlock_static", make_spring_curve(c, 1.0), y50,
                   {0.0, c.y_lin_m, std::pow(1.44, 3) * y50, 3 * y50, 8 * y50, 15 * y50}});
  }
  {
    TablePy t;
    t.y_m = {0.0, 0.002, 0.005, 0.01, 0.03, 0.06};
    t.p_N_m = {0.0, 8e3, 15e3, 19e3, 22e3, 22.5e3};
    auto c = table_curve(t);
    std::vector<double> k(t.y_m.begin(), t.y_m.end());
    out.push_back({"table", make_spring_curve(c, 1.0), 0.005, k});
  }
  {
    GravelPy g;
    g.gradation = GravelPy::Gradation::kInhomogeneous;
    g.d_min_mm = 2;
    g.d_max_mm = 300;
    g.porosity_real = 0.31;
    g.porosity_dem = 0.386;
    g.unit_weight_N_m3 = 22.66e3;
    auto c = gravel_curve(g, 2.0, 5.0, 2.0 * 22.66e3);
    out.push_back({"gravel", make_spring_curve(c, 1.0), c.p_u_N_m / c.E0_N_m2, {}});
  }
  return out;
}

// Central-difference check of f at y; returns false (and reports) on failure. Skips points
// within 3h of a kink.
bool check_tangent(const std::function<PyPoint(double)>& f, double y, double scale,
                   const std::vector<double>& kinks, bool* skipped) {
  const double h = std::cbrt(kEps) * scale;
  *skipped = false;
  for (double k : kinks) {
    if (std::abs(std::abs(y) - k) < 3.0 * h) {
      *skipped = true;
      return true;
    }
  }
  const PyPoint a = f(y), ap = f(y + h), am = f(y - h);
  const double fd = (ap.p - am.p) / (2.0 * h);
  const double p3 = std::abs(ap.dp_dy - 2.0 * a.dp_dy + am.dp_dy) / (h * h);
  const double pmax = std::max({std::abs(a.p), std::abs(ap.p), std::abs(am.p)});
  const double tol = 8.0 * (h * h / 6.0 * p3 + kEps * pmax / h) + 8.0 * kEps * std::abs(a.dp_dy);
  INFO("y = " << y << ", analytic " << a.dp_dy << ", central difference " << fd << ", tol " << tol);
  CHECK(std::abs(fd - a.dp_dy) <= tol);
  return std::abs(fd - a.dp_dy) <= tol;
}

}  // namespace

TEST_CASE("backbone tangents against central differences", "[py][tangent]") {
  const double r = GENERATE(-30.0, -6.0, -1.7, -0.6, -0.05, 0.004, 0.02, 0.3, 0.97, 1.03, 2.2,
                            2.99, 3.01, 5.0, 7.9, 8.1, 12.0, 14.9, 15.2, 25.0, 60.0);
  int checked = 0;
  for (const Case& c : cases()) {
    INFO(c.name << ", y/scale = " << r);
    bool skipped = false;
    check_tangent([&c](double y) { return backbone(c.curve, y); }, r * c.scale, c.scale, c.kinks,
                  &skipped);
    if (!skipped) ++checked;
  }
  CHECK(checked > 0);
}

TEST_CASE("backbone tangents just off the kinks", "[py][tangent]") {
  const double off = GENERATE(-10.0, -4.0, 4.0, 10.0);  // in units of h
  const double sgn = GENERATE(-1.0, 1.0);
  for (const Case& c : cases()) {
    const double h = std::cbrt(kEps) * c.scale;
    for (double k : c.kinks) {
      if (k + off * h <= 0.0) continue;
      INFO(c.name << ", kink " << k << ", offset " << off << " h, sign " << sgn);
      bool skipped = false;
      check_tangent([&c](double y) { return backbone(c.curve, y); }, sgn * (k + off * h), c.scale,
                    c.kinks, &skipped);
      CHECK_FALSE(skipped);
    }
  }
}

TEST_CASE("history-rule tangent against central differences", "[py][tangent][history]") {
  // committed state: loaded to 2 scale, partly unloaded to 1.2 scale (elastic branch), or
  // unloaded through to the mirrored bound (-0.3 scale)
  const double r = GENERATE(-2.5, -0.8, -0.1, 0.5, 1.0, 1.5, 1.9, 2.4, 4.0);
  for (const Case& c : cases()) {
    PyHistory h0, h1, h2;
    evaluate(c.curve, 2.0 * c.scale, h0, &h1);
    evaluate(c.curve, 1.2 * c.scale, h1, &h2);
    // kinks of the history rule: where the elastic line meets U or L (found by scanning)
    std::vector<double> kinks = c.kinks;
    const double k = c.curve.unloading_stiffness;
    auto gap = [&](double y, double sgn) { return h2.p + k * (y - h2.y) - sgn * backbone(c.curve, std::abs(y)).p; };
    for (double sgn : {1.0, -1.0}) {
      const int n = 4000;
      for (int i = 0; i < n; ++i) {
        const double ya = -6.0 * c.scale + 12.0 * c.scale * i / n, yb = ya + 12.0 * c.scale / n;
        if ((gap(ya, sgn) > 0) != (gap(yb, sgn) > 0)) {
          double lo = ya, hi = yb;
          for (int it = 0; it < 100; ++it) {
            const double mid = 0.5 * (lo + hi);
            ((gap(mid, sgn) > 0) == (gap(lo, sgn) > 0) ? lo : hi) = mid;
          }
          kinks.push_back(std::abs(0.5 * (lo + hi)));
        }
      }
    }
    INFO(c.name << ", y/scale = " << r);
    bool skipped = false;
    check_tangent([&](double y) { PyHistory t; return evaluate(c.curve, y, h2, &t); },
                  r * c.scale, c.scale, kinks, &skipped);
  }
}
