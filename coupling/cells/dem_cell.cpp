#include "coupling/cells/dem_cell.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "dem/cells/cell_common.hpp"

namespace dembeam::coupling {

QuasiStaticCheck check_push(const dem::PushReport& r, const DemCellOptions& o) {
  QuasiStaticCheck q;
  if (!r.ok()) {
    q.status = Status::kFatal;
    q.message = "DEM guard fired: " + r.step.cause;
    return q;
  }
  const double i_flag = o.inertial_flag_factor * o.push.inertial_number_max;
  if (r.inertial_number > i_flag) {
    std::ostringstream os;
    os << "pushed too fast: inertial number " << r.inertial_number << " > " << i_flag
       << " (not quasi-static; lower the pile speed / inertial_number_max)";
    q.status = Status::kRecoverable, q.message = os.str();
    return q;
  }
  if (o.require_relaxed && o.push.relax && !r.relaxed) {
    std::ostringstream os;
    os << "relaxation did not reach ufr " << o.push.relax_ufr << " (ufr " << r.ufr << ")";
    q.status = Status::kRecoverable, q.message = os.str();
  }
  return q;
}

DemCell::DemCell(dem::PileSegmentCell cell, DemCellOptions options, double k0_estimate)
    : cell_(std::move(cell)), opt_(options), k0_(k0_estimate) {}

CellResponse DemCell::move_to(double y) {
  CellResponse out;
  if (y == cell_.y_m()) {
    out.y_m = cell_.y_m(), out.p_N_m = cell_.p_N_m();
    return out;
  }
  const auto t0 = std::chrono::steady_clock::now();
  last_ = cell_.push_to(y, opt_.push);
  mon_.work_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++mon_.moves;
  mon_.steps += last_.steps;
  const QuasiStaticCheck q = check_push(last_, opt_);
  out.status = q.status, out.message = q.message;
  out.y_m = last_.y_m, out.p_N_m = last_.p_N_m;
  return out;
}

std::string DemCell::checkpoint() const {
  dem::BlobWriter w;
  w.str("dembeam-dem-cell-1");
  w.f64(last_.inertial_number), w.f64(last_.ufr), w.i64(last_.relaxed ? 1 : 0);
  w.str(cell_.checkpoint());
  return w.b;
}

void DemCell::restore(const std::string& blob) {
  dem::BlobReader r{blob};
  if (r.str() != "dembeam-dem-cell-1") throw UserError("not a DEM-cell checkpoint", exit_code::kIo);
  last_.inertial_number = r.f64(), last_.ufr = r.f64(), last_.relaxed = r.i64() != 0;
  const std::string cell = r.str();
  r.finish();
  cell_.restore(cell);
}

void DemCell::set_threads(int threads) {
  // PileSegmentCell exposes its engine read-only; the engine object itself is not const (the
  // cell owns it through a unique_ptr), and the thread count is not part of the physical state
  // (not in checkpoints; trajectories are bit-identical for any count, dem/engine.hpp).
  const_cast<dem::Engine&>(cell_.engine()).set_threads(std::max(threads, 1));
}

CellMonitors DemCell::monitors() const {
  CellMonitors m = mon_;
  const dem::CellMonitors d = cell_.monitors();
  m.porosity = d.porosity, m.coordination = d.coordination, m.unbalanced_force_ratio = d.ufr;
  m.inertial_number = last_.inertial_number;
  m.p0_N_m = cell_.p0_N_m(), m.p0_noise_N_m = cell_.p0_noise_N_m();
  return m;
}

CellFactory dem_cell_factory(dem::PileCellSpec base, std::shared_ptr<const dem::CellPacking> packing,
                             DemCellOptions options, std::function<double(double, double)> k0_of_depth) {
  DB_CHECK(packing != nullptr, "dem_cell_factory needs a packing");
  return [base, packing, options, k0_of_depth](int, double z, double D) -> std::unique_ptr<LateralCell> {
    const dem::PileCellSpec s = base.at_depth(z);
    DB_CHECK(std::abs(D - s.pile_diameter_m) <= 1e-12 * D, "cell diameter " << s.pile_diameter_m << " vs pile " << D);
    dem::PileSegmentCell cell = dem::PileSegmentCell::from_packing(s, *packing);
    return std::make_unique<DemCell>(std::move(cell), options, k0_of_depth(z, D));
  };
}

}  // namespace dembeam::coupling
