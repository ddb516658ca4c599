// Scheme A, monotonic loading: every cell is pushed only forwards, as far as the largest
// deflection the beam has asked of it, and caches its (y, p) points; the beam reads the cached
// curves (PCHIP, interpolated between cell depths in normalised form, see
// curve_interpolation.hpp) as history-free springs. A cell extends its curve only when a trial
// deflection goes past what it knows. No DEM work is repeated: every move of a cell goes to a
// new point beyond its last one.
//
// Prefetch (ahead of each load step, concurrent across cells): before load step k the beam
// solves steps 1..k on a "dry" curve set — each cached curve is used as it is, extended
// linearly with its end slope beyond its last point, and no cell moves; every deflection the
// dry solve asks beyond a cell's final range is recorded as that cell's demand. All cells with
// a demand are then extended together (CurveSet::extend_all: threads across cells, and threads
// inside a cell when fewer cells than threads need work), and the dry solve is repeated until
// it asks nothing new. The real solve that follows then finds every point it needs cached, so
// cells are extended in parallel batches instead of one at a time inside the beam's residual
// (lazy extension stays as the safety net and is counted: SchemeAResult::lazy_moves).
//
// Points lie on a fixed geometric grid in y (first step dy0, growth g, capped at dy_max), so a
// cell's curve is the same whatever the order and size of the requests: the result does not
// depend on the prefetch, on the thread count or on the partition of cells over processes.
// Loading is taken as monotone and symmetric: p(−y) = −p(y) (cells are pushed towards +y only).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "beam/pile_analysis.hpp"
#include "beam/py/py_spec.hpp"
#include "coupling/schemes/curve_interpolation.hpp"
#include "coupling/cells/cell_counters.hpp"
#include "coupling/cells/lateral_cell.hpp"

namespace dembeam::coupling {

/// Format version of the curve set's payload (core/blob kind kCurveSet, the hybrid checkpoint
/// under scheme = "monotonic"): 2 carries the work counters (CellCounters per cell, the curve's
/// own move count, SchemeAProgress); 3: the cells' DEM engine states inside are core/blob
/// payloads with no frame of their own (dem::kEngineStateVersion 10); 4: with the grains'
/// stiffness factors (dem::kEngineStateVersion 11). A file of another version is refused on
/// --resume.
inline constexpr std::uint32_t kCurveSetFormat = 4;

/// Where run_scheme_a stands and what it has counted, saved with the curve set: a resumed run
/// continues its prefetch where the saved one was (no dry solve repeated) and reports the
/// counts of the whole run (SchemeAResult), as the uninterrupted run does.
struct SchemeAProgress {
  int next_step = 1;   ///< prefetch: the load step of the next dry solve (steps + 1: prefetch over)
  int next_round = 0;  ///< ... and its round (0-based)
  long cell_moves = 0, lazy_moves = 0;
  int prefetches = 0, dry_solves = 0;
  std::vector<long> step_moves;      ///< per load step (empty: nothing counted yet)
  std::vector<int> step_dry_solves;  ///< per load step (as step_moves)
};

/// Grid of the cached points and limits, in units of the cell's diameter.
struct CurveGrid {
  double first_step_D = 0.0005; ///< first point at y = first_step_D · D [-]
  double growth = 1.2;          ///< ratio of successive steps [-]
  double max_step_D = 0.02;     ///< largest step [-]
  double limit_D = 0.6;         ///< a cell is never pushed beyond limit_D · D [-]
  /// Grid point k ≥ 0 [in units of D] (point 0 is y = 0).
  double point(int k) const;
};

/// One cell and the curve it has produced so far.
class CellCurveCache {
 public:
  CellCurveCache(std::unique_ptr<LateralCell> cell, CurveGrid grid);
  /// Make the curve known up to y [m] without look-ahead (pushes the cell over the next grid points). kRecoverable
  /// beyond the grid limit or when a move fails (the points obtained so far are kept).
  Status extend_to(double y_m);
  /// The y [m] up to which the curve must be known for an evaluation at y [m] to be final
  /// (the grid point after the one at or above y, capped at the limit); +inf beyond the limit.
  double final_target(double y_m) const;
  /// Make the curve final on the interval containing y [m]: known up to the grid point after
  /// the one at or above y (PCHIP slopes there depend on one neighbour further), so that an
  /// evaluation never changes after a later extension. kRecoverable beyond the limit.
  /// `is_request`: counts as a deflection asked of the cell (false for prefetching).
  Status ensure(double y_m, bool is_request = true);
  /// Largest y known [m].
  double known_y() const { return y_.back(); }
  /// Largest y asked so far (trials included) [m].
  double requested_y() const { return requested_; }
  void note_request(double y_m) { requested_ = std::max(requested_, y_m); }
  /// Normalised curve p̂(ŷ) through the points (rebuilt after every extension).
  const MonotoneCurve& normalised() const { return curve_; }
  const std::vector<double>& y_points() const { return y_; }
  const std::vector<double>& p_points() const { return p_; }
  const LateralCell& cell() const { return *cell_; }
  LateralCell& cell() { return *cell_; }
  const CurveGrid& grid() const { return grid_; }
  Normalisation norm() const { return {cell_->vertical_stress_Pa(), cell_->diameter_m()}; }
  /// Moves that extended the curve (of the whole run when it was resumed); wall time in moves
  /// in this process [s].
  long moves() const { return moves_; }
  double cell_wall_s() const { return wall_s_; }
  std::mutex& mutex() { return mutex_; }
  /// Points, move count, the cell's counters (`counters`, CellMonitors of the whole run) and the
  /// cell's state as a blob, and back (same cell; `source` names the file in messages). load()
  /// returns the saved counters.
  std::string save(const CellCounters& counters) const;
  CellCounters load(const std::string& blob, const std::string& source = "curve set");
  /// save() with `cell_blob` as the cell's state (the checkpoint of a cell moved by another
  /// process, coupling/schemes/mpi_curve_host.hpp).
  std::string save_with_cell(const std::string& cell_blob, const CellCounters& counters) const;
  /// The points, move count and move time alone, and back: what a cache on another process
  /// needs to read the curve of a cell moved elsewhere (requests are not included: they are
  /// noted where the beam asks).
  std::string points() const;
  void set_points(const std::string& blob);

