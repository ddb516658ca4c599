// PySpring history: commit/revert semantics, the bounding-backbone unloading rule, energy of a
// load–unload–reload cycle.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "beam/py/api_sand.hpp"
#include "beam/py/factory.hpp"
#include "beam/py/py_spring.hpp"

using namespace dembeam::beam::py;
using dembeam::Status;
using dembeam::beam::SoilResponse;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

SpringCurve api_curve() {
  ApiSandPy s;
  s.friction_angle_deg = 36;
  s.unit_weight_N_m3 = 10e3;
  return make_spring_curve(api_sand_curve(s, 3.0, 0.61, 30e3, false), 1.0);
}

bool same(const PyHistory& a, const PyHistory& b) {
  return a.y == b.y && a.p == b.p && a.y_max == b.y_max && a.y_min == b.y_min &&
         a.on_bound == b.on_bound;
}

// Drive the spring along ys with a commit after every step; returns ∮ p dy (trapezoid).
double drive(PySpring& s, const std::vector<double>& ys, std::vector<SoilResponse>* resp) {
  double work = 0.0, y_prev = s.committed_history().y, p_prev = s.committed_history().p;
  for (double y : ys) {
    SoilResponse r;
    REQUIRE(s.trial(y, &r) == Status::kOk);
    s.commit();
    work += 0.5 * (r.p + p_prev) * (y - y_prev);
    y_prev = y;
    p_prev = r.p;
    if (resp) resp->push_back(r);
  }
  return work;
}

std::vector<double> ramp(double from, double to, int n) {
  std::vector<double> v;
  for (int i = 1; i <= n; ++i) v.push_back(from + (to - from) * i / n);
  return v;
}

}  // namespace

TEST_CASE("PySpring: trial never mutates committed state, revert is exact", "[py][history]") {
  PySpring s(api_curve());
  const double yr = s.reference_displacement();
  SoilResponse r1, r2, r3;
  REQUIRE(s.trial(2.0 * yr, &r1) == Status::kOk);
  s.commit();
  const PyHistory c0 = s.committed_history();
  REQUIRE(s.trial(1.0 * yr, &r2) == Status::kOk);
  CHECK(same(s.committed_history(), c0));
  REQUIRE(s.trial(-3.0 * yr, &r3) == Status::kOk);
  CHECK(same(s.committed_history(), c0));
  // the same trial again gives bit-identical results (each trial starts from committed)
  SoilResponse r2b;
  REQUIRE(s.trial(1.0 * yr, &r2b) == Status::kOk);
  CHECK(r2b.p == r2.p);
  CHECK(r2b.dp_dy == r2.dp_dy);
  s.revert();
  CHECK(same(s.trial_history(), c0));
  s.commit();  // commit after revert keeps the old state
  CHECK(same(s.committed_history(), c0));
  CHECK(s.trial(std::nan(""), &r3) == Status::kRecoverable);
  // fresh copy is virgin
  auto f = s.fresh_copy();
  SoilResponse rv;
  REQUIRE(f->trial(1.0 * yr, &rv) == Status::kOk);
  CHECK(rv.p == backbone(s.curve(), 1.0 * yr).p);
}

