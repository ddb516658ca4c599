// Reese, Cox & Koop (1974) p–y curves for sand (OTC 2080; procedure as in the LPILE technical
// manual and Reese & Van Impe 2011):
//   α = φ/2, β = 45° + φ/2, K0 = 0.4, Ka = tan²(45° − φ/2)
//   p_st = σ'v [K0 z tanφ sinβ/(tan(β−φ) cosα) + tanβ/tan(β−φ) (D + z tanβ tanα)
//               + K0 z tanβ (tanφ sinβ − tanα) − Ka D]
//   p_sd = Ka D σ'v (tan⁸β − 1) + K0 D σ'v tanφ tan⁴β,   p_s = min(p_st, p_sd)
//   point u: y_u = 3D/80, p_u = A p_s;  point m: y_m = D/60, p_m = B p_s
//   m–u straight line (slope m = (p_u − p_m)/(y_u − y_m)); parabola p = C y^(1/n) through m
//   tangent to it (n = p_m/(m y_m), C = p_m/y_m^(1/n)); initial line p = k z y, which meets
//   the parabola at y_k = (C/(k z))^(n/(n−1)).
// Intersection rule: p = min(k z y, parabola | m–u line | p_u), i.e. the initial line is used
// up to its first intersection with the rest of the curve; when y_k > y_m the parabola is
// skipped and the line runs into the m–u line (or the plateau). When the parabola degenerates
// (n ≤ 1) the k–m section is the straight line p = p_m y/y_m (the n = 1 limit);
// p_m is capped at p_u.
// (with tan(β−φ) = 1/tanβ, p_st = (C1 z + C2 D) σ'v and p_sd = C3 D σ'v of api_sand.hpp.)
// In a layered profile γ z is replaced by the effective overburden σ'v.
#pragma once

#include "beam/py/py_common.hpp"
#include "beam/py/py_spec.hpp"

namespace dembeam::beam::py {

/// Empirical coefficients of Reese et al. (1974) (COM624P Figs. 3.12–3.13) at z/D:
/// A (p_u = A p_s) and B (p_m = B p_s), static or cyclic.
struct ReeseCoefficients {
  double A = 0.88;  ///< Ā_s or Ā_c: p_u = A p_s [-]
  double B = 0.5;   ///< B̄_s or B̄_c: p_m = B p_s [-]
};

/// Ā and B̄ at z/D (static or cyclic), interpolated linearly in the tabulation of
/// reese_sand.cpp (constant beyond z/D = 5).
ReeseCoefficients reese_coefficients(double z_over_D, bool cyclic);

/// Reese sand curve at one depth.
struct ReeseSandCurve {
  double p_s_N_m = 0.0;  ///< min(p_st, p_sd) [N/m]
  double kz_N_m2 = 0.0;  ///< initial slope k z [N/m^2]
  double y_m_m = 0.0, p_m_N_m = 0.0;  ///< point m
  double y_u_m = 0.0, p_u_N_m = 0.0;  ///< point u (p_u is the ultimate resistance)
  double slope_mu = 0.0;  ///< slope of the m–u line [N/m^2]
  double n = 1.0;         ///< parabola exponent denominator, p = C y^(1/n) [-]; 1 = degenerate (straight line to m)
  double C = 0.0;         ///< parabola coefficient [N/m^(1+1/n)]
  double y_k_m = 0.0;     ///< point k: end of the initial line [m] (0 when the line is never used)
};

/// Build the curve at depth z [m], diameter D [m], effective vertical stress [Pa]; k from φ
/// (same chart fit as API) above/below water when spec.k_N_m3 is NaN.
ReeseSandCurve reese_sand_curve(const ReeseSandPy& spec, double z_m, double D_m,
                                double sigma_v_eff_Pa, bool below_water);

/// p [N/m], dp/dy [N/m^2]; odd in y.
PyPoint backbone(const ReeseSandCurve& c, double y);

}  // namespace dembeam::beam::py
