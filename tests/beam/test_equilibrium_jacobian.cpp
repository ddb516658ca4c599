// Global equilibrium of the converged solution and a central-difference check of the assembled
// Jacobian, on nonlinear (tanh) springs with every model term switched on.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "beam/hermite_element.hpp"
#include "beam_test_util.hpp"

namespace dembeam::beam {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

TEST_CASE("Integrated soil reaction balances head shear and moment", "[beam][equilibrium]") {
  const double H = GENERATE(2.0e5, -3.0e5);
  const double M = GENERATE(0.0, 4.0e5);
  const double stick_up = 2.0, z_head = -stick_up;
  PileAnalysisSpec s = test::single_section_pile(22.0, stick_up, 0.9, 5.0e8, 120);
  s.solver.residual_tolerance = 1e-13;
  s.loading.control = ControlKind::kForce;
  for (int k = 1; k <= 4; ++k) {
    s.loading.head_shear_N.push_back(H * k / 4);
    s.loading.head_moment_Nm.push_back(M * k / 4);
  }
  const auto factory = [](double z, double) {
    return std::make_unique<test::TanhSpring>(5.0e4 * (1.0 + z), 2.0e6 * (0.5 + z));
  };
  const PileAnalysisResult r = run_pile_analysis(s, factory);
  REQUIRE(r.complete);
  // Same quadrature as the assembly: Σ p w over the stations.
  double force = 0.0, moment = 0.0, force_abs = 0.0;
  for (std::size_t i = 0; i < r.springs.size(); ++i) {
    const double p = r.springs[i].p_N_m.back(), w = r.mesh.stations[i].weight_m;
    force += p * w;
    force_abs += std::abs(p * w);
    moment += p * (r.mesh.stations[i].z_m - z_head) * w;
  }
  CAPTURE(H, M, force, moment);
  // Rigid translation and rotation are in the kernel of K_b: Σ p w = H and
  // Σ p (z - z_h) w = -M_h exactly, up to the residual tolerance and round-off.
  const double scale = std::max(force_abs, std::abs(H));
  CHECK(std::abs(force - H) <= 1e-9 * scale);
  const double m_scale = std::max(std::abs(M), scale * 22.0);
  CHECK(std::abs(moment + M) <= 1e-9 * m_scale);
  // The node profile agrees: V at the head = H, M at the head = M_h.
  const NodeProfile& pr = r.steps.back().profile;
  CHECK(std::abs(pr.V_N.front() - H) <= 1e-9 * scale);
  CHECK(std::abs(pr.M_Nm.front() - M) <= 1e-9 * m_scale);
  CHECK(std::abs(pr.V_N.back()) <= 1e-9 * scale);
  CHECK(std::abs(pr.M_Nm.back()) <= 1e-9 * m_scale);
}

TEST_CASE("Assembled Jacobian matches central differences", "[beam][jacobian]") {
  PileSpec pile;
  pile.stick_up_m = 1.5;
  SectionSpec a, b;
  a.length_m = 6.0, a.diameter_m = 1.2, a.youngs_modulus_Pa = 2.1e11, a.wall_thickness_m = 0.03;
  b.length_m = 9.0, b.diameter_m = 1.0, b.bending_stiffness_Nm2 = 3.0e9;
  pile.sections = {a, b};
  pile.elements = 24;
  pile.axial_load_N = 2.0e6;
  pile.toe_shear_spring_N_m = 1.0e7;
  pile.toe_moment_spring_Nm_rad = 1.0e8;
  HeadSpec head;
  head.kind = HeadKind::kRotationalSpring;
  head.rotational_stiffness_Nm_rad = 5.0e8;
  const double pu0 = 1.0e5, k0 = 3.0e7;
  std::vector<double> p3;  // third-derivative bound per station
  const auto factory = [&](double z, double) {
    auto s = std::make_unique<test::TanhSpring>(pu0 * (1 + z), k0 * (1 + 0.2 * z));
    p3.push_back(s->third_derivative_bound());
    return s;
  };
  PileModel model(pile, head, ControlKind::kForce, {{0.0, 3.0, 1.0e4}}, factory);
  model.set_load({1.0e5, 2.0e5, 1.0, 0.0});
  const int n = model.dofs();
  // A deflected shape with y of the order of the springs' reference displacement p_u/k0.
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::VectorXd u(n), scale(n);
  const double y_ref = pu0 / k0;
  for (int i = 0; i < n; i += 2) {
    const double z = model.mesh().z_m[i / 2];
    u[i] = y_ref * (2.0 * std::cos(0.4 * z) + 0.3 * uni(gen));
    u[i + 1] = y_ref * (-0.8 * std::sin(0.4 * z) + 0.1 * uni(gen));
    scale[i] = y_ref, scale[i + 1] = y_ref;
  }
  Eigen::VectorXd r0(n), rp(n), rm(n);
  REQUIRE(model.residual(u.data(), r0.data()) == Status::kOk);
  SparseJacobian& J = model.jacobian_pattern();
  REQUIRE(model.jacobian(u.data(), J.valuePtr()) == Status::kOk);
  const Eigen::MatrixXd Jd(J);
  // Magnitude of the terms summed in each row (for the round-off part of the error bound).
  Eigen::VectorXd row_abs = Jd.cwiseAbs() * u.cwiseAbs();
  row_abs += Eigen::VectorXd::Constant(n, 3.0e5);
  // Third-derivative bound per (row, column): Σ_s |N_i| |N_j|^3 |p'''|_max w_s (springs only;
  // beam, toe and head terms are linear, exact under central differences).
  Eigen::MatrixXd b3 = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t s = 0; s < model.mesh().stations.size(); ++s) {
    const SpringStation& st = model.mesh().stations[s];
    const BeamElement& el = model.mesh().elements[st.element];
    const Vec4 N = hermite_shape(st.xi, el.length_m);
    const int d0 = 2 * el.first_node;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) b3(d0 + i, d0 + j) += std::abs(N[i]) * std::pow(std::abs(N[j]), 3) * p3[s] * st.weight_m;
  }
  double worst_ratio = 0.0;
  for (int j = 0; j < n; ++j) {
    const double h = std::cbrt(kEps) * scale[j];
    Eigen::VectorXd up = u, um = u;
    up[j] += h, um[j] -= h;
    REQUIRE(model.residual(up.data(), rp.data()) == Status::kOk);
    REQUIRE(model.residual(um.data(), rm.data()) == Status::kOk);
    for (int i = 0; i < n; ++i) {
      const double fd = (rp[i] - rm[i]) / (2 * h);
      // Central difference error: h^2/6 |R'''| + (rounding of R±) ~ 2 eps |row| / (2h); x4 margin.
      const double tol = 4.0 * (h * h / 6.0 * b3(i, j) + 2.0 * kEps * row_abs[i] / h);
      const double err = std::abs(fd - Jd(i, j));
      worst_ratio = std::max(worst_ratio, err / tol);
      if (err > tol) {
        CAPTURE(i, j, fd, Jd(i, j), tol);
        CHECK(err <= tol);
      }
    }
  }
  WARN("Jacobian central-difference check: worst error / tolerance = " << worst_ratio);
  CHECK(worst_ratio <= 1.0);
}

}  // namespace
}  // namespace dembeam::beam
