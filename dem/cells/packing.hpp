// Grain sizes and the radius-expansion packing of a DEM cell (seed §2.2: "porosity can be
// achieved by the loading of boundaries (walls)"; §3.2.1: "different porosities were created by
// generating different amounts of particles in a uniform region").
//
// Procedure (PFC radius expansion): the number of grains is fixed by the target porosity of the
// generation region; centres are drawn uniformly (not inside the pile, not through a wall) at a
// reduced radius; the radii are then grown in stages to full size while the walls stay fixed;
// the caller (cell builders) afterwards servo-loads the walls to the consolidation stress, which
// sets the final porosity (reported, never forced).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/engine.hpp"

namespace dembeam::dem {

/// How diameters are distributed between d_min and d_max.
enum class SizeDistribution {
  kUniformByVolume,  ///< mass passing linear in d (docs/gravel_py.md §5 central estimate)
  kUniformByNumber,  ///< diameters uniform by number (PFC `generate` default)
};

/// A grain-size distribution [m]; `multiplier` scales every diameter (coarse graining, seed
/// §3.2.2 "gravel size 1–7 times that of gravel 126").
struct Gradation {
  double d_min_m = 12.5e-3;  ///< smallest diameter [m] (before the multiplier)
  double d_max_m = 16e-3;    ///< largest diameter [m] (before the multiplier)
  SizeDistribution distribution = SizeDistribution::kUniformByVolume;  ///< see SizeDistribution
  double multiplier = 1.0;   ///< grain-size multiplier s [-] (1 = the named gravel)
  /// Mean diameter of the label, (d_min + d_max)/2 × s [m] (docs/gravel_py.md A3).
  double d_mean_m() const { return 0.5 * (d_min_m + d_max_m) * multiplier; }
};

/// Draws diameters [m] until their solid volume reaches `solid_volume_m3`; deterministic for a
/// given seed (mt19937_64, 53-bit uniforms).
std::vector<double> sample_diameters(const Gradation& g, double solid_volume_m3,
                                     std::uint64_t seed);

/// A vertical cylinder to keep free of grains (the pile) [m].
struct Exclusion {
  bool active = false;       ///< false: no exclusion
  double x = 0, y = 0;       ///< axis position [m]
  double radius = 0;         ///< [m]
};

/// Automatic porosity control. Each trial grows the grains (their number fixed by the target
/// porosity of the cell region) in a box of growth porosity n_g, compresses them to the
/// packing stress with the servo at a compaction friction f, restores the gravel's friction,
/// re-consolidates and measures the porosity. One parameter x ∈ [−1, 1] sets the procedure
/// (larger x, looser packing):
///  * x ≤ 0: n_g = target + generation_offset (a loose gas, grown once and shared), f =
///    f_gravel (1 + x) during the compression (the classic dense preparation: less friction,
///    denser; x = −1 frictionless);
///  * x > 0: f = f_gravel, n_g = target + generation_offset − x (generation_offset +
///    prestress_offset): grown nearer to, or beyond, the target the grains jam during the
///    growth and the servo then relieves them, which jams looser than a compression from a
///    gas. (A compaction friction above f_gravel does not help: restoring f collapses the
///    packing back, measured on soil 532; nor does a faster compression, measured on 126.)
/// x starts at 0 (the natural packing), is bracketed (half way, then the bound) and found by
/// regula falsi (Illinois). A target outside [n(−1), n(+1)] cannot be reached: the closest
/// packing is kept and the report says so.
///
/// Coarse-seeded search (coarse_fraction > 0): that search runs first on a coarse cell, the
/// region narrowed in x and y (narrowed_region: the height, the gradation, the pile and the
/// procedure kept) to coarse_fraction of its soil volume. Its trials give n(x) near the target;
/// the full-size cell is compacted once, at the x where the coarse relation crosses the target.
/// Within the tolerance, that is the packing. Otherwise the full-size search continues from that
/// trial (its first step along the coarse slope, then bracket and regula falsi as above, at
/// most max_trials full-size compactions), and only porosities a full-size trial reached are
/// reported.
struct PorosityControl {
  double tolerance = 0.004;        ///< |n − target| accepted [-]
  int max_trials = 7;              ///< compactions at most (full-size; the coarse search has as many)
  double prestress_offset = 0.03;  ///< growth porosity = target − this at x = 1 [-]
  double generation_offset = 0.06; ///< growth porosity = target + this [-]
  /// Soil volume of the coarse cell / the cell's [-]: 0 = no coarse search (every trial at full
  /// size); in (0, 1): the coarse-seeded search above
  double coarse_fraction = 0;
  /// Compaction friction at parameter x [-].
  double friction_at(double x, double f_gravel) const { return x < 0 ? f_gravel * (1.0 + x) : f_gravel; }
  /// Growth porosity at parameter x [-].
  double generation_porosity_at(double x, double target) const {
    return x <= 0 ? target + generation_offset
                  : target + generation_offset - x * (generation_offset + prestress_offset);
  }
};

/// Generation controls of the radius expansion.
struct PackingControl {
  double initial_scale = 0.55;   ///< radii start at this fraction of full size [-]
  int stages = 12;               ///< growth stages to full size
  int steps_per_stage = 300;     ///< DEM steps per stage
  int relax_steps = 3000;        ///< max steps of the final relaxation at full size
  double relax_ufr = 1e-2;       ///< stop relaxing below this unbalanced-force ratio [-]
  /// Stop relaxing, too, once the mean stress of the grains (Monitors::mean_stress over the
  /// growth box: grain–grain and grain–wall contacts) is below this fraction of the stress the
  /// packing is then compacted to (grow_grains' `compaction_stress_Pa`) [-]; 0 = off. The
  /// growth box of the porosity control is looser than jamming: the overlaps the last stage
  /// left relax within a few hundred steps, and then the unbalanced-force ratio of a gas of
  /// sparse contacts no longer measures equilibrium (it falls for thousands of steps more). A
  /// packing that jams during the growth keeps its stress and relaxes by the ratio as before.
  double relax_stress_ratio = 0;
  /// Grain friction while growing, and the switch of the porosity control: −1 (default) =
  /// automatic (PorosityControl: the friction of the compaction is searched so that the target
  /// porosity is met); ≥ 0 = the legacy procedure, grown with this friction in the target
  /// region, porosity set by the servo (lands near jamming whatever the target).
  double friction = -1;
  PorosityControl control;       ///< the automatic control (used when friction = −1)
};

/// One compaction of the search.
struct PorosityTrial {
  double parameter = 0;            ///< x of PorosityControl [-]
  double friction = 0;             ///< compaction friction [-]
  double generation_porosity = 0;  ///< growth porosity [-]
  double porosity = 0;             ///< porosity measured after the gravel's f is restored [-]
  std::int64_t steps = 0;          ///< DEM steps of the trial
  bool converged = false;          ///< both consolidations met their criteria
  bool coarse = false;             ///< a trial of the coarse cell (PorosityControl::coarse_fraction)
  /// coarse: the coarse cell's own porosity (`porosity` is the one transferred to the cell) [-]
  double measured_porosity = 0;
};

/// Outcome of the porosity control.
struct PorosityControlReport {
  bool active = false;             ///< false: legacy procedure (PackingControl::friction ≥ 0)
  bool reached = false;            ///< |porosity − target| ≤ tolerance
  double target = 0;               ///< asked [-]
  double porosity = 0;             ///< of the packing kept (the closest trial) [-]
  double parameter = 0;            ///< its x [-]
  double friction = 0;             ///< its compaction friction [-]
  double generation_porosity = 0;  ///< its growth porosity [-]
  std::vector<PorosityTrial> trials;  ///< the full-size compactions, in order
  std::vector<PorosityTrial> coarse_trials;  ///< the coarse cell's, in order (none: no coarse search)
  std::string message;             ///< one line for logs and summaries
};

/// The one sentence of a porosity target not reached, for logs and summaries (the porosity
/// control's and the consolidated control's message; a hybrid prefixes the cell and its depth):
/// `porosity target T of <whose> NOT reached: N is kept, the closest; <rule>`, `whose` "the
/// packing" (porosity_target_state = "packed") or "the consolidated cell" ("consolidated"),
/// `rule` what was missed and why.
std::string porosity_target_missed(bool consolidated, double target, double kept, const std::string& rule);

/// Observer of the porosity search (a long packing's progress): called after each trial with
/// the trial and its index (0-based, among the trials of its cell: PorosityTrial::coarse).
/// Null (default) = none. Set by a command to log.
using PorosityTrialObserver = void (*)(const PorosityTrial& trial, int index);
void set_porosity_trial_observer(PorosityTrialObserver observer);

/// The trial the porosity search keeps: the one strictly closer to the target than every
/// earlier one (the first on ties).
class ClosestTrial {
 public:
  explicit ClosestTrial(double target) : target_(target) {}
  /// True, and remembered, when `porosity` is strictly closer to the target than all before.
  bool improves(double porosity) {
    const double err = std::fabs(porosity - target_);
    if (!(err < best_error_)) return false;
    best_error_ = err;
    return true;
  }
  double best_error() const { return best_error_; }  ///< |n − target| of the kept trial