 private:
  /// The normalised PCHIP curve through the points (at least two).
  void rebuild_curve();
  std::unique_ptr<LateralCell> cell_;
  CurveGrid grid_;
  std::vector<double> y_{0.0}, p_{0.0};
  MonotoneCurve curve_;
  double requested_ = 0.0;
  long moves_ = 0;
  double wall_s_ = 0.0;
  std::mutex mutex_;
};

/// Where the cells of a CurveSet are moved when some live in other processes (MPI ranks,
/// coupling/schemes/mpi_curve_host.hpp). The set keeps a cache of every cell's points; the host
/// moves the cells and brings the new points into those caches.
class CurveHost {
 public:
  virtual ~CurveHost() = default;
  /// CellCurveCache::extend_to(y_m[k]) of cells[k] where each cell lives, all together; the
  /// caches handed to the CurveSet hold the new points afterwards. One status per cell.
  virtual std::vector<Status> extend_to(const std::vector<int>& cells, const std::vector<double>& y_m) = 0;
  /// The state of cell c's DEM (LateralCell::checkpoint()) from where it lives.
  virtual std::string cell_checkpoint(int c) = 0;
  /// Restores cell c where it lives from a blob of CellCurveCache::save() (points and state).
  virtual void load(int c, const std::string& cache_blob) = 0;
  /// Monitors of cell c from where it lives.
  virtual CellMonitors monitors(int c) = 0;
};

/// The cached curves of all cells, sorted by depth, and the interpolation onto stations.
class CurveSet {
 public:
  /// Cells at strictly increasing depths.
  explicit CurveSet(std::vector<std::unique_ptr<LateralCell>> cells, CurveGrid grid = {});
  /// From existing caches (shared: their points are reused, e.g. by adaptive placement).
  explicit CurveSet(std::vector<std::shared_ptr<CellCurveCache>> caches);
  /// Caches of cells at strictly increasing depths whose cells are moved by `host` (the first
  /// grid point of every cell is made, as by the constructor from cells). Used from one thread.
  CurveSet(std::vector<std::shared_ptr<CellCurveCache>> caches, std::shared_ptr<CurveHost> host);
  int cells() const { return static_cast<int>(caches_.size()); }
  CellCurveCache& cache(int c) { return *caches_[c]; }
  std::shared_ptr<CellCurveCache> shared_cache(int c) const { return caches_[c]; }
  const CellCurveCache& cache(int c) const { return *caches_[c]; }
  const std::vector<double>& depths() const { return depths_; }
  /// p [N/m] and dp/dy at deflection y of a station at depth z with width D and stress σ'v,
  /// extending the cells concerned when needed (kRecoverable beyond their limit).
  Status evaluate(double z_m, const Normalisation& station, double y_m, CurvePoint* out);
  /// Extend every cell to its own target [m], concurrently: the cells that need work are spread
  /// over min(threads, cells needing work) threads (dynamic schedule), each cell's DEM running
  /// on threads / that many threads (LateralCell::set_threads). Results do not depend on it.
  Status extend_all(const std::vector<double>& targets_m, int threads);
  /// Dry mode (prefetch prediction): evaluate() never moves a cell; it uses the cached curves
  /// as they are (linear beyond the last point) and records, per cell, the largest
  /// final_target() beyond the known range that was asked. end_dry() returns those demands
  /// (0 where none) and leaves dry mode.
  void begin_dry();
  std::vector<double> end_dry();
  /// Factor on cell c's reaction (scales[c] × its p̂ and slope in evaluate(); empty = none, the
  /// default): the sensitivity of an answer to a relative change of one cell's soil reaction
  /// (coupling/schemes/fidelity_refinement.hpp). One factor per cell, or empty.
  void set_scales(std::vector<double> scales);
  /// Cell moves made inside evaluate() (the beam's residual: one cell at a time).
  long lazy_moves() const { return lazy_moves_; }
  long total_moves() const;
  /// Checkpoint of every cell's curve, counters and state, and the progress of the run
  /// (resume of long runs: the DEM work is kept). The same bytes whether the cells live here or
  /// are moved by a host.
  std::string save(const SchemeAProgress& progress = {}) const;
  /// Restores a blob of save() of a set with the same cell depths and returns its progress
  /// (UserError kIo otherwise, naming `source`). The counters are range-checked and checked
  /// against what the points imply: a curve's moves at least its points after the first, a
  /// cell's moves at most its curve's, the run's moves at most all curves' and their parts
  /// (lazy, per step) at most the run's, the dry solves per step summing to all of them.
  SchemeAProgress load(const std::string& blob, const std::string& source = "curve set");
  /// Monitors of cell c after its last move (from where the cell lives); its counters are those
  /// of the whole run when the set was loaded from a checkpoint.
  CellMonitors monitors(int c) const;

