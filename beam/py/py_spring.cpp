// PySpring (see py_spring.hpp).
#include "beam/py/py_spring.hpp"

#include <cmath>
#include <utility>

namespace dembeam::beam::py {

PySpring::PySpring(SpringCurve curve) : curve_(std::move(curve)) {}

Status PySpring::trial(double y, SoilResponse* out) {
  if (!std::isfinite(y)) return Status::kRecoverable;
  const PyPoint r = evaluate(curve_, y, committed_, &trial_);
  if (out != nullptr) *out = r;
  return Status::kOk;
}

void PySpring::commit() { committed_ = trial_; }

void PySpring::revert() { trial_ = committed_; }

std::string_view PySpring::name() const { return curve_name(curve_.curve); }

double PySpring::reference_displacement() const {
  return curve_reference_displacement(curve_.curve);
}

double PySpring::ultimate_resistance() const {
  const double u = curve_ultimate(curve_.curve);
  return std::isinf(u) ? u : curve_.p_multiplier * u;
}

double PySpring::initial_stiffness() const {
  return curve_.p_multiplier * curve_initial_tangent(curve_.curve);
}

std::unique_ptr<SoilReaction> PySpring::fresh_copy() const {
  return std::make_unique<PySpring>(curve_);
}

}  // namespace dembeam::beam::py
