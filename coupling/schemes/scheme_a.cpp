#include "coupling/schemes/scheme_a.hpp"


#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "beam/py/factory.hpp"
#include "coupling/cells/nested_parallel.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/table_writer.hpp"
#include "dem/cells/cell_common.hpp"

namespace dembeam::coupling {
namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

double CurveGrid::point(int k) const {
  double y = 0.0, s = first_step_D;
  for (int j = 0; j < k; ++j) y += std::min(s, max_step_D), s *= growth;
  return y;
}

CellCurveCache::CellCurveCache(std::unique_ptr<LateralCell> cell, CurveGrid grid)
    : cell_(std::move(cell)), grid_(grid) {
  DB_CHECK(cell_ != nullptr, "cache without a cell");
  DB_CHECK(grid_.first_step_D > 0 && grid_.growth >= 1 && grid_.max_step_D > 0 && grid_.limit_D > 0,
           "bad curve grid");
}

Status CellCurveCache::extend_to(double y_m) {
  const double D = cell_->diameter_m();
  if (y_m <= known_y()) return Status::kOk;
  if (y_m > grid_.limit_D * D * (1.0 + 1e-12)) return Status::kRecoverable;
  const auto t0 = std::chrono::steady_clock::now();
  Status st = Status::kOk;
  while (known_y() < y_m) {
    const double next = grid_.point(static_cast<int>(y_.size())) * D;
    if (next > grid_.limit_D * D * (1.0 + 1e-12) && known_y() >= grid_.limit_D * D * (1 - 1e-12)) {
      st = Status::kRecoverable;
      break;
    }
    const CellResponse r = cell_->move_to(std::min(next, grid_.limit_D * D));
    ++moves_;
    if (!r.ok()) {
      st = r.status;
      break;
    }
    y_.push_back(r.y_m);
    p_.push_back(r.p_N_m);
  }
  wall_s_ += seconds_since(t0);
  rebuild_curve();
  return st;
}

double CellCurveCache::final_target(double y_m) const {
  const double D = cell_->diameter_m();
  if (y_m > grid_.limit_D * D * (1.0 + 1e-12)) return std::numeric_limits<double>::infinity();
  int k = 0;
  while (grid_.point(k) * D < y_m) ++k;
  return std::min(grid_.point(k + 1) * D, grid_.limit_D * D);
}

Status CellCurveCache::ensure(double y_m, bool is_request) {
  if (is_request) note_request(y_m);
  const double target = final_target(y_m);
  if (!std::isfinite(target)) return Status::kRecoverable;
  if (target <= known_y()) return Status::kOk;
  return extend_to(target);
}

CurveSet::CurveSet(std::vector<std::unique_ptr<LateralCell>> cells, CurveGrid grid) {
  DB_CHECK(!cells.empty(), "a curve set needs at least one cell");
  for (auto& c : cells) {
    DB_CHECK(depths_.empty() || c->depth_m() > depths_.back(), "cell depths must increase");
    depths_.push_back(c->depth_m());
    caches_.push_back(std::make_shared<CellCurveCache>(std::move(c), grid));
  }
  // First grid point of every cell: the curves are defined from the start.
  std::vector<double> first(caches_.size());
  for (std::size_t c = 0; c < caches_.size(); ++c) first[c] = grid.point(1) * caches_[c]->cell().diameter_m();
  extend_all(first, 0);
}

CurveSet::CurveSet(std::vector<std::shared_ptr<CellCurveCache>> caches, std::shared_ptr<CurveHost> host)
    : caches_(std::move(caches)), host_(std::move(host)) {
  DB_CHECK(!caches_.empty(), "a curve set needs at least one cell");
  DB_CHECK(host_ != nullptr, "a hosted curve set needs its host");
  for (const auto& c : caches_) {
    DB_CHECK(depths_.empty() || c->cell().depth_m() > depths_.back(), "cell depths must increase");
    depths_.push_back(c->cell().depth_m());
  }
  // First grid point of every cell, as the constructor from cells.
  std::vector<double> first(caches_.size());
  for (std::size_t c = 0; c < caches_.size(); ++c) first[c] = caches_[c]->grid().point(1) * caches_[c]->cell().diameter_m();
  extend_all(first, 0);
}

Status CurveSet::ensure_cell(int c, double y_m, bool is_request) {
  CellCurveCache& cc = *caches_[c];
  if (!host_) return cc.ensure(y_m, is_request);
  // CellCurveCache::ensure, with the move made where the cell lives.
  if (is_request) cc.note_request(y_m);
  const double target = cc.final_target(y_m);
  if (!std::isfinite(target)) return Status::kRecoverable;
  if (target <= cc.known_y()) return Status::kOk;
  return host_->extend_to({c}, {target}).front();
}

CellMonitors CurveSet::live_monitors(int c) const {
  return host_ ? host_->monitors(c) : caches_[c]->cell().monitors();
}

CellMonitors CurveSet::monitors(int c) const {
  const CellMonitors m = live_monitors(c);
  return carry_.empty() ? m : carry_[c].apply(m);
}

CurveSet::CurveSet(std::vector<std::shared_ptr<CellCurveCache>> caches) : caches_(std::move(caches)) {
  DB_CHECK(!caches_.empty(), "a curve set needs at least one cell");
  std::sort(caches_.begin(), caches_.end(),
            [](const auto& a, const auto& b) { return a->cell().depth_m() < b->cell().depth_m(); });
  for (const auto& c : caches_) {
    DB_CHECK(depths_.empty() || c->cell().depth_m() > depths_.back(), "cell depths must increase");
    depths_.push_back(c->cell().depth_m());
  }
}

Status CurveSet::evaluate(double z_m, const Normalisation& st, double y_m, CurvePoint* out) {
  const DepthWeight w = depth_weight(depths_, z_m);
  const double yh = st.y_hat(std::abs(y_m));
  double f = 0.0, df = 0.0;
  for (int k = 0; k < (w.a == w.b ? 1 : 2); ++k) {
    const int c = k == 0 ? w.a : w.b;
    const double wt = w.a == w.b ? 1.0 : (k == 0 ? 1.0 - w.t : w.t);
    CellCurveCache& cc = *caches_[c];
    const double y_cell = yh * cc.cell().diameter_m();
    {
      std::lock_guard<std::mutex> lock(cc.mutex());
      if (dry_ && cc.normalised().empty()) {
        // No curve yet (a cache made outside a CurveSet constructor): its first points are
        // needed whatever the look-ahead says.
        const long m0 = cc.moves();
        const Status s = ensure_cell(c, std::min(y_cell, cc.final_target(0.0)), false);
        lazy_moves_ += cc.moves() - m0;
        if (s != Status::kOk) return s;
      }
      if (dry_) {
        const double target = cc.final_target(y_cell);
        if (!std::isfinite(target)) return Status::kRecoverable;  // as the real evaluation
        if (target > cc.known_y()) demand_[c] = std::max(demand_[c], target);
      } else {
        const long m0 = cc.moves();
        const Status s = ensure_cell(c, y_cell, true);
        lazy_moves_ += cc.moves() - m0;
        if (s != Status::kOk) return s;
      }
    }
    const CurvePoint cp = cc.normalised().eval(yh);
    const double sc = scale_.empty() ? 1.0 : scale_[c];
    f += wt * sc * cp.f, df += wt * sc * cp.df;
  }
  const double sgn = y_m < 0.0 ? -1.0 : 1.0;
  out->f = sgn * st.p(f);
  out->df = st.sigma_v_Pa * df;  // d(σ D p̂(y/D))/dy = σ dp̂/dŷ
  return Status::kOk;
}

Status CurveSet::extend_all(const std::vector<double>& targets, int threads) {
  DB_CHECK(targets.size() == caches_.size(), "one target per cell");
  std::vector<int> todo;
  for (int c = 0; c < cells(); ++c)
    if (targets[c] > caches_[c]->known_y()) todo.push_back(c);
  if (todo.empty()) return Status::kOk;
  const int n = static_cast<int>(todo.size());
  std::vector<Status> st(n, Status::kOk);
  if (host_) {
    // CellCurveCache::ensure(target, false) of every cell, the moves made together where the
    // cells live (the host's own threads across and inside its cells).
    std::vector<int> work, at;
    std::vector<double> finals;
    for (int k = 0; k < n; ++k) {
      const CellCurveCache& cc = *caches_[todo[k]];
      const double target = cc.final_target(targets[todo[k]]);
      if (!std::isfinite(target)) st[k] = Status::kRecoverable;
      else if (target > cc.known_y()) work.push_back(todo[k]), at.push_back(k), finals.push_back(target);
    }
    if (!work.empty()) {
      const std::vector<Status> ws = host_->extend_to(work, finals);
      for (std::size_t i = 0; i < work.size(); ++i) st[at[i]] = ws[i];
    }
    for (Status s : st)
      if (s != Status::kOk) return s;
    return Status::kOk;
  }
  // Threads across the cells and inside each (coupling/cells/nested_parallel.hpp): which thread runs
  // which cell, and with how many inner threads, does not change any cell's result.
  for_each_nested(n, threads, [&](int k, int inside) {
    CellCurveCache& cc = *caches_[todo[k]];
    std::lock_guard<std::mutex> lock(cc.mutex());
    cc.cell().set_threads(inside);
    st[k] = cc.ensure(targets[todo[k]], false);
    cc.cell().set_threads(1);
  });
  for (Status s : st)
    if (s != Status::kOk) return s;
  return Status::kOk;
}

void CurveSet::begin_dry() {
  dry_ = true;
  demand_.assign(caches_.size(), 0.0);
}

void CurveSet::set_scales(std::vector<double> scales) {
  DB_CHECK(scales.empty() || scales.size() == caches_.size(), "one scale per cell, or none");
  scale_ = std::move(scales);
}

std::vector<double> CurveSet::end_dry() {
  dry_ = false;
  return demand_;
}

long CurveSet::total_moves() const {
  long m = 0;
  for (const auto& c : caches_) m += c->moves();
  return m;
}

CachedCurveSpring::CachedCurveSpring(std::shared_ptr<CurveSet> set, double z_m, Normalisation station)
    : set_(std::move(set)), z_(z_m), norm_(station) {}

Status CachedCurveSpring::trial(double y, beam::SoilResponse* out) {
  if (!std::isfinite(y)) return Status::kRecoverable;
  CurvePoint cp;
  const Status s = set_->evaluate(z_, norm_, y, &cp);
  if (s != Status::kOk) return s;
  *out = {cp.f, cp.df};
  return Status::kOk;
}

double CachedCurveSpring::initial_stiffness() const {
  CurvePoint cp;
  set_->evaluate(z_, norm_, 0.0, &cp);
  return cp.df;
}

std::unique_ptr<beam::SoilReaction> CachedCurveSpring::fresh_copy() const {
  return std::make_unique<CachedCurveSpring>(set_, z_, norm_);
}

std::string CellCurveCache::save(const CellCounters& counters) const {
  return save_with_cell(cell_->checkpoint(), counters);
}

std::string CellCurveCache::save_with_cell(const std::string& cell_blob, const CellCounters& counters) const {
  dem::BlobWriter w;
  w.f64(cell_->depth_m());
  w.i64(static_cast<std::int64_t>(y_.size()));
  for (std::size_t i = 0; i < y_.size(); ++i) w.f64(y_[i]), w.f64(p_[i]);
  w.f64(requested_);
  w.i64(moves_);
  put_counters(w, counters);
  w.str(cell_blob);
  return w.b;
}

std::string CellCurveCache::points() const {
  dem::BlobWriter w;
  w.i64(static_cast<std::int64_t>(y_.size()));
  for (std::size_t i = 0; i < y_.size(); ++i) w.f64(y_[i]), w.f64(p_[i]);
  w.i64(moves_);
  w.f64(wall_s_);
  return w.b;
}

void CellCurveCache::set_points(const std::string& blob) {
  dem::BlobReader r{blob};
  const std::int64_t n = r.i64();
  DB_CHECK(n >= 1 && n <= 1000000, "cell points: corrupt point count " << n);
  y_.resize(n), p_.resize(n);
  for (std::int64_t i = 0; i < n; ++i) y_[i] = r.f64(), p_[i] = r.f64();
  moves_ = static_cast<long>(r.i64());
  wall_s_ = r.f64();
  rebuild_curve();
}

void CellCurveCache::rebuild_curve() {
  const Normalisation nm = norm();
  std::vector<double> xh(y_.size()), fh(p_.size());
  for (std::size_t i = 0; i < y_.size(); ++i) xh[i] = nm.y_hat(y_[i]), fh[i] = nm.p_hat(p_[i]);
  if (y_.size() >= 2) curve_ = MonotoneCurve(std::move(xh), std::move(fh));
}

CellCounters CellCurveCache::load(const std::string& blob, const std::string& source) {
  dem::BlobReader r{blob, 0, source};
  const double z = r.f64();
  if (z != cell_->depth_m())
    throw UserError("cell cache: depth " + std::to_string(z) + " m does not match the cell at " +
                        std::to_string(cell_->depth_m()) + " m", exit_code::kIo);
  const std::int64_t n = r.i64();
  if (n < 1 || n > 1000000) throw UserError("cell cache: corrupt point count", exit_code::kIo);
  r.need_items(static_cast<std::uint64_t>(n), 2 * sizeof(double));
  std::vector<double> y(n), p(n);
  for (std::int64_t i = 0; i < n; ++i) y[i] = r.f64(), p[i] = r.f64();
  const double requested = r.f64();
  // every point after the first is one move (a failed move adds none): at least n - 1 moves;
  // the cell moves only when its curve is extended: at most as many moves as the curve
  const std::int64_t moves = r.i64();
  if (moves < n - 1 || moves > std::numeric_limits<int>::max())
    r.fail("a curve of " + std::to_string(n) + " points made by " + std::to_string(moves) + " moves");
  const CellCounters counters = get_counters(r);
  if (counters.moves > moves)
    r.fail("a cell moved " + std::to_string(counters.moves) + " times for a curve extended by " +
           std::to_string(moves) + " moves");
  const std::string cell_blob = r.str();
  r.finish();
  // What the case fixes is checked (the grid of the pushes: point k is the cell's offset after
  // its move to grid point k, within the round-off of a DEM cell's kinematic pile, 1e-9 D); the
  // measured p values and the cell's own state are data, guarded by the frame's checksum only.
  const double D = cell_->diameter_m();
  auto bad = [&](const std::string& what) {
    throw UserError("cell cache: the curve of the cell at " + std::to_string(z) + " m " + what, exit_code::kIo);
  };
  if (y[0] != 0.0 || p[0] != 0.0) bad("does not start at y = 0, p = 0");
  double g = 0.0, step = grid_.first_step_D;
  for (std::int64_t k = 1; k < n; ++k) {
    g += std::min(step, grid_.max_step_D), step *= grid_.growth;
    const double target = std::min(g, grid_.limit_D) * D;
    if (!std::isfinite(p[k]) || !(std::abs(y[k] - target) <= 1e-9 * D) || !(y[k] > y[k - 1]))
      bad("has point " + std::to_string(k) + " (y " + format_double(y[k]) + " m, p " + format_double(p[k]) +
          " N/m) off its grid point y = " + format_double(target) + " m");
  }
  if (!std::isfinite(requested) || requested < 0.0) bad("has a corrupt largest request");
  cell_->restore(cell_blob);
  // the cell at the last point reports that point's p (a cell beyond it made a failed move)
  if (n >= 2 && cell_->y_m() == y[n - 1] && cell_->p_N_m() != p[n - 1])
    bad("ends at p = " + format_double(p[n - 1]) + " N/m but its saved state gives " + format_double(cell_->p_N_m()) +
        " N/m");
  y_ = std::move(y), p_ = std::move(p), requested_ = requested, moves_ = static_cast<long>(moves);
  rebuild_curve();
  return counters;
}

std::string CurveSet::save(const SchemeAProgress& pr) const {
  dem::BlobWriter w;
  w.str("dembeam-curve-set-2");
  w.i64(static_cast<std::int64_t>(caches_.size()));
  for (int c = 0; c < cells(); ++c) {
    const CellCounters k = counters_of(monitors(c));
    w.str(host_ ? caches_[c]->save_with_cell(host_->cell_checkpoint(c), k) : caches_[c]->save(k));
  }
  w.i64(pr.next_step), w.i64(pr.next_round);
  w.i64(pr.cell_moves), w.i64(pr.lazy_moves), w.i64(pr.prefetches), w.i64(pr.dry_solves);
  DB_CHECK(pr.step_moves.size() == pr.step_dry_solves.size(), "Scheme A progress: one count of each per step");
  w.i64(static_cast<std::int64_t>(pr.step_moves.size()));
  for (std::size_t k = 0; k < pr.step_moves.size(); ++k) w.i64(pr.step_moves[k]), w.i64(pr.step_dry_solves[k]);
  return w.b;
}

namespace {
/// An i64 field holding a count: refused outside [0, 2^31) (never truncated into range).
int get_count(dem::BlobReader& r, const char* what) {
  const std::int64_t v = r.i64();
  if (v < 0 || v > std::numeric_limits<int>::max()) r.fail(std::string(what) + " of " + std::to_string(v));
  return static_cast<int>(v);
}
}  // namespace

SchemeAProgress CurveSet::load(const std::string& blob, const std::string& source) {
  dem::BlobReader r{blob, 0, source};
  const std::string tag = r.str();
  if (tag != "dembeam-curve-set-2")
    throw UserError(source + ": not a dembeam curve-set checkpoint of this format (tag \"" + tag.substr(0, 40) +
                        "\", this build reads \"dembeam-curve-set-2\")", exit_code::kIo);
  if (r.i64() != static_cast<std::int64_t>(caches_.size()))
    throw UserError(source + ": different number of cells", exit_code::kIo);
  std::vector<CellCounters> saved(caches_.size());
  long curve_moves = 0;
  for (int c = 0; c < cells(); ++c) {
    const std::string b = r.str();
    saved[c] = caches_[c]->load(b, source);  // a cell living elsewhere: the points here, the state ...
    if (host_) host_->load(c, b);             // ... where it lives
    curve_moves += caches_[c]->moves();
  }
  SchemeAProgress pr;
  pr.next_step = get_count(r, "a prefetch step");
  pr.next_round = get_count(r, "a prefetch round");
  pr.cell_moves = get_count(r, "a move count"), pr.lazy_moves = get_count(r, "a lazy move count");
  pr.prefetches = get_count(r, "a prefetch count"), pr.dry_solves = get_count(r, "a dry-solve count");
  const std::int64_t n = r.i64();
  if (n < 0) r.fail("a load-step count of " + std::to_string(n));
  r.need_items(static_cast<std::uint64_t>(n), 2 * sizeof(std::int64_t));
  long step_sum = 0, dry_sum = 0;
  for (std::int64_t k = 0; k < n; ++k) {
    pr.step_moves.push_back(get_count(r, "a step's move count"));
    pr.step_dry_solves.push_back(get_count(r, "a step's dry-solve count"));
    step_sum += pr.step_moves.back(), dry_sum += pr.step_dry_solves.back();
  }
  r.finish();
  // what the counts imply of each other and of the curves (every move of the run is a move of a
  // curve; the constructor's first points are moves of the curves too)
  if (pr.next_step < 1 || pr.cell_moves > curve_moves || pr.lazy_moves > pr.cell_moves || step_sum > pr.cell_moves ||
      pr.prefetches > pr.dry_solves || (n > 0 && dry_sum != pr.dry_solves) ||
      (n == 0 && (pr.cell_moves != 0 || pr.dry_solves != 0 || pr.next_step != 1 || pr.next_round != 0)))
    r.fail("run counters that contradict each other or the curves (moves " + std::to_string(pr.cell_moves) +
           " of which lazy " + std::to_string(pr.lazy_moves) + " and per step " + std::to_string(step_sum) +
           ", curves' moves " + std::to_string(curve_moves) + ", prefetches " + std::to_string(pr.prefetches) +
           ", dry solves " + std::to_string(pr.dry_solves) + " and per step " + std::to_string(dry_sum) + ")");
  carry_.assign(caches_.size(), {});
  for (int c = 0; c < cells(); ++c) carry_[c] = {saved[c], counters_of(live_monitors(c))};
  return pr;
}

double station_vertical_stress(const beam::py::SoilProfile& soil, double z_m) {
  return std::max(beam::py::effective_vertical_stress(soil, z_m), 1.0);
}

beam::SpringFactory curve_spring_factory(const beam::PileAnalysisSpec& spec, std::shared_ptr<CurveSet> set) {
  const beam::py::SoilProfile soil = spec.soil;
  return [soil, set](double z, double D) -> std::unique_ptr<beam::SoilReaction> {
    if (beam::py::find_layer(soil, z) < 0) return nullptr;
    return std::make_unique<CachedCurveSpring>(set, z, Normalisation{station_vertical_stress(soil, z), D});
  };
}

SchemeAResult run_scheme_a(const beam::PileAnalysisSpec& spec, std::shared_ptr<CurveSet> set,
                           const SchemeAOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  SchemeAResult out;
  const long moves0 = set->total_moves();
  double cells0 = 0.0;
  for (int c = 0; c < set->cells(); ++c) cells0 += set->cache(c).cell_wall_s();
  const beam::SpringFactory factory = curve_spring_factory(spec, set);
  beam::AnalysisOptions aopt = options.analysis;
  const long lazy0 = set->lazy_moves();
  const int n_all = spec.loading.steps();
  out.step_moves.assign(n_all, 0), out.step_dry_solves.assign(n_all, 0), out.step_wall_prefetch_s.assign(n_all, 0.0);
  // A resumed run: its counts go on from the saved ones, its prefetch from the saved position.
  SchemeAProgress& pr = out.progress;
  const SchemeAProgress base = options.resume ? *options.resume : SchemeAProgress{};
  if (options.resume) {
    const auto bad = [](const std::string& what) {
      throw UserError("Scheme A checkpoint: " + what + " (inconsistent content); the file is left as it is",
                      exit_code::kIo);
    };
    if (!base.step_moves.empty() && (static_cast<int>(base.step_moves.size()) != n_all ||
                                     static_cast<int>(base.step_dry_solves.size()) != n_all))
      bad("counts of " + std::to_string(base.step_moves.size()) + " load steps, the case has " + std::to_string(n_all));
    if (base.next_step < 1 || base.next_step > n_all + 1 || base.next_round < 0 ||
        base.next_round >= options.max_prefetch_rounds || (base.next_step == n_all + 1 && base.next_round != 0))
      bad("a prefetch position (load step " + std::to_string(base.next_step) + ", round " +
          std::to_string(base.next_round) + ") beyond the case's " + std::to_string(n_all) + " load steps");
    if (!base.step_moves.empty()) out.step_moves = base.step_moves, out.step_dry_solves = base.step_dry_solves;
    out.prefetches = base.prefetches, out.dry_solves = base.dry_solves;
    pr.next_step = base.next_step, pr.next_round = base.next_round;
  }
  const auto snapshot = [&] {  // the counts so far into the progress
    pr.cell_moves = base.cell_moves + set->total_moves() - moves0;
    pr.lazy_moves = base.lazy_moves + set->lazy_moves() - lazy0;
    pr.prefetches = out.prefetches, pr.dry_solves = out.dry_solves;
    pr.step_moves = out.step_moves, pr.step_dry_solves = out.step_dry_solves;
  };
  const auto stop = [&] { return aopt.stop_requested && aopt.stop_requested(); };
  if (options.prefetch) {
    // Look-ahead: before load step k, dry solves of steps 1..k find what the step will ask of
    // every cell; the cells concerned are extended together, until a dry solve asks nothing new.
    beam::AnalysisOptions dry_opt;
    dry_opt.backend = aopt.backend;
    dry_opt.record_profiles = false, dry_opt.record_springs = false;
    const int n_steps = spec.loading.steps();
    beam::PileAnalysisSpec partial = spec;
    const int k_first = pr.next_step, round_first = pr.next_round;
    // where the prefetch goes on after step k: the next step, or nowhere (steps + 1)
    const auto after_step = [&](int k, bool dry_complete) {
      pr.next_step = dry_complete && k < n_steps ? k + 1 : n_steps + 1, pr.next_round = 0;
    };
    for (int k = k_first; k <= n_steps; ++k) {
      auto cut = [k](std::vector<double>& v) { if (static_cast<int>(v.size()) > k) v.resize(k); };
      partial.loading = spec.loading;
      cut(partial.loading.head_shear_N), cut(partial.loading.head_moment_Nm), cut(partial.loading.head_deflection_m);
      bool dry_complete = false, stopped = false;
      long mark = set->total_moves();
      const auto count_moves = [&] {
        out.step_moves[k - 1] += set->total_moves() - mark;
        mark = set->total_moves();
      };
      for (int round = k == k_first ? round_first : 0; round < options.max_prefetch_rounds; ++round) {
        const auto td = std::chrono::steady_clock::now();
        set->begin_dry();
        const beam::PileAnalysisResult dry = beam::run_pile_analysis(partial, factory, dry_opt);
        const std::vector<double> demand = set->end_dry();
        out.wall_dry_s += seconds_since(td);
        ++out.dry_solves, ++out.step_dry_solves[k - 1];
        dry_complete = dry.complete;
        bool any = false;
        for (int c = 0; c < set->cells(); ++c) any = any || demand[c] > set->cache(c).known_y();
        if (!any) break;
        const auto te = std::chrono::steady_clock::now();
        const Status es = set->extend_all(demand, options.threads);
        out.wall_prefetch_s += seconds_since(te);
        out.step_wall_prefetch_s[k - 1] += seconds_since(te);
        ++out.prefetches;
        count_moves();
        if (es != Status::kOk) dry_complete = false;  // a cell failed or hit its limit: the real solve reports it
        if (es == Status::kOk && round + 1 < options.max_prefetch_rounds) pr.next_step = k, pr.next_round = round + 1;
        else after_step(k, dry_complete);
        if (options.on_extend) {
          snapshot();
          options.on_extend(pr);
        }
        if (es != Status::kOk) break;
        if (stop()) {  // the real solve stops before step 1; a resume goes on from pr
          stopped = true;
          break;
        }
      }
      count_moves();
      if (!stopped) after_step(k, dry_complete);
      if (stopped || stop()) break;
      if (!dry_complete) break;  // the real solve stops here too (or extends lazily)
    }
  }
  long lazy_before = set->total_moves();
  const auto user_cb = aopt.on_step;
  aopt.on_step = [&](const beam::SolveReport& rep, int steps) {
    const long mv = set->total_moves();
    if (rep.step >= 1 && rep.step <= n_all) out.step_moves[rep.step - 1] += mv - lazy_before;
    lazy_before = mv;
    if (user_cb) user_cb(rep, steps);
  };
  out.analysis = beam::run_pile_analysis(spec, factory, aopt);
  out.cell_moves = base.cell_moves + set->total_moves() - moves0;
  out.lazy_moves = base.lazy_moves + set->lazy_moves() - lazy0;
  snapshot();
  for (int c = 0; c < set->cells(); ++c) out.wall_cells_s += set->cache(c).cell_wall_s();
  out.wall_cells_s -= cells0;
  out.wall_total_s = seconds_since(t0);
  return out;
}

}  // namespace dembeam::coupling
