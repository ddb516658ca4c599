// Linear (Winkler) p–y spring: p = E_s(z) y with E_s = modulus + gradient z. Hetényi (1946)
// beams on elastic foundation (gradient 0) and Matlock & Reese (1960) soils (modulus 0).
#pragma once

#include "beam/py/py_common.hpp"
#include "beam/py/py_spec.hpp"

namespace dembeam::beam::py {

/// Linear spring at one depth.
struct LinearCurve {
  double E_s_N_m2 = 0.0;  ///< subgrade modulus E_s = dp/dy [N/m^2]
};

/// Build the linear curve at depth z [m] below ground: E_s = modulus + gradient z.
LinearCurve linear_curve(const LinearPy& spec, double z_m);

/// p = E_s y [N/m], dp/dy = E_s [N/m^2]; valid for y of either sign.
inline PyPoint backbone(const LinearCurve& c, double y) { return {c.E_s_N_m2 * y, c.E_s_N_m2}; }

}  // namespace dembeam::beam::py
