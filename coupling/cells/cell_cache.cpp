// The cell cache (coupling/cells/cell_cache.hpp).
#include "coupling/cells/cell_cache.hpp"

#include <toml++/toml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/log.hpp"
#include "coupling/schema/cell_case_loader.hpp"
#include "dembeam_engine_hash.hpp"  // generated at build time (cmake/EngineHash.cmake)

namespace dembeam::coupling {
namespace {

using Clock = std::chrono::steady_clock;

// A new field of dem::CellMonitors must be written and read below (and served cells then
// report it): this size is the layout those functions know.
static_assert(sizeof(dem::CellMonitors) == 168, "dem::CellMonitors changed: update put/get_monitors in coupling/cells/cell_cache.cpp");

constexpr const char* kCellMagic = "dembeam-cached-cell-1";

void put_monitors(blob::BlobWriter& w, const dem::CellMonitors& m) {
  for (double v : {m.depth_m, m.sigma_v_target_Pa, m.sigma_top_Pa, m.sigma_bottom_Pa, m.sigma_front_Pa,
                   m.sigma_back_Pa, m.sigma_side_Pa, m.k0_measured, m.mean_stress_Pa, m.porosity, m.height_m,
                   m.kn_N_m, m.dt_s, m.ufr, m.inertial_number, m.coordination, m.pile_force_x_N, m.pile_force_y_N,
                   m.p_noise_N_m})
    w.put<double>(v);
  for (int v : {m.particles, m.contacts, m.pile_contacts}) w.put<std::int32_t>(v);
}

dem::CellMonitors get_monitors(blob::BlobReader& r) {
  dem::CellMonitors m;
  for (double* v : {&m.depth_m, &m.sigma_v_target_Pa, &m.sigma_top_Pa, &m.sigma_bottom_Pa, &m.sigma_front_Pa,
                    &m.sigma_back_Pa, &m.sigma_side_Pa, &m.k0_measured, &m.mean_stress_Pa, &m.porosity, &m.height_m,
                    &m.kn_N_m, &m.dt_s, &m.ufr, &m.inertial_number, &m.coordination, &m.pile_force_x_N,
                    &m.pile_force_y_N, &m.p_noise_N_m})
    *v = r.get<double>();
  for (int* v : {&m.particles, &m.contacts, &m.pile_contacts}) *v = r.get<std::int32_t>();
  return m;
}

void put_start(blob::BlobWriter& w, const CellStart& s) {
  put_monitors(w, s.monitors);
  w.put<double>(s.p0_N_m), w.put<double>(s.p0_noise_N_m), w.put<double>(s.pile_rest_x_m);
  w.put<std::uint8_t>(s.consolidated ? 1 : 0);
  w.put<std::int64_t>(s.consolidation_steps);
  w.put<double>(s.pile_force_error);
  w.put<std::int64_t>(s.packing_grains);
  w.put<double>(s.packing_porosity);
  w.put<std::uint8_t>(s.packing_converged ? 1 : 0);
  w.put<double>(s.packing_wall_s);
  w.put<std::uint8_t>(s.packing_target_reached ? 1 : 0);
  w.str(s.packing_control_message);
}

CellStart get_start(blob::BlobReader& r) {
  CellStart s;
  s.monitors = get_monitors(r);
  s.p0_N_m = r.get<double>(), s.p0_noise_N_m = r.get<double>(), s.pile_rest_x_m = r.get<double>();
  s.consolidated = r.flag();
  s.consolidation_steps = r.get<std::int64_t>();
  s.pile_force_error = r.get<double>();
  s.packing_grains = r.get<std::int64_t>();
  s.packing_porosity = r.get<double>();
  s.packing_converged = r.flag();
  s.packing_wall_s = r.get<double>();
  s.packing_target_reached = r.flag();
  s.packing_control_message = r.str();
  return s;
}

void put_point(blob::BlobWriter& w, const CellPoint& p) {
  for (double v : {p.target_m, p.y_m, p.p_N_m, p.p_mean_N_m, p.velocity_m_s, p.inertial_number, p.ufr, p.wall_s})
    w.put<double>(v);
  w.put<std::int64_t>(p.steps);
  w.put<std::uint8_t>(p.relaxed ? 1 : 0);
  put_monitors(w, p.after);
}

CellPoint get_point(blob::BlobReader& r) {
  CellPoint p;
  for (double* v : {&p.target_m, &p.y_m, &p.p_N_m, &p.p_mean_N_m, &p.velocity_m_s, &p.inertial_number, &p.ufr,
                    &p.wall_s})
    *v = r.get<double>();
  p.steps = r.get<std::int64_t>();
  p.relaxed = r.flag();
  p.after = get_monitors(r);
  return p;
}

void put_points(blob::BlobWriter& w, const std::vector<CellPoint>& pts) {
  w.put<std::uint64_t>(pts.size());
  for (const CellPoint& p : pts) put_point(w, p);
}

std::vector<CellPoint> get_points(blob::BlobReader& r) {
  const auto n = r.get<std::uint64_t>();
  r.need_items(n, 8 * 8 + 8 + 1 + 19 * 8 + 3 * 4);
  std::vector<CellPoint> pts;
  pts.reserve(n);
  for (std::uint64_t k = 0; k < n; ++k) pts.push_back(get_point(r));
  return pts;
}

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

CellStart start_of(const dem::PileSegmentCell& c, const dem::CellPacking* pk, const CellStart* pk_from) {
  CellStart s;
  s.monitors = c.monitors();
  s.p0_N_m = c.p0_N_m(), s.p0_noise_N_m = c.p0_noise_N_m();
  s.pile_rest_x_m = c.engine().pile().centre[0];
  s.consolidated = c.consolidation().converged;
  s.consolidation_steps = c.consolidation().steps;
  s.pile_force_error = c.consolidation().pile_force_error;
  if (pk) {
    s.packing_grains = static_cast<std::int64_t>(pk->r.size());
    s.packing_porosity = pk->porosity;
    s.packing_converged = pk->converged;
    s.packing_wall_s = pk->wall_s;
    s.packing_target_reached = packing_target_reached(*pk);
    s.packing_control_message = packing_control_message(*pk);
  } else if (pk_from) {
    s.packing_grains = pk_from->packing_grains, s.packing_porosity = pk_from->packing_porosity;
    s.packing_converged = pk_from->packing_converged, s.packing_wall_s = pk_from->packing_wall_s;
    s.packing_target_reached = pk_from->packing_target_reached;
    s.packing_control_message = pk_from->packing_control_message;
  }
  return s;
}

std::string short_num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string summary_of(const dem::PileCellSpec& s, CellStage stage, std::int64_t grains, double y_m, std::size_t n) {
  std::ostringstream os;
  os << "soil = " << s.gravel.name << " x" << short_num(s.grain_multiplier) << ", n " << short_num(s.porosity) << "\n";
  os << "grains = " << grains << "\n";
  os << "D_m = " << short_num(s.pile_diameter_m) << "\n";
  if (stage != CellStage::kPacking) os << "depth_m = " << short_num(s.depth_m) << "\n";
  if (stage == CellStage::kCurve) os << "y_m = " << short_num(y_m) << "\n" << "points = " << n << "\n";
  return os.str();
}

}  // namespace

// ---- keys -------------------------------------------------------------------------------------

std::string cell_engine_version() { return std::string("dembeam ") + DEMBEAM_VERSION + " engine " + DEMBEAM_ENGINE_HASH; }

std::string to_string(CellStage s) {
  switch (s) {
    case CellStage::kPacking: return "packing";
    case CellStage::kConsolidated: return "consolidated";
    case CellStage::kCurve: return "curve";
  }
  return "?";
}

std::string py_cell_family(double sample_every_m) { return "py_cell samples every " + fmt(sample_every_m) + " m"; }

std::string grid_family(const CurveGrid& g, double D) {
  return "grid first_step_D " + fmt(g.first_step_D) + " growth " + fmt(g.growth) + " max_step_D " +
         fmt(g.max_step_D) + " D_m " + fmt(D);
}

std::string cell_key_text(const dem::PileCellSpec& cell, std::uint64_t seed, CellStage stage,
                          const dem::PushControl* push, const std::string& family) {
  DB_CHECK(stage != CellStage::kCurve || push != nullptr, "a curve key needs the push control");
  CellCaseSpec cs;
  cs.kind = CellCaseKind::kPyCell;
  cs.name = "cell";
  cs.cell = cell;
  cs.seed = seed;
  cs.depths_m = {cell.depth_m};
  cs.gravel_preset = cell.gravel.name;
  if (push) cs.push.control = *push;
  toml::table t = toml::parse(resolved_cell_case_toml(cs));
  // what does not change the physics of the stage
  if (auto* c = t["case"].as_table()) c->erase("name"), c->erase("question"), c->erase("kind");
  // size_correction maps a curve after the DEM work (py-cell) or moves the targets (Scheme A:
  // they are in the family, see cached_dem_cell_factory); it changes no stage's DEM physics
  if (auto* g = t["gravel"].as_table()) g->erase("name"), g->erase("label"), g->erase("size_correction");
  if (auto* n = t["numerics"].as_table()) n->erase("threads");
  t.erase("output");
  t.erase("limits");
  if (auto* c = t["cell"].as_table()) c->erase("depths_m");
  if (stage == CellStage::kCurve) {
    if (auto* p = t["push"].as_table())
      for (const char* k : {"y_max_m", "sample_every_m", "k_window_m", "pu_band_m", "checkpoint_every"}) p->erase(k);
  } else {
    t.erase("push");
  }
  toml::table c{{"stage", to_string(stage)},
                {"engine", cell_engine_version()},
                {"push_sign", cell.push_sign},
                {"spatial_sort", cell.spatial_sort}};
  // a packing made for the consolidated target is made for its depth's consolidation
  if (stage != CellStage::kPacking || cell.porosity_target.state == dem::PorosityTargetState::kConsolidated)
    c.insert_or_assign("depth_m", cell.depth_m);
  if (stage == CellStage::kCurve) c.insert_or_assign("targets", family);
  t.insert_or_assign("cache", std::move(c));
  std::ostringstream os;
  os << toml::toml_formatter(t, toml::toml_formatter::default_flags & ~toml::format_flags::indentation) << "\n";
  return os.str();
}

// ---- CellCache --------------------------------------------------------------------------------

bool packing_target_reached(const dem::CellPacking& pk) {
  if (pk.consolidated_control.active) return pk.consolidated_control.reached;
  return !pk.control.active || pk.control.reached;
}

std::string packing_control_message(const dem::CellPacking& pk) {
  if (pk.consolidated_control.active) return pk.consolidated_control.message;
  return pk.control.active ? pk.control.message : std::string();
}

void CellCache::note_start(const dem::PileCellSpec& cell, const CellStart& start) const {
  if (start.packing_target_reached) return;
  std::lock_guard<std::mutex> l(mutex_);
  for (const MissedTarget& m : missed_)
    if (m.depth_m == cell.depth_m && m.grain_multiplier == cell.grain_multiplier) return;
  missed_.push_back({cell.depth_m, cell.grain_multiplier, start.packing_control_message});
}

std::vector<CellCache::MissedTarget> CellCache::missed_targets() const {
  std::lock_guard<std::mutex> l(mutex_);
  return missed_;
}

CellCache::Counters CellCache::counters() const {
  std::lock_guard<std::mutex> l(mutex_);
  return counters_;
}

void CellCache::count(const std::function<void(Counters&)>& f) const {
  std::lock_guard<std::mutex> l(mutex_);
  f(counters_);
}

Json cell_cache_summary(const CellCache& cache, const std::string& folder) {
  const CellCache::Counters k = cache.counters();
  Json cj = Json::object();
  cj["folder"] = folder.empty() ? std::string("none (--no-cache)") : folder;
  cj["packings_served"] = k.packings_served, cj["packings_made"] = k.packings_made;
  cj["cell_starts_served"] = k.starts_served, cj["cell_starts_made"] = k.starts_made;
  cj["points_served"] = k.points_served, cj["points_pushed"] = k.points_pushed;
  cj["points_replayed"] = k.points_replayed, cj["curves_written"] = k.curves_written;
  return cj;
}

dem::PushReport CellPoint::report() const {
  dem::PushReport r;
  r.y_m = y_m, r.p_N_m = p_N_m, r.p_mean_N_m = p_mean_N_m, r.velocity_m_s = velocity_m_s;
  r.inertial_number = inertial_number, r.ufr = ufr, r.steps = steps, r.relaxed = relaxed;
  return r;
}

std::shared_ptr<const dem::CellPacking> cached_packing(const CellCache& cache, const dem::PileCellSpec& cell,
                                                       std::uint64_t seed, bool* served) {
  const std::string key = cell_key_text(cell, seed, CellStage::kPacking);
  if (cache.store) {
    if (auto e = cache.store->get(key)) {
      try {
        auto pk = std::make_shared<const dem::CellPacking>(dem::packing_from_blob(e->data));
        DB_INFO("cell cache: packing " << e->info.id << " (" << pk->r.size() << " grains) from " << e->info.file.string());
        cache.count([](auto& c) { ++c.packings_served; });
        if (served) *served = true;
        return pk;
      } catch (const UserError& err) {
        DB_WARN("cache: ignoring entry " << e->info.file.string() << ": " << err.what() << "; it is rebuilt");
      }
    }
  }
  auto pk = std::make_shared<const dem::CellPacking>(dem::PileSegmentCell::make_packing(cell, seed));
  cache.count([](auto& c) { ++c.packings_made; });
  if (served) *served = false;
  if (cache.store)
    cache.store->put(key, {"packing", cell_engine_version(), summary_of(cell, CellStage::kPacking, pk->r.size(), 0, 0)},
                     dem::packing_to_blob(*pk));
  return pk;
}

PackingSource lazy_packing(std::shared_ptr<const CellCache> cache, dem::PileCellSpec cell, std::uint64_t seed) {
  struct Shared {
    std::mutex m;
    std::map<double, std::shared_ptr<const dem::CellPacking>> pk;  ///< by depth (one key: every depth)
  };
  auto sh = std::make_shared<Shared>();
  const bool by_depth = cell.porosity_target.state == dem::PorosityTargetState::kConsolidated;
  return [sh, cache, cell, seed, by_depth](double depth_m) {
    std::lock_guard<std::mutex> l(sh->m);
    const double key = by_depth ? depth_m : 0.0;
    auto& pk = sh->pk[key];
    if (!pk) {
      const dem::PileCellSpec c = by_depth ? cell.at_depth(depth_m) : cell;
      pk = cached_packing(*cache, c, seed);
    }
    return pk;
  };
}

// ---- CachedCell -------------------------------------------------------------------------------

struct CachedCell::Curve : CachedCurve {};

CachedCurve read_curve_entry(const std::string& data, const std::string& source) {
  blob::BlobReader r{data, source};
  CachedCurve c;
  c.start = get_start(r);
  c.points = get_points(r);
  c.end_state = r.str();
  r.finish();
  if (c.points.empty()) throw UserError(source + ": a curve without points", exit_code::kIo);
  return c;
}

std::pair<CellStart, std::string> read_consolidated_entry(const std::string& data, const std::string& source) {
  blob::BlobReader r{data, source};
  CellStart s = get_start(r);
  std::string state = r.str();
  r.finish();
  return {s, std::move(state)};
}

CachedCell::CachedCell(std::shared_ptr<const CellCache> cache, dem::PileCellSpec cell, std::uint64_t seed,
                       dem::PushControl push, std::string family, PackingSource packing)
    : cache_(cache ? std::move(cache) : std::make_shared<const CellCache>()),
      spec_(std::move(cell)),
      seed_(seed),
      push_(push),
      family_(std::move(family)),
      packing_(std::move(packing)),
      threads_(std::max(spec_.threads, 1)) {
  key_consolidated_ = cell_key_text(spec_, seed_, CellStage::kConsolidated);
  if (!family_.empty()) key_curve_ = cell_key_text(spec_, seed_, CellStage::kCurve, &push_, family_);
}

CachedCell::~CachedCell() = default;
CachedCell::CachedCell(CachedCell&&) noexcept = default;

std::size_t CachedCell::cached_points() const { return cached_ ? cached_->points.size() : 0; }

namespace {
std::string curve_data(const CellStart& s, const std::vector<CellPoint>& pts, const std::string& end_state) {
  blob::BlobWriter w;
  put_start(w, s);
  put_points(w, pts);
  w.str(end_state);
  return w.b;
}
}  // namespace

void CachedCell::load_start() {
  if (start_) return;
  const cache::Store* st = cache_->store.get();
  if (st && !key_curve_.empty()) {
    if (auto e = st->get(key_curve_)) {
      try {
        auto c = std::make_unique<Curve>();
        static_cast<CachedCurve&>(*c) = read_curve_entry(e->data, e->info.file.string());
        start_ = c->start;
        cached_ = std::move(c);
        start_source_ = "curve";
        cache_->count([](auto& k) { ++k.starts_served; });
        DB_INFO("cell cache: " << spec_.depth_m << " m: curve " << e->info.id << " (" << cached_->points.size()
                               << " points to y " << cached_->points.back().y_m << " m)");
        return;
      } catch (const UserError& err) {
        DB_WARN("cache: ignoring entry " << err.what() << "; it is rebuilt");
      }
    }
  }
  consolidate_or_restore_start();
}

void CachedCell::consolidate_or_restore_start() {
  // the real cell at y = 0: from the consolidated entry, else consolidated from the packing
  const cache::Store* st = cache_->store.get();
  if (st) {
    if (auto e = st->get(key_consolidated_)) {
      try {
        const auto [s, state] = read_consolidated_entry(e->data, e->info.file.string());
        dem::PileCellSpec sp = spec_;
        sp.threads = threads_;
        auto c = std::make_unique<dem::PileSegmentCell>(dem::PileSegmentCell::from_checkpoint(sp, state));
        cell_ = std::move(c);
        if (!start_) {
          start_ = s;
          start_source_ = "consolidated";
          cache_->count([](auto& k) { ++k.starts_served; });
        }
        DB_INFO("cell cache: " << spec_.depth_m << " m: consolidated state " << e->info.id);
        return;
      } catch (const UserError& err) {
        DB_WARN("cache: ignoring entry " << err.what() << "; it is rebuilt");
      }
    }
  }
  DB_CHECK(packing_ != nullptr, "a cell to consolidate needs a packing");
  const std::shared_ptr<const dem::CellPacking> pk = packing_(spec_.depth_m);
  dem::PileCellSpec sp = spec_;
  sp.threads = threads_;
  cell_ = std::make_unique<dem::PileSegmentCell>(dem::PileSegmentCell::from_packing(sp, *pk));
  const CellStart s = start_of(*cell_, pk.get(), nullptr);
  if (!start_) {
    start_ = s;
    start_source_ = "made";
  }
  cache_->count([](auto& k) { ++k.starts_made; });
  if (st) {
    blob::BlobWriter w;
    put_start(w, s);
    w.str(cell_->checkpoint());
    st->put(key_consolidated_,
            {"consolidated", cell_engine_version(), summary_of(spec_, CellStage::kConsolidated, pk->r.size(), 0, 0)},
            w.b);
  }
}

const CellStart& CachedCell::start() {
  load_start();
  cache_->note_start(spec_, *start_);
  return *start_;
}

dem::PileSegmentCell& CachedCell::cell() {
  load_start();
  if (cell_) return *cell_;
  if (cached_ && points_.size() == cached_->points.size()) {
    dem::PileCellSpec sp = spec_;
    sp.threads = threads_;
    cell_ = std::make_unique<dem::PileSegmentCell>(dem::PileSegmentCell::from_checkpoint(sp, cached_->end_state));
    return *cell_;
  }
  // inside the cached curve: the consolidated state, then the same pushes again (same bits)
  consolidate_or_restore_start();
  for (const CellPoint& p : points_) {
    const dem::PushReport r = cell_->push_to(p.target_m, push_);
    cache_->count([](auto& k) { ++k.points_replayed; });
    if (!r.ok() || r.p_N_m != p.p_N_m || r.y_m != p.y_m)
      throw InternalError("cell cache: replaying the cached push at " + fmt(spec_.depth_m) + " m to y " +
                          fmt(p.target_m) + " m did not give the cached point");
  }
  return *cell_;
}

void CachedCell::with_start_cell(const std::function<void(const dem::PileSegmentCell&)>& f) {
  load_start();
  if (cell_ && points_.empty()) {
    f(*cell_);
    return;
  }
  std::unique_ptr<dem::PileSegmentCell> keep = std::move(cell_);
  consolidate_or_restore_start();
  f(*cell_);
  cell_ = std::move(keep);
}

CellPoint CachedCell::advance(double target, dem::StepReport* fault) {
  load_start();
  const std::size_t k = points_.size();
  if (!cell_ && cached_ && k < cached_->points.size() && cached_->points[k].target_m == target) {
    points_.push_back(cached_->points[k]);
    cache_->count([](auto& c) { ++c.points_served; });
    return points_.back();
  }
  dem::PileSegmentCell& c = cell();
  const auto t0 = Clock::now();
  const dem::PushReport r = c.push_to(target, push_);
  CellPoint p;
  p.target_m = target;
  p.y_m = r.y_m, p.p_N_m = r.p_N_m, p.p_mean_N_m = r.p_mean_N_m, p.velocity_m_s = r.velocity_m_s;
  p.inertial_number = r.inertial_number, p.ufr = r.ufr, p.steps = r.steps, p.relaxed = r.relaxed;
  p.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!r.ok()) {
    broken_ = true;
    if (fault) *fault = r.step;
    return p;
  }
  p.after = c.monitors();
  points_.push_back(p);
  cache_->count([](auto& x) { ++x.points_pushed; });
  return p;
}

