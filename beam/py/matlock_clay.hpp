// Matlock (1970) p–y curves for soft clay below water (OTC 1204):
//   p_u = min((3 + σ'v/s_u + J z/D) s_u D, 9 s_u D)   (σ'v = γ' z for a uniform layer)
//   y50 = 2.5 ε50 D
//   static:  p/p_u = 0.5 (y/y50)^(1/3) for y ≤ 8 y50, p = p_u beyond
//   cyclic:  p/p_u = 0.5 (y/y50)^(1/3) up to 0.72 (reached at 2.986 y50; flat to 3 y50);
//            z ≥ z_r: p = 0.72 p_u beyond 3 y50;
//            z < z_r: linear from 0.72 p_u at 3 y50 to 0.72 p_u z/z_r at 15 y50, constant beyond,
//            with z/z_r = (N_p − 3)/6, N_p = 3 + σ'v/s_u + J z/D (z_r: depth at which N_p = 9;
//            equals 6 s_u D/(γ' D + J s_u) for uniform s_u and γ').
// Infinite initial tangent: below y_lin = small_y_linear_y50 · y50 the curve is replaced by the
// secant p = p(y_lin) y/y_lin (tangent p(y_lin)/y_lin), so p and dp/dy are finite and the curve
// stays continuous; that secant is also the unloading stiffness (py_history.hpp).
#pragma once

#include "beam/py/py_common.hpp"
#include "beam/py/py_spec.hpp"

namespace dembeam::beam::py {

/// Matlock soft clay curve at one depth.
struct MatlockClayCurve {
  double p_u_N_m = 0.0;   ///< ultimate resistance [N/m]
  double y50_m = 0.0;     ///< displacement at p = p_u/2 [m]
  double s_u_Pa = 0.0;    ///< undrained strength at this depth [Pa]
  double N_p = 0.0;       ///< bearing factor p_u/(s_u D), 3 ≤ N_p ≤ 9 [-]
  double z_over_zr = 1.0; ///< z/z_r clamped at 1 [-]
  double y_lin_m = 0.0;   ///< end of the small-y secant segment [m]
  bool cyclic = false;    ///< cyclic (true) or static curve
};

/// Build the curve at depth z [m] for diameter D [m], effective vertical stress sigma_v_eff [Pa]
/// and depth below the top of the layer z_in_layer [m] (s_u = s_u,top + gradient z_in_layer).
MatlockClayCurve matlock_clay_curve(const MatlockClayPy& spec, double z_m, double D_m,
                                    double sigma_v_eff_Pa, double z_in_layer_m);

/// p [N/m], dp/dy [N/m^2] of the Matlock backbone; odd in y.
PyPoint backbone(const MatlockClayCurve& c, double y);

}  // namespace dembeam::beam::py
