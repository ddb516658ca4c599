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
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/engine.hpp"

namespace dembeam::dem {

/// How diameters are distributed between d_min and d_max.
enum class SizeDistribution {
  kUniformByVolume,  ///< mass passing linear in d (gravel_py.md §5 central estimate)
  kUniformByNumber,  ///< diameters uniform by number (PFC `generate` default)
};

/// A grain-size distribution [m]; `multiplier` scales every diameter (coarse graining, seed
/// §3.2.2 "gravel size 1–7 times that of gravel 126").
struct Gradation {
  double d_min_m = 12.5e-3;  ///< smallest diameter [m] (before the multiplier)
  double d_max_m = 16e-3;    ///< largest diameter [m] (before the multiplier)
  SizeDistribution distribution = SizeDistribution::kUniformByVolume;  ///< see SizeDistribution
  double multiplier = 1.0;   ///< grain-size multiplier s [-] (1 = the named gravel)
  /// Mean diameter of the label, (d_min + d_max)/2 × s [m] (gravel_py.md A3).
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

/// Automatic porosity control (the classic DEM preparation: the lower the inter-particle
/// friction during isotropic compression, the denser the packing). The grains are grown at a
/// porosity `generation_offset` looser than the target in an enlarged box; each trial
/// compresses that same grown state with a trial friction f to the packing stress, restores the
/// gravel's friction, re-consolidates and measures the porosity n(f). f is bracketed in
/// [friction_min, friction_max] and found by regula falsi (Illinois). A target outside
/// [n(friction_min), n(friction_max)] cannot be reached: the closest packing is kept and the
/// report says so.
struct PorosityControl {
  double tolerance = 0.004;        ///< |n − target| accepted [-]
  int max_trials = 7;              ///< compactions at most
  double friction_min = 0.0;       ///< friction of the densest compaction [-]
  double friction_max = 1.0;       ///< friction of the loosest compaction [-]
  double generation_offset = 0.06; ///< growth porosity = target + this [-]
};

/// Generation controls of the radius expansion.
struct PackingControl {
  double initial_scale = 0.55;   ///< radii start at this fraction of full size [-]
  int stages = 12;               ///< growth stages to full size
  int steps_per_stage = 300;     ///< DEM steps per stage
  int relax_steps = 3000;        ///< max steps of the final relaxation at full size
  double relax_ufr = 1e-2;       ///< stop relaxing below this unbalanced-force ratio [-]
  /// Grain friction while growing, and the switch of the porosity control: −1 (default) =
  /// automatic (PorosityControl: the friction of the compaction is searched so that the target
  /// porosity is met); ≥ 0 = the legacy procedure, grown with this friction in the target
  /// region, porosity set by the servo (lands near jamming whatever the target).
  double friction = -1;
  PorosityControl control;       ///< the automatic control (used when friction = −1)
};

/// One compaction of the search.
struct PorosityTrial {
  double friction = 0;             ///< compaction friction [-]
  double porosity = 0;             ///< porosity measured after the gravel's f is restored [-]
  std::int64_t steps = 0;          ///< DEM steps of the trial
  bool converged = false;          ///< both consolidations met their criteria
};

/// Outcome of the porosity control.
struct PorosityControlReport {
  bool active = false;             ///< false: legacy procedure (PackingControl::friction ≥ 0)
  bool reached = false;            ///< |porosity − target| ≤ tolerance
  double target = 0;               ///< asked [-]
  double porosity = 0;             ///< of the packing kept (the closest trial) [-]
  double friction = 0;             ///< its compaction friction [-]
  std::vector<PorosityTrial> trials;  ///< in order
  std::string message;             ///< one line for logs and summaries
};

/// The search of PorosityControl. `trial(f)` compacts with friction f and returns the trial;
/// the caller keeps the state of the trial strictly closest to the target so far (the first on
/// ties), the one the report names. f_natural (the gravel's f, clamped) is tried first.
PorosityControlReport search_compaction_friction(
    double target, double f_natural, const PorosityControl& ctrl,
    const std::function<PorosityTrial(double f)>& trial);

/// Growth box for the control: `region` scaled by s about (ax, ay) in x, y and about its bottom
/// in z, with s³ = (1 − target)/(1 − target − offset) on the soil volume (the pile excluded).
Box enlarged_region(const Box& region, const Exclusion& ex, double target, double offset);

/// Radius expansion of the grains of porosity `porosity_target` in `region` (their solid volume
/// and count) inside `growth_box` (⊇ region; equal for the legacy procedure).
StepReport grow_grains(Engine& engine, const Box& region, const Box& growth_box,
                       const Exclusion& ex, const Gradation& g, double porosity_target,
                       const PackingControl& ctrl, std::uint64_t seed);

/// Fills `engine` (no particles yet; walls added; not initialised) with grains for porosity
/// `porosity_target` of `region` minus the exclusion, places them and grows them to full size.
/// Initialises the engine. Returns the first failed StepReport (or ok).
StepReport pack_by_radius_expansion(Engine& engine, const Box& region, const Exclusion& ex,
                                    const Gradation& g, double porosity_target,
                                    const PackingControl& ctrl, std::uint64_t seed);

/// Sets dt to `factor` × the engine's stable step (call after a stiffness or radius change).
StepReport set_stable_dt(Engine& engine, double factor);

}  // namespace dembeam::dem
