// What the seed reads off a computed p–y curve (seed §3.2): the initial modulus of subgrade
// reaction (initial slope, fitted over a stated window) and the ultimate resistance p_u, "the
// lateral resistance at a large pile displacement of 0.1 m" (§3.2.2).
#pragma once

#include <vector>

namespace dembeam::dem {

/// Initial slope k_py = dp/dy [N/m²]: least squares through the origin over the samples with
/// 0 < y ≤ window_m (the fitting window is reported with the value). 0 when no sample fits.
double initial_slope(const std::vector<double>& y_m, const std::vector<double>& p_N_m,
                     double window_m);
/// p_u [N/m]: mean p over the samples with y_u − band ≤ y ≤ y_u (noise averaged; band = 0:
/// the sample nearest y_u).
double ultimate_resistance(const std::vector<double>& y_m, const std::vector<double>& p_N_m,
                           double y_u_m, double band_m);

}  // namespace dembeam::dem