void CachedCell::publish() {
  const cache::Store* st = cache_->store.get();
  if (!st || key_curve_.empty() || broken_ || !cell_ || points_.empty() || !start_) return;
  if (points_.size() <= cached_points()) return;
  // another run may have stored a longer curve meanwhile: keep the longer one
  if (auto e = st->get(key_curve_)) {
    try {
      blob::BlobReader r{e->data, e->info.file.string()};
      get_start(r);
      if (get_points(r).size() >= points_.size()) return;
    } catch (const UserError&) {
    }
  }
  const std::string data = curve_data(*start_, points_, cell_->checkpoint());
  if (st->put(key_curve_, {"curve", cell_engine_version(),
                           summary_of(spec_, CellStage::kCurve, start_->monitors.particles, points_.back().y_m,
                                      points_.size())},
              data))
    cache_->count([](auto& c) { ++c.curves_written; });
}

void CachedCell::set_threads(int threads) {
  threads_ = std::max(threads, 1);
  if (cell_) const_cast<dem::Engine&>(cell_->engine()).set_threads(threads_);  // not part of the state
}

std::string CachedCell::checkpoint() const {
  DB_CHECK(start_.has_value(), "checkpoint of a cached cell before its start");
  blob::BlobWriter w;
  w.str(kCellMagic);
  put_start(w, *start_);
  w.str(start_source_);
  put_points(w, points_);
  w.put<std::uint8_t>(broken_ ? 1 : 0);
  w.put<std::uint8_t>(cell_ ? 1 : 0);
  if (cell_) {
    w.str(cell_->checkpoint());
  } else {
    // served: the rest of the cached curve and its end state
    std::vector<CellPoint> rest;
    if (cached_ && cached_->points.size() > points_.size())
      rest.assign(cached_->points.begin() + static_cast<std::ptrdiff_t>(points_.size()), cached_->points.end());
    put_points(w, rest);
    w.str(cached_ ? cached_->end_state : std::string());
  }
  return w.b;
}

