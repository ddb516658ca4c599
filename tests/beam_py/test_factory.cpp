// Spring factory: layer lookup, σ'v through layers, water table, p-multipliers, sampling.
#include <catch2/catch.hpp>

#include "beam/py/factory.hpp"
#include "beam/py/py_spring.hpp"

using namespace dembeam::beam::py;
using dembeam::Status;
using dembeam::beam::SoilResponse;

namespace {

SoilProfile two_sand_layers() {
  SoilProfile p;
  ApiSandPy a;
  a.friction_angle_deg = 30;
  a.unit_weight_N_m3 = 9e3;
  ApiSandPy b;
  b.friction_angle_deg = 40;
  b.unit_weight_N_m3 = 10e3;
  p.layers.push_back({0.0, 3.0, 1.0, a});
  p.layers.push_back({3.0, 10.0, 1.0, b});
  return p;
}

}  // namespace

TEST_CASE("factory: layer lookup and sigma'v through two layers", "[py][factory]") {
  const SoilProfile p = two_sand_layers();
  CHECK(find_layer(p, -0.1) == -1);
  CHECK(find_layer(p, 0.0) == 0);
  CHECK(find_layer(p, 2.999) == 0);
  CHECK(find_layer(p, 3.0) == 1);  // boundary: lower layer
  CHECK(find_layer(p, 12.0) == 1);  // below the last layer: extended
  CHECK(effective_vertical_stress(p, 2.0) == Approx(18e3).epsilon(1e-15));
  CHECK(effective_vertical_stress(p, 3.0) == Approx(27e3).epsilon(1e-15));
  CHECK(effective_vertical_stress(p, 5.0) == Approx(27e3 + 20e3).epsilon(1e-15));
  CHECK(effective_vertical_stress(p, 12.0) == Approx(27e3 + 90e3).epsilon(1e-15));

  const double D = 0.61;
  CHECK(make_spring(p, -0.5, D) == nullptr);
  auto s5 = make_spring(p, 5.0, D);
  REQUIRE(s5 != nullptr);
  CHECK(s5->name() == "api_sand");
  ApiSandPy b = std::get<ApiSandPy>(p.layers[1].model);
  const ApiSandCurve ref = api_sand_curve(b, 5.0, D, 47e3, false);
  CHECK(s5->ultimate_resistance() == Approx(ref.A * ref.p_u_N_m).epsilon(1e-14));
  CHECK(s5->initial_stiffness() == Approx(ref.E0_N_m2).epsilon(1e-14));
  // at the boundary the lower layer (φ = 40°) with σ'v = 27 kPa
  auto s3 = make_spring(p, 3.0, D);
  const ApiSandCurve ref3 = api_sand_curve(b, 3.0, D, 27e3, false);
  CHECK(s3->ultimate_resistance() == Approx(ref3.A * ref3.p_u_N_m).epsilon(1e-14));
  // the water table selects the submerged k
  SoilProfile w = p;
  w.water_table_depth_m = 4.0;
  CHECK(make_spring(w, 5.0, D)->initial_stiffness() ==
        Approx(api_k_from_phi_N_m3(40, true) * 5.0).epsilon(1e-14));
  CHECK(make_spring(w, 3.5, D)->initial_stiffness() ==
        Approx(api_k_from_phi_N_m3(40, false) * 3.5).epsilon(1e-14));
}

TEST_CASE("factory: p-multipliers (layer constant × depth function)", "[py][factory]") {
  SoilProfile p = two_sand_layers();
  p.layers[0].p_multiplier = 0.8;
  p.p_multiplier_depth_m = {0.0, 4.0};
  p.p_multiplier_value = {0.5, 1.0};
  CHECK(depth_p_multiplier(p, 2.0) == Approx(0.75).epsilon(1e-15));
  CHECK(depth_p_multiplier(p, 8.0) == 1.0);
  const double D = 0.61;
  const SpringCurve m = make_curve(p, 2.0, D);
  CHECK(m.p_multiplier == Approx(0.6).epsilon(1e-15));
  ApiSandPy a = std::get<ApiSandPy>(p.layers[0].model);
  const ApiSandCurve ref = api_sand_curve(a, 2.0, D, 18e3, false);
  auto s = make_spring(p, 2.0, D);
  CHECK(s->ultimate_resistance() == Approx(0.6 * ref.A * ref.p_u_N_m).epsilon(1e-14));
  SoilResponse r;
  REQUIRE(s->trial(0.004, &r) == Status::kOk);
  CHECK(r.p == Approx(0.6 * backbone(ref, 0.004).p).epsilon(1e-14));
  CHECK(r.dp_dy == Approx(0.6 * backbone(ref, 0.004).dp_dy).epsilon(1e-14));
}

TEST_CASE("factory: every model through the factory, and backbone sampling", "[py][factory]") {
  SoilProfile p;
  LinearPy l;
  l.modulus_N_m2 = 1e6;
  l.unit_weight_N_m3 = 8e3;
  MatlockClayPy m;
  m.undrained_strength_Pa = 20e3;
  m.unit_weight_N_m3 = 7e3;
  TablePy t;
  t.y_m = {0.0, 0.01, 0.05};
  t.p_N_m = {0.0, 1e4, 1.5e4};
  ReeseSandPy r;
  r.friction_angle_deg = 34;
  r.unit_weight_N_m3 = 10e3;
  GravelPy g;
  g.gradation = GravelPy::Gradation::kInhomogeneous;
  g.d_min_mm = 5;
  g.d_max_mm = 32;
  g.porosity_real = 0.40;
  g.unit_weight_N_m3 = 15.3e3;
  p.layers = {{0, 1, 1.0, l}, {1, 2, 1.0, m}, {2, 3, 1.0, t}, {3, 4, 1.0, r}, {4, 6, 1.0, g}};
  const char* names[] = {"linear", "matlock_clay", "table", "reese_sand", "gravel_fitted"};
  for (int i = 0; i < 5; ++i) {
    auto s = make_spring(p, 0.5 + i, 0.25);
    REQUIRE(s != nullptr);
    CHECK(s->name() == names[i]);
  }
  // Matlock at 1.5 m: σ'v = 8 kPa (linear layer) + 3.5 kPa
  auto sm = make_spring(p, 1.5, 0.25);
  const MatlockClayCurve mc = matlock_clay_curve(m, 1.5, 0.25, 11.5e3, 0.5);
  CHECK(sm->ultimate_resistance() == Approx(mc.p_u_N_m).epsilon(1e-14));
  // sampling: virgin backbone, the spring itself untouched
  auto sg = make_spring(p, 5.0, 0.25);
  const auto pts = sample_backbone(*sg, -0.05, 0.05, 11);
  REQUIRE(pts.size() == 11);
  const SpringCurve& gc = static_cast<const PySpring&>(*sg).curve();
  for (const auto& q : pts) CHECK(q.p_N_m == Approx(backbone(gc, q.y_m).p).margin(1e-9));
  CHECK(static_cast<const PySpring&>(*sg).committed_history().y == 0.0);
  const auto pc = sample_backbone(gc, 0.0, 0.1, 5);
  CHECK(pc.back().p_N_m == backbone(gc, 0.1).p);
}
