// Matlock (1970) soft clay p–y curves (see matlock_clay.hpp).
#include "beam/py/matlock_clay.hpp"

#include <algorithm>
#include <cmath>

namespace dembeam::beam::py {
namespace {

// Backbone for a ≥ y_lin (no small-y segment).
PyPoint raw(const MatlockClayCurve& c, double a) {
  const double pu = c.p_u_N_m, y50 = c.y50_m;
  const double r = std::cbrt(a / y50);
  const double p_cube = 0.5 * pu * r;
  const double t_cube = p_cube / (3.0 * a);  // d/da of 0.5 pu (a/y50)^(1/3)
  if (!c.cyclic) {
    if (a <= 8.0 * y50) return {p_cube, t_cube};
    return {pu, 0.0};
  }
  const double p72 = 0.72 * pu;
  if (a <= 3.0 * y50) {
    if (p_cube < p72) return {p_cube, t_cube};
    return {p72, 0.0};
  }
  if (c.z_over_zr >= 1.0) return {p72, 0.0};
  if (a <= 15.0 * y50) {
    const double slope = -p72 * (1.0 - c.z_over_zr) / (12.0 * y50);
    return {p72 + slope * (a - 3.0 * y50), slope};
  }
  return {p72 * c.z_over_zr, 0.0};
}

}  // namespace

MatlockClayCurve matlock_clay_curve(const MatlockClayPy& spec, double z_m, double D_m,
                                    double sigma_v_eff_Pa, double z_in_layer_m) {
  MatlockClayCurve c;
  const double z = std::max(z_m, 0.0);
  c.cyclic = spec.cyclic;
  c.s_u_Pa = std::max(spec.undrained_strength_Pa + spec.strength_gradient_Pa_m * z_in_layer_m, 0.0);
  c.y50_m = 2.5 * spec.eps50 * D_m;
  c.y_lin_m = std::max(spec.small_y_linear_y50, 1e-9) * c.y50_m;  // > 0: finite tangent at 0
  if (c.s_u_Pa > 0.0) {
    c.N_p = std::min(3.0 + std::max(sigma_v_eff_Pa, 0.0) / c.s_u_Pa + spec.J * z / D_m, 9.0);
    c.z_over_zr = std::min((c.N_p - 3.0) / 6.0, 1.0);
  }
  c.p_u_N_m = c.N_p * c.s_u_Pa * D_m;
  return c;
}

PyPoint backbone(const MatlockClayCurve& c, double y) {
  if (!(c.p_u_N_m > 0.0) || !(c.y50_m > 0.0)) return {0.0, 0.0};
  return odd_extension(y, [&c](double a) -> PyPoint {
    if (a < c.y_lin_m) {
      const double k = raw(c, c.y_lin_m).p / c.y_lin_m;
      return {k * a, k};
    }
    return raw(c, a);
  });
}

}  // namespace dembeam::beam::py
