// The pile-segment cell of seed §3.1 (Fig. 2): a slice of gravel around a rigid pile segment at
// one depth, loaded by walls, through which the pile is pushed laterally to give p(y).
//
// Geometry (pile axis = z through the origin, push along +x by default; extents measured from
// the pile centre, docs/gravel_py.md §5 reading B):
//   x ∈ [−behind, front] (front = 4.8D = 1.2 m, behind = 2D = 0.5 m default; the seed does not
//   state it, docs/gravel_py.md §4), y ∈ [−side, side] (side = 2.8D = 0.7 m), z ∈ [0, height] (0.2 m).
//   Half symmetry: y ∈ [0, side] with a frictionless mirror plane at y = 0 (p doubled).
// Walls (seed §3.1): top and bottom frictionless; side/front/back walls with the particle f and
// stiffness (lateral_wall_friction: another f); the pile with f = gravel f (A18). Top wall servo-held at σ_v = γH (A14 default) or
// 50 kPa + γ(H − 1) (A14 switch). Lateral walls servo-held at K0 σ_v while the cell is
// consolidated, then fixed during the push (A18: unstated in the seed; a choice made here).
// While the walls consolidate, the pile floats laterally at zero net force of the grains (a
// servo; `pile_servo`), then is fixed there: that position is y = 0. The residual force left
// at y = 0, p0, is measured and removed from every p the cell reports (p_N_m), so the curve
// is the soil's reaction to the push alone.
// Contact stiffness kn = ks for the depth's mean stress p = (1 + 2 K0) σ_v / 3 by seed Eq 2
// (GravelSpec::stiffness_at: Table 1 anchor, exponent a), × grain_multiplier under the
// default coarse-graining law (GravelSpec::coarse_graining). No gravity (seed §2.2).
// Packing: one per gravel and porosity (make_packing: radius expansion, isotropic servo at
// packing_stress_Pa), re-consolidated for each depth (from_packing), as the seed does.
// p = (force of the grains on the pile · −push direction) / current segment height [N/m].
//
// USAGE (the API the hybrid coupling uses):
//   dembeam::dem::PileCellSpec spec;               // defaults: soil 126, paper geometry, H = 1 m
//   spec.depth_m = 3.0;
//   auto cell = dembeam::dem::PileSegmentCell::build(spec, /*seed=*/1);   // pack + consolidate
//   dembeam::dem::PushControl ctrl;                // I ≤ 1e-3 sets the pile speed
//   dembeam::dem::PushReport r = cell.push_to(0.01, ctrl);   // move to y = 10 mm (+ relax)
//   if (!r.ok()) { /* r.step.cause: guard fired; state is unusable */ }
//   double p = cell.p_N_m();                       // soil reaction per metre [N/m]
//   std::string snap = cell.checkpoint();  cell.restore(snap);   // bit-identical continuation
// Small cells for fast tests: PileSegmentCell::small_spec() (a few hundred to ~2000 grains:
// coarse grains, a 0.1 m pile, a thin segment); same code path as the paper-fidelity cell.
// Determinism: results are bit-identical for any number of threads (the engine's guarantee) and
// after checkpoint()/restore(); push_to() depends only on the state and its arguments.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dem/cells/cell_common.hpp"
#include "dem/cells/packing.hpp"
#include "dem/engine.hpp"
#include "dem/spec.hpp"

