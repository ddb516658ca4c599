// The full 3-D soil body (dem/full3d/soil_body.hpp) on a small coarse body (≈ 2·10³ grains): at
// rest under gravity the vertical stress is the overburden γ (z_g − z), the mirror plane
// carries no tangential force, the walls and the pile carry the weight, porosity reported.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <numbers>

#include "dem/full3d/soil_body.hpp"
#include "small_body.hpp"

using namespace dembeam::dem;

namespace {

/// The small body with its porosity searched (the porosity control's test).
const SoilBody& searched_body() {
  static const SoilBody b = SoilBody::build(testing::small_body(), 3);
  return b;
}

/// The small body as one trial at x = 1, the parameter the search keeps for it (the porosity
/// test checks that one trial at the kept parameter is the searched body bit for bit): the
/// body of the tests at rest, at a third of the search's cost.
const SoilBody& body() {
  static const SoilBody b = [] {
    SoilBodySpec s = testing::small_body();
    s.porosity_parameter = 1.0;
    return SoilBody::build(s, 3);
  }();
  return b;
}

}  // namespace

TEST_CASE("soil body at rest: vertical stress is the overburden γ(z_g − z)", "[dem][full3d][body]") {
  const SoilBody& b = body();
  const SoilBodyReport& r = b.report();
  INFO(r.step.cause);
  REQUIRE(r.step.ok());
  REQUIRE(r.settled);
  std::cout << "soil body: " << r.grains << " grains, porosity " << r.porosity << ", ground "
            << r.ground_z_m << " m, kn " << r.kn_N_m << " N/m, " << r.steps << " steps, "
            << r.wall_s << " s\n";
  CHECK(r.grains > 1500);
  CHECK(r.porosity > 0.30);
  CHECK(r.porosity < 0.50);
  const SoilBodySpec& s = b.spec();
  const double dmax = s.gravel.d_max * s.grain_multiplier;
  const double gamma = s.gravel.density * 9.81 * (1.0 - r.porosity);
  // Slabs 2 d_max thick from one d_max above the base to one d_max below the ground, in
  // columns of D clear of the pile (its shaft friction carries part of the weight near it).
  // Tolerance per slab (derived): 3 standard errors of the column mean (force-chain scatter)
  // + γ d_max/2 (the ground of a surface of grains is defined to half a grain: z_g is the
  // measured mass-equivalent level of the interior columns) + the unbalanced-force ratio of the state times
  // the slab's stress (the residual of equilibrium).
  const std::vector<StressSlab> slabs = b.vertical_stress(2.0 * dmax, r.ground_z_m - dmax, s.pile_diameter_m,
                                                          s.pile_diameter_m);
  REQUIRE(slabs.size() >= 4);
  int checked = 0;
  for (const StressSlab& sl : slabs) {
    if (sl.z_lo < dmax) continue;
    const double zc = 0.5 * (sl.z_lo + sl.z_hi);
    const double expect = gamma * (r.ground_z_m - zc);
    const double tol = 3.0 * sl.standard_error_Pa + 0.5 * gamma * dmax + r.ufr * expect;
    INFO("slab [" << sl.z_lo << ", " << sl.z_hi << "] m: σzz " << sl.sigma_zz_Pa << " Pa, γ(z_g − z) "
                  << expect << " Pa, ± " << tol << " (SE " << sl.standard_error_Pa << ", "
                  << sl.columns << " columns)");
    std::cout << "  z " << zc << " m: sigma_zz " << sl.sigma_zz_Pa << " Pa, gamma*depth " << expect
              << " Pa, tol " << tol << " Pa\n";
    CHECK(std::fabs(sl.sigma_zz_Pa - expect) <= tol);
    ++checked;
  }
  CHECK(checked >= 3);
}

