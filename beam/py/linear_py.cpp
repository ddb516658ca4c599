// Linear p–y spring (see linear_py.hpp).
#include "beam/py/linear_py.hpp"

namespace dembeam::beam::py {

LinearCurve linear_curve(const LinearPy& spec, double z_m) {
  return {spec.modulus_N_m2 + spec.modulus_gradient_N_m3 * z_m};
}

}  // namespace dembeam::beam::py