namespace dembeam::dem {

/// Which top-wall pressure represents depth H (docs/gravel_py.md A14).
enum class TopPressure {
  kOverburden,    ///< σ_v = γ H (default)
  kCalibrated50,  ///< σ_v = 50 kPa + γ (H − 1 m): the "previous calibrated wall pressure at 1 m"
};

/// The pile-segment cell's default consolidation: ConsolidationCriterion::kEnergy.
inline ConsolidationControl energy_consolidation() {
  ConsolidationControl c;
  c.criterion = ConsolidationCriterion::kEnergy;
  return c;
}

/// What the cell's porosity target is the porosity of (`[cell] porosity_target_state`).
enum class PorosityTargetState {
  kPacked,        ///< the packing's (PorosityControl, at the packing stress): the cell as before
  kConsolidated,  ///< the cell's after its consolidation at depth_m (ConsolidatedPorosityControl)
};

/// The porosity control on the consolidated cell: the porosity of the measuring window after the
/// consolidation at depth_m (CellMonitors::porosity, what the cell reports) is brought to the
/// target by re-targeting the packing. Trial 0 packs to the target itself and consolidates; each
/// later trial packs to n_p + (target − n_c) / slope, (n_p, n_c) the last trial's packed and
/// consolidated porosity and slope dn_c/dn_p the secant of the last two trials (1 for the first
/// step, or when the secant is not in [0.25, 4]: the compaction of the last consolidation kept).
/// The repacking searches start from the crossing of all earlier compaction trials (crossing())
/// and are run to min(PorosityControl::tolerance, tolerance / 2). The packing kept is the trial
/// whose consolidated porosity is closest to the target; a target missed after max_trials is
/// reported, never claimed.
struct ConsolidatedPorosityControl {
  PorosityTargetState state = PorosityTargetState::kPacked;
  double tolerance = 0.001;  ///< |n_c − target| accepted [-]
  int max_trials = 4;        ///< packings (each consolidated once) at most
};

/// One packing of the consolidated control: its target, the porosity it reached and the cell's
/// after the consolidation.
struct ConsolidatedPorosityTrial {
  double packing_target = 0;         ///< the packing's porosity target [-]
  double packed_porosity = 0;        ///< the packing's porosity (PorosityControlReport::porosity) [-]
  bool packing_reached = false;      ///< the packing met its target (PorosityControlReport::reached)
  double consolidated_porosity = 0;  ///< the cell's after the consolidation at depth (CellMonitors::porosity) [-]
  bool consolidated = false;         ///< the consolidation met its criteria
  std::int64_t steps = 0;            ///< DEM steps of the packing and the consolidation
};

/// Outcome of the consolidated control (active = false: porosity_target_state = "packed").
struct ConsolidatedPorosityReport {
  bool active = false;
  bool reached = false;              ///< |porosity − target| ≤ tolerance
  double target = 0;                 ///< asked, of the consolidated cell [-]
  double tolerance = 0;              ///< [-]
  double depth_m = 0;                ///< the depth of the consolidation [m]
  double porosity = 0;               ///< the kept packing's consolidated porosity [-]
  std::vector<ConsolidatedPorosityTrial> trials;  ///< in order
  std::string message;               ///< one line for logs and summaries
};

/// Everything that defines one pile-segment cell (SI units).
struct PileCellSpec {
  GravelSpec gravel = named_gravel("126");  ///< grains: sizes, f, density, Eq 2 (Table 1)
  SizeDistribution distribution = SizeDistribution::kUniformByVolume;  ///< size distribution
  double grain_multiplier = 1.0;   ///< every diameter × this (coarse-graining option) [-]
  double porosity = 0.43;          ///< target porosity of the generation [-] (seed Fig. 11: 0.43)
  double pile_diameter_m = 0.25;   ///< D [m] (seed §3.1)
  double front_m = 1.2;            ///< gravel ahead of the pile centre, 4.8D [m]
  double side_m = 0.7;             ///< gravel to each side of the pile centre, 2.8D [m]
  double behind_m = 0.5;           ///< gravel behind the pile centre [m] (not in the seed; ≥ 2D)
  double height_m = 0.2;           ///< segment height [m] (seed: 0.2 m; smaller = thin option)
  bool half_symmetry = false;      ///< mirror plane y = 0 (frictionless), p doubled
  int push_sign = +1;              ///< +1: push along +x (front at +x); −1: along −x (mirror)
  double depth_m = 1.0;            ///< H [m]
  TopPressure top_pressure = TopPressure::kOverburden;  ///< A14
  double unit_weight_N_m3 = 0;     ///< γ [N/m³]; 0 = ρ_s g (1 − porosity) (A10)
  double k0 = 0.5;                 ///< lateral/vertical stress ratio of the consolidation [-]
  double packing_stress_Pa = 10e3; ///< isotropic stress at which the packing is made [Pa]
  /// Stress of the contact stiffness (Eq 2) [Pa]; 0 (default) = the depth's mean stress
  /// mean_stress_Pa(); > 0: one stiffness for every depth (the full 3-D body's single stiffness)
  double stiffness_stress_Pa = 0;
  double pile_friction = -1;       ///< pile–grain f; −1 = the gravel's f (A18) [-]
  /// Grain–wall f of the front, back and side walls; −1 = the gravel's f (seed §3.1) [-]. The
  /// friction of these walls carries part of the top platen's load while the cell consolidates
  /// (a silo effect: σ_v falls from the top to the bottom wall, more the taller the cell); 0
  /// takes it out.
  double lateral_wall_friction = -1;
  /// Zone at the top and at the bottom wall left out of the cell's measures [m]: with g > 0 the
  /// porosity (the packing's target, the monitors) and p are those of the window z ∈ [g, h − g]
  /// (p: the force of the grains whose centre lies in it, per metre of it); 0 = the whole
  /// segment. Next to a flat wall the grains pack looser (a layer of porosity ≈ 0.7 within a
  /// quarter grain of it), so the whole-segment porosity of a thin cell hides a denser interior
  /// (validation/coarse_graining/README.md, the segment height).
  double wall_zone_m = 0;
  bool pile_servo = true;          ///< consolidate with the pile floating at zero net lateral
                                   ///< force (false: held at the centre, which locks in the
                                   ///< force of the unequal soil in front and behind)
  double local_damping = 0.7;      ///< PFC local damping α [-] (PFC default, A18)
  double dt_factor = 0.9;          ///< dt = this × the engine's stable step [-] (not the packing's: kPackingDtFactor)
  int threads = 1;                 ///< OpenMP threads (0 = OpenMP default); results do not
                                   ///< depend on it (1: best on a shared, loaded machine)
  bool spatial_sort = true;        ///< engine spatial sort (off for exact mirror tests)
  PackingControl packing;          ///< radius-expansion controls
  /// Whether `porosity` is the packing's or the consolidated cell's (then the packing depends on
  /// depth_m and is made by make_packing for it)
  ConsolidatedPorosityControl porosity_target;
  /// The porosity target as a function of depth: points (depth [m], porosity [-]) in strictly
  /// increasing depth; empty (default) = `porosity` at every depth. Non-empty (needs the
  /// consolidated target state: one packing per depth): the target of the cell at depth z is
  /// the linear interpolation of the points, the end values beyond them (at_depth()).
  std::vector<std::array<double, 2>> porosity_profile;
  /// servo convergence criteria (the stress and kinetic-energy criterion, ConsolidationCriterion)
  ConsolidationControl consolidation = energy_consolidation();