void CachedCell::restore(const std::string& blob) {
  blob::BlobReader r{blob, "cached cell checkpoint"};
  if (r.str() != kCellMagic) throw UserError("not a cached-cell checkpoint", exit_code::kIo);
  start_ = get_start(r);
  start_source_ = r.str();
  points_ = get_points(r);
  broken_ = r.flag();
  const bool real = r.flag();
  cell_.reset();
  cached_.reset();
  dem::PileCellSpec sp = spec_;
  sp.threads = threads_;
  if (real) {
    cell_ = std::make_unique<dem::PileSegmentCell>(dem::PileSegmentCell::from_checkpoint(sp, r.str()));
  } else {
    auto c = std::make_unique<Curve>();
    c->start = *start_;
    c->points = points_;
    for (CellPoint& p : get_points(r)) c->points.push_back(p);
    c->end_state = r.str();
    cached_ = std::move(c);
  }
  r.finish();
}

// ---- CachedDemCell ----------------------------------------------------------------------------

CachedDemCell::CachedDemCell(CachedCell cell, DemCellOptions options, double k0_estimate)
    : cell_(std::move(cell)), opt_(options), k0_(k0_estimate) {
  cell_.start();
}

double CachedDemCell::y_m() const { return cell_.points().empty() ? 0.0 : cell_.points().back().y_m; }
double CachedDemCell::p_N_m() const { return cell_.points().empty() ? 0.0 : cell_.points().back().p_N_m; }