TEST_CASE("soil body: frictionless mirror plane, walls and pile carry the weight", "[dem][full3d][body]") {
  const SoilBody& b = body();
  REQUIRE(b.report().step.ok());
  const Engine& e = b.engine();
  const PlaneWall& m = e.planes()[static_cast<std::size_t>(b.mirror_plane())];
  CHECK(m.n_contacts > 20);
  CHECK(m.force[1] < 0.0);         // the grains press on the plane (−y)
  CHECK(m.force[0] == 0.0);        // and exert no tangential force on it, exactly
  CHECK(m.force[2] == 0.0);
  // Newton's third law across the walls: Σ (force of the grains on walls and pile) + weight =
  // −Σ (net force on the grains); the last is small at rest
  const ParticleStore& p = e.particles();
  const double W = p.m.sum() * 9.81;
  double walls = 0;
  for (const PlaneWall& w : e.planes()) walls += w.force[2];
  const double pile = b.pile().total_force(e)[2];
  double net = 0;
  for (Eigen::Index i = 0; i < p.size(); ++i) net += p.f(2, i);
  CHECK(std::fabs(walls + pile + W + net) <= 1e-9 * W);
  CHECK(std::fabs(net) <= b.spec().settle_ufr * W);  // the settling criterion, checked here
  std::cout << "soil body: weight " << W << " N, base and walls " << -walls << " N, pile " << -pile
            << " N, net on grains " << net << " N\n";
}

TEST_CASE("soil body: the porosity control keeps its closest trial, and one trial at that parameter is that body",
          "[dem][full3d][body][porosity]") {
  const SoilBody& b = searched_body();
  const SoilBodyReport& r = b.report();
  REQUIRE(r.step.ok());
  const PorosityControlReport& c = r.control;
  REQUIRE(c.active);
  std::cout << "porosity control: " << c.message << "\n";
  for (const PorosityTrial& t : c.trials)
    std::cout << "  x " << t.parameter << ": friction " << t.friction << ", growth porosity " << t.generation_porosity
              << " -> interior porosity " << t.porosity << " (" << t.steps << " steps)\n";
  std::cout << "  kept x " << c.parameter << ", levelled: interior " << r.porosity << ", with the wall layers "
            << r.porosity_with_walls << "\n";
  REQUIRE(c.trials.size() >= 2);
  // the search's trials follow PorosityControl: x = 0 first, then towards the bound of the
  // side the target lies on; each trial's growth porosity and friction are the control's
  const PorosityControl& pc = b.spec().packing.control;
  CHECK(c.trials.front().parameter == 0.0);
  for (const PorosityTrial& t : c.trials) {
    CHECK(t.generation_porosity == pc.generation_porosity_at(t.parameter, 0.43));
    CHECK(t.friction == pc.friction_at(t.parameter, b.spec().gravel.friction));
  }
  // the trial kept is the one strictly closest to the target; with the fill the trials are
  // first preparations (the box of height H, not levelled) and only the kept one is filled
  // and levelled: the control reports the trial's porosity, the body its levelled interior's
  double best = 1e300;
  for (const PorosityTrial& t : c.trials) best = std::min(best, std::fabs(t.porosity - 0.43));
  CHECK(std::fabs(c.porosity - 0.43) == best);
  REQUIRE(b.spec().level_ground);
  CHECK(r.fill_grains > r.grains);
  CHECK(r.trial_costs.size() == c.trials.size());
  // the first preparation of the kept body is the kept trial: its settled ground sized the fill
  CHECK(r.first.steps == [&] {
    for (std::size_t i = 0; i < c.trials.size(); ++i)
      if (c.trials[i].parameter == c.parameter) return r.trial_costs[i].steps;
    return std::int64_t{-1};
  }());
  // a trial is a function of (spec, seed, x): one preparation at the kept parameter without
  // the search is the kept body, bit for bit
  SoilBodySpec one = b.spec();
  one.porosity_parameter = c.parameter;
  const SoilBody b1 = SoilBody::build(one, 3);
  REQUIRE(b1.report().control.trials.size() == 1);
  CHECK(b1.report().control.porosity == c.porosity);
  CHECK(b1.report().fill_first_ground_z_m == r.fill_first_ground_z_m);
  CHECK(b1.report().porosity == r.porosity);
  CHECK(b1.report().porosity_with_walls == r.porosity_with_walls);
  REQUIRE(b1.engine().particles().size() == b.engine().particles().size());
  CHECK(b1.engine().particles().x == b.engine().particles().x);
  // the wall layers are looser than the interior (the cells' box porosity includes them)
  CHECK(r.porosity_with_walls > r.porosity);
  // the interior per depth band: contiguous bands of one diameter (the last the remainder, in
  // [D/2, 3D/2)) from the interior's top to its bottom, whose volume-weighted porosity is the
  // interior's: exact but for the quadrature of the grains the bands' inner faces cut (each
  // cut volume within 1 % of the exact one, Engine::porosity's 48 x 48 midpoint rule)
  const Box in = b.interior_box();
  const double D = b.spec().pile_diameter_m, zg = r.ground_z_m;
  const auto& bands = r.porosity_by_depth;
  REQUIRE(!bands.empty());
  CHECK(bands.front().depth_top_m == zg - in.hi[2]);
  CHECK(bands.back().depth_bottom_m == zg - in.lo[2]);
  double solid = 0;
  for (std::size_t k = 0; k < bands.size(); ++k) {
    const double h = bands[k].depth_bottom_m - bands[k].depth_top_m;
    if (k + 1 < bands.size()) {
      CHECK(bands[k + 1].depth_top_m == bands[k].depth_bottom_m);
      CHECK(h == Approx(D).epsilon(1e-12));
    } else {
      CHECK((h >= 0.5 * D - 1e-12 && h < 1.5 * D));
    }
    solid += (1.0 - bands[k].porosity) * h;
  }
  const ParticleStore& p = b.engine().particles();
  double v_cut = 0;
  for (Eigen::Index i = 0; i < p.size(); ++i)
    for (std::size_t k = 0; k + 1 < bands.size(); ++k)
      if (std::fabs(p.x(2, i) - (zg - bands[k].depth_bottom_m)) < p.r[i])
        v_cut += 4.0 / 3.0 * std::numbers::pi * p.r[i] * p.r[i] * p.r[i];
  const double H_in = in.hi[2] - in.lo[2];
  std::cout << "  interior per band of D: " << bands.size() << " bands, volume-weighted " << 1.0 - solid / H_in
            << " against " << r.porosity << "\n";
  CHECK(std::fabs((1.0 - solid / H_in) - r.porosity) <= 0.01 * v_cut / in.volume() + 1e-12);
}

