// The full 3-D soil body around a segmented pile: the reference against which the hybrid's
// independent slice cells are tested (validation/full3d_vs_hybrid/README.md).
//
// Geometry (pile axis = z through the origin, push along +x, z = 0 at the body's base):
//   x ∈ [−behind, front], y ∈ [0, side] (half symmetry: the plane y = 0 through the pile axis
//   along the push direction is a frictionless mirror wall), z ∈ [0, H], H = embedded length +
//   below_toe; ground level = H (the pile's ground, depth 0 of everything), a free surface after
//   the preparation (see "Ground" below). Defaults: 8D in front,
//   4D behind, 4D to the side, 2D below the toe. The far walls (front, back, side) and the base
//   are fixed and frictionless (rollers: the vertical stress is the overburden, no silo effect).
//   The pile is a SegmentedPile (dem/segmented_pile.hpp) from the toe to the ground, plus a
//   stick-up segment above it; grain–pile friction = the gravel's f; closed-ended (a toe plate:
//   the grains below the toe cannot enter the pile from beneath while the packing grows).
// Preparation (porosity control, the default, packing.friction = −1): the cells' porosity
//   control (dem/cells/packing.hpp, PorosityControl, the same parameter x and the same search,
//   search_compaction) applied to the body. One trial at x: the grains of the target porosity
//   of the body's box (their number and sizes) are grown by radius expansion in the box with
//   its top wall at the height of the growth porosity n_g(x) (the other walls at the body's
//   extents); the top wall is servo-held at the packing stress σ_c (γH/2 by default, the
//   body's mean overburden) with the compaction friction f(x), then with the gravel's f again;
//   then the top wall is taken away, gravity switched on and the body settled under its own
//   weight (local damping) until the unbalanced-force ratio and the global vertical residual
//   |Σ F_z| / W are below settle_ufr. The trial's porosity is the interior's after settling;
//   the search keeps the body of the trial closest to the target. `porosity_parameter` set: one
//   trial at that x (no search; e.g. a parameter searched once, reused for other seeds).
//   Legacy (packing.friction ≥ 0): grown at the target in the box with that friction, top
//   wall taken away, settled; the porosity is whatever the settling gives (reported).
// Ground (fill and level, the default level_ground): a body grown at the target porosity in
//   the box of height H settles below H (0.16 m of grain tops in front of the pile on the 5 m
//   pile, validation/full3d_vs_hybrid/README.md), so the pile's top would stand out of the soil.
//   Instead: a first preparation as above in the box of height H settles to a ground z_0
//   (measured as ground_z_m); the grains of the target porosity of the taller box
//   H_f = H (H + 3 d_max) / z_0 are prepared the same way (the pile's top segment raised through
//   the fill; the settled ground scales with the height prepared), so that they settle to about
//   H + 3 d_max; every grain whose centre lies above H is removed and the rest settled again in
//   the body's own engine (the pile as specified; the contact histories start anew). The soil
//   then holds, in expectation, the solid of a body of its porosity up to H exactly (a sphere of
//   a centre below H reaching above it is balanced by one above H that would have reached below
//   it, whatever the sizes). The removed fill loaded every depth by γ × 3 d_max more during the
//   settling than after it (its unloading loosens the body a little: the contacts' elastic
//   overlaps). A fill that settles below H + d_max is a failed preparation. With the porosity
//   control the trials are first preparations (the box of height H, not levelled; a trial's
//   porosity is its interior's) and only the kept trial is filled and levelled, from its own
//   settled ground: a search of n trials costs n + 1 preparations, one trial at a given x two,
//   and the levelled body is the one of a single trial at the kept x bit for bit. The
//   levelled body's interior (SoilBodyReport::porosity) is denser than its trial's by the
//   fill's load (0.358 against 0.366 on the test body). level_ground = false: the first
//   preparation only (its ground lies below H).
// Contact stiffness (the rule, stated): kn = ks = GravelSpec::stiffness_at(p_ref, s), seed Eq 2
//   with the gravel's coarse-graining law (× s by default, as the cells),
//   k = k_ref (p/p_ref)^a anchored at the gravel's Table 1, at the mean stress of the pile's
//   mid-embedment depth p_ref = (1 + 2 K0)/3 · γ L/2 (γ = ρ_s g (1 − n)), one stiffness for
//   every grain of the body (the default). stiffness_per_grain: each grain's own, as the cells'
//   rule per depth: the law keeps k_ref = stiffness_at(p_ref, s) and grain i gets the factor
//   c_i = stiffness_at(p_i, s) / k_ref (Engine::set_stiffness_factors; a pair's stiffness is
//   its two balls in series, k_ref/2 · 2 c_i c_j / (c_i + c_j), a wall contact's k_ref/2 · c_i)
//   at p_i = (1 + 2 K0)/3 · γ max(H − z_i, d_max), its depth below the pile's ground (floored
//   at one largest grain), set when the grains are deposited: before each preparation's
//   settling under gravity and before the levelled body's settling, from the grains' positions
//   then. The time step follows the stiffest grain (the deepest).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "dem/cells/packing.hpp"
#include "dem/engine.hpp"
#include "dem/segmented_pile.hpp"
#include "dem/spec.hpp"

