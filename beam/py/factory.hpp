// Building p–y springs from a layered soil profile: layer lookup, effective overburden through
// the layers, the p-multiplier (layer constant × piecewise-linear depth function), the model
// curve at the station, and sampling of a spring's virgin backbone for plots and CSV output.
#pragma once

#include <memory>
#include <vector>

#include "beam/py/py_curve.hpp"
#include "beam/py/py_spec.hpp"
#include "beam/soil_reaction.hpp"

namespace dembeam::beam::py {

/// Index of the layer containing depth z [m]: top ≤ z < bottom; at a boundary between two
/// layers the lower layer is taken; z at or below the bottom of the last layer gives the last
/// layer (its model is extended downwards). Returns -1 when z < top of the first layer (above
/// ground or in a gap above the soil) or the profile is empty.
int find_layer(const SoilProfile& soil, double z_m);

/// Effective unit weight of a layer's model [N/m^3] (0 when the model has none).
double layer_unit_weight(const SoilLayer& layer);

/// Effective vertical stress σ'v(z) = Σ γ'_i Δz_i [Pa], integrated from the top of the first
/// layer through every layer above z (unit weights are the models' effective γ'); below the
/// last layer its γ' is extended.
double effective_vertical_stress(const SoilProfile& soil, double z_m);

/// Depth function of the p-multiplier at z (piecewise linear through the given points,
/// constant outside; 1 when none are given) [-].
double depth_p_multiplier(const SoilProfile& soil, double z_m);

/// The curve at depth z [m] for diameter D [m] with its p-multiplier (layer constant × depth
/// function). Precondition: find_layer(soil, z) ≥ 0.
SpringCurve make_curve(const SoilProfile& soil, double depth_m, double diameter_m);

/// A virgin PySpring at depth z [m] for pile diameter D [m], or nullptr when there is no soil
/// at that depth (find_layer < 0). One spring per integration station.
std::unique_ptr<SoilReaction> make_spring(const SoilProfile& soil, double depth_m,
                                          double diameter_m);

/// One point of a sampled backbone.
struct BackbonePoint {
  double y_m = 0.0;     ///< deflection [m]
  double p_N_m = 0.0;   ///< resistance [N/m]
  double dp_dy = 0.0;   ///< tangent [N/m^2]
};

/// Virgin backbone of any soil reaction sampled at n ≥ 2 equally spaced y in [y_from, y_to]:
/// each point is a trial from the virgin state of spring.fresh_copy() (the spring itself is not
/// touched). Works for every SoilReaction (for DEM cells each point is a cell run).
std::vector<BackbonePoint> sample_backbone(const SoilReaction& spring, double y_from_m,
                                           double y_to_m, int n);

/// Backbone of a curve (p-multiplier included) at n ≥ 2 equally spaced y in [y_from, y_to].
std::vector<BackbonePoint> sample_backbone(const SpringCurve& curve, double y_from_m,
                                           double y_to_m, int n);

}  // namespace dembeam::beam::py
