// Finite beam on a linear Winkler foundation (Hetényi 1946): EI w'''' + k w = 0 on [0, L], free
// toe. The exact solution is the homogeneous solution
//   w = C1 e^{-βz} cos βz + C2 e^{-βz} sin βz + C3 e^{-βs} cos βs + C4 e^{-βs} sin βs, s = L - z,
// β = (k / 4EI)^{1/4}, with C1..C4 from the four boundary conditions (solved in long double;
// this basis is well conditioned for any βL). Free head: EI w''(0) = M, EI w'''(0) = H; fixed
// head: w'(0) = 0, EI w'''(0) = H; toe: w''(L) = w'''(L) = 0.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "beam_test_util.hpp"

namespace dembeam::beam {
namespace {

using LD = long double;

/// Value and derivatives 0..3 (w.r.t. z) of the four basis functions at z.
void basis(LD beta, LD L, LD z, LD out[4][4]) {
  // f = ca a(s) + cb b(s), a = e^{-βs}cos βs, b = e^{-βs} sin βs; d/ds maps
  // (ca, cb) -> β(-ca + cb, -ca - cb).
  for (int f = 0; f < 4; ++f) {
    const bool from_toe = f >= 2;
    const LD s = from_toe ? L - z : z;
    const LD a = std::exp(-beta * s) * std::cos(beta * s), b = std::exp(-beta * s) * std::sin(beta * s);
    LD ca = (f % 2 == 0) ? 1 : 0, cb = (f % 2 == 0) ? 0 : 1;
    LD sign = 1;
    for (int d = 0; d < 4; ++d) {
      out[f][d] = sign * (ca * a + cb * b);
      const LD na = beta * (-ca + cb), nb = beta * (-ca - cb);
      ca = na, cb = nb;
      if (from_toe) sign = -sign;  // d/dz = -d/ds
    }
  }
}

struct Exact {
  double y0, theta0;
};

/// Exact head response; `k_rot` > 0 adds a rotational head spring: EI w''(0) - k_rot w'(0) = M
/// (the pile's head moment is the applied moment plus the spring's k_rot θ).
Exact hetenyi(double ei, double k, double L, double H, double M, bool fixed_head, double k_rot = 0.0) {
  const LD beta = std::pow(static_cast<LD>(k) / (4 * static_cast<LD>(ei)), 0.25L);
  LD b0[4][4], bl[4][4];
  basis(beta, L, 0, b0);
  basis(beta, L, L, bl);
  Eigen::Matrix<LD, 4, 4> A;
  Eigen::Matrix<LD, 4, 1> rhs;
  for (int f = 0; f < 4; ++f) {
    A(0, f) = fixed_head ? b0[f][1] : ei * b0[f][2] - static_cast<LD>(k_rot) * b0[f][1];
    A(1, f) = ei * b0[f][3];
    A(2, f) = bl[f][2];
    A(3, f) = bl[f][3];
  }
  rhs << (fixed_head ? 0.0L : static_cast<LD>(M)), H, 0, 0;
  const Eigen::Matrix<LD, 4, 1> c = A.fullPivLu().solve(rhs);
  Exact e{0, 0};
  for (int f = 0; f < 4; ++f) e.y0 += static_cast<double>(c[f] * b0[f][0]), e.theta0 += static_cast<double>(c[f] * b0[f][1]);
  return e;
}

struct FeHead {
  double y, theta;
};

FeHead fe_head(double ei, double k, double L, double H, double M, bool fixed_head, int elements) {
  PileAnalysisSpec s = test::single_section_pile(L, 0.0, 1.0, ei, elements);
  s.head.kind = fixed_head ? HeadKind::kFixed : HeadKind::kFree;
  test::one_force_step(&s, H, M);
  const auto factory = [k](double, double) { return std::make_unique<test::LinearSpring>(k); };
  AnalysisOptions o;
  o.record_springs = false;
  const PileAnalysisResult r = run_pile_analysis(s, factory, o);
  REQUIRE(r.complete);
  return {r.steps.back().head_deflection_m, r.steps.back().head_rotation_rad};
}

void convergence_study(bool fixed_head, double H, double M) {
  const double ei = 2.0e8, L = 20.0;
  for (double beta_l : {1.0, 2.0, 4.0, 8.0}) {
    const double beta = beta_l / L, k = 4.0 * ei * std::pow(beta, 4);
    const Exact ex = hetenyi(ei, k, L, H, M, fixed_head);
    std::vector<int> ns;
    std::vector<double> ey, et;
    for (int n = 4; n <= 512; n *= 2) {
      const FeHead fe = fe_head(ei, k, L, H, M, fixed_head, n);
      ns.push_back(n);
      ey.push_back(std::abs(fe.y / ex.y0 - 1.0));
      et.push_back(fixed_head ? 0.0 : std::abs(fe.theta / ex.theta0 - 1.0));
      if (ey.back() < 1e-9 && et.back() < 1e-9 && n >= 32) break;
    }
    // Observed order from the finest pair whose errors stay well above the solver's noise floor
    // (residual tolerance 1e-10 relative and round-off in K u: errors below ~1e-8 are noise).
    double order = 0.0;
    for (std::size_t i = 1; i < ey.size(); ++i)
      if (ey[i] > 1e-8) order = std::log(ey[i - 1] / ey[i]) / std::log(static_cast<double>(ns[i]) / ns[i - 1]);
    std::ostringstream os;
    for (std::size_t i = 0; i < ns.size(); ++i) os << " n=" << ns[i] << ": ey=" << ey[i] << " eθ=" << et[i] << ";";
    WARN("Hetényi " << (fixed_head ? "fixed" : "free") << " head, βL = " << beta_l << " (H=" << H
                    << ", M=" << M << "):" << os.str() << " observed order (y) = " << order);
    CAPTURE(beta_l, order);
    CHECK(ey.back() <= 1e-6);
    CHECK(et.back() <= 1e-6);
    // Cubic Hermite elements: nodal deflection error O(h^4) (energy-norm O(h^2) squared); 3-point
    // Gauss spring integration errs at O(h^6), so it does not spoil the order. Accept >= 3.5.
    if (order != 0.0) CHECK(order >= 3.5);
  }
}

TEST_CASE("Hetényi finite beam, free head, shear load", "[beam][hetenyi]") {
  convergence_study(false, 1.0e5, 0.0);
}

TEST_CASE("Hetényi finite beam, free head, moment load", "[beam][hetenyi]") {
  convergence_study(false, 0.0, 2.0e5);
}

TEST_CASE("Hetényi finite beam, fixed head, shear load", "[beam][hetenyi][fixed]") {
  convergence_study(true, 1.0e5, 0.0);
}

TEST_CASE("Long Winkler pile tends to the semi-infinite closed forms", "[beam][hetenyi]") {
  // y0 = 2Hβ/k + 2Mβ²/k (free), y0 = Hβ/k (fixed); βL = 12 so e^{-βL} ~ 6e-6.
  const double ei = 2.0e8, L = 20.0, beta = 12.0 / L, k = 4 * ei * std::pow(beta, 4), H = 1e5, M = 5e4;
  const FeHead free_head = fe_head(ei, k, L, H, M, false, 400);
  const FeHead fixed = fe_head(ei, k, L, H, 0.0, true, 400);
  const double tol = 10.0 * std::exp(-beta * L);
  CHECK(free_head.y == Approx(2 * H * beta / k + 2 * M * beta * beta / k).epsilon(tol));
  CHECK(free_head.theta == Approx(-(2 * H * beta * beta / k + 4 * M * std::pow(beta, 3) / k)).epsilon(tol));
  CHECK(fixed.y == Approx(H * beta / k).epsilon(tol));
}

TEST_CASE("Rotational head spring against the closed form", "[beam][hetenyi][head_spring]") {
  const double ei = 2.0e8, L = 20.0, beta = 3.0 / L, k = 4 * ei * std::pow(beta, 4), H = 1e5, M = 3e4;
  for (double k_rot : {1e6, 2e7, 4e8}) {
    const Exact ex = hetenyi(ei, k, L, H, M, false, k_rot);
    PileAnalysisSpec s = test::single_section_pile(L, 0.0, 1.0, ei, 256);
    s.head.kind = HeadKind::kRotationalSpring;
    s.head.rotational_stiffness_Nm_rad = k_rot;
    test::one_force_step(&s, H, M);
    const PileAnalysisResult r = run_pile_analysis(s, [k](double, double) { return std::make_unique<test::LinearSpring>(k); });
    REQUIRE(r.complete);
    CAPTURE(k_rot);
    CHECK(std::abs(r.steps.back().head_deflection_m / ex.y0 - 1) <= 1e-6);
    CHECK(std::abs(r.steps.back().head_rotation_rad / ex.theta0 - 1) <= 1e-6);
    // Pile head moment = applied + spring moment k_rot θ (θ < 0 here: it reduces the moment).
    CHECK(r.steps.back().profile.M_Nm.front() == Approx(M + k_rot * r.steps.back().head_rotation_rad).epsilon(1e-9));
  }
}

TEST_CASE("Head stiffness at zero load equals the inverse closed-form flexibility", "[beam][hetenyi][head_stiffness]") {
  const double ei = 2.0e8, L = 20.0;
  for (double beta_l : {1.5, 6.0}) {
    const double beta = beta_l / L, k = 4 * ei * std::pow(beta, 4);
    const Exact eh = hetenyi(ei, k, L, 1.0, 0.0, false), em = hetenyi(ei, k, L, 0.0, 1.0, false);
    PileAnalysisSpec s = test::single_section_pile(L, 0.0, 1.0, ei, 256);
    const HeadStiffness hs = head_stiffness_at_zero_load(s, [k](double, double) { return std::make_unique<test::LinearSpring>(k); });
    REQUIRE(hs.ok);
    CAPTURE(beta_l);
    CHECK(std::abs(hs.flexibility(0, 0) / eh.y0 - 1) <= 1e-6);
    CHECK(std::abs(hs.flexibility(0, 1) / em.y0 - 1) <= 1e-6);
    CHECK(std::abs(hs.flexibility(1, 0) / eh.theta0 - 1) <= 1e-6);
    CHECK(std::abs(hs.flexibility(1, 1) / em.theta0 - 1) <= 1e-6);
    // Maxwell–Betti: y per unit moment = (-θ) per unit shear, so the (y, φ = -θ) stiffness is
    // symmetric and positive definite.
    CHECK(hs.stiffness(0, 1) == Approx(hs.stiffness(1, 0)).epsilon(1e-9));
    CHECK(hs.stiffness(0, 0) > 0);
    CHECK(hs.stiffness.determinant() > 0);
  }
}

TEST_CASE("Displacement control: head reaction equals the closed-form stiffness", "[beam][hetenyi][control]") {
  const double ei = 2.0e8, L = 20.0, beta = 4.0 / L, k = 4 * ei * std::pow(beta, 4);
  const Exact unit = hetenyi(ei, k, L, 1.0, 0.0, false);
  PileAnalysisSpec s = test::single_section_pile(L, 0.0, 1.0, ei, 256);
  s.loading.control = ControlKind::kDisplacement;
  s.loading.head_deflection_m = {0.01, 0.02, -0.01};
  const PileAnalysisResult r = run_pile_analysis(s, [k](double, double) { return std::make_unique<test::LinearSpring>(k); });
  REQUIRE(r.complete);
  for (const StepResult& st : r.steps) {
    CHECK(st.head_deflection_m == Approx(s.loading.head_deflection_m[st.step - 1]).epsilon(1e-14));
    CHECK(std::abs(st.head_shear_N / (st.head_deflection_m / unit.y0) - 1) <= 1e-6);
    CHECK(std::abs(st.head_rotation_rad / (st.head_shear_N * unit.theta0) - 1) <= 1e-6);
  }
}

TEST_CASE("Critical-length study re-meshes to each embedded length", "[beam][hetenyi][critical_length]") {
  const double ei = 2.0e8, L = 20.0, beta = 0.25, k = 4 * ei * std::pow(beta, 4), H = 1e5;
  PileAnalysisSpec s = test::single_section_pile(L, 0.0, 1.0, ei, 200);
  const std::vector<double> lengths{4.0, 8.0, 12.0, 16.0, 24.0, 32.0};
  const auto pts = critical_length_study(s, [k](double, double) { return std::make_unique<test::LinearSpring>(k); }, H, 0.0, lengths, 1);
  REQUIRE(pts.size() == lengths.size());
  for (const CriticalLengthPoint& p : pts) {
    REQUIRE(p.converged);
    const Exact ex = hetenyi(ei, k, p.embedded_length_m, H, 0.0, false);
    CAPTURE(p.embedded_length_m, p.elements);
    CHECK(p.elements == static_cast<int>(std::lround(200 * p.embedded_length_m / L)));
    CHECK(std::abs(p.head_deflection_m / ex.y0 - 1) <= 1e-6);
  }
  // Long piles approach the semi-infinite value 2Hβ/k (βL = 8: within e^{-8}-ish).
  CHECK(pts.back().head_deflection_m == Approx(2 * H * beta / k).epsilon(1e-3));
}

}  // namespace
}  // namespace dembeam::beam