  /// This spec for the cell at depth z: depth_m = z and, with a porosity_profile, `porosity` its
  /// value at z (the profile then cleared: the cell at z is the cell of that one target).
  PileCellSpec at_depth(double z) const;
  /// The profile's porosity at depth z (`porosity` when there is no profile) [-].
  double porosity_at(double z) const;
  /// γ used for σ_v [N/m³].
  double unit_weight() const;
  /// Top-wall target σ_v at depth_m [Pa] (A14).
  double vertical_stress_Pa() const;
  /// Mean stress p = (1 + 2 K0) σ_v / 3 [Pa] (of Eq 2 unless stiffness_stress_Pa is set).
  double mean_stress_Pa() const;
  /// The stress of Eq 2's contact stiffness [Pa].
  double contact_stiffness_stress_Pa() const { return stiffness_stress_Pa > 0 ? stiffness_stress_Pa : mean_stress_Pa(); }
  /// The cell's soil region [m].
  Box box() const;
  /// All violated rules (empty = valid).
  std::vector<Problem> validate(const std::string& prefix = "cell") const;
};

/// How the pile is moved by push_to().
struct PushControl {
  double inertial_number_max = 1e-3;  ///< bound on I = (v/D) d_mean / sqrt(p/ρ_s) [-]
  double velocity_m_s = 0;            ///< pile speed [m/s]; 0 = from the I bound
  bool relax = true;                  ///< after the move, hold the pile and relax
  double relax_ufr = 1e-2;            ///< relax until the unbalanced-force ratio is below [-]
  std::int64_t relax_max_steps = 20000;  ///< relax at most this many steps
};

/// Outcome of push_to(): expected failure is data.
struct PushReport {
  StepReport step;                ///< last engine report (guards)
  double y_m = 0;                 ///< pile offset at the end [m]
  double p_N_m = 0;               ///< p at the end [N/m]
  double p_mean_N_m = 0;          ///< p averaged over the steps of the move [N/m]
  double velocity_m_s = 0;        ///< pile speed used [m/s]
  double inertial_number = 0;     ///< engine-measured I at the end of the move [-]
  double ufr = 0;                 ///< unbalanced-force ratio at the end [-]
  std::int64_t steps = 0;         ///< steps of this call
  bool relaxed = false;           ///< relax criterion met (if relax requested)
  /// True when no guard fired.
  bool ok() const { return step.ok(); }
};

/// State of the cell for reports and tests.
struct CellMonitors {
  double depth_m = 0;              ///< H [m]
  double sigma_v_target_Pa = 0;    ///< top-wall target [Pa]
  double sigma_top_Pa = 0;         ///< top-wall normal stress [Pa]
  double sigma_bottom_Pa = 0;      ///< bottom-wall normal stress [Pa]
  double sigma_front_Pa = 0;       ///< front-wall normal stress [Pa]
  double sigma_back_Pa = 0;        ///< back-wall normal stress [Pa]
  double sigma_side_Pa = 0;        ///< mean of the side walls' normal stresses [Pa]
  double k0_measured = 0;          ///< mean lateral / top stress [-]
  double mean_stress_Pa = 0;       ///< (σ_top + σ_bottom + 2 lateral... )/3 from walls [Pa]
  double porosity = 0;             ///< soil porosity of the measuring window (pile volume excluded;
                                   ///< the whole segment unless wall_zone_m > 0) [-]
  double height_m = 0;             ///< current segment height [m]
  double kn_N_m = 0;               ///< contact stiffness kn = ks (ball) [N/m]
  double dt_s = 0;                 ///< time step [s]
  double ufr = 0;                  ///< unbalanced-force ratio [-]
  double inertial_number = 0;      ///< engine-measured I [-]
  double coordination = 0;         ///< Z [-]
  int particles = 0;               ///< grains
  int contacts = 0;                ///< grain–grain contacts
  int pile_contacts = 0;           ///< grains touching the pile
  double pile_force_x_N = 0;       ///< force of the grains on the pile, x [N]
  double pile_force_y_N = 0;       ///< y [N]
  double p_noise_N_m = 0;          ///< 1σ of p from the discreteness of the pile contacts [N/m]
};

/// One slab z ∈ [z_lo, z_hi) of a cell's height (PileSegmentCell::z_profile): where in the
/// segment the grains are packed, push on the pile and carry stress.
struct CellZSlab {
  double z_lo_m = 0, z_hi_m = 0;   ///< slab bounds, from the bottom wall [m]
  double porosity = 0;             ///< soil porosity of the slab (pile volume excluded), spheres
                                   ///< cut by the slab planes counted by their inside part [-]
  double p_raw_N_m = 0;            ///< force on the pile of the grains whose centre lies in the
                                   ///< slab, per metre of slab, p0 not removed [N/m]
  int pile_contacts = 0;           ///< of those grains, the ones touching the pile
  double sigma_xx_Pa = 0, sigma_yy_Pa = 0, sigma_zz_Pa = 0;  ///< Love–Weber stress of the slab's
                                   ///< grain–grain contacts, compressive positive, each grain's
                                   ///< Σ F ⊗ branch shared by its volume in the slab [Pa]
};

/// A packing (grains at rest) for one gravel and porosity, to be re-consolidated per depth.
struct CellPacking {
  Eigen::Matrix3Xd x;              ///< centres [m]
  Eigen::VectorXd r;               ///< radii [m]
  Box box;                         ///< wall box at the end of the packing [m]
  double porosity = 0;             ///< soil porosity after the packing consolidation [-]
  double stress_Pa = 0;            ///< isotropic packing stress [Pa]
  bool converged = false;          ///< packing consolidation met its criteria
  std::int64_t steps = 0;          ///< DEM steps used
  double wall_s = 0;               ///< wall time [s]
  PorosityControlReport control;   ///< the automatic porosity control (active = false: legacy)
  /// the control on the consolidated cell (active = false: the target was the packing's)
  ConsolidatedPorosityReport consolidated_control;
};

/// CellPacking as a binary blob (positions and radii bit-exact) and back (UserError kIo).
std::string packing_to_blob(const CellPacking& p);
/// Inverse of packing_to_blob.
CellPacking packing_from_blob(const std::string& blob);

/// Mirror a packing: axis 0 (x → −x: push direction reversed; box mirrored) or 1 (y → −y).
CellPacking mirror_packing(const CellPacking& p, int axis);

/// The pile-segment cell. Movable, not copyable (owns its engine).
class PileSegmentCell {
 public:
  /// A packing for spec's gravel, porosity, geometry and grains (radius expansion + isotropic
  /// servo at packing_stress_Pa). Throws UserError (kBadInput) when the spec is invalid. With
  /// porosity_target.state = kConsolidated the packing is re-targeted until the cell that
  /// from_packing(spec, packing) consolidates at spec.depth_m has the target porosity
  /// (ConsolidatedPorosityControl; its report in CellPacking::consolidated_control).
  static CellPacking make_packing(const PileCellSpec& spec, std::uint64_t seed);
  /// The cell at spec.depth_m from a packing: Eq 2 stiffness, servo consolidation (top σ_v,
  /// lateral K0 σ_v), lateral walls then fixed. Check consolidation().converged.
  static PileSegmentCell from_packing(const PileCellSpec& spec, const CellPacking& packing);
  /// make_packing + from_packing.
  static PileSegmentCell build(const PileCellSpec& spec, std::uint64_t seed);
  /// A cell restored from checkpoint() of a cell with the same spec, without re-consolidating
  /// (resume of a long push). UserError (kIo) on a corrupt blob.
  static PileSegmentCell from_checkpoint(const PileCellSpec& spec, const std::string& blob);
  /// A small, fast cell (≈ 10³ grains) of the given named gravel: D = 0.1 m, front 0.3 m,
  /// sides 0.2 m, behind 0.15 m, height 0.08 m, grains × 2 (126) — for tests and smoke runs.
  static PileCellSpec small_spec(const std::string& gravel = "126");

