// The full 3-D DEM pile coupled to the beam (coupling/cells/full_dem_pile.hpp) on the small body:
// a zero head deflection leaves everything at zero; at a prescribed head deflection the beam's
// head reaction balances the segments' grain forces; results do not depend on the threads.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "beam/pile_mesh.hpp"
#include "coupling/cells/full_dem_pile.hpp"
#include "small_body.hpp"

using namespace dembeam;
using namespace dembeam::coupling;

namespace {

/// Steel pipe D 0.1 m, t 5 mm, 0.3 m embedded + 0.05 m stick-up, free head; 4 elements (one
/// above ground, one per 0.1 m segment: each segment's centre is its element's middle Gauss
/// point). Head deflection 0, then 2 mm (0.02 D).
FullDemPileSpec tiny_spec() {
  FullDemPileSpec s;
  s.body = dem::testing::small_body();
  s.body.porosity_parameter = 1.0;  // one trial of the porosity control (the loosest)
  beam::SectionSpec sec;
  sec.length_m = 0.35, sec.diameter_m = 0.1, sec.youngs_modulus_Pa = 2.1e11, sec.wall_thickness_m = 0.005;
  s.analysis.pile.sections = {sec};
  s.analysis.pile.stick_up_m = 0.05;
  s.analysis.pile.elements = 4;
  s.analysis.loading.control = beam::ControlKind::kDisplacement;
  s.analysis.loading.head_deflection_m = {0.0, 0.002};
  s.seed = 3;
  s.move.relax_max_steps = 3000;
  return s;
}

struct Run {
  FullDemPileResult r;
  std::unique_ptr<FullDemPileExecutor> exec;
};

const Run& run(int threads) {
  static Run runs[3];
  Run& x = runs[threads];
  if (!x.exec) x.r = run_full_dem_pile(tiny_spec(), threads, &x.exec);
  return x;
}

}  // namespace

TEST_CASE("full 3-D pile: zero head deflection stays zero, the head reaction balances the segments",
          "[coupling][full3d]") {
  const Run& x = run(1);
  const SchemeBResult& c = x.r.coupling;
  INFO(c.message);
  REQUIRE(x.exec);
  REQUIRE(c.complete);
  REQUIRE(c.steps.size() == 2);
  // step 1: zero head deflection -> the at-rest state: exactly zero everywhere, one iteration
  CHECK(c.steps[0].head_deflection_m == 0.0);
  CHECK(c.steps[0].head_shear_N == 0.0);
  for (double y : c.steps[0].profile.y_m) CHECK(y == 0.0);
  CHECK(c.reports[0].iterations == 1);
  // step 2: the beam's head shear = Σ over the bound stations of w_s p_s(y_s), with
  // p_s = p_c + k_c (y_s − x_c) (Scheme B's interface spring): the segments' reaction
  // −2 Σ ΔF_x (half body) up to Σ w_s k_c |y_s − x_c| (the interface residual) and the beam's
  // Newton tolerance.
  const beam::PileMesh mesh = beam::build_pile_mesh(tiny_spec().analysis.pile);
  FullDemPileExecutor& e = *x.exec;  // monitors() is not const
  // k_c as Scheme B sets it: the cell's k0, floored at 10 % of the stiffest (factor 1)
  double k0_max = 0.0;
  for (const CellInfo& ci : e.info()) k0_max = std::max(k0_max, ci.k0_N_m2);
  double dem = 0.0, slack = 0.0;
  for (int k = 0; k < e.cells(); ++k) {
    dem += -2.0 * e.reaction_N(k);
    const int s = c.cell_station[static_cast<std::size_t>(k)];
    const double w = mesh.stations[static_cast<std::size_t>(s)].weight_m;
    const double ys = c.springs[static_cast<std::size_t>(s)].y_m.back();
    const double xc = c.cell_y[static_cast<std::size_t>(k)].back();
    slack += w * std::max(e.info()[static_cast<std::size_t>(k)].k0_N_m2, 0.1 * k0_max) * std::fabs(ys - xc);
    // the interface force at the station is the segment's force
    CHECK(c.cell_p[static_cast<std::size_t>(k)].back() * w == Approx(-2.0 * e.reaction_N(k)).epsilon(1e-12));
  }
  const double H = c.steps[1].head_shear_N;
  std::cout << "full 3-D tiny: head 2 mm -> head shear " << H << " N, segments " << dem << " N, slack "
            << slack << " N, iterations " << c.reports[1].iterations << ", p(z) [N/m]:";
  for (const auto& p : x.r.segment_p_N_m) std::cout << " " << p.back();
  std::cout << "; DEM: " << e.monitors()[0].moves << " evaluations (probe and at-rest included), "
            << e.body().engine().counters().steps - x.r.body.body_steps << " steps after the preparation ("
            << x.r.body.grains << " grains, dt " << e.body().engine().dt() << " s), coupling "
            << c.wall_s << " s\n";
  CHECK(c.steps[1].head_deflection_m == 0.002);
  CHECK(H > 0.0);  // the soil resists the push
  CHECK(std::fabs(H - dem) <= slack + 1e-8 * std::fabs(H));
}

TEST_CASE("full 3-D pile: bit-identical on 1 and 2 threads", "[coupling][full3d][determinism]") {
  const Run& a = run(1);
  const Run& b = run(2);
  REQUIRE(a.r.coupling.complete);
  REQUIRE(b.r.coupling.complete);
  REQUIRE(a.r.coupling.steps.size() == b.r.coupling.steps.size());
  for (std::size_t i = 0; i < a.r.coupling.steps.size(); ++i) {
    CHECK(a.r.coupling.steps[i].head_shear_N == b.r.coupling.steps[i].head_shear_N);
    CHECK(a.r.coupling.steps[i].profile.y_m == b.r.coupling.steps[i].profile.y_m);
    CHECK(a.r.coupling.steps[i].profile.M_Nm == b.r.coupling.steps[i].profile.M_Nm);
  }
  CHECK(a.r.coupling.cell_p == b.r.coupling.cell_p);
  CHECK(a.r.coupling.total_iterations == b.r.coupling.total_iterations);
  CHECK(a.exec->body().engine().particles().x == b.exec->body().engine().particles().x);
}

TEST_CASE("full 3-D pile: an iterate beyond the move bound is refused, recoverable, the body untouched",
          "[coupling][full3d]") {
  FullDemPileSpec s = tiny_spec();
  FullDemPileResult res;
  std::unique_ptr<FullDemPileExecutor> exec = prepare_full_dem_pile(s, 1, &res);
  REQUIRE(exec);
  exec->begin_step();
  const std::string start = exec->step_start(0);
  const double D = s.body.pile_diameter_m, bound = s.move.max_move_D * D;
  REQUIRE(bound > 0);
  std::vector<double> y(static_cast<std::size_t>(exec->cells()), 0.0), p;
  y.back() = 1.01 * bound;  // one segment just beyond the bound
  std::string why;
  CHECK(exec->evaluate(y, &p, &why) == Status::kRecoverable);
  INFO(why);
  CHECK(why.find("max_move_D") != std::string::npos);
  CHECK(exec->refused() == 1);
  for (double v : p) CHECK(v == 0.0);
  CHECK(exec->checkpoint(0) == start);  // not a step taken
  // within the bound the body moves; the reaction resists the push
  y.back() = 0.5 * bound;
  REQUIRE(exec->evaluate(y, &p, &why) == Status::kOk);
  CHECK(p.back() > 0.0);  // p = −2 ΔF_x / h: the grains push back along −x
  CHECK(exec->refused() == 1);
}
