// The job drivers of the DEM cell cases (behind `dembeam triaxial` and `dembeam py-cell`).
//   triaxial: one packing, then per confining stress an isotropic consolidation and a
//     strain-controlled compression (seed §2.2, Fig. 1); optional calibration of kn and f with
//     the fitted exponent a of Eq 2. Writes triaxial_<σ3>kPa.csv, summary.csv, calibration.csv,
//     packing.bin and test_<σ3>kPa.bin (for --resume), plots/*.png.
//   py-cell: one packing per gravel and porosity, re-consolidated per depth (seed §3.1); the
//     pile pushed to y_max in samples; writes depth_<H>m/curve.csv, initial.json, VTK
//     snapshots (particles + force chains, seed Fig. 6), checkpoint.bin; summary.csv with K
//     (window stated) and p_u per depth; plots/*.png. A resumed run continues bit-identically.
// Both keep their preparation phases interruptible: SIGINT / SIGTERM stop a packing or a
// consolidation within a few hundred steps (dem::set_preparation_stop_hook); each porosity
// trial is logged as it ends. On a stop the summary says why (never "complete"), the saved
// packing (if any) is kept for a resume, and the exit code is exit_code::kInterrupted.
// The saved objects' formats: coupling/jobs/cell_job_blobs.hpp.
#pragma once

#include "core/output_dir.hpp"
#include "core/table_writer.hpp"
#include "coupling/schema/cell_case_loader.hpp"
#include "coupling/jobs/pile_job.hpp"

namespace dembeam::coupling {

/// The porosity control of a packing (a cell's or the full 3-D body's) for summary.json.
Json porosity_control_json(const dem::PorosityControlReport& c);
/// Logs the control's one-line message (info when reached, warning otherwise; none if inactive).
void log_porosity_control(const dem::PorosityControlReport& c);
/// The consolidated porosity control of a packing (porosity_target_state) for summary.json.
Json consolidated_porosity_json(const dem::ConsolidatedPorosityReport& c);
/// Logs each of its packings (target, packed and consolidated porosity) and its outcome (a
/// warning when the target is not reached).
void log_consolidated_porosity(const dem::ConsolidatedPorosityReport& c);

/// Run the triaxial case `spec` (kind triaxial) into `out`; options.resume reads back the
/// packing and the finished tests found there. Fills `*summary` (may be null; "case", "kind",
/// "status" and the results are added to what the caller put there) and writes it to
/// summary.json at the start and on an early stop; the caller closes it (core/run_frame.hpp).
/// Returns exit_code::kOk, kNumericalFault (a test stopped by a guard; the others ran) or
/// kInterrupted. Throws UserError (kIo) when an output cannot be written or read.
int run_triaxial_job(const CellCaseSpec& spec, const OutputDir& out, const RunOptions& options, Json* summary);

/// Run the py-cell case `spec` (kind py_cell) into `out`; a packing.bin found there is reused,
/// and options.resume continues each depth from its checkpoint.bin. Summary and return as
/// run_triaxial_job (kNumericalFault: a push stopped by a guard; later depths are skipped).
/// Throws UserError (kIo) naming a checkpoint that cannot be read (the file is left as it is).
int run_py_cell_job(const CellCaseSpec& spec, const OutputDir& out, const RunOptions& options, Json* summary);

}  // namespace dembeam::coupling