  /// Moves the pile quasi-statically to lateral offset y [m] (along the push direction, from the
  /// consolidated position; negative = backwards), then relaxes if requested.
  PushReport push_to(double y_m, const PushControl& ctrl);
  /// Pile speed [m/s] that gives inertial number I at this depth: v = I D sqrt(p/ρ_s)/d_mean.
  double velocity_for_inertial_number(double inertial_number) const;
  /// The same for a cell of `spec` (no cell needed).
  static double velocity_for_inertial_number(const PileCellSpec& spec, double inertial_number);
  /// Current soil reaction p [N/m] (≥ 0 when the soil resists the push): the force of the
  /// grains on the pile per metre less its residual p0 at y = 0 after the consolidation.
  double p_N_m() const;
  /// The force of the grains on the pile per metre, p0 included [N/m].
  double p_raw_N_m() const;
  /// Residual lateral force per metre at y = 0 after the consolidation, p0 [N/m].
  double p0_N_m() const { return p0_; }
  /// 1σ discreteness noise of p0 (CellMonitors::p_noise_N_m at y = 0) [N/m].
  double p0_noise_N_m() const { return p0_noise_; }
  /// The force of the grains whose centre lies in z ∈ [z_lo, z_hi) (from the bottom wall) on
  /// the pile, per metre of that window, p0 included [N/m]. (A grain touches the pile's side at
  /// its own centre's level.)
  double p_raw_window_N_m(double z_lo_m, double z_hi_m) const;
  /// The segment in `bins` equal slabs from the bottom to the top wall: porosity, p and stress
  /// of each (a diagnostic of the walls' zones; O(N + contacts)).
  std::vector<CellZSlab> z_profile(int bins) const;
  /// The measuring window z ∈ [lo, hi] from the bottom wall (spec().wall_zone_m; the whole
  /// current segment at 0) [m].
  std::pair<double, double> window_m() const;
  /// Current pile offset y [m].
  double y_m() const;
  /// Depth H [m].
  double depth_m() const { return spec_.depth_m; }
  /// Monitors (O(N + contacts)).
  CellMonitors monitors() const;
  /// Result of the consolidation at this depth.
  const ConsolidationReport& consolidation() const { return consolidation_; }
  /// The spec (validated).
  const PileCellSpec& spec() const { return spec_; }
  /// The engine (read access for snapshots).
  const Engine& engine() const { return *engine_; }

