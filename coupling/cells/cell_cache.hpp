// The cell cache: DEM pile-segment cells reused across runs (core/cache_store.hpp holds the
// entries). Three stages, each its own entry:
//   packing       the packed grains of one gravel, porosity, cell geometry and seed (shared by
//                 every depth, as the seed does);
//   consolidated  the cell consolidated at one depth, at y = 0 (engine state + what the jobs
//                 report of it);
//   curve         the points of a push along one family of targets (py-cell: every
//                 sample_every_m; hybrid Scheme A: the curve grid in units of D) and the cell
//                 state after the last point.
// The key of an entry is a canonical TOML text: the resolved cell case (the same writer as
// `dembeam check`) with what does not change the stage's physics removed — the case name and
// question, [output], the thread count (results are bit-identical for any count,
// dem/engine.hpp), the other depths, the push end y_max_m, the post-processing windows
// (k_window_m, pu_band_m), checkpoint_every; the packing does not depend on the depth nor the
// curve-free stages on [push] — and a [cache] table with the stage, the depth, the target
// family and the engine version (dembeam version + a hash of the DEM engine and cell sources
// and the compiler, cmake/EngineHash.cmake). tests/dem_cells/test_cell_cache.cpp changes every
// key of a resolved cell case and checks which stage keys move.
//
// CachedCell runs one cell through the stages: a point whose target is the next one of the
// cached curve is served from it (no DEM work); past the cached curve the cell is restored from
// the cached end state and pushed on; a push that leaves the cached targets (another family,
// a shorter y_max whose end is not on the grid) restores the consolidated state and replays
// the cached points (deterministic: the same bits). Served and pushed points are the same
// numbers a fresh run gives: tests/hybrid/test_cell_cache_hybrid.cpp and
// tests/dem_cells/test_cell_cache.cpp compare them bit for bit.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/cache_store.hpp"
#include "core/table_writer.hpp"
#include "coupling/cells/dem_cell.hpp"
#include "coupling/cells/lateral_cell.hpp"
#include "coupling/cells/size_correction.hpp"
#include "coupling/schemes/scheme_a.hpp"
#include "dem/cells/pile_segment_cell.hpp"

