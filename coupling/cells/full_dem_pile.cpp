#include "coupling/cells/full_dem_pile.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "beam/pile_mesh.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"

namespace dembeam::coupling {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Depths of the embedded segments' centres below the pile's ground level (the body's top H,
/// where the levelled body's ground is).
std::vector<double> segment_depths(const dem::SoilBodySpec& s) {
  const std::vector<double> z = dem::equal_segments(s.height_m() - s.embedded_m, s.height_m(), s.segments);
  std::vector<double> d;
  for (int k = 0; k < s.segments; ++k)
    d.push_back(s.height_m() - 0.5 * (z[static_cast<std::size_t>(k)] + z[static_cast<std::size_t>(k) + 1]));
  return d;
}

}  // namespace

void bind_segments(const beam::PileMesh& mesh, const dem::SoilBodySpec& body_spec,
                   std::vector<int>* station, std::vector<double>* weight_m) {
  *station = bind_to_stations(mesh, segment_depths(body_spec));
  weight_m->clear();
  for (int s : *station) weight_m->push_back(mesh.stations[static_cast<std::size_t>(s)].weight_m);
}

FullDemPileExecutor::FullDemPileExecutor(dem::SoilBody body, const BodyMoveControl& ctrl,
                                         std::vector<double> station_weight_m)
    : body_(std::move(body)), ctrl_(ctrl), w_(std::move(station_weight_m)) {
  const dem::SoilBodySpec& s = body_.spec();
  n_ = s.segments;
  DB_CHECK(static_cast<int>(w_.size()) == n_, "station weights " << w_.size() << " for " << n_ << " segments");
  dem::Engine& e = body_.engine();
  const double D = s.pile_diameter_m;
  const double d_mean = 0.5 * (s.gravel.d_min + s.gravel.d_max) * s.grain_multiplier;
  // push speed from the inertial-number bound at the reference stress (as the cells' rule)
  speed_ = ctrl_.inertial_number_max * D * std::sqrt(s.reference_stress_Pa() / s.gravel.density) / d_mean;
  // at-rest forces: relaxed once more at zero offset, the same procedure as every evaluation
  start_ = e.checkpoint();
  std::string why;
  const std::vector<double> zero(static_cast<std::size_t>(n_), 0.0);
  Status st = move_and_relax(zero, &why);
  if (st != Status::kOk) {
    failure_ = "relaxation at rest failed: " + why;
    return;
  }
  for (int k = 0; k < n_; ++k) f0_.push_back(body_.pile().force(e, k)[0]);
  // stiffness probe: every segment moved by the probe offset from the at-rest state
  const double probe = ctrl_.probe_m > 0 ? ctrl_.probe_m : 0.002 * D;
  e.restore(start_);
  st = move_and_relax(std::vector<double>(static_cast<std::size_t>(n_), probe), &why);
  if (st != Status::kOk) {
    failure_ = "stiffness probe failed: " + why;
    return;
  }
  const std::vector<double> depth = segment_depths(s);
  for (int k = 0; k < n_; ++k) {
    k_probe_.push_back(std::max(0.0, p_per_length_N_m(k)) / probe);
    CellInfo ci;
    ci.depth_m = depth[static_cast<std::size_t>(k)];
    ci.diameter_m = D;
    ci.vertical_stress_Pa = s.unit_weight() * ci.depth_m;
    // the lumped station carries h_k / w_s times the per-length reaction
    ci.k0_N_m2 = k_probe_.back() * height_m(k) / w_[static_cast<std::size_t>(k)];
    ci.name = "segment" + std::to_string(k);
    info_.push_back(ci);
  }
  e.restore(start_);
}

double FullDemPileExecutor::height_m(int k) const {
  const dem::CylinderWall& w = body_.pile().segment(body_.engine(), k);
  return w.z_max - w.z_min;
}

double FullDemPileExecutor::reaction_N(int k) const {
  return body_.pile().force(body_.engine(), k)[0] - f0_[static_cast<std::size_t>(k)];
}

double FullDemPileExecutor::p_per_length_N_m(int k) const {
  const double f0 = f0_.empty() ? body_.pile().force(body_.engine(), k)[0] : f0_[static_cast<std::size_t>(k)];
  return 2.0 * (f0 - body_.pile().force(body_.engine(), k)[0]) / height_m(k);  // +0 at rest
}

Status FullDemPileExecutor::move_and_relax(const std::vector<double>& x, std::string* message) {
  // all segments from their current offsets to x at once (the stick-up segment, if any, with
  // the top embedded one), each at constant speed, the fastest at speed_; then held and relaxed
  dem::Engine& e = body_.engine();
  const dem::SegmentedPile& pile = body_.pile();
  const int all = pile.size();
  auto target = [&](int k) { return x[static_cast<std::size_t>(std::min(k, n_ - 1))]; };
  double dmax = 0.0;
  for (int k = 0; k < all; ++k) dmax = std::max(dmax, std::fabs(target(k) - pile.offset(e, k)[0]));
  const double dt = e.dt();
  const std::int64_t steps = dmax > 0 ? static_cast<std::int64_t>(std::ceil(dmax / (speed_ * dt))) : 0;
  dem::StepReport r;
  if (steps > 0) {
    for (int k = 0; k < all; ++k)
      pile.set_velocity(e, k, {(target(k) - pile.offset(e, k)[0]) / (static_cast<double>(steps) * dt), 0.0});
    r = e.advance(steps);
    move_steps_ += steps;
    for (int k = 0; k < all; ++k) {
      pile.set_velocity(e, k, {0.0, 0.0});
      pile.set_offset(e, k, {target(k), pile.offset(e, k)[1]});  // exact end point
    }
  }
  for (std::int64_t s = 0; r.ok() && s < ctrl_.relax_max_steps; s += 100) {
    r = e.advance(100);
    relax_steps_ += 100;
    if (r.ok() && e.monitors().unbalanced_force_ratio < ctrl_.relax_ufr) break;
  }
  if (!r.ok()) {
    if (message) *message = r.cause;
    return Status::kFatal;
  }
  ++moves_;
  return Status::kOk;
}

void FullDemPileExecutor::begin_step() { start_ = body_.engine().checkpoint(); }

Status FullDemPileExecutor::evaluate(const std::vector<double>& y_m, std::vector<double>* p_N_m,
                                     std::string* message) {
  DB_CHECK(static_cast<int>(y_m.size()) == n_, "offsets " << y_m.size() << " for " << n_ << " segments");
  const auto t0 = std::chrono::steady_clock::now();
  p_N_m->assign(static_cast<std::size_t>(n_), 0.0);
  // an iterate beyond the move bound is refused before the body moves (recoverable: the step
  // is cut back), never driven into the grains
  const dem::SegmentedPile& pile = body_.pile();
  double move = 0.0;
  body_.engine().restore(start_);
  for (int k = 0; k < n_; ++k)
    move = std::max(move, std::fabs(y_m[static_cast<std::size_t>(k)] - pile.offset(body_.engine(), k)[0]));
  const double bound = ctrl_.max_move_D * body_.spec().pile_diameter_m;
  if (ctrl_.max_move_D > 0 && !(move <= bound)) {
    if (message) {
      std::ostringstream os;
      os << "iterate moves a segment by " << move << " m from the step start, beyond the bound max_move_D x D = "
         << bound << " m";
      *message = os.str();
    }
    ++refused_;
    wall_s_ = seconds_since(t0);
    return Status::kRecoverable;
  }
  const Status st = move_and_relax(y_m, message);
  if (st == Status::kOk)
    for (int k = 0; k < n_; ++k)  // lumped at the bound station (see the header)
      (*p_N_m)[static_cast<std::size_t>(k)] = p_per_length_N_m(k) * height_m(k) / w_[static_cast<std::size_t>(k)];
  wall_s_ = seconds_since(t0);
  return st;
}

void FullDemPileExecutor::restore_step() { body_.engine().restore(start_); }

std::string FullDemPileExecutor::checkpoint(int c) { return c == 0 ? body_.engine().checkpoint() : std::string(); }
std::string FullDemPileExecutor::step_start(int c) { return c == 0 ? start_ : std::string(); }
void FullDemPileExecutor::set_state(int c, const std::string& blob) {
  if (c == 0) body_.engine().restore(blob);
}

std::vector<CellMonitors> FullDemPileExecutor::monitors() {
  const dem::Monitors m = body_.engine().monitors(body_.spec().box().volume());
  CellMonitors cm;
  cm.porosity = body_.report().porosity;
  cm.coordination = m.coordination;
  cm.unbalanced_force_ratio = m.unbalanced_force_ratio;
  cm.inertial_number = m.inertial_number;
  cm.moves = moves_;
  cm.steps = body_.engine().counters().steps;
  return std::vector<CellMonitors>(static_cast<std::size_t>(n_), cm);
}

SchemeBSpec FullDemPileSpec::default_coupling() {
  SchemeBSpec s;
  s.tol_displacement = 1e-3;
  s.tol_force = 1e-2;
  s.max_iterations = 30;
  s.max_cutbacks = 3;
  s.acceleration.max_update_ratio = 5.0;  // noisy DEM secants: no update beyond 5 plain steps
  return s;
}

std::vector<Problem> FullDemPileSpec::validate() const {
  std::vector<Problem> out = body.validate("body");
  const auto num = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  const beam::PileSpec& p = analysis.pile;
  if (std::fabs(p.embedded_length() - body.embedded_m) > 1e-9 * body.embedded_m)
    out.push_back(Problem::of("body.embedded_m", num(body.embedded_m),
                              "must equal the pile's embedded length " + num(p.embedded_length()) + " m"));
  for (const beam::SectionSpec& sc : p.sections)
    if (std::fabs(sc.diameter_m - body.pile_diameter_m) > 1e-12)
      out.push_back(Problem::of("body.pile_diameter_m", num(body.pile_diameter_m),
                                "must equal every section's diameter (" + num(sc.diameter_m) + " m)"));
  if (body.stick_up_m > 0 && std::fabs(body.stick_up_m - p.stick_up_m) > 1e-12)
    out.push_back(Problem::of("body.stick_up_m", num(body.stick_up_m),
                              "must be 0 or the pile's stick-up " + num(p.stick_up_m) + " m"));
  return out;
}

std::unique_ptr<FullDemPileExecutor> prepare_full_dem_pile(const FullDemPileSpec& spec, int threads,
                                                           FullDemPileResult* res) {
  const std::vector<Problem> pr = spec.validate();
  if (!pr.empty()) throw UserError("invalid full 3-D DEM pile:\n" + format_problems(pr), exit_code::kBadInput);
  dem::SoilBodySpec bs = spec.body;
  bs.threads = threads;
  dem::SoilBody body = dem::SoilBody::build(bs, spec.seed);
  res->body = body.report();
  if (!res->body.step.ok() || !res->body.settled) {
    res->coupling.complete = false;
    res->coupling.status = beam::PathStatus::kFatal;
    res->coupling.message = "soil body preparation failed: " +
                            (res->body.step.ok() ? std::string("not settled (unbalanced-force ratio ") +
                                                       std::to_string(res->body.ufr) + ")"
                                                 : res->body.step.cause);
    return nullptr;
  }
  const beam::PileMesh mesh = beam::build_pile_mesh(spec.analysis.pile);
  std::vector<int> station;
  std::vector<double> weight;
  bind_segments(mesh, bs, &station, &weight);
  auto exec = std::make_unique<FullDemPileExecutor>(std::move(body), spec.move, weight);
  if (!exec->failure().empty()) {
    res->coupling.complete = false;
    res->coupling.status = beam::PathStatus::kFatal;
    res->coupling.message = "soil body: " + exec->failure();
    return nullptr;
  }
  return exec;
}

void collect_segments(const FullDemPileExecutor& exec, FullDemPileResult* res) {
  res->segment_depth_m.clear(), res->segment_height_m.clear(), res->segment_p_N_m.clear();
  for (int k = 0; k < exec.cells(); ++k) {
    res->segment_depth_m.push_back(exec.info()[static_cast<std::size_t>(k)].depth_m);
    res->segment_height_m.push_back(exec.height_m(k));
    std::vector<double> pk;
    if (static_cast<std::size_t>(k) < res->coupling.cell_p.size())
      for (double p : res->coupling.cell_p[static_cast<std::size_t>(k)])
        pk.push_back(p * exec.station_weight_m(k) / exec.height_m(k));
    res->segment_p_N_m.push_back(std::move(pk));
  }
}

FullDemPileResult run_full_dem_pile(const FullDemPileSpec& spec, int threads,
                                    std::unique_ptr<FullDemPileExecutor>* keep) {
  FullDemPileResult res;
  std::unique_ptr<FullDemPileExecutor> exec = prepare_full_dem_pile(spec, threads, &res);
  if (!exec) return res;
  res.coupling = run_scheme_b(spec.analysis, *exec, nullptr, spec.coupling);
  collect_segments(*exec, &res);
  if (keep) *keep = std::move(exec);
  return res;
}

}  // namespace dembeam::coupling
