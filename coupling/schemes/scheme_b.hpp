// Scheme B, path-dependent loading (unloading, reloading, cyclic head load): implicit
// partitioned coupling of the beam and the cells per load (sub-)step.
//
// Each cell is bound to the integration station nearest to its depth. Interface unknowns are the
// cells' offsets x [m]. One coupling iteration evaluates the fixed-point operator H:
//   1. cells: every cell is restored to its step-start checkpoint and moved to x_c → p_c
//      (in parallel: threads across cells, or MPI ranks — see CellExecutor);
//   2. beam: every bound station gets a "frozen" Robin interface spring
//          p(y) = p_c + k_c (y − x_c),   k_c = interface_stiffness_factor × max(cell k0, 0.1 max k0),
//      every other station its formula spring (the fitted equations by default), reverted to
//      the step start; the nonlinear beam is solved by the beam's Newton solver (PileModel +
//      StaticSolver, the same KINSOL/KLU path as run_pile_analysis) → y_c at the bound stations;
//   3. H(x) = y, residual r = H(x) − x; the next x from the InterfaceAccelerator (none, constant,
//      Aitken, IQN-ILS).
// Converged when both the displacement residual ‖r‖∞ / max(‖x‖∞, 1e-6 D) ≤ tol_displacement and
// the interface force residual max_c k_c |r_c| / max(‖p‖∞, k̄ 1e-6 D) ≤ tol_force (the Robin
// spring's force mismatch between the beam's and the cell's offset). Then the cells' states (at
// the last x) and the beam's springs are committed. The load path is beam/load_path.hpp's
// stepper, as run_pile_analysis's: a step that does not converge within max_iterations, or
// whose beam deflects beyond [solver] max_deflection_m, is cut back (halved), cells restored,
// up to max_cutbacks times; a fatal fault (a cell's guard, a spring's fault) stops the run at
// once (status kFatal, no cut-back).
// Starts from the zero state (x = 0, p = 0); a zero load increment gives r = 0 at the first
// iteration (1 iteration, no update). With the interface stiffness near the true tangent the
// plain iteration already contracts; far below it, it oscillates or diverges (see
// validation/stability/) and Aitken / IQN-ILS are needed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "beam/pile_analysis.hpp"
#include "coupling/cells/cell_executor.hpp"
#include "coupling/schemes/interface_acceleration.hpp"

namespace dembeam::coupling {

/// Format version of the Scheme B state's payload (core/blob kind kSchemeBState, the hybrid
/// checkpoint under scheme = "partitioned"; inside the full 3-D DEM pile's checkpoint too): 2
/// carries every cell's work counters (coupling/cells/cell_counters.hpp); 3: the cells' DEM
/// engine states inside are core/blob payloads with no frame of their own
/// (dem::kEngineStateVersion 10); 4: with the grains' stiffness factors (dem::kEngineStateVersion
/// 11). A file of another version is refused on --resume.
inline constexpr std::uint32_t kSchemeBStateFormat = 4;

struct SchemeBSpec {
  AccelerationSpec acceleration;
  double tol_displacement = 1e-9;          ///< relative ‖r‖∞ [-]
  double tol_force = 1e-9;                 ///< relative interface force mismatch [-]
  int max_iterations = 100;                ///< coupling iterations per (sub-)step
  int max_cutbacks = 4;                    ///< halvings of a failed increment
  double interface_stiffness_factor = 1.0; ///< k_c / (cell k0) [-]
};

/// One load step of the coupling.
struct CouplingStepReport {
  int step = 0;                  ///< 1-based
  int substeps = 0;              ///< converged sub-steps
  int cutbacks = 0;
  int iterations = 0;            ///< coupling iterations, all sub-steps and attempts
  std::vector<int> iterations_per_substep;
  double displacement_residual = 0;  ///< at the end [-]
  double force_residual = 0;         ///< at the end [-]
  long beam_iterations = 0;      ///< Newton iterations of the beam solves
  int columns_used = 0;          ///< IQN-ILS columns in the last update
  int columns_dropped = 0;       ///< IQN-ILS columns filtered out (this step)
  bool converged = false;
  std::string message;
  double wall_cells_s = 0, wall_beam_s = 0, wall_s = 0;
  /// Residual history of the last attempt (displacement, relative) — for the stability study.
  std::vector<double> residual_history;
};

/// The result of a Scheme B run: the load path's result (status, converged steps, springs,
/// mesh; beam/pile_analysis.hpp) and the coupling's own records.
struct SchemeBResult : beam::LoadPathResult {
  std::vector<CouplingStepReport> reports;        ///< one per attempted step
  std::vector<int> cell_station;                  ///< station bound to each cell
  std::vector<std::vector<double>> cell_y, cell_p;  ///< per cell, per converged sub-step
  std::vector<int> cell_point_step;               ///< load step of each of those points
  int total_iterations = 0;
  double wall_cells_s = 0, wall_beam_s = 0;
  /// Every cell's monitors at the end; their counters (moves, steps, work_s) are those of the
  /// whole run, a resumed one included (CellExecutor::monitors counts this process only).
  std::vector<CellMonitors> cell_monitors;
};

/// Checkpointing of a long run. `save` is called after every converged load step with a blob
/// holding everything needed to continue: the cells' states and work counters, the interface
/// accelerator, the coupling reports and, per converged sub-step, the load, the beam's DOFs and
/// the interface (x, p). Resuming rebuilds the beam's path-dependent springs by replaying those sub-steps
/// (each spring's trial at the recorded u, then commit: the state after a commit depends only
/// on the state before and the deflection), restores the cells, and continues: the result is
/// bit-identical to the uninterrupted run (timings excepted).
struct SchemeBCheckpoint {
  std::function<void(const std::string& blob)> save;  ///< may be empty
  std::string resume;  ///< a blob of an earlier `save` of the same case: continue from there
  std::string source = "Scheme B checkpoint";  ///< names `resume` in messages (its file)
  /// Polled before every load step (after the previous step's `save`) and before every coupling
  /// iteration: true stops the run there (SchemeBResult::interrupted; a step stopped inside is
  /// not saved, the blob saved last continues from its start).
  std::function<bool()> stop;
};

/// Run the load path of `spec` with `cells` bound to their nearest stations and the springs of
/// `between` elsewhere (nullptr = no soil there).
SchemeBResult run_scheme_b(const beam::PileAnalysisSpec& spec, CellExecutor& cells,
                           const beam::SpringFactory& between, const SchemeBSpec& options = {},
                           const SchemeBCheckpoint* checkpoint = nullptr);

/// Station index nearest to each depth (distinct; throws UserError when two cells share one).
std::vector<int> bind_to_stations(const beam::PileMesh& mesh, const std::vector<double>& depths_m);

}  // namespace dembeam::coupling
