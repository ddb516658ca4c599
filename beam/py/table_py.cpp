// Monotone PCHIP p–y table (see table_py.hpp).
#include "beam/py/table_py.hpp"

#include <algorithm>
#include <cmath>

namespace dembeam::beam::py {
namespace {

// Three-point end derivative with the shape-preserving corrections of Fritsch–Carlson as
// implemented by SciPy (pchip _edge_case): h0, h1 interval widths, d0, d1 their secants.
double edge_derivative(double h0, double h1, double d0, double d1) {
  double d = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
  if (d * d0 <= 0.0) {
    d = 0.0;
  } else if (d0 * d1 <= 0.0 && std::abs(d) > std::abs(3.0 * d0)) {
    d = 3.0 * d0;
  }
  return d;
}

}  // namespace

TableCurve table_curve(const TablePy& spec) {
  TableCurve c;
  const std::size_t n = std::min(spec.y_m.size(), spec.p_N_m.size());
  if (n < 2) return c;
  c.y_m.assign(spec.y_m.begin(), spec.y_m.begin() + n);
  c.p_N_m.assign(spec.p_N_m.begin(), spec.p_N_m.begin() + n);
  c.dp_dy.assign(n, 0.0);
  std::vector<double> h(n - 1), delta(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = c.y_m[i + 1] - c.y_m[i];
    delta[i] = (c.p_N_m[i + 1] - c.p_N_m[i]) / h[i];
  }
  if (n == 2) {
    c.dp_dy[0] = c.dp_dy[1] = delta[0];
    return c;
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (delta[i - 1] * delta[i] <= 0.0) {
      c.dp_dy[i] = 0.0;  // local extremum or flat: keeps the interpolant monotone
    } else {
      // weighted harmonic mean (Fritsch & Butland 1984)
      const double w1 = 2.0 * h[i] + h[i - 1];
      const double w2 = h[i] + 2.0 * h[i - 1];
      c.dp_dy[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
    }
  }
  c.dp_dy[0] = edge_derivative(h[0], h[1], delta[0], delta[1]);
  c.dp_dy[n - 1] = edge_derivative(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
  return c;
}

PyPoint backbone(const TableCurve& c, double y) {
  if (c.y_m.size() < 2) return {0.0, 0.0};
  return odd_extension(y, [&c](double a) -> PyPoint {
    const std::size_t n = c.y_m.size();
    if (a >= c.y_m[n - 1]) return {c.p_N_m[n - 1], 0.0};
    // interval i with y_i <= a < y_{i+1}
    const auto it = std::upper_bound(c.y_m.begin(), c.y_m.end(), a);
    const std::size_t i = static_cast<std::size_t>(it - c.y_m.begin()) - 1;
    const double h = c.y_m[i + 1] - c.y_m[i];
    const double t = (a - c.y_m[i]) / h;
    const double t2 = t * t, t3 = t2 * t;
    // cubic Hermite basis and its derivative with respect to t
    const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t;
    const double h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
    const double g00 = 6 * t2 - 6 * t, g10 = 3 * t2 - 4 * t + 1;
    const double g01 = -6 * t2 + 6 * t, g11 = 3 * t2 - 2 * t;
    const double p0 = c.p_N_m[i], p1 = c.p_N_m[i + 1];
    const double m0 = c.dp_dy[i], m1 = c.dp_dy[i + 1];
    return {h00 * p0 + h10 * h * m0 + h01 * p1 + h11 * h * m1,
            (g00 * p0 + g01 * p1) / h + g10 * m0 + g11 * m1};
  });
}

}  // namespace dembeam::beam::py
