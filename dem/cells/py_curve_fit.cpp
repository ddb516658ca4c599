#include "dem/cells/py_curve_fit.hpp"

#include <cmath>
#include <limits>

namespace dembeam::dem {

double initial_slope(const std::vector<double>& y, const std::vector<double>& p, double window) {
  double syy = 0, syp = 0;
  for (std::size_t i = 0; i < y.size() && i < p.size(); ++i) {
    if (!(y[i] > 0 && y[i] <= window * (1 + 1e-9))) continue;
    syy += y[i] * y[i];
    syp += y[i] * p[i];
  }
  return syy > 0 ? syp / syy : 0.0;
}

double ultimate_resistance(const std::vector<double>& y, const std::vector<double>& p,
                           double y_u, double band) {
  double s = 0;
  int n = 0;
  std::size_t best = 0;
  double dbest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < y.size() && i < p.size(); ++i) {
    if (std::fabs(y[i] - y_u) < dbest) { dbest = std::fabs(y[i] - y_u); best = i; }
    if (band > 0 && y[i] >= y_u - band - 1e-12 && y[i] <= y_u + 1e-12) { s += p[i]; ++n; }
  }
  if (n > 0) return s / n;
  return p.empty() ? 0.0 : p[best];
}

}  // namespace dembeam::dem