namespace dembeam::coupling {

/// "dembeam 0.3.0 engine 0123456789abcdef": entries of another engine version are never found.
std::string cell_engine_version();

enum class CellStage { kPacking, kConsolidated, kCurve };
std::string to_string(CellStage s);

/// The targets of a push: py-cell samples (y_k = k × sample_every_m, the last one capped at
/// y_max_m) or the Scheme A grid (y_k = grid.point(k) × D, capped at limit_D × D).
std::string py_cell_family(double sample_every_m);
std::string grid_family(const CurveGrid& grid, double diameter_m);

/// The canonical key text of `stage` of the cell `cell` (its depth_m is the depth) packed with
/// `seed`; `push` and `family` only for kCurve.
std::string cell_key_text(const dem::PileCellSpec& cell, std::uint64_t seed, CellStage stage,
                          const dem::PushControl* push = nullptr, const std::string& family = "");

/// What the jobs report of a cell consolidated at its depth (and of its packing).
struct CellStart {
  dem::CellMonitors monitors;      ///< at y = 0
  double p0_N_m = 0, p0_noise_N_m = 0;
  double pile_rest_x_m = 0;        ///< pile centre x at y = 0
  bool consolidated = false;       ///< consolidation().converged
  std::int64_t consolidation_steps = 0;
  double pile_force_error = 0;     ///< consolidation().pile_force_error
  // the packing it came from
  std::int64_t packing_grains = 0;
  double packing_porosity = 0;
  bool packing_converged = false;
  double packing_wall_s = 0;
  /// the packing's porosity target (of the packing, or with porosity_target_state =
  /// "consolidated" of the consolidated cell) met; the control's one-line message
  bool packing_target_reached = true;
  std::string packing_control_message;
};

/// The porosity target of a packing met (PorosityControlReport::reached, or the consolidated
/// control's when active; the legacy procedure has no target: true) and its message.
bool packing_target_reached(const dem::CellPacking& pk);
std::string packing_control_message(const dem::CellPacking& pk);

/// One move of the pile: the target, the push report and the monitors after it.
struct CellPoint {
  double target_m = 0;
  double y_m = 0, p_N_m = 0, p_mean_N_m = 0, velocity_m_s = 0, inertial_number = 0, ufr = 0;
  std::int64_t steps = 0;          ///< DEM steps of this move
  bool relaxed = false;
  double wall_s = 0;               ///< wall time of the move when it was pushed [s]
  dem::CellMonitors after;         ///< monitors after the move
  /// The push report it stands for (step ok).
  dem::PushReport report() const;
};

/// The data of a kCurve entry (what CachedCell reads): the start, the points, the cell's state
/// after the last point.
struct CachedCurve {
  CellStart start;
  std::vector<CellPoint> points;
  std::string end_state;  ///< PileSegmentCell::checkpoint() after the last point
};
/// Parse the data of a kCurve entry / a kConsolidated entry (start and cell state). UserError
/// (kIo) naming `source` on damaged data (a curve without points included).
CachedCurve read_curve_entry(const std::string& data, const std::string& source);
std::pair<CellStart, std::string> read_consolidated_entry(const std::string& data, const std::string& source);

/// The cache of a run: a store, or none (everything computed, nothing stored).
struct CellCache {
  std::shared_ptr<const cache::Store> store;  ///< null: no cache
  /// Counters for the summary (atomic updates under the mutex).
  struct Counters {
    int packings_served = 0, packings_made = 0;
    int starts_served = 0, starts_made = 0;  ///< consolidated states (or a curve's start)
    long points_served = 0, points_pushed = 0, points_replayed = 0;
    int curves_written = 0;
  };
  Counters counters() const;
  void count(const std::function<void(Counters&)>& f) const;
  /// A cell start of the run (CachedCell: made or served) whose packing missed its porosity
  /// target: what a run warns of. One per depth and grain multiplier.
  struct MissedTarget {
    double depth_m = 0, grain_multiplier = 0;
    std::string message;
  };
  void note_start(const dem::PileCellSpec& cell, const CellStart& start) const;
  std::vector<MissedTarget> missed_targets() const;
  explicit CellCache(std::shared_ptr<const cache::Store> s = nullptr) : store(std::move(s)) {}

 private:
  mutable std::mutex mutex_;
  mutable Counters counters_;
  mutable std::vector<MissedTarget> missed_;
};

/// The `cell_cache` object of a run's summary: the folder ("" = no cache) and the counters.
Json cell_cache_summary(const CellCache& cache, const std::string& folder);

/// The packing of `cell` with `seed`: from the cache when there, else made (and stored).
std::shared_ptr<const dem::CellPacking> cached_packing(const CellCache& cache, const dem::PileCellSpec& cell,
                                                       std::uint64_t seed, bool* served = nullptr);

/// Lazily made or fetched packing of the cell at a depth [m], shared by the cells of a run
/// (thread-safe, made once: once for every depth, or with porosity_target_state =
/// "consolidated" once per depth, the packing then being made for that depth's consolidation).
using PackingSource = std::function<std::shared_ptr<const dem::CellPacking>(double depth_m)>;
PackingSource lazy_packing(std::shared_ptr<const CellCache> cache, dem::PileCellSpec cell, std::uint64_t seed);

/// One cell at one depth run through the cached stages.
class CachedCell {
 public:
  CachedCell(std::shared_ptr<const CellCache> cache, dem::PileCellSpec cell, std::uint64_t seed,
             dem::PushControl push, std::string family, PackingSource packing);
  ~CachedCell();
  CachedCell(CachedCell&&) noexcept;

