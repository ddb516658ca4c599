// One p–y backbone of any model at one station: the variant of the model curves, the uniform
// queries on it (backbone, ultimate resistance, characteristic displacement, unloading
// stiffness), and SpringCurve = curve × p-multiplier, which is what a PySpring evaluates.
#pragma once

#include <string_view>
#include <variant>

#include "beam/py/api_sand.hpp"
#include "beam/py/gravel_fitted.hpp"
#include "beam/py/linear_py.hpp"
#include "beam/py/matlock_clay.hpp"
#include "beam/py/py_common.hpp"
#include "beam/py/reese_sand.hpp"
#include "beam/py/table_py.hpp"

namespace dembeam::beam::py {

/// A backbone of any of the library's models (same order as PyModel).
using PyCurve = std::variant<LinearCurve, ApiSandCurve, ReeseSandCurve, MatlockClayCurve,
                             TableCurve, GravelCurve>;

/// Virgin backbone p [N/m], dp/dy [N/m^2] at y [m] (either sign; odd in y).
PyPoint backbone(const PyCurve& c, double y);

/// Model name for outputs: "linear", "api_sand", "reese_sand", "matlock_clay", "table",
/// "gravel_fitted".
std::string_view curve_name(const PyCurve& c);

/// Largest |p| of the backbone [N/m] (A p_u, p_u, 0.72 p_u cyclic Matlock, table maximum);
/// +inf for a linear spring with E_s > 0.
double curve_ultimate(const PyCurve& c);

/// Characteristic displacement [m]: A p_u/(k z) (API), p_u/E0 (gravel), y50 (Matlock), y_m
/// (Reese), first y where the table reaches half its maximum; 0 for linear springs or when
/// undefined (zero resistance).
double curve_reference_displacement(const PyCurve& c);

/// Initial tangent dp/dy at y = 0+ [N/m^2] (Matlock: the small-y secant).
double curve_initial_tangent(const PyCurve& c);

/// Unloading/reloading stiffness of the history rule [N/m^2]: the largest tangent of the
/// backbone (= the initial tangent for every concave backbone: linear, API, gravel, Reese,
/// Matlock's small-y secant; for a table the largest tangent found by sampling).
double curve_unloading_stiffness(const PyCurve& c);

/// A curve with its p-multiplier (layer constant × depth function), evaluated by PySpring.
struct SpringCurve {
  PyCurve curve;                    ///< the model backbone
  double p_multiplier = 1.0;        ///< multiplies p and dp/dy [-]
  double unloading_stiffness = 0.0; ///< multiplier × curve_unloading_stiffness [N/m^2]
};

/// Wrap a curve with a p-multiplier; computes the unloading stiffness once.
SpringCurve make_spring_curve(PyCurve curve, double p_multiplier);

/// Backbone of a SpringCurve (multiplier applied) [N/m], [N/m^2].
PyPoint backbone(const SpringCurve& c, double y);

}  // namespace dembeam::beam::py
