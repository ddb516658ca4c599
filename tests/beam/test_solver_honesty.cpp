// The solver never reports a convergence it did not reach, and says when an equilibrium it
// found is not a physical answer:
//  - P-Δ: a long pile on a Winkler foundation (p = k y) under a constant axial force P buckles
//    at P_cr = 2 sqrt(k EI) (Hetényi, infinite beam; a free end lowers it to no less than
//    sqrt(k EI)). Below sqrt(k EI) every converged step has 0 negative tangent pivots; above
//    2 sqrt(k EI) the steps are flagged (negative_pivots > 0).
//  - round-off floor: every converged step reports its computed floor; a step accepted above
//    residual_tolerance is flagged at_floor and its residual is below the floor.
//  - a residual tolerance that no mesh can meet (1e-30) is never reported as converged at it:
//    the step converges only at_floor, with residual_final <= roundoff_floor.
//  - fine meshes: element forces are formed from element deformations and a stalled iterate
//    is refined as the unrounded state u + du, so the floor no longer grows as elements^3.
//    A 3 m pile (the one of build/tools/beam/beam_residual_floor) reached scaled residuals of
//    1.8e-11 at 2000 elements and 3.0e-11 at 4000 asked for 1e-30; asked for 1e-10 (a margin
//    of 5.4 and 3.3 over those floors) every step converges at the tolerance, not at a floor.
#include <catch2/catch.hpp>

#include <cmath>

#include "beam/hermite_element.hpp"
#include "beam/pile_analysis.hpp"
#include "beam/py/factory.hpp"
#include "beam_test_util.hpp"

using namespace dembeam;
using namespace dembeam::beam;
using dembeam::beam::test::LinearSpring;

namespace {

constexpr double kEI = 1.0e7, kK = 1.0e6, kD = 0.3;

PileAnalysisResult run_axial(double axial_N, int elements, double tol = 1e-10) {
  // wavelength 2 pi (EI/k)^(1/4) = 11.2 m; 60 m holds five of them
  PileAnalysisSpec s = test::single_section_pile(60.0, 0.0, kD, kEI, elements);
  s.pile.axial_load_N = axial_N;
  s.solver.residual_tolerance = tol;
  test::one_force_step(&s, 1.0e3, 0.0);
  const SpringFactory f = [](double, double) { return std::make_unique<LinearSpring>(kK); };
  return run_pile_analysis(s, f, AnalysisOptions{});
}

}  // namespace

TEST_CASE("P-delta: steps above the buckling load are flagged unstable, below they are not", "[beam][honesty]") {
  const double p_cr = 2.0 * std::sqrt(kK * kEI);  // 6.3e6 N
  const PileAnalysisResult below = run_axial(0.45 * p_cr, 240);
  REQUIRE(below.complete);
  for (const SolveReport& r : below.reports) CHECK(r.negative_pivots == 0);
  const PileAnalysisResult none = run_axial(0.0, 240);
  REQUIRE(none.complete);
  for (const SolveReport& r : none.reports) CHECK(r.negative_pivots == 0);
  const PileAnalysisResult above = run_axial(1.5 * p_cr, 240);
  bool flagged = false;
  for (const SolveReport& r : above.reports)
    if (r.converged) flagged = flagged || r.negative_pivots > 0;
  // a linear system: Newton finds the (unstable) equilibrium, which must be flagged
  REQUIRE(above.complete);
  CHECK(flagged);
}

TEST_CASE("every converged step reports its round-off floor, at_floor only above the tolerance", "[beam][honesty]") {
  const PileAnalysisResult r = run_axial(0.0, 240);
  REQUIRE(r.complete);
  for (const SolveReport& s : r.reports) {
    CHECK(s.roundoff_floor > 0.0);
    CHECK(s.at_floor == (s.residual_final > 1e-10));
  }
  // A tolerance below any double-precision floor: converged only at the floor, flagged.
  const PileAnalysisResult f = run_axial(0.0, 240, 1e-30);
  REQUIRE(f.complete);
  for (const SolveReport& s : f.reports) {
    CHECK(s.at_floor);
    CHECK(s.residual_final <= s.roundoff_floor);
    CHECK(s.residual_final > 1e-30);
  }
}

