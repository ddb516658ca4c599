// Spring factory and backbone sampling (see factory.hpp).
#include "beam/py/factory.hpp"

#include <algorithm>
#include <cmath>

#include "beam/py/py_spring.hpp"
#include "core/check.hpp"
#include "core/overloaded.hpp"

namespace dembeam::beam::py {
int find_layer(const SoilProfile& soil, double z_m) {
  const auto& L = soil.layers;
  if (L.empty() || !(z_m >= L.front().top_m)) return -1;
  for (std::size_t i = 0; i < L.size(); ++i) {
    if (z_m < L[i].bottom_m) return static_cast<int>(i);  // top_i ≤ z < bottom_i (lower layer at a boundary)
  }
  return static_cast<int>(L.size()) - 1;
}

double layer_unit_weight(const SoilLayer& layer) {
  return std::visit([](const auto& m) { return m.unit_weight_N_m3; }, layer.model);
}

double effective_vertical_stress(const SoilProfile& soil, double z_m) {
  double sv = 0.0;
  const auto& L = soil.layers;
  for (std::size_t i = 0; i < L.size(); ++i) {
    if (z_m <= L[i].top_m) break;
    const double g = layer_unit_weight(L[i]);
    const double bottom = (i + 1 == L.size()) ? std::max(L[i].bottom_m, z_m) : L[i].bottom_m;
    sv += (std::isnan(g) ? 0.0 : g) * (std::min(z_m, bottom) - L[i].top_m);
  }
  return sv;
}

double depth_p_multiplier(const SoilProfile& soil, double z_m) {
  const auto& zs = soil.p_multiplier_depth_m;
  const auto& vs = soil.p_multiplier_value;
  const std::size_t n = std::min(zs.size(), vs.size());
  if (n == 0) return 1.0;
  if (z_m <= zs[0]) return vs[0];
  if (z_m >= zs[n - 1]) return vs[n - 1];
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (z_m <= zs[i + 1]) {
      const double h = zs[i + 1] - zs[i];
      if (!(h > 0.0)) return vs[i + 1];
      return vs[i] + (vs[i + 1] - vs[i]) * (z_m - zs[i]) / h;
    }
  }
  return vs[n - 1];
}

SpringCurve make_curve(const SoilProfile& soil, double depth_m, double diameter_m) {
  const int i = find_layer(soil, depth_m);
  DB_CHECK(i >= 0, "no soil layer at depth " << depth_m << " m");
  DB_CHECK(diameter_m > 0.0, "diameter = " << diameter_m);
  const SoilLayer& layer = soil.layers[static_cast<std::size_t>(i)];
  const double z = depth_m;
  const double D = diameter_m;
  const double sv = effective_vertical_stress(soil, z);
  const bool below_water = z >= soil.water_table_depth_m;
  PyCurve curve = std::visit(
      Overloaded{
          [&](const LinearPy& s) -> PyCurve { return linear_curve(s, z); },
          [&](const ApiSandPy& s) -> PyCurve { return api_sand_curve(s, z, D, sv, below_water); },
          [&](const ReeseSandPy& s) -> PyCurve { return reese_sand_curve(s, z, D, sv, below_water); },
          [&](const MatlockClayPy& s) -> PyCurve {
            return matlock_clay_curve(s, z, D, sv, z - layer.top_m);
          },
          [&](const TablePy& s) -> PyCurve { return table_curve(s); },
          [&](const GravelPy& s) -> PyCurve { return gravel_curve(s, z, D, sv); }},
      layer.model);
  return make_spring_curve(std::move(curve), layer.p_multiplier * depth_p_multiplier(soil, z));
}

std::unique_ptr<SoilReaction> make_spring(const SoilProfile& soil, double depth_m,
                                          double diameter_m) {
  if (find_layer(soil, depth_m) < 0) return nullptr;
  return std::make_unique<PySpring>(make_curve(soil, depth_m, diameter_m));
}

std::vector<BackbonePoint> sample_backbone(const SoilReaction& spring, double y_from_m,
                                           double y_to_m, int n) {
  DB_CHECK(n >= 2, "n = " << n);
  std::unique_ptr<SoilReaction> s = spring.fresh_copy();
  std::vector<BackbonePoint> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double y = y_from_m + (y_to_m - y_from_m) * j / (n - 1);
    SoilResponse r;
    if (s->trial(y, &r) != Status::kOk) r = {std::nan(""), std::nan("")};
    s->revert();
    out.push_back({y, r.p, r.dp_dy});
  }
  return out;
}

std::vector<BackbonePoint> sample_backbone(const SpringCurve& curve, double y_from_m,
                                           double y_to_m, int n) {
  DB_CHECK(n >= 2, "n = " << n);
  std::vector<BackbonePoint> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double y = y_from_m + (y_to_m - y_from_m) * j / (n - 1);
    const PyPoint r = backbone(curve, y);
    out.push_back({y, r.p, r.dp_dy});
  }
  return out;
}

}  // namespace dembeam::beam::py