 private:
  double target_;
  double best_error_ = 1e300;
};

/// Where the search of PorosityControl starts: the first trial's x and the expected slope
/// dn/dx near it (from a coarse search; 0 = unknown: the moves half way, then to the bound).
struct SearchStart {
  double x = 0;      ///< first trial's parameter, in [−1, 1]
  double slope = 0;  ///< dn/dx expected [-]; > 0 used, else unknown
};

/// The search of PorosityControl (its coarse_fraction is not looked at: one cell). `trial(x)`
/// compacts at parameter x and returns the trial (with its friction and rate filled in); the
/// caller keeps the state of the trial that ClosestTrial keeps, the one the report names.
/// From `start`: the first trial at start.x; with a slope, each move towards the target is the
/// secant step (the expected slope first, then that of the last two trials when it is
/// positive), the bound after a step that does not bracket the target.
PorosityControlReport search_compaction(double target, const PorosityControl& ctrl,
                                        const std::function<PorosityTrial(double x)>& trial,
                                        SearchStart start = {});

/// The x and slope where the trials' n(x) crosses the target: the secant of the two trials
/// that bracket the target nearest to it (else of the two trials closest to the target);
/// slope 0 when the trials give no positive one (then x is the closest trial's).
SearchStart crossing(const std::vector<PorosityTrial>& trials, double target);

/// Grains of a growth: centres and radii [m].
struct GrownGrains {
  Eigen::Matrix3Xd x;
  Eigen::VectorXd r;
};

/// A compacted trial as the search sees it: its measured porosity (of the soil volume of `box`,
/// the pile excluded), the grains and the cell's box (its walls) at the end of the compaction.
struct CompactedGrains {
  double porosity;
  const Eigen::Matrix3Xd& x;
  const Eigen::VectorXd& r;
  Box box;
};

/// The porosity search of a cell (search_compaction with the trial procedure every cell
/// shares). At parameter x the grains of `region` (their number and sizes) are grown in the
/// control's growth box, that region enlarged (enlarged_region) to the growth porosity at x, by
/// `grow(region, box)`; the loose gas of x ≤ 0 is grown once per region and reused.
/// `compact(box, grains, friction, keep)` then compacts them at the compaction friction of x
/// (PorosityControl::friction_at of `f_cell`, the cell's own friction), restores f_cell,
/// measures the porosity and returns the trial (porosity, steps, converged); once the porosity
/// is measured it calls `keep` with it and the compacted grains and, when that is true (the
/// trial the search keeps so far), saves its state as the cell's packing (never true for a
/// coarse trial). With ctrl.coarse_fraction > 0 the search is the coarse-seeded one of
/// PorosityControl: the coarse cell is narrowed_region(region, ex, coarse_fraction,
/// kCoarseClearance d_max_m) (d_max_m: the largest grain diameter) and each coarse trial's
/// porosity is carried over to the cell's size by transferred_porosity (layer kWallLayer
/// d_max_m); the coarse cell's own porosity is its measured_porosity.
using KeepTrial = std::function<bool(const CompactedGrains& compacted)>;
using GrowTrialGrains = std::function<GrownGrains(const Box& region, const Box& box)>;
using CompactTrial = std::function<PorosityTrial(const Box& box, const GrownGrains& grains, double friction,
                                                 const KeepTrial& keep)>;
/// `start` (non-null): the full-size search starts there and no coarse search is run (a
/// repacking seeded by the trials of an earlier search, crossing()).
PorosityControlReport search_porosity(const Box& region, const Exclusion& ex, double target, double f_cell,
                                      const PorosityControl& ctrl, double d_max_m, const GrowTrialGrains& grow,
                                      const CompactTrial& compact, const SearchStart* start = nullptr);

/// The coarse cell of the coarse-seeded search: `region` narrowed in x and y by one factor s
/// about the pile axis (or the centre), its height kept, so that its soil volume (the pile
/// excluded) is `fraction` of the region's; s is raised, up to 1, until every lateral wall
/// stands at least `clearance` from the pile surface (no exclusion: from the centre).
Box narrowed_region(const Box& region, const Exclusion& ex, double fraction, double clearance);

/// Soil volume of `region` [m³]: the part of the exclusion (full or half) inside it removed.
double soil_volume(const Box& region, const Exclusion& ex);

/// The coarse cell's lateral walls stand at least this many largest grain diameters from the
/// pile surface (from the centre without one).
inline constexpr double kCoarseClearance = 5.0;
/// Thickness of the lateral wall layer of transferred_porosity, in largest grain diameters.
inline constexpr double kWallLayer = 2.5;
/// The slope dn/dx of the coarse search's first step from x = 0 (SearchStart::slope; later
/// steps take the trials' own secant): about the slope of soil 126 between x = −0.5 and 0,
/// 0.026–0.034 measured in cells of 3e3–2e4 grains (tools/dem/porosity_search.cpp).
inline constexpr double kCoarseFirstSlope = 0.03;

/// Fraction of the soil volume of `box` (the exclusion removed) within `w` of a lateral wall
/// (x and y faces) or of the exclusion's surface: the lateral wall layer [-].
double lateral_layer_fraction(const Box& box, const Exclusion& ex, double w);

/// The porosity the cell `region` has at the compaction that gave `c` in the coarse cell
/// `coarse_region` (narrowed_region of `region`), by the wall layers: the solid fraction is
/// φ = φ_I + f_L (φ_L − φ_I), with f_L the lateral layer fraction (lateral_layer_fraction, layer
/// `w`) and φ_L, φ_I the solid fractions of the layer and of the rest (grains assigned by their
/// centres) measured in `c`; the top and bottom walls are the same in both cells. The cell's
/// box is `region` strained as the coarse cell was (each lateral wall's distance from the axis
/// scaled as the coarse cell's). Returns c.porosity − (φ_L − φ_I) (f_L(cell) − f_L(coarse)).
double transferred_porosity(const CompactedGrains& c, const Exclusion& ex, const Box& coarse_region,
                            const Box& region, double w);

/// Growth box for the control: `region` scaled by s about the pile axis (or the centre) in x, y
/// and about its bottom in z, so that its soil volume (the pile excluded) is
/// (1 − target)/(1 − target − offset) × the region's (offset < 0: a smaller box).
Box enlarged_region(const Box& region, const Exclusion& ex, double target, double offset);

/// Radius expansion of the grains of porosity `porosity_target` in `region` (their solid volume
/// and count) inside `growth_box` (⊇ region; equal for the legacy procedure).
/// The relaxation at full size ends at ctrl.relax_steps, or at the first check (every 100
/// steps) where the unbalanced-force ratio is below ctrl.relax_ufr or (ctrl.relax_stress_ratio
/// > 0) the grains' mean stress is below ctrl.relax_stress_ratio × `compaction_stress_Pa` (> 0
/// whenever the ratio is).
StepReport grow_grains(Engine& engine, const Box& region, const Box& growth_box,
                       const Exclusion& ex, const Gradation& g, double porosity_target,
                       const PackingControl& ctrl, std::uint64_t seed, double compaction_stress_Pa = 0);

/// Fills `engine` (no particles yet; walls added; not initialised) with grains for porosity
/// `porosity_target` of `region` minus the exclusion, places them and grows them to full size.
/// Initialises the engine. Returns the first failed StepReport (or ok).
StepReport pack_by_radius_expansion(Engine& engine, const Box& region, const Exclusion& ex,
                                    const Gradation& g, double porosity_target,
                                    const PackingControl& ctrl, std::uint64_t seed);

/// Sets dt to `factor` × the engine's stable step (call after a stiffness or radius change).
StepReport set_stable_dt(Engine& engine, double factor);

/// The dt factor of every packing stage of every cell (set_stable_dt's `factor` there): the
/// radius expansion (grow_grains) and the compactions of the porosity search, in the
/// pile-segment and in the triaxial cell alike. A cell's own `dt_factor` is that of its runs
/// after the packing (consolidation at depth, push, shearing), not of its packing.
inline constexpr double kPackingDtFactor = 0.95;

/// The one rule of a dt factor (the cells' and the soil body's `dt_factor`, set_stable_dt's
/// `factor`): "" when 0 < factor <= 1 (never above the stable step), else the rule broken.
std::string dt_factor_rule(double factor);

}  // namespace dembeam::dem
