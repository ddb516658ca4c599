#include "coupling/cells/stand_in_cell.hpp"

#include <cmath>
#include <algorithm>
#include <cstring>

#include "beam/py/factory.hpp"
#include "beam/py/py_curve.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"

namespace dembeam::coupling {

Backbone tanh_backbone(double k0, double p_u) {
  DB_CHECK(k0 > 0.0 && p_u > 0.0, "k0 " << k0 << " p_u " << p_u);
  return [k0, p_u](double y) { return p_u * std::tanh(k0 * y / p_u); };
}

Backbone linear_backbone(double k0) {
  return [k0](double y) { return k0 * y; };
}

Backbone softening_backbone(double p_peak, double y_peak) {
  DB_CHECK(p_peak > 0.0 && y_peak > 0.0, "p_peak " << p_peak << " y_peak " << y_peak);
  return [p_peak, y_peak](double y) { return p_peak * (y / y_peak) * std::exp(1.0 - y / y_peak); };
}

Backbone library_backbone(const beam::py::SoilProfile& soil, double depth_m, double diameter_m) {
  const beam::py::SpringCurve curve = beam::py::make_curve(soil, depth_m, diameter_m);
  return [curve](double y) { return beam::py::backbone(curve, y).p; };
}

StandInCell::StandInCell(Backbone backbone, Path path, double depth_m, double diameter_m,
                         double vertical_stress_Pa, std::string name)
    : backbone_(std::move(backbone)), path_(path), depth_(depth_m), diameter_(diameter_m),
      sigma_v_(vertical_stress_Pa), name_(std::move(name)) {
  DB_CHECK(backbone_ != nullptr && diameter_m > 0.0, "stand-in cell needs a backbone and D > 0");
}

double StandInCell::backbone(double y) const { return y >= 0.0 ? backbone_(y) : -backbone_(-y); }

StandInCell::State StandInCell::advance(const State& from, double y) const {
  State s = from;
  if (path_ == Path::kElastic) {
    s.y = y, s.p = backbone(y), s.dir = y > from.y ? 1.0 : (y < from.y ? -1.0 : from.dir);
    return s;
  }
  if (y == from.y) return s;
  const double dir = y > from.y ? 1.0 : -1.0;
  if (from.dir != 0.0 && dir != from.dir) {  // reversal: a new Masing branch from here
    s.y_r = from.y, s.p_r = from.p, s.on_backbone = 0.0;
  }
  s.dir = dir, s.y = y;
  if (s.on_backbone > 0.5 || dir * y >= s.y_max) {
    // On the backbone, or past the largest excursion: the virgin backbone bounds every branch.
    s.p = backbone(y), s.on_backbone = 1.0;
  } else {
    s.p = s.p_r + 2.0 * backbone(0.5 * (y - s.y_r));
  }
  s.y_max = std::max(s.y_max, std::abs(y));
  return s;
}

CellResponse StandInCell::move_to(double y) {
  CellResponse r;
  if (!std::isfinite(y)) {
    r.status = Status::kRecoverable, r.message = "non-finite target offset";
    r.y_m = s_.y, r.p_N_m = s_.p;
    return r;
  }
  if (y != s_.y) ++mon_.moves;
  s_ = advance(s_, y);
  r.y_m = s_.y, r.p_N_m = s_.p;
  return r;
}

double StandInCell::peek(double y) const { return advance(s_, y).p; }

std::string StandInCell::checkpoint() const {
  std::string blob(sizeof(State), '\0');
  std::memcpy(blob.data(), &s_, sizeof(State));
  return blob;
}

void StandInCell::restore(const std::string& blob) {
  if (blob.size() != sizeof(State))
    throw UserError("stand-in cell checkpoint of " + std::to_string(blob.size()) + " bytes, " +
                        std::to_string(sizeof(State)) + " expected", exit_code::kIo);
  std::memcpy(&s_, blob.data(), sizeof(State));
}

double StandInCell::initial_stiffness_estimate() const {
  const double h = 1e-7 * diameter_;
  return backbone(h) / h;
}

CellFactory stand_in_factory(const beam::py::SoilProfile& soil, StandInCell::Path path) {
  return [soil, path](int, double z, double D) -> std::unique_ptr<LateralCell> {
    return std::make_unique<StandInCell>(library_backbone(soil, z, D), path, z, D,
                                         std::max(beam::py::effective_vertical_stress(soil, z), 1.0),
                                         path == StandInCell::Path::kMasing ? "stand_in_masing"
                                                                            : "stand_in_elastic");
  };
}

}  // namespace dembeam::coupling
