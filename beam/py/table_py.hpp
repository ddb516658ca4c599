// User-tabulated p–y curve: a monotone piecewise-cubic Hermite interpolant (PCHIP; Fritsch &
// Carlson 1980, derivative rule of Fritsch & Butland 1984 as in SciPy's PchipInterpolator)
// through the points (y_i, p_i), y_0 = 0 < y_1 < ..., p_0 = 0. It preserves monotonicity of the
// data on every interval and reproduces linear data exactly. p(-y) = -p(y); beyond the last
// point p stays constant (dp/dy = 0).
#pragma once

#include <vector>

#include "beam/py/py_common.hpp"
#include "beam/py/py_spec.hpp"

namespace dembeam::beam::py {

/// PCHIP representation of a table: nodes and node derivatives.
struct TableCurve {
  std::vector<double> y_m;     ///< nodes, strictly increasing, y_m[0] = 0 [m]
  std::vector<double> p_N_m;   ///< values at the nodes [N/m]
  std::vector<double> dp_dy;   ///< Fritsch–Carlson node derivatives [N/m^2]
};

/// Build the interpolant. Precondition (validated by the case loader): at least two points,
/// y strictly increasing from 0, p[0] = 0. A single point (or none) gives the zero spring.
TableCurve table_curve(const TablePy& spec);

/// p [N/m], dp/dy [N/m^2] of the interpolant, odd in y.
PyPoint backbone(const TableCurve& c, double y);

}  // namespace dembeam::beam::py
