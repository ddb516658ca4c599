// Piecewise sections, mesh breakpoints, section stiffness formulas and distributed loads, each
// against a closed form of elementary beam theory (Hermite elements are nodally exact for
// polynomial loads up to cubic on a prismatic element without soil).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>

#include "beam_test_util.hpp"

namespace dembeam::beam {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::unique_ptr<SoilReaction> no_soil(double, double) { return nullptr; }

TEST_CASE("Section bending stiffness from E and the circular section", "[beam][section]") {
  SectionSpec solid;
  solid.diameter_m = 1.2, solid.youngs_modulus_Pa = 3.0e10;
  CHECK(solid.bending_stiffness() == Approx(3.0e10 * std::numbers::pi * std::pow(1.2, 4) / 64).epsilon(1e-15));
  SectionSpec pipe = solid;
  pipe.wall_thickness_m = 0.05;
  CHECK(pipe.bending_stiffness() == Approx(3.0e10 * std::numbers::pi * (std::pow(1.2, 4) - std::pow(1.1, 4)) / 64).epsilon(1e-13));
  SectionSpec given = pipe;
  given.bending_stiffness_Nm2 = 7.0e9;
  CHECK(given.bending_stiffness() == 7.0e9);
}

TEST_CASE("Mesh has nodes at the ground and at every section break", "[beam][mesh]") {
  PileSpec p;
  p.stick_up_m = 1.7;
  SectionSpec a, b;
  a.length_m = 6.0, a.diameter_m = 5.0, a.bending_stiffness_Nm2 = 1e11;  // ground inside a
  b.length_m = 9.0, b.diameter_m = 4.0, b.bending_stiffness_Nm2 = 5e10;
  p.sections = {a, b};
  p.elements = 37;
  p.gauss_points = 3;
  const PileMesh m = build_pile_mesh(p);
  CHECK(static_cast<int>(m.elements.size()) == 37);
  CHECK(m.z_m.front() == -1.7);
  CHECK(m.z_m.back() == Approx(13.3).epsilon(1e-15));
  CHECK(m.z_m[m.ground_node] == 0.0);
  bool break_node = false;
  for (double z : m.z_m) break_node |= std::abs(z - 4.3) < 1e-12;
  CHECK(break_node);
  for (const BeamElement& e : m.elements) {
    const double za = m.z_m[e.first_node], zb = m.z_m[e.first_node + 1];
    CHECK(e.embedded == (za >= 0.0));
    CHECK((zb <= 0.0 || za >= 0.0));                 // no element straddles the ground
    CHECK((zb <= 4.3 + 1e-12 || za >= 4.3 - 1e-12));  // nor the section break
    CHECK(e.diameter_m == (zb <= 4.3 + 1e-12 ? 5.0 : 4.0));
  }
  // Stations: only on embedded elements, inside them, weights summing to the embedded length.
  double w = 0.0;
  for (const SpringStation& st : m.stations) {
    CHECK(m.elements[st.element].embedded);
    CHECK(st.z_m > 0.0);
    w += st.weight_m;
  }
  CHECK(w == Approx(13.3).epsilon(1e-13));
}

TEST_CASE("Stepped cantilever (caisson 5 m over 4 m) tip deflection", "[beam][section][cantilever]") {
  // Unit-load method: δ = P ∫ z^2 / EI(z) dz = P (a^3/3EI1 + (L^3 - a^3)/3EI2), z from the tip.
  const double a = 4.0, L = 10.0, ei1 = 2e10, ei2 = 8e10, P = 1e6;
  PileAnalysisSpec s;
  SectionSpec s1, s2;
  s1.length_m = a, s1.diameter_m = 4.0, s1.bending_stiffness_Nm2 = ei1;
  s2.length_m = L - a, s2.diameter_m = 5.0, s2.bending_stiffness_Nm2 = ei2;
  s.pile.sections = {s1, s2};
  s.pile.elements = 9;
  s.pile.toe_shear_spring_N_m = s.pile.toe_moment_spring_Nm_rad = kInf;
  test::one_force_step(&s, P, 0.0);
  const PileAnalysisResult r = run_pile_analysis(s, no_soil);
  REQUIRE(r.complete);
  const double exact = P * (a * a * a / (3 * ei1) + (L * L * L - a * a * a) / (3 * ei2));
  CHECK(r.steps.back().head_deflection_m == Approx(exact).epsilon(1e-10));
}

TEST_CASE("Distributed load on a span, scaled by the load factor", "[beam][distributed]") {
  const double L = 8.0, ei = 1e8, q = 2e4;
  PileAnalysisSpec s = test::single_section_pile(L, 0.0, 1.0, ei, 8);
  s.pile.toe_shear_spring_N_m = s.pile.toe_moment_spring_Nm_rad = kInf;
  SECTION("whole length, fixed far end: tip qL^4/8EI") {
    s.loading.distributed = {{0.0, L, q}};
    s.loading.head_shear_N = {0.0};  // no head shear: load factor 1
    const PileAnalysisResult r = run_pile_analysis(s, no_soil);
    REQUIRE(r.complete);
    CHECK(r.steps.back().head_deflection_m == Approx(q * std::pow(L, 4) / (8 * ei)).epsilon(1e-10));
    CHECK(r.steps.back().profile.V_N.back() == Approx(q * L).epsilon(1e-10));
  }
  SECTION("part span [c, L] inside elements, with head shear: factor = H_i / max|H|") {
    const double c = 2.7;  // not a node
    s.loading.distributed = {{c, L, q}};
    s.loading.head_shear_N = {5e3, 1e4};
    const PileAnalysisResult r = run_pile_analysis(s, no_soil);
    REQUIRE(r.complete);
    // Tip deflection of the cantilever under q on [c, L] (z from the tip) by the unit-load
    // method: δ_q = ∫_c^L M_q(z) z dz / EI with M_q = q (z - c)^2 / 2; plus the head shear's
    // H L^3 / 3EI.
    const auto tip_q = [&](double qq) {
      const double I = (std::pow(L, 4) - std::pow(c, 4)) / 4 - 2 * c * (std::pow(L, 3) - std::pow(c, 3)) / 3 +
                       c * c * (L * L - c * c) / 2;
      return qq / 2 * I / ei;
    };
    for (const StepResult& st : r.steps) {
      const double H = s.loading.head_shear_N[st.step - 1], lf = H / 1e4;
      CHECK(st.load.load_factor == Approx(lf));
      // Nodally exact: the consistent load vector integrates N q exactly even with the load's
      // end inside an element, and Hermite nodal values of a prismatic 1-D beam are exact.
      CHECK(st.head_deflection_m == Approx(H * L * L * L / (3 * ei) + tip_q(lf * q)).epsilon(1e-10));
    }
  }
}

}  // namespace
}  // namespace dembeam::beam