namespace dembeam::dem {

/// Everything that defines a soil body (SI units; extents in pile diameters D).
struct SoilBodySpec {
  GravelSpec gravel = named_gravel("126");  ///< grains: sizes, f, density, Eq 2 (Table 1)
  SizeDistribution distribution = SizeDistribution::kUniformByVolume;  ///< size distribution
  double grain_multiplier = 1.0;   ///< every diameter × this (coarse graining) [-]
  double porosity = 0.43;          ///< target porosity of the generation [-] (the cells' case)
  double pile_diameter_m = 0.25;   ///< D [m]
  double embedded_m = 5.0;         ///< pile length below the ground L [m]
  double stick_up_m = 0.0;         ///< pile above the ground (one extra segment when > 0) [m]
  int segments = 20;               ///< segments over the embedded length [-]
  double front_D = 8.0;            ///< soil ahead of the pile axis [D]
  double behind_D = 4.0;           ///< soil behind the pile axis [D]
  double side_D = 4.0;             ///< soil beside the pile axis (half body) [D]
  double below_toe_D = 2.0;        ///< soil below the toe [D]
  double k0 = 0.5;                 ///< K0 of p_ref (stiffness rule above) [-]
  double local_damping = 0.7;      ///< PFC local damping α [-]
  double dt_factor = 0.9;          ///< dt = this × the engine's stable step [-]
  double settle_ufr = 1e-2;        ///< settled when the unbalanced-force ratio and the
                                   ///< vertical residual |Σ F_z| / W are both below this [-]
  std::int64_t settle_max_steps = 200000;  ///< give up settling after this many steps
  int threads = 1;                 ///< OpenMP threads (results do not depend on it)
  PackingControl packing;          ///< radius expansion; friction = −1: the porosity control
                                   ///< (packing.control, header); ≥ 0: the legacy procedure
                                   ///< (grown at the target with that friction, then settled)
  /// x of the porosity control for one trial without a search; NaN (default) = search [-]
  double porosity_parameter = std::numeric_limits<double>::quiet_NaN();
  double packing_stress_Pa = 0;    ///< σ_c of the top wall's servo; 0 = γ H / 2 [Pa]
  /// p_ref of the contact stiffness and of the push speed [Pa]; 0 (default) = the rule's
  /// (1 + 2 K0)/3 · γ L/2. > 0: another body's stiffness (a near-surface block given the full
  /// body's one, coupling/cells/surface_block.hpp)
  double stiffness_stress_Pa = 0;
  /// Each grain's contact stiffness from Eq 2 at its depth (header, "Contact stiffness");
  /// false (default): one stiffness, Eq 2 at p_ref, for every grain
  bool stiffness_per_grain = false;
  /// Fill to above the pile's ground and level the settled body at it (header, "Ground");
  /// false: the ground settles below the pile's
  bool level_ground = true;
  /// σ_c used [Pa].
  double compaction_stress_Pa() const { return packing_stress_Pa > 0 ? packing_stress_Pa : 0.5 * unit_weight() * height_m(); }
  /// Body height H = L + below_toe [m].
  double height_m() const { return embedded_m + below_toe_D * pile_diameter_m; }
  /// The body's box, ground at its top z = H [m].
  Box box() const;
  /// γ = ρ_s g (1 − n_target) [N/m³].
  double unit_weight() const;
  /// p_ref of the stiffness rule, or stiffness_stress_Pa when set [Pa].
  double reference_stress_Pa() const;
  /// All violated rules (empty = valid).
  std::vector<Problem> validate(const std::string& prefix = "body") const;
};

/// Cost of one preparation (radius expansion, compaction under the top wall, settling) or of
/// the levelled body's re-settling: wall and process CPU time (every thread) and DEM steps.
struct PreparationCost {
  double wall_s = 0;               ///< wall time [s]
  double cpu_s = 0;                ///< CPU time of the process (all threads) [s]
  std::int64_t steps = 0;          ///< DEM steps
  std::int64_t grow_steps = 0;     ///< of those, the radius expansion's
  std::int64_t compact_steps = 0;  ///< the top wall's servo (both frictions)
  std::int64_t settle_steps = 0;   ///< the settling under gravity
  int grains = 0;                  ///< grains prepared
  std::string failure;             ///< why it failed or did not settle (empty: it settled)
};

/// Outcome of building the body.
struct SoilBodyReport {
  StepReport step;                 ///< last engine report (guards)
  bool settled = false;            ///< unbalanced-force ratio reached settle_ufr
  double ufr = 0;                  ///< unbalanced-force ratio at the end [-]
  double vertical_residual = 0;    ///< |Σ net F_z on the grains| / weight at the end [-]
  std::int64_t steps = 0;          ///< DEM steps of packing + settling (every preparation)
  std::int64_t body_steps = 0;     ///< of those, the body's own engine's (its step counter at
                                   ///< the end of the build; with the fill the levelled re-settling)
  double porosity = 0;             ///< porosity of the interior (see interior_box) [-]
  /// porosity of the whole box below 2 d_max under the ground, the layers at the walls and the
  /// base included, the pile excluded: the definition of the cells' porosity (their box) [-]
  double porosity_with_walls = 0;
  /// The interior's porosity per depth band (interior_box cut into slabs of one pile diameter
  /// from 2 d_max below the measured ground down to 2 d_max above the base; the last slab
  /// takes the remainder): the body's state at each depth, to which a slice cell's
  /// consolidated porosity is matched (validation/full3d_vs_hybrid).
  struct DepthPorosity {
    double depth_top_m = 0, depth_bottom_m = 0;  ///< below the measured ground [m]
    double porosity = 0;                         ///< of the slab of the interior [-]
  };
  std::vector<DepthPorosity> porosity_by_depth;
  /// The settled ground measured: per column of side ≥ 2 d_max of the interior in plan (in
  /// front of the pile, 2 d_max clear of it and of the walls) the level z_a + V_s / ((1 − n) A)
  /// of its solid V_s above z_a = ground − 2 d_max at the porosity n of the 4 d_max below z_a
  /// (the mass-equivalent level of a surface of grains); the mean over the columns [m]. With
  /// the fill it is the pile's ground H within the grain scale.
  double ground_z_m = 0;
  double ground_standard_error_m = 0;  ///< standard error of ground_z_m over its columns [m]
  int ground_columns = 0;              ///< columns of ground_z_m
  double fill_first_ground_z_m = 0;    ///< ground of the first preparation, which sizes the
                                       ///< fill (the same measure; 0 without the fill) [m]
  double fill_ground_z_m = 0;          ///< the fill's settled ground before levelling (the same
                                       ///< measure; 0 without the fill) [m]
  int fill_grains = 0;                 ///< grains of the fill before levelling (0 without) [-]
  double kn_N_m = 0;               ///< contact stiffness of the rule [N/m] (k_ref, of p_ref)
  double stiffness_factor_min = 1; ///< stiffness_per_grain: the smallest c_i of the body [-]
  double stiffness_factor_max = 1; ///< stiffness_per_grain: the largest c_i of the body [-]
  int grains = 0;                  ///< number of grains
  double wall_s = 0;               ///< wall time [s]
  double cpu_s = 0;                ///< CPU time of the process (all threads) [s]
  /// The kept body's preparations: the first (which sizes the fill; the only one without the
  /// fill), the fill's, and the levelled body's re-settling (zero without the fill).
  PreparationCost first, fill, level;
  /// Every trial of the porosity control in order (one entry without the search): its whole
  /// cost (both preparations and the re-settling).
  std::vector<PreparationCost> trial_costs;
  /// The porosity control (active = false: the legacy procedure); every trial's porosity is
  /// the interior's after settling.
  PorosityControlReport control;
};

/// Horizontally averaged vertical stress in one horizontal slab.
struct StressSlab {
  double z_lo = 0, z_hi = 0;       ///< slab [m]
  double sigma_zz_Pa = 0;          ///< mean σ_zz (compressive +) over the columns [Pa]
  double standard_error_Pa = 0;    ///< standard error of that mean over the columns [Pa]
  int columns = 0;                 ///< columns averaged
};

/// The soil body: engine, grains, segmented pile. Movable, not copyable (owns its engine).
class SoilBody {
 public:
  /// Packs and settles the body (see the header comment). Throws UserError (kBadInput) on an
  /// invalid spec; numerical failure is in report().
  static SoilBody build(const SoilBodySpec& spec, std::uint64_t seed);

