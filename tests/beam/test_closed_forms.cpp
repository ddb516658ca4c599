// Closed forms and an independent ODE reference:
//  - Matlock–Reese long pile, E_s = n_h z: A_y, B_y against a shooting solution of
//    A'''' + x A = 0 (x = z/T, T = (EI/n_h)^{1/5}) by RK4 in long double, written here.
//  - Cantilever without soil: tip PL^3/3EI (+ toe spring terms), slope PL^2/2EI.
//  - P-Δ: cantilever beam-column with compressive P, δ = H (tan αL - αL) / (α^3 EI), α = √(P/EI).
#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <numbers>

#include "beam_test_util.hpp"

namespace dembeam::beam {
namespace {

using LD = long double;
using State = std::array<LD, 4>;  // A, A', A'', A'''

State rhs(LD x, const State& s) { return {s[1], s[2], s[3], -x * s[0]}; }

/// Integrate A'''' = -x A from x = x_toe (where A'' = A''' = 0, (A, A') = start) up to x = 0.
State integrate_to_head(LD x_toe, State s, int steps) {
  const LD h = -x_toe / steps;
  LD x = x_toe;
  for (int i = 0; i < steps; ++i) {
    State k1 = rhs(x, s), t;
    for (int j = 0; j < 4; ++j) t[j] = s[j] + h / 2 * k1[j];
    State k2 = rhs(x + h / 2, t);
    for (int j = 0; j < 4; ++j) t[j] = s[j] + h / 2 * k2[j];
    State k3 = rhs(x + h / 2, t);
    for (int j = 0; j < 4; ++j) t[j] = s[j] + h * k3[j];
    State k4 = rhs(x + h, t);
    for (int j = 0; j < 4; ++j) s[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    x += h;
  }
  return s;
}

/// (A_y, A_θ) for unit shear or (B_y, B_θ) for unit moment at the head, free toe at x_toe.
std::pair<double, double> matlock_reese(LD x_toe, bool moment, int steps) {
  const State u1 = integrate_to_head(x_toe, {1, 0, 0, 0}, steps);
  const State u2 = integrate_to_head(x_toe, {0, 1, 0, 0}, steps);
  // c1 u1 + c2 u2 with (A'', A''') at the head = (0, 1) for shear, (1, 0) for moment.
  const LD r2 = moment ? 1 : 0, r3 = moment ? 0 : 1;
  const LD det = u1[2] * u2[3] - u2[2] * u1[3];
  const LD c1 = (r2 * u2[3] - u2[2] * r3) / det, c2 = (u1[2] * r3 - r2 * u1[3]) / det;
  return {static_cast<double>(c1 * u1[0] + c2 * u2[0]), static_cast<double>(c1 * u1[1] + c2 * u2[1])};
}

TEST_CASE("Matlock–Reese coefficients A_y, B_y for E_s = n_h z", "[beam][matlock_reese]") {
  const double ei = 3.0e8, nh = 2.0e7;
  const double T = std::pow(ei / nh, 0.2);
  const double z_max = 10.0;  // L/T = 10: a long pile (A_y changes < 1e-6 beyond 5)
  // Reference: RK4 error ~ h^4; compare two step sizes to make sure it is converged.
  const auto ref_h = matlock_reese(z_max, false, 200000), ref_m = matlock_reese(z_max, true, 200000);
  const auto ref_h2 = matlock_reese(z_max, false, 100000);
  REQUIRE(std::abs(ref_h.first / ref_h2.first - 1.0) < 1e-12);
  // Published (rounded) values are a sanity check only: A_y ≈ 2.435, B_y ≈ 1.623.
  CHECK(ref_h.first == Approx(2.435).epsilon(3e-3));
  CHECK(ref_m.first == Approx(1.623).epsilon(3e-3));

  PileAnalysisSpec s = test::single_section_pile(z_max * T, 0.0, 1.0, ei, 200);
  const auto factory = [nh](double z, double) { return std::make_unique<test::LinearSpring>(nh * z); };
  AnalysisOptions o;
  o.record_springs = false;
  const double H = 1.0e5, M = 1.0e5;
  test::one_force_step(&s, H, 0.0);
  const PileAnalysisResult rh = run_pile_analysis(s, factory, o);
  test::one_force_step(&s, 0.0, M);
  const PileAnalysisResult rm = run_pile_analysis(s, factory, o);
  REQUIRE(rh.complete);
  REQUIRE(rm.complete);
  const double ay = rh.steps.back().head_deflection_m * ei / (H * T * T * T);
  const double by = rm.steps.back().head_deflection_m * ei / (M * T * T);
  const double as = rh.steps.back().head_rotation_rad * ei / (H * T * T);
  const double bs = rm.steps.back().head_rotation_rad * ei / (M * T);
  WARN("Matlock–Reese: A_y = " << ay << " (ref " << ref_h.first << "), B_y = " << by << " (ref "
                               << ref_m.first << "), A_s = " << as << " (ref " << ref_h.second
                               << "), B_s = " << bs << " (ref " << ref_m.second << ")");
  CHECK(std::abs(ay / ref_h.first - 1.0) <= 1e-4);
  CHECK(std::abs(by / ref_m.first - 1.0) <= 1e-4);
  CHECK(std::abs(as / ref_h.second - 1.0) <= 1e-4);
  CHECK(std::abs(bs / ref_m.second - 1.0) <= 1e-4);
}

TEST_CASE("Cantilever without soil: tip deflection PL^3/3EI plus toe springs", "[beam][cantilever]") {
  const double L = 12.0, ei = 4.0e8, P = 2.0e4;
  const double kt = GENERATE(std::numeric_limits<double>::infinity(), 5.0e6);
  const double kr = GENERATE(std::numeric_limits<double>::infinity(), 8.0e8);
  PileAnalysisSpec s = test::single_section_pile(L, 0.0, 1.0, ei, 7);
  s.pile.toe_shear_spring_N_m = kt;
  s.pile.toe_moment_spring_Nm_rad = kr;
  test::one_force_step(&s, P, 0.0);
  const auto no_soil = [](double, double) { return std::unique_ptr<SoilReaction>(); };
  const PileAnalysisResult r = run_pile_analysis(s, no_soil);
  REQUIRE(r.complete);
  // Hermite elements are nodally exact for a prismatic beam with end loads.
  const double y = P * L * L * L / (3 * ei) + (std::isinf(kt) ? 0.0 : P / kt) + (std::isinf(kr) ? 0.0 : P * L * L / kr);
  const double slope = -(P * L * L / (2 * ei) + (std::isinf(kr) ? 0.0 : P * L / kr));
  CAPTURE(kt, kr);
  CHECK(r.steps.back().head_deflection_m == Approx(y).epsilon(1e-10));
  CHECK(r.steps.back().head_rotation_rad == Approx(slope).epsilon(1e-10));
  // Moment at the fixed end: w = P/(6EI)(2L^3 - 3L^2 z + z^3) gives M = EI w'' = +P L.
  CHECK(r.steps.back().profile.M_Nm.back() == Approx(P * L).epsilon(1e-10));
}

TEST_CASE("P-Δ: beam-column cantilever against the closed form", "[beam][pdelta]") {
  const double L = 10.0, ei = 1.0e8, H = 1.0e4;
  const double p_cr = std::numbers::pi * std::numbers::pi * ei / (4 * L * L);
  const double frac = GENERATE(0.3, 0.7);
  const double P = frac * p_cr, alpha = std::sqrt(P / ei);
  const double exact = H * (std::tan(alpha * L) - alpha * L) / (alpha * alpha * alpha * ei);
  std::vector<double> err;
  std::vector<int> ns;
  for (int n = 4; n <= 128; n *= 2) {
    PileAnalysisSpec s = test::single_section_pile(L, 0.0, 1.0, ei, n);
    s.pile.axial_load_N = P;
    s.pile.toe_shear_spring_N_m = s.pile.toe_moment_spring_Nm_rad = std::numeric_limits<double>::infinity();
    test::one_force_step(&s, H, 0.0);
    const PileAnalysisResult r = run_pile_analysis(s, [](double, double) { return std::unique_ptr<SoilReaction>(); });
    REQUIRE(r.complete);
    err.push_back(std::abs(r.steps.back().head_deflection_m / exact - 1.0));
    ns.push_back(n);
  }
  double order = 0.0;
  for (std::size_t i = 1; i < err.size(); ++i)
    if (err[i] > 1e-9) order = std::log2(err[i - 1] / err[i]);
  WARN("P-Δ cantilever P/P_cr = " << frac << ": exact δ = " << exact << " m (first order "
                                  << H * L * L * L / (3 * ei) << " m); rel. errors n=4..128: "
                                  << err[0] << " " << err[1] << " " << err[2] << " " << err[3] << " "
                                  << err[4] << " " << err[5] << "; observed order " << order);
  CHECK(err.back() <= 1e-6);
  // Consistent geometric stiffness with cubic Hermite: O(h^4) at the nodes (the same argument
  // as for the Winkler term).
  CHECK(order >= 3.5);
}

}  // namespace
}  // namespace dembeam::beam
