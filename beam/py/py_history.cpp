// Bounding-backbone unloading rule (see py_history.hpp).
#include "beam/py/py_history.hpp"

#include <algorithm>
#include <cmath>

namespace dembeam::beam::py {

PyPoint evaluate(const SpringCurve& curve, double y, const PyHistory& committed, PyHistory* trial) {
  const double k = curve.unloading_stiffness;
  const double pe = committed.p + k * (y - committed.y);
  // Upper bound U(y) = B(|y|), lower bound L(y) = −B(|y|); B(|y|) = |B(y)| since B is odd.
  const PyPoint b = backbone(curve, std::abs(y));
  const double s = (y < 0.0) ? -1.0 : 1.0;  // d|y|/dy
  PyPoint r{pe, k};
  bool bound = false;
  if (pe >= b.p) {
    r = {b.p, s * b.dp_dy};
    bound = true;
  } else if (pe <= -b.p) {
    r = {-b.p, -s * b.dp_dy};
    bound = true;
  }
  if (trial != nullptr) {
    trial->y = y;
    trial->p = r.p;
    trial->y_max = std::max(committed.y_max, y);
    trial->y_min = std::min(committed.y_min, y);
    trial->on_bound = bound;
  }
  return r;
}

}  // namespace dembeam::beam::py