  /// The engine (drive the pile between steps through pile()).
  Engine& engine() { return *engine_; }
  const Engine& engine() const { return *engine_; }
  /// The segmented pile (segments 0 .. segments−1 embedded from the toe up, then the stick-up).
  const SegmentedPile& pile() const { return pile_; }
  /// The spec (validated).
  const SoilBodySpec& spec() const { return spec_; }
  /// The build report.
  const SoilBodyReport& report() const { return report_; }
  /// Box of the interior, where the porosity is measured: in front of the pile, 2 d_max clear
  /// of the pile, of every wall and of the ground [m].
  Box interior_box() const;
  /// The measured ground of the grains now (SoilBodyReport::ground_z_m; first guess: the mean
  /// of the columns' highest grain tops) [m]; its standard error [m] and columns (may be null).
  double measure_ground(double* se, int* columns) const;
  /// Index of the mirror plane y = 0 in engine().planes().
  int mirror_plane() const { return mirror_; }

  /// σ_zz (Love–Weber: Σ V_p σ_p,zz / V over the grains whose centres lie in the cell) in slabs
  /// of thickness `dz` from the base up to z_top, over square columns of side `column` [m] that
  /// lie fully in the body at a horizontal distance ≥ `clear` from the pile axis; per slab the
  /// mean over the columns and its standard error.
  std::vector<StressSlab> vertical_stress(double dz, double z_top, double column, double clear) const;

  /// The grain surface along the push axis (the heave of a passive wedge): the strip
  /// y ∈ [0, strip) beside the axis is cut into square columns of side `bin` [m] in x over
  /// [−behind, front] and y; per column the highest grain top z + r; per x bin the mean over
  /// its columns that hold a grain (NaN when none). `x_centre` (may be null) gets the bins'
  /// centres [m], the distance from the pile axis along +x (negative behind the pile).
  std::vector<double> surface_profile(double bin, double strip, std::vector<double>* x_centre) const;

  SoilBody(SoilBody&&) noexcept;
  SoilBody& operator=(SoilBody&&) noexcept;
  ~SoilBody();

 private:
  SoilBody() = default;
  /// One preparation: legacy (x ignored) or one trial of the porosity control at x; with the
  /// fill, `first_done` (may be null: made here) is its first preparation, settled.
  static SoilBody build_once(const SoilBodySpec& spec, std::uint64_t seed, bool control, double x,
                             PorosityTrial* trial, const SoilBody* first_done = nullptr);
  SoilBodySpec spec_;
  std::unique_ptr<Engine> engine_;
  SegmentedPile pile_;
  SoilBodyReport report_;
  int mirror_ = -1, top_ = -1;
};

}  // namespace dembeam::dem
