// The run driver behind `dembeam run` for `kind = "full_dem_pile"`: the pile in one full 3-D
// DEM soil body (coupling/cells/full_dem_pile.hpp), the reference of the hybrid's slice cells.
//
// Phases: the body's preparation (packing, settling, the at-rest forces and the stiffness
// probe), the coupled load path (Scheme B with the body as its executor), the outputs.
// Files in OUT (atomic, units in the column names):
//   head.csv, profiles.csv  the pile answer, the columns of a pile run (coupling/jobs/pile_tables.hpp)
//   p_curves.csv            segment, z_m, height_m, step, y_m, p_N_m: every segment's offset and
//                           per-length soil reaction of the full pile, per converged sub-step
//   heave.csv               step, x_m, surface_z_m, heave_m: the grain surface along the push
//                           axis (SoilBody::surface_profile, columns of d_max over y ∈ [0, D)),
//                           at rest (step 0) and after every converged load step; heave = the
//                           surface less the one at rest
//   coupling_steps.csv      per load step: iterations, residuals, cut-backs, wall times
//   vtk/                    ([full_dem] vtk = true) grains and contacts at rest and after every
//                           load step (dem/vtk_output), body.pvd the series
//   full_dem_checkpoint.bin after every converged load step: the Scheme B state (the body's
//                           engine as cell 0) and the heave rows; --resume continues from it
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/output_dir.hpp"
#include "core/table_writer.hpp"
#include "coupling/cells/full_dem_pile.hpp"
#include "coupling/jobs/pile_job.hpp"

namespace dembeam::coupling {

/// Everything a full 3-D DEM pile run needs besides its outputs folder.
struct FullDemJobSpec {
  FullDemPileSpec run;            ///< the beam analysis, the body, its driving, the coupling
  bool vtk = false;               ///< ParaView snapshots at rest and after every load step
  std::string checkpoint_file;    ///< empty = none
  bool resume = false;            ///< continue from checkpoint_file when it exists
  std::uint64_t case_hash = 0;    ///< core/blob case hash of the resolved case
};

/// Run it, write the outputs into `out`, fill `*summary` (may be null). Returns
/// exit_code::kOk (complete), kNotConverged (results up to the last converged step),
/// kNumericalFault (the body's preparation failed or a DEM guard fired) or kInterrupted
/// (SIGINT/SIGTERM: stopped in the preparation or before the next load step; the checkpoint
/// continues it). Throws UserError (kBadInput / kIo).
int run_full_dem_job(const FullDemJobSpec& spec, const OutputDir& out, const RunOptions& options, Json* summary);

/// Format version of the run's checkpoint (core/blob kind kFullDemCheckpoint): that of the
/// Scheme B state inside it, kSchemeBStateFormat (coupling/schemes/scheme_b.hpp): 2 its work
/// counters, 3 its DEM engine states as core/blob payloads (dem::kEngineStateVersion 10), 4 the
/// grains' stiffness factors in them (dem::kEngineStateVersion 11).
inline constexpr std::uint32_t kFullDemCheckpointFormat = 4;

/// The payload of the run's checkpoint (core/blob kind kFullDemCheckpoint): a tag, the grain
/// surfaces (`bins` values each) of the converged steps and the Scheme B checkpoint, and back
/// (returns the Scheme B part; UserError kIo on a damaged payload, kBadInput on a body with
/// another number of surface bins).
std::string full_dem_checkpoint_pack(const std::vector<std::vector<double>>& surfaces, const std::string& scheme_b);
std::string full_dem_checkpoint_unpack(const std::string& blob, std::size_t bins,
                                      std::vector<std::vector<double>>* surfaces);

}  // namespace dembeam::coupling
