// API RP 2A-WSD (2000) sand p–y curves (see api_sand.hpp for equations and sources).
#include "beam/py/api_sand.hpp"

#include <algorithm>
#include <cmath>

namespace dembeam::beam::py {

ApiCoefficients api_coefficients(double friction_angle_deg) {
  constexpr double K0 = 0.4;
  const double phi = deg2rad(friction_angle_deg);
  const double alpha = phi / 2.0;
  const double beta = kPi / 4.0 + phi / 2.0;
  const double t = std::tan(kPi / 4.0 - phi / 2.0);
  const double Ka = t * t;
  const double Kp = 1.0 / Ka;
  ApiCoefficients c;
  c.C1 = std::tan(beta) *
         (Kp * std::tan(alpha) +
          K0 * (std::tan(phi) * std::sin(beta) * (1.0 / std::cos(alpha) + 1.0) - std::tan(alpha)));
  c.C2 = Kp - Ka;
  c.C3 = Kp * Kp * (Kp + K0 * std::tan(phi)) - Ka;
  return c;
}

double api_k_from_phi_N_m3(double friction_angle_deg, bool below_water) {
  const double p = friction_angle_deg;
  const double k_kN = below_water ? 197.8 * p * p - 10232.0 * p + 136820.0
                                  : 215.3 * p * p - 8232.0 * p + 63657.0;
  return std::max(k_kN, 5400.0) * kN;
}

ApiSandCurve api_sand_curve(const ApiSandPy& spec, double z_m, double D_m, double sigma_v_eff_Pa,
                            bool below_water) {
  ApiSandCurve c;
  const double z = std::max(z_m, 0.0);
  const double sv = std::max(sigma_v_eff_Pa, 0.0);
  c.coeff = api_coefficients(spec.friction_angle_deg);
  c.p_us_N_m = (c.coeff.C1 * z + c.coeff.C2 * D_m) * sv;
  c.p_ud_N_m = c.coeff.C3 * D_m * sv;
  c.p_u_N_m = std::min(c.p_us_N_m, c.p_ud_N_m);
  c.A = spec.cyclic ? 0.9 : std::max(3.0 - 0.8 * z / D_m, 0.9);
  c.k_N_m3 = std::isnan(spec.k_N_m3) ? api_k_from_phi_N_m3(spec.friction_angle_deg, below_water)
                                     : spec.k_N_m3;
  c.E0_N_m2 = c.k_N_m3 * z;
  return c;
}

PyPoint backbone(const ApiSandCurve& c, double y) {
  const double Apu = c.A * c.p_u_N_m;
  if (!(Apu > 0.0) || !(c.E0_N_m2 > 0.0)) return {0.0, 0.0};
  const double x = c.E0_N_m2 * y / Apu;
  const double th = std::tanh(x);
  // sech² = 1 - tanh², exact enough and never overflows.
  return {Apu * th, c.E0_N_m2 * (1.0 - th * th)};
}

}  // namespace dembeam::beam::py