CellResponse CachedDemCell::move_to(double y) {
  CellResponse out;
  if (y == y_m()) {
    out.y_m = y_m(), out.p_N_m = p_N_m();
    return out;
  }
  const auto t0 = Clock::now();
  dem::StepReport fault;
  const CellPoint p = cell_.advance(y, &fault);
  work_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
  ++moves_;
  steps_ += p.steps;
  dem::PushReport r = p.report();
  if (!fault.ok()) r.step = fault;
  const QuasiStaticCheck q = check_push(r, opt_);
  out.status = q.status, out.message = q.message;
  out.y_m = p.y_m, out.p_N_m = p.p_N_m;
  return out;
}

std::string CachedDemCell::checkpoint() const {
  blob::BlobWriter w;
  w.put<std::int64_t>(moves_), w.put<std::int64_t>(steps_);
  w.str(cell_.checkpoint());
  return w.b;
}

void CachedDemCell::restore(const std::string& blob) {
  blob::BlobReader r{blob, "DEM cell checkpoint"};
  moves_ = static_cast<long>(r.get<std::int64_t>());
  steps_ = static_cast<long>(r.get<std::int64_t>());
  cell_.restore(r.str());
  r.finish();
}

CellMonitors CachedDemCell::monitors() const {
  CellMonitors m;
  const auto& pts = cell_.points();
  const dem::CellMonitors d = pts.empty() ? const_cast<CachedCell&>(cell_).start().monitors : pts.back().after;
  m.porosity = d.porosity, m.coordination = d.coordination, m.unbalanced_force_ratio = d.ufr;
  m.inertial_number = pts.empty() ? 0.0 : pts.back().inertial_number;
  m.moves = moves_, m.steps = steps_, m.work_s = work_s_;
  const CellStart& s = const_cast<CachedCell&>(cell_).start();
  m.p0_N_m = s.p0_N_m, m.p0_noise_N_m = s.p0_noise_N_m;
  return m;
}

