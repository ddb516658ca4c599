// Scheme A, monotonic loading: every cell is pushed only forwards, as far as the largest
// deflection the beam has asked of it, and caches its (y, p) points; the beam reads the cached
// curves (PCHIP, interpolated between cell depths in normalised form, see
// curve_interpolation.hpp) as history-free springs. A cell extends its curve only when a trial
// deflection goes past what it knows — lazily inside the beam's residual, and ahead of time
// (in parallel across cells) from the trend of the last load steps. No DEM work is repeated:
// every move of a cell goes to a new point beyond its last one.
//
// Points lie on a fixed geometric grid in y (first step dy0, growth g, capped at dy_max), so a
// cell's curve is the same whatever the order and size of the requests: the result does not
// depend on the prefetch, on the thread count or on the partition of cells over processes.
// Loading is taken as monotone and symmetric: p(−y) = −p(y) (cells are pushed towards +y only).
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include "beam/pile_analysis.hpp"
#include "beam/py/py_spec.hpp"
#include "coupling/curve_interpolation.hpp"
#include "coupling/lateral_cell.hpp"

namespace dembeam::coupling {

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
  Normalisation norm() const { return {cell_->vertical_stress_Pa(), cell_->diameter_m()}; }
  /// Moves that extended the curve; wall time in moves [s].
  long moves() const { return moves_; }
  double cell_wall_s() const { return wall_s_; }
  std::mutex& mutex() { return mutex_; }
  /// Points and cell state as a blob, and back (same cell).
  std::string save() const;
  void load(const std::string& blob);

 private:
  std::unique_ptr<LateralCell> cell_;
  CurveGrid grid_;
  std::vector<double> y_{0.0}, p_{0.0};
  MonotoneCurve curve_;
  double requested_ = 0.0;
  long moves_ = 0;
  double wall_s_ = 0.0;
  std::mutex mutex_;
};

/// The cached curves of all cells, sorted by depth, and the interpolation onto stations.
class CurveSet {
 public:
  /// Cells at strictly increasing depths.
  explicit CurveSet(std::vector<std::unique_ptr<LateralCell>> cells, CurveGrid grid = {});
  /// From existing caches (shared: their points are reused, e.g. by adaptive placement).
  explicit CurveSet(std::vector<std::shared_ptr<CellCurveCache>> caches);
  int cells() const { return static_cast<int>(caches_.size()); }
  CellCurveCache& cache(int c) { return *caches_[c]; }
  std::shared_ptr<CellCurveCache> shared_cache(int c) const { return caches_[c]; }
  const CellCurveCache& cache(int c) const { return *caches_[c]; }
  const std::vector<double>& depths() const { return depths_; }
  /// p [N/m] and dp/dy at deflection y of a station at depth z with width D and stress σ'v,
  /// extending the cells concerned when needed (kRecoverable beyond their limit).
  Status evaluate(double z_m, const Normalisation& station, double y_m, CurvePoint* out);
  /// Extend every cell (threads across cells, static partition) to its own target [m].
  Status extend_all(const std::vector<double>& targets_m, int threads);
  long total_moves() const;
  /// Checkpoint of every cell's curve and state (resume of long runs: the DEM work is kept).
  std::string save() const;
  /// Restores a blob of save() of a set with the same cell depths (UserError kIo otherwise).
  void load(const std::string& blob);

 private:
  std::vector<std::shared_ptr<CellCurveCache>> caches_;
  std::vector<double> depths_;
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
  bool prefetch = true;  ///< extend cells ahead of each load step from the trend (in parallel)
  int threads = 0;       ///< threads across cells (0 = OpenMP default)
  beam::AnalysisOptions analysis;
};

struct SchemeAResult {
  beam::PileAnalysisResult analysis;
  long cell_moves = 0;       ///< all cells
  int prefetches = 0;        ///< ahead-of-time extensions
  double wall_cells_s = 0;   ///< time in cell moves (sum over cells)
  double wall_total_s = 0;
};

/// σ'v at a station from the soil profile (clamped at a small positive floor so that p̂ is
/// defined at the surface: 1 Pa).
double station_vertical_stress(const beam::py::SoilProfile& soil, double z_m);

/// Run `spec` with every station's spring read from the cells' cached curves. `set` keeps
/// its curves (and can be reused by a later run, which then reuses the points).
SchemeAResult run_scheme_a(const beam::PileAnalysisSpec& spec, std::shared_ptr<CurveSet> set,
                           const SchemeAOptions& options = {});

}  // namespace dembeam::coupling