 private:
  /// CellCurveCache::ensure(y_m, is_request) of cell c, through the host when there is one.
  Status ensure_cell(int c, double y_m, bool is_request);
  /// The cell's own monitors, from where it lives.
  CellMonitors live_monitors(int c) const;
  std::vector<std::shared_ptr<CellCurveCache>> caches_;
  std::vector<CounterCarry> carry_;  ///< per cell: the counters of a loaded checkpoint
  std::shared_ptr<CurveHost> host_;
  std::vector<double> depths_;
  bool dry_ = false;
  std::vector<double> demand_;
  std::vector<double> scale_;
  long lazy_moves_ = 0;
};

/// A history-free station spring on a CurveSet.
class CachedCurveSpring final : public beam::SoilReaction {
 public:
  CachedCurveSpring(std::shared_ptr<CurveSet> set, double z_m, Normalisation station);
  Status trial(double y, beam::SoilResponse* out) override;
  void commit() override {}
  void revert() override {}
  std::string_view name() const override { return "dem_cells_interpolated"; }
  double initial_stiffness() const override;
  std::unique_ptr<beam::SoilReaction> fresh_copy() const override;

 private:
  std::shared_ptr<CurveSet> set_;
  double z_;
  Normalisation norm_;
};

struct SchemeAOptions {
  CurveGrid grid;
  bool prefetch = true;  ///< extend cells ahead of each load step from a dry solve (in parallel)
  int threads = 0;       ///< threads for the cells (0 = OpenMP default)
  int max_prefetch_rounds = 50;  ///< dry solves per load step at most
  /// Called after every prefetch extension (e.g. to checkpoint the cells: CurveSet::save of the
  /// progress passed here).
  std::function<void(const SchemeAProgress&)> on_extend;
  /// The progress loaded with the set (CurveSet::load) when the run continues a checkpoint:
  /// the prefetch goes on from there and the counts add to it. UserError (kIo) when it does not
  /// fit the case (another number of load steps, a position beyond them).
  const SchemeAProgress* resume = nullptr;
  beam::AnalysisOptions analysis;
};

/// The counts are of the whole run, a resumed one included (SchemeAOptions::resume); the wall
/// times are of this call.
struct SchemeAResult {
  beam::PileAnalysisResult analysis;
  long cell_moves = 0;       ///< all cells
  long lazy_moves = 0;       ///< of which made one at a time inside the beam's residual
  int prefetches = 0;        ///< ahead-of-time (concurrent) extensions
  int dry_solves = 0;        ///< prefetch prediction solves
  double wall_prefetch_s = 0;  ///< wall time of the concurrent extensions
  double wall_dry_s = 0;     ///< wall time of the dry solves (beam)
  /// Per load step (index step − 1): cell moves made for it (prefetch before it + lazy during
  /// it), dry solves before it, wall time of its prefetch extensions [s].
  std::vector<long> step_moves;
  std::vector<int> step_dry_solves;
  std::vector<double> step_wall_prefetch_s;
  double wall_cells_s = 0;   ///< time in cell moves (sum over cells)
  double wall_total_s = 0;
  /// Where the run stopped and its counts: what CurveSet::save keeps for a resume.
  SchemeAProgress progress;
};

/// σ'v at a station from the soil profile (clamped at a small positive floor so that p̂ is
/// defined at the surface: 1 Pa).
double station_vertical_stress(const beam::py::SoilProfile& soil, double z_m);

/// The station springs of `spec` on `set` (CachedCurveSpring at every station inside the soil,
/// σ'v from the profile): what run_scheme_a solves with.
beam::SpringFactory curve_spring_factory(const beam::PileAnalysisSpec& spec, std::shared_ptr<CurveSet> set);

/// Run `spec` with every station's spring read from the cells' cached curves. `set` keeps
/// its curves (and can be reused by a later run, which then reuses the points).
SchemeAResult run_scheme_a(const beam::PileAnalysisSpec& spec, std::shared_ptr<CurveSet> set,
                           const SchemeAOptions& options = {});

}  // namespace dembeam::coupling
