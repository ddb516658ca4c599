// Small shared helpers of the p–y library: unit conversion between the SI inputs and the kN–m
// units in which the source papers print their equations, odd-symmetric evaluation of a
// backbone given for y >= 0, and rate-limited warnings (one spring is built per integration
// station, so a warning about a layer would otherwise repeat hundreds of times).
#pragma once

#include <cmath>
#include <string>

#include "beam/soil_reaction.hpp"

namespace dembeam::beam::py {

/// The response type of every backbone: p [N/m] and dp/dy [N/m^2].
using PyPoint = beam::SoilResponse;

inline constexpr double kN = 1.0e3;  ///< newtons per kilonewton
inline constexpr double kPi = 3.14159265358979323846;

/// Degrees to radians.
inline double deg2rad(double deg) { return deg * kPi / 180.0; }

/// Odd extension of a backbone f given for y >= 0 with f(0) = 0: p(-y) = -p(y), and the
/// tangent is even, dp/dy(-y) = dp/dy(y). `f(|y|)` must return {p, dp/dy} at |y|.
template <class F>
PyPoint odd_extension(double y, F&& f) {
  const double s = (y < 0.0) ? -1.0 : 1.0;
  PyPoint r = f(std::abs(y));
  r.p *= s;
  return r;
}

/// Emit a DB_WARN with the given key at most `limit` times per process (a suppression note is
/// printed with the last one). Thread-safe. Keys are short identifiers ("gravel.s_range").
void warn_limited(const char* key, const std::string& message, int limit = 3);

/// Reset the per-key counts of warn_limited (tests; a new analysis in the same process).
void reset_warning_limits();

}  // namespace dembeam::beam::py