  /// Full state (engine + cell) as a blob; restore() continues bit-identically.
  std::string checkpoint() const;
  /// Restores a blob of checkpoint() of a cell built from the same spec. UserError (kIo) on a
  /// corrupt blob.
  void restore(const std::string& blob);

  PileSegmentCell(PileSegmentCell&&) noexcept;
  PileSegmentCell& operator=(PileSegmentCell&&) noexcept;
  ~PileSegmentCell();

 private:
  PileSegmentCell() = default;
  /// make_packing's packing to spec.porosity (the target the packing's); `start`: the search's
  /// first trial (search_porosity).
  static CellPacking make_packed(const PileCellSpec& spec, std::uint64_t seed, const SearchStart* start);
  /// make_packing's packing for the consolidated target (ConsolidatedPorosityControl).
  static CellPacking make_consolidated_target(const PileCellSpec& spec, std::uint64_t seed);
  void update_areas();
  static void update_areas_cb(Engine& e, void* self);

  PileCellSpec spec_;
  std::unique_ptr<Engine> engine_;
  double x0_ = 0;          // pile centre x at y = 0 [m]
  double p0_ = 0;          // p_raw at y = 0 after the consolidation [N/m]
  double p0_noise_ = 0;    // its discreteness noise [N/m]
  ConsolidationReport consolidation_;
  int top_ = -1, bottom_ = -1, front_ = -1, back_ = -1, left_ = -1, right_ = -1;  // planes
};

/// Overlap (fraction of the smaller radius) accepted at initialize() for grains this code
/// grew itself (the porosity trials restart from a growth's end state, which a DEM run already
/// integrated; near jamming it can exceed the 0.25 refused in a user's packing). A centre
/// inside the other grain is still refused.
inline constexpr double kGrownOverlapTolerance = 1.0;

/// Engine for a cell: contact law of `gravel` at stress p for grains × grain_multiplier (its
/// coarse-graining law), numerics of the spec.
std::unique_ptr<Engine> make_cell_engine(const GravelSpec& gravel, double p_Pa,
                                         double grain_multiplier,
                                         double local_damping, double skin_m, int threads,
                                         bool spatial_sort,
                                         double overlap_tolerance = EngineSpec{}.initial_overlap_tolerance);

}  // namespace dembeam::dem
