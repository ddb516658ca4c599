// Unloading/reloading rule of the library springs ("elastic–plastic with the backbone as the
// bounding surface", no Masing scaling):
//
//   Let B(y) be the virgin backbone (odd, B(0) = 0) and k_u the unloading stiffness (the
//   initial tangent; for Matlock clay the secant of the small-y segment; for a table the
//   largest tangent, so that k_u ≥ dB/dy everywhere). From the committed point (y_c, p_c) a
//   trial y gives the elastic predictor
//       p_e = p_c + k_u (y − y_c)
//   which is clamped to the band bounded by the backbone in both directions,
//       L(y) = −B(|y|) ≤ p ≤ U(y) = B(|y|),
//   i.e. p = min(max(p_e, L(y)), U(y)) with the consistent tangent k_u when p = p_e and
//   dU/dy or dL/dy when a bound is active. Virgin loading from the origin therefore follows the
//   backbone exactly (k_u y ≥ B(y)); a reversal unloads elastically with k_u; when the elastic
//   line reaches the mirrored backbone, p follows it (towards 0 at y = 0, a "gap" at the
//   origin), and loading beyond the previous extreme rejoins the virgin backbone. Because
//   k_u ≥ dB/dy, once a bound is hit within a monotone increment it stays active, so the
//   one-step clamp equals the incremental path. A load–unload–reload cycle encloses positive
//   area (dissipated energy > 0). The extremes y_max ≥ 0 ≥ y_min ever reached are recorded
//   (for mobilisation reports). For a linear spring the rule is exactly linear elastic.
#pragma once

#include "beam/py/py_curve.hpp"

namespace dembeam::beam::py {

/// State of one spring; held twice by PySpring (committed / trial).
struct PyHistory {
  double y = 0.0;      ///< deflection of the last accepted point [m]
  double p = 0.0;      ///< resistance at that point [N/m]
  double y_max = 0.0;  ///< largest deflection reached so far (≥ 0) [m]
  double y_min = 0.0;  ///< smallest deflection reached so far (≤ 0) [m]
  bool on_bound = false;  ///< the point lies on the backbone (bound active)
};

/// Pure evaluation of the rule above: p and dp/dy at y from `committed`, new state in *trial.
/// Never modifies `committed`; `trial` may alias nothing else.
PyPoint evaluate(const SpringCurve& curve, double y, const PyHistory& committed, PyHistory* trial);

}  // namespace dembeam::beam::py