  /// The consolidated start: from the curve entry or the consolidated entry when there, else
  /// the cell is consolidated from the packing (and the consolidated entry stored).
  const CellStart& start();
  /// Move to `target` [m]: served from the cached curve when `target` is its next target, else
  /// pushed. A fired guard gives a point whose report() is not ok (`fault` says why); the cell
  /// is then unusable and nothing more is stored.
  CellPoint advance(double target_m, dem::StepReport* fault = nullptr);
  /// The points so far (served and pushed).
  const std::vector<CellPoint>& points() const { return points_; }
  /// The DEM cell at the current point (restored from the cached end state, or replayed from
  /// the consolidated state when the current point is inside the cached curve).
  dem::PileSegmentCell& cell();
  /// Call `f` with the DEM cell at y = 0 (for a snapshot): the cell itself while it is there and
  /// not yet moved, else a cell restored from the consolidated entry (consolidated again when
  /// the cache has lost it) that is dropped afterwards; this cell's points are left as they are.
  void with_start_cell(const std::function<void(const dem::PileSegmentCell&)>& f);
  /// True when the DEM cell exists (pushed or restored); false while points are served.
  bool materialized() const { return cell_ != nullptr; }
  /// Store the curve entry when this cell knows more points than the cache holds.
  void publish();
  /// Threads of the DEM cell (results do not depend on them).
  void set_threads(int threads);
  /// The whole state (served or real) as a blob, and back.
  std::string checkpoint() const;
  void restore(const std::string& blob);
  /// The cell's spec (depth set).
  const dem::PileCellSpec& spec() const { return spec_; }
  /// Where the start came from: "curve", "consolidated", "made".
  const std::string& start_source() const { return start_source_; }
  /// Cached points available at the start of the run.
  std::size_t cached_points() const;

 private:
  struct Curve;
  void load_start();
  void consolidate_or_restore_start();
  std::shared_ptr<const CellCache> cache_;
  dem::PileCellSpec spec_;
  std::uint64_t seed_;
  dem::PushControl push_;
  std::string family_;
  PackingSource packing_;
  std::string key_consolidated_, key_curve_;
  std::optional<CellStart> start_;
  std::string start_source_;
  std::unique_ptr<Curve> cached_;           // the curve entry found (points + end state)
  std::vector<CellPoint> points_;
  std::unique_ptr<dem::PileSegmentCell> cell_;  // the real cell at points_.size(), when it exists
  bool broken_ = false;                      // a guard fired: nothing more is stored
  int threads_ = 1;
};

/// The LateralCell of Scheme A on a CachedCell: move_to(y) = advance(y) with DemCell's
/// quasi-static checks (coupling/dem_cell.hpp check_push), also on served points.
class CachedDemCell final : public LateralCell {
 public:
  CachedDemCell(CachedCell cell, DemCellOptions options, double k0_estimate);
  CellResponse move_to(double y_m) override;
  double y_m() const override;
  double p_N_m() const override;
  std::string checkpoint() const override;
  void restore(const std::string& blob) override;
  double depth_m() const override { return cell_.spec().depth_m; }
  double diameter_m() const override { return cell_.spec().pile_diameter_m; }
  double vertical_stress_Pa() const override { return cell_.spec().vertical_stress_Pa(); }
  double initial_stiffness_estimate() const override { return k0_; }
  CellMonitors monitors() const override;
  void set_threads(int threads) override { cell_.set_threads(threads); }
  std::string name() const override { return "dem_pile_segment"; }
  CachedCell& cached() { return cell_; }
  const CachedCell& cached() const { return cell_; }

 private:
  CachedCell cell_;
  DemCellOptions opt_;
  double k0_;
  long moves_ = 0, steps_ = 0;
  double work_s_ = 0;
};

/// Scheme A cells through the cache: each made cell has its start ready (consolidated or
/// served), its points served from or pushed into the cache. With a size correction `sc`
/// (coupling/cells/size_correction.hpp) every cell is a SizeCorrectedCell: the DEM cell is
/// pushed to the grid targets × a / b, a family of targets of its own in the cache.
/// `k0_of_depth` estimates the true gravel's initial tangent (the DEM cell's is that / a).
CellFactory cached_dem_cell_factory(std::shared_ptr<const CellCache> cache, dem::PileCellSpec base,
                                    std::uint64_t seed, PackingSource packing, DemCellOptions options,
                                    CurveGrid grid, std::function<double(double z, double D)> k0_of_depth,
                                    SizeCorrection sc = {});
/// Scheme B cells (path-dependent: no curve stage): DemCells from the cached consolidated state,
/// each a SizeCorrectedCell under a size correction `sc` (as above).
CellFactory consolidated_dem_cell_factory(std::shared_ptr<const CellCache> cache, dem::PileCellSpec base,
                                          std::uint64_t seed, PackingSource packing, DemCellOptions options,
                                          std::function<double(double z, double D)> k0_of_depth,
                                          SizeCorrection sc = {});

}  // namespace dembeam::coupling
