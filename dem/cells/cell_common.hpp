// Shared pieces of the DEM cells: servo consolidation to a wall-stress target, wall bookkeeping
// and the cooperative stop of the preparation phases.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/blob.hpp"
#include "dem/engine.hpp"

namespace dembeam::dem {

/// When a servo consolidation has arrived (checked every check_every steps).
enum class ConsolidationCriterion {
  /// Stress and kinetic energy, stop at the first check that meets it: every servo wall within
  /// stress_tolerance of its target; a pile under its lateral force servo with |F_lateral| /
  /// servo_force_scale (its residual force as a stress on its projected area, against the
  /// lateral stress) within the same stress_tolerance; and (translational + rotational
  /// kinetic energy) / (elastic energy in the contacts) below kinetic_energy_ratio.
  kEnergy,
  /// Static equilibrium held: the walls within stress_tolerance, the unbalanced-force ratio
  /// below ufr_tolerance, the floating pile within pile_force_tolerance, at hold_checks
  /// consecutive checks.
  kEquilibrium,
};

/// How a servo consolidation drives its servo walls and the floating pile.
enum class ConsolidationServo {
  /// The engine's PFC servo at every step at the walls' own gains (PlaneWall::servo_alpha,
  /// CylinderWall::servo_alpha: v = α A e / (k_n N_c Δt), the stiffness of the wall's own
  /// contacts as the bound of the assembly's).
  kPfc,
  /// The same servo with a gain per wall (one for the pile) set at each check: × gain_up while
  /// the wall's stress error keeps its sign (the pile: while its lateral force keeps pointing
  /// the same way, a positive dot product with the last check's), ÷ gain_down when it turns,
  /// between 1 and gain_max times the wall's servo_alpha. The walls' own servo_alpha are back
  /// when consolidate() returns. An assembly that creeps under the servo (the lateral walls and
  /// the pile keep an error of one sign while the grains flow) is followed up to gain_max times
  /// faster; gain_max is bounded by the servo's stability (each wall moves by α e A / (k_n N_c)
  /// a step, which overshoots its own contacts for α of order 1).
  kAdaptive,
};

/// Criteria of a servo consolidation.
struct ConsolidationControl {
  ConsolidationCriterion criterion = ConsolidationCriterion::kEquilibrium;  ///< see the enum
  ConsolidationServo servo = ConsolidationServo::kPfc;  ///< see the enum
  double gain_up = 1.5;            ///< kAdaptive: gain factor per check of unchanged sign [-]
  double gain_down = 2.0;          ///< kAdaptive: gain divisor when the error turns [-]
  double gain_max = 3.0;           ///< kAdaptive: largest gain, × servo_alpha [-]
  double stress_tolerance = 0.02;  ///< max |σ_wall − σ_target|/σ_target over servo walls [-]
  double kinetic_energy_ratio = 1e-4;  ///< kEnergy: kinetic / elastic energy below this [-]
  double ufr_tolerance = 5e-3;     ///< kEquilibrium: unbalanced-force ratio below this [-]
  /// kEquilibrium, a pile under its lateral force servo: |F_lateral| / servo_force_scale below
  /// this [-]
  double pile_force_tolerance = 5e-3;
  int check_every = 100;           ///< steps between checks
  std::int64_t max_steps = 200000; ///< give up (status kRecoverable) after this many steps
  int hold_checks = 3;             ///< kEquilibrium: consecutive passing checks required
};

/// Result of a consolidation: converged or not (data), steps used, worst stress error.
struct ConsolidationReport {
  StepReport step;                 ///< last engine report (failure = guard fired)
  bool converged = false;          ///< criteria met
  std::int64_t steps = 0;          ///< steps taken
  double stress_error = 0;         ///< worst relative wall-stress error at the end [-]
  double ufr = 0;                  ///< unbalanced-force ratio at the end [-]
  double pile_force_error = 0;     ///< servo pile: |F_lateral| / servo_force_scale at the end [-]
  double kinetic_energy_ratio = 0; ///< (kinetic + rotational) / elastic energy at the end [-]
};

/// One check of a preparation phase (a consolidation, or the relaxation after the grain growth):
/// the quantities its stop criteria look at, for a tool's history of where the steps go.
struct PhaseCheck {
  const char* phase = "";          ///< "consolidation" or "relaxation"
  std::int64_t steps = 0;          ///< steps of the phase so far
  double stress_error = 0;         ///< worst relative wall-stress error over servo walls [-]
  double ufr = 0;                  ///< unbalanced-force ratio [-]
  double pile_force_error = 0;     ///< servo pile: |F_lateral| / servo_force_scale [-]
  double kinetic_energy_ratio = 0; ///< (kinetic + rotational) / elastic energy [-]
  double elastic_energy = 0;       ///< elastic energy in the contacts [J]
  double mean_stress = 0;          ///< relaxation: the grains' mean stress (Monitors) [Pa]
};
/// Observer of every check of consolidate() and of the relaxation of grow_grains(). Null
/// (default) = none. Set by a measuring tool; only for serial callers.
using PhaseCheckObserver = void (*)(const PhaseCheck& check);
void set_phase_check_observer(PhaseCheckObserver observer);
/// Calls the observer, if one is set.
void notify_phase_check(const PhaseCheck& check);

/// Callback run before each chunk of steps (updates the loaded areas of walls as they move).
using WallAreaUpdate = void (*)(Engine&, void*);

/// Steps `engine` in chunks until every kServo wall holds its target and the assembly is in
/// equilibrium; a pile under its lateral force servo with a servo_force_scale must also hold
/// |F_lateral| / servo_force_scale below pile_force_tolerance. `update` (may be null)
/// refreshes the wall areas before each chunk.
ConsolidationReport consolidate(Engine& engine, const ConsolidationControl& ctrl,
                                WallAreaUpdate update, void* ctx);

/// Cooperative stop of the long preparation phases (packing, consolidation). A command that
/// can stop cleanly there (py-cell, triaxial: nothing is half-written, the saved packing is
/// kept) sets a hook; consolidate() and grow_grains() poll it between chunks of steps (every
/// 100–300 steps; grain placement every 256 grains, PileSegmentCell::push_to and the triaxial
/// shearing every 200 steps) and, when it returns true, throw UserError (exit_code::kInterrupted) naming
/// the phase and the step. Null (the default) = never polled. Only for serial callers: the
/// hybrid prepares cells inside OpenMP regions and stops between load steps instead.
using StopHook = bool (*)();
void set_preparation_stop_hook(StopHook hook);
/// Throws UserError (kInterrupted) if the hook is set and returns true.
void poll_preparation_stop(const char* phase, std::int64_t step);

/// Index of the plane named `name` (InternalError if absent).
int plane_index(const Engine& engine, const std::string& name);

/// A cell spec's rule: unless `ok`, adds the problem of `key` (its value `v` to 9 digits).
void require_rule(std::vector<Problem>& out, bool ok, const std::string& key, double v, const std::string& rule);

/// core/blob's payload writer and reader with the cells' spellings f64 / i64 (the bytes of put
/// and get of a double / std::int64_t). The reader starts at byte `at` of `in`; its messages
/// name `source`.
struct BlobWriter : blob::BlobWriter {
  void f64(double v) { put(v); }
  void i64(std::int64_t v) { put(v); }
};
struct BlobReader : blob::BlobReader {
  explicit BlobReader(std::string_view in, std::size_t at = 0, std::string what = "cell checkpoint") {
    b = in, pos = at, source = std::move(what);
  }
  double f64() { return get<double>(); }
  std::int64_t i64() { return get<std::int64_t>(); }
};

}  // namespace dembeam::dem
