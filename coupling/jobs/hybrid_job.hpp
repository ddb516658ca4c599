// The hybrid run driver behind `dembeam run` for `kind = "hybrid"`.
//
// Phases (each timed, in phases.csv and the summary): fitted reference (run_pile_job into
// OUT/fitted/: everything a fitted-spring pile run writes), cell build (packing + consolidation
// per depth), placement (adaptive only), coupled run (cells and beam times separately), outputs.
// Files in OUT (atomic, units in the column names):
//   head.csv, profiles.csv, py_visited.csv   the hybrid pile answer, same columns as a pile run
//   cell_curves.csv     cell, z_m, step, y_m, p_N_m, p_fitted_N_m: every cell point with the
//                       fitted-equation p at the same depth and y
//   cell_monitors.csv   cell, z_m, porosity, coordination, ufr, inertial_number, moves, steps, work_s
//   coupling_steps.csv  per load step: iterations (Scheme B) or cell moves (Scheme A), residuals,
//                       cut-backs, wall times
//   phases.csv          phase, wall_s
//   comparison.csv      step, head_shear_N, y_head_hybrid_m, y_head_fitted_m
// Over MPI ranks rank 0 runs this and writes every file; the other ranks only move cells
// (serve_hybrid_cells), and the files are the same bytes as a one-process run's.
#pragma once

#include "coupling/schema/hybrid_spec.hpp"
#include "coupling/jobs/pile_job.hpp"
#include "core/output_dir.hpp"
#include "core/table_writer.hpp"

namespace dembeam::coupling {

/// Run the hybrid `spec`, write its outputs into `out`, fill `*summary` (may be null).
/// Returns exit_code::kOk (complete), kNotConverged (results up to the last converged step),
/// kNumericalFault (a cell's guard fired), or kInterrupted (SIGINT/SIGTERM: stopped before the
/// next load step or cell extension, outputs and checkpoint written for --resume). Throws
/// UserError (kBadInput / kIo).
int run_hybrid_job(const HybridSpec& spec, const OutputDir& out, const RunOptions& options, Json* summary);

/// The ranks other than 0 of a hybrid run over MPI ranks (`mpirun -np N dembeam run CASE`,
/// coupling/cells/mpi_ranks.hpp): build this rank's cells (c % N == rank) as rank 0's
/// run_hybrid_job does, move them for rank 0 until it has finished (Scheme A:
/// coupling/schemes/mpi_curve_host.hpp; Scheme B: coupling/cells/mpi_cell_executor.hpp). Writes
/// nothing. Throws UserError(kBadInput) for what rank 0 refuses too (adaptive placement).
int serve_hybrid_cells(const HybridSpec& spec);

/// The DEM cell of fidelity rung s: the cell case's with grains × s; with `fidelity_height =
/// "scaled"` its segment height and wall zone × s / the cell case's multiplier (the same heights
/// in grains), else the cell case's.
dem::PileCellSpec fidelity_rung_cell(const HybridSpec& spec, double s);

}  // namespace dembeam::coupling