CellFactory cached_dem_cell_factory(std::shared_ptr<const CellCache> cache, dem::PileCellSpec base, std::uint64_t seed,
                                    PackingSource packing, DemCellOptions options, CurveGrid grid,
                                    std::function<double(double, double)> k0_of_depth, SizeCorrection sc) {
  return [=](int, double z, double D) -> std::unique_ptr<LateralCell> {
    const dem::PileCellSpec s = base.at_depth(z);
    DB_CHECK(std::abs(D - s.pile_diameter_m) <= 1e-12 * D, "cell diameter " << s.pile_diameter_m << " vs pile " << D);
    // under a size correction the DEM cell is pushed to the grid targets x a/b: another family
    const std::string family =
        grid_family(grid, D) + (sc.identity() ? "" : " size_correction " + to_string(sc.law) + " targets x " + fmt(sc.a / sc.b));
    CachedCell c(cache, s, seed, options.push, family, packing);
    const double k0 = sc.identity() ? k0_of_depth(z, D) : k0_of_depth(z, D) / sc.a;
    return size_corrected(std::make_unique<CachedDemCell>(std::move(c), options, k0), sc);
  };
}

CellFactory consolidated_dem_cell_factory(std::shared_ptr<const CellCache> cache, dem::PileCellSpec base,
                                          std::uint64_t seed, PackingSource packing, DemCellOptions options,
                                          std::function<double(double, double)> k0_of_depth, SizeCorrection sc) {
  return [=](int, double z, double D) -> std::unique_ptr<LateralCell> {
    const dem::PileCellSpec s = base.at_depth(z);
    DB_CHECK(std::abs(D - s.pile_diameter_m) <= 1e-12 * D, "cell diameter " << s.pile_diameter_m << " vs pile " << D);
    CachedCell c(cache, s, seed, options.push, "", packing);
    c.start();
    dem::PileSegmentCell cell = std::move(c.cell());
    const double k0 = sc.identity() ? k0_of_depth(z, D) : k0_of_depth(z, D) / sc.a;
    return size_corrected(std::make_unique<DemCell>(std::move(cell), options, k0), sc);
  };
}

}  // namespace dembeam::coupling