TEST_CASE("PySpring: virgin loading on the backbone, unloading with the initial tangent, "
          "positive dissipation", "[py][history]") {
  PySpring s(api_curve());
  const SpringCurve& c = s.curve();
  const double yr = s.reference_displacement(), k0 = s.initial_stiffness();
  CHECK(c.unloading_stiffness == k0);
  std::vector<SoilResponse> up;
  const std::vector<double> y_up = ramp(0.0, 3.0 * yr, 60);
  const double w_load = drive(s, y_up, &up);
  for (std::size_t i = 0; i < y_up.size(); ++i) {
    CHECK(up[i].p == backbone(c, y_up[i]).p);
    CHECK(up[i].dp_dy == backbone(c, y_up[i]).dp_dy);
  }
  const double p_top = up.back().p;
  // first unloading step: slope and tangent equal the initial tangent
  SoilResponse r;
  const double dy = 0.01 * yr;
  REQUIRE(s.trial(3.0 * yr - dy, &r) == Status::kOk);
  CHECK(r.dp_dy == k0);
  CHECK((p_top - r.p) / dy == Approx(k0).epsilon(64 * kEps * p_top / (k0 * dy)));
  s.revert();
  // unload to 0, reload to the same peak
  const double w_unload = drive(s, ramp(3.0 * yr, 0.0, 60), nullptr);
  std::vector<SoilResponse> re;
  const double w_reload = drive(s, ramp(0.0, 3.0 * yr, 60), &re);
  CHECK(re.back().p == Approx(p_top).epsilon(1e-14));  // back on the backbone at the old peak
  const double w_cycle = w_unload + w_reload;  // closed cycle 3yr → 0 → 3yr
  // the cycle encloses positive area: more than 10 % of the virgin loading work here
  CHECK(w_cycle > 0.1 * w_load);
  CHECK(s.committed_history().y_max == Approx(3.0 * yr).epsilon(1e-14));
  // full reversal to the negative side joins the negative backbone
  drive(s, ramp(3.0 * yr, -4.0 * yr, 140), nullptr);
  CHECK(s.committed_history().p == Approx(backbone(c, -4.0 * yr).p).epsilon(1e-14));
  CHECK(s.committed_history().y_min == Approx(-4.0 * yr).epsilon(1e-14));
  CHECK(s.committed_history().on_bound);
}

TEST_CASE("PySpring: linear spring stays linear elastic through cycles", "[py][history]") {
  LinearPy l;
  l.modulus_N_m2 = 5e6;
  PySpring s(make_spring_curve(linear_curve(l, 1.0), 1.0));
  const double w = drive(s, ramp(0, 0.01, 10), nullptr) + drive(s, ramp(0.01, -0.01, 20), nullptr) +
                   drive(s, ramp(-0.01, 0.0, 10), nullptr);
  CHECK(std::abs(w) <= 1e-12 * 5e6 * 1e-4);
  CHECK(s.committed_history().p == 0.0);
  CHECK(std::isinf(s.ultimate_resistance()));
}

TEST_CASE("PySpring: every nonlinear model dissipates energy in a cycle", "[py][history]") {
  SoilProfile p;
  MatlockClayPy m;
  m.undrained_strength_Pa = 20e3;
  m.unit_weight_N_m3 = 7e3;
  ReeseSandPy r;
  r.friction_angle_deg = 34;
  r.unit_weight_N_m3 = 10e3;
  TablePy t;
  t.y_m = {0.0, 0.002, 0.01, 0.05};
  t.p_N_m = {0.0, 1e4, 2e4, 2.2e4};
  GravelPy g;
  g.gradation = GravelPy::Gradation::kInhomogeneous;
  g.d_min_mm = 5;
  g.d_max_mm = 32;
  g.porosity_real = 0.40;
  g.unit_weight_N_m3 = 15.3e3;
  ApiSandPy a;
  a.friction_angle_deg = 38;
  a.unit_weight_N_m3 = 10e3;
  a.cyclic = true;
  p.layers = {{0, 2, 1.0, m}, {2, 4, 1.0, r}, {4, 6, 1.0, t}, {6, 8, 1.0, g}, {8, 10, 1.0, a}};
  for (double z : {1.0, 3.0, 5.0, 7.0, 9.0}) {
    auto base = make_spring(p, z, 0.61);
    PySpring& s = static_cast<PySpring&>(*base);
    const double yr = s.reference_displacement();
    INFO(s.name() << " at z = " << z);
    REQUIRE(yr > 0.0);
    drive(s, ramp(0.0, 4.0 * yr, 80), nullptr);
    const double w_cycle = drive(s, ramp(4.0 * yr, -4.0 * yr, 160), nullptr) +
                           drive(s, ramp(-4.0 * yr, 4.0 * yr, 160), nullptr);
    CHECK(w_cycle > 0.0);
    // unloading stiffness = the largest backbone tangent (initial tangent, Matlock secant)
    SoilResponse u;
    REQUIRE(s.trial(4.0 * yr * (1 - 1e-3), &u) == Status::kOk);
    CHECK(u.dp_dy == s.curve().unloading_stiffness);
    if (s.name() != "table") CHECK(u.dp_dy == Approx(s.initial_stiffness()).epsilon(1e-15));
  }
}