TEST_CASE("soil body: the settled ground is the pile's ground level, and without the fill it is not",
          "[dem][full3d][body][ground]") {
  // The fill is levelled at the pile's ground H (every grain centre above H removed, the rest
  // settled again): the mass-equivalent level of the interior columns is H in expectation (a
  // sphere of a centre below H reaching above it balances one above H that would have reached
  // below it). Tolerance (derived): half a d_max (the ground of a surface of grains is defined
  // to half a grain: the re-settling rolls the surface layer's grains) + 3 standard errors of
  // the measurement over its columns.
  const SoilBody& b = body();
  const SoilBodyReport& r = b.report();
  REQUIRE(r.step.ok());
  REQUIRE(r.settled);
  const SoilBodySpec& s = b.spec();
  const double H = s.height_m(), dmax = s.gravel.d_max * s.grain_multiplier;
  std::cout << "levelled body: ground " << r.ground_z_m << " m (SE " << r.ground_standard_error_m << ", "
            << r.ground_columns << " columns), pile's ground " << H << " m; the fill's " << r.fill_grains
            << " grains (sized from a first preparation settling to " << r.fill_first_ground_z_m << " m) settled to "
            << r.fill_ground_z_m << " m, " << r.grains << " kept\n";
  REQUIRE(r.ground_columns >= 2);
  CHECK(r.fill_ground_z_m >= H + dmax);
  CHECK(r.fill_first_ground_z_m < H);
  CHECK(r.grains < r.fill_grains);
  const double tol = 0.5 * dmax + 3.0 * r.ground_standard_error_m;
  CHECK(std::fabs(r.ground_z_m - H) <= tol);
  // the first preparation (the same body without the fill, which sizes the fill) settles below
  // the pile's ground by more than the tolerance: the measurement tells the two apart
  CHECK(H - r.fill_first_ground_z_m > tol);
}