TEST_CASE("element end forces from deformations: rigid motions give none, the rest is K u", "[beam][honesty]") {
  // An element of 2^-9 m (2000 of them make a 3.9 m pile) and DOFs that are sums of powers of
  // two, so that every u below is exactly the rigid motion plus the deformation it names.
  const double ei = 1.142e7, p = 2.0e5, L = std::ldexp(1.0, -9);
  const double eps = std::numeric_limits<double>::epsilon();
  const Mat4 k = bending_stiffness_matrix(ei, L) - geometric_stiffness_matrix(p, L);
  const double w = std::ldexp(1.0, -10), th = std::ldexp(1.0, -10);  // about 1 mm and 1 mrad
  // A rigid translation: no force; K u leaves the rounding of terms of 12 EI/L^3 |w| = 9e12 N.
  const Vec4 shift(w, 0.0, w, 0.0);
  CHECK(element_end_forces(ei, p, L, shift).cwiseAbs().maxCoeff() == 0.0);
  // A rigid rotation: only the axial force's P-Δ shear P θ at the ends, no moment.
  const Vec4 turn(w, th, w + th * L, th);
  const Vec4 ft = element_end_forces(ei, p, L, turn);
  CAPTURE(ft.transpose(), (k * turn).transpose());
  CHECK(std::abs(ft[0] - p * th) <= 2.0 * eps * p * th);
  CHECK(std::abs(ft[2] + p * th) <= 2.0 * eps * p * th);
  CHECK(ft[1] == 0.0);
  CHECK(ft[3] == 0.0);
  // Bent on top of the rigid rotation: the forces of the bending alone, K bend (which has no
  // cancellation: bend is small), within the bound on the rounding that `magnitude` gives.
  const Vec4 bend(std::ldexp(1.0, -29), 3.0 * std::ldexp(1.0, -19), -std::ldexp(1.0, -30), -std::ldexp(1.0, -17));
  const Vec4 u = turn + bend;
  REQUIRE((u - turn - bend).cwiseAbs().maxCoeff() == 0.0);  // exact sums
  Vec4 mag;
  const Vec4 f = element_end_forces(ei, p, L, u, &mag), f_bend = k * bend;
  for (int i = 0; i < 4; ++i) {
    const double rigid = i == 0 ? p * th : i == 2 ? -p * th : 0.0;
    const double bound = 8.0 * eps * (mag[i] + (k.row(i).cwiseAbs() * bend.cwiseAbs())(0) + std::abs(rigid));
    CAPTURE(i, f[i], f_bend[i] + rigid, bound);
    CHECK(std::abs(f[i] - (f_bend[i] + rigid)) <= bound);
    // the matrix product of the absolute DOFs is off by far more than that bound
    if (i == 1 || i == 3) CHECK(std::abs((k * u)[i] - f_bend[i]) > bound);
  }
}

TEST_CASE("a 3 m pile converges at a residual of 1e-10 at 2000 and 4000 elements", "[beam][honesty]") {
  py::ApiSandPy sand;
  sand.friction_angle_deg = 38.0;
  sand.unit_weight_N_m3 = 10e3;
  py::SoilProfile soil;
  py::SoilLayer layer;
  layer.top_m = 0.0, layer.bottom_m = 3.0, layer.model = sand;
  soil.layers = {layer};
  const SpringFactory f = [&soil](double z, double d) { return py::make_spring(soil, z, d); };
  double y_head = 0.0;
  for (const int elements : {2000, 4000}) {
    PileAnalysisSpec s = test::single_section_pile(3.0, 0.0, 0.25, 1.142e7, elements);
    s.solver.max_deflection_m = std::numeric_limits<double>::quiet_NaN();
    s.solver.residual_tolerance = 1e-10;
    s.loading.control = ControlKind::kForce;
    for (int i = 1; i <= 10; ++i) s.loading.head_shear_N.push_back(1e3 * i), s.loading.head_moment_Nm.push_back(0.0);
    const PileAnalysisResult r = run_pile_analysis(s, f, AnalysisOptions{});
    CAPTURE(elements);
    REQUIRE(r.complete);
    for (const SolveReport& st : r.reports) {
      CAPTURE(st.step, st.residual_final, st.roundoff_floor);
      CHECK(st.converged);
      CHECK_FALSE(st.at_floor);
      CHECK(st.residual_final <= 1e-10);
      // the computed floor (64 eps over the terms' magnitudes, the correction's included)
      // was at most 2.7e-9 at 4000 elements: far below the 1e-6 that did not hold before
      CHECK(st.roundoff_floor <= 1e-8);
    }
    // The head at 4000 elements is that at 2000: it moved by 2.5e-11 m (1.0e-10 D) with these
    // residuals, by 6.1e-9 m when the floor held the residual near 2e-6 and 2e-5; bound 2e-10 D.
    if (y_head != 0.0) CHECK(std::abs(r.steps.back().head_deflection_m - y_head) <= 2e-10 * 0.25);
    y_head = r.steps.back().head_deflection_m;
  }
}
