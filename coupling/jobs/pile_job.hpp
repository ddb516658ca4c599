// The pile run driver behind `dembeam run` for a pile case: runs the beam analysis
// (beam::run_pile_analysis with springs from beam::py::make_spring), the zero-load head
// stiffness and the critical-length study, writes the CSV outputs and fills the run summary,
// then draws the PNGs with scripts/plot_pile.py when python3 is available.
//
// Files written into the output folder (atomically; units in the column names):
//   profiles.csv        step, z_m, y_m, theta_rad, M_Nm, V_N, p_N_m (every converged step)
//   head.csv            step, load_factor, head_shear_N, head_moment_Nm, y_head_m, theta_head_rad, ...
//   py_curves.csv       station, z_m, model, y_m, p_N_m: sampled virgin backbone of every spring
//   py_visited.csv      station, z_m, step, y_m, p_N_m: points the solution visited (sub-steps)
//   solver_steps.csv    one row per attempted load step (SolveReport)
//   head_stiffness.csv  2 x 2 pile-head stiffness and flexibility at zero load
//   critical_length.csv head deflection and rotation against embedded length for one load
//   plots/*.png         profiles, head load–deflection, p–y curves, critical length, solver
#pragma once

#include <string>

#include "beam/pile_analysis.hpp"
#include "beam/pile_spec.hpp"
#include "core/output_dir.hpp"
#include "core/table_writer.hpp"

namespace dembeam::coupling {

/// Options of one run (every job kind) that are not part of the case physics.
struct RunOptions {
  bool quiet = false;            ///< no progress line
  bool plots = true;             ///< run scripts/plot_pile.py OUTDIR when python3 exists
  bool critical_length = true;   ///< run the critical-length study
  std::string case_name;         ///< for plot titles and the summary
  bool resume = false;           ///< cell jobs: continue from the saved objects in the folder
  std::string cache_dir;         ///< py-cell: the cell cache folder ("" = no cache)
};

/// Run the pile analysis `spec`, write its outputs into `out` and add the results to
/// `*summary` (may be null): status "complete"/"incomplete", steps, max head deflection, max
/// moment and its depth, iterations, head stiffness, critical length, timings.
/// Returns exit_code::kOk when every load step converged, kNotConverged (results up to the
/// last converged step are written), kNumericalFault when a spring reported a fatal fault, or
/// kInterrupted when SIGINT/SIGTERM arrived (stopped before the next load step; the converged
/// steps are written, the critical-length study and the plots are skipped).
/// `*result` (may be null): the analysis, for a caller that compares with it (the hybrid's
/// fitted reference), so that it is not run twice.
/// Throws UserError(kIo) when an output cannot be written.
int run_pile_job(const beam::PileAnalysisSpec& spec, const OutputDir& out, const RunOptions& options,
                 Json* summary, beam::PileAnalysisResult* result = nullptr);

}  // namespace dembeam::coupling
