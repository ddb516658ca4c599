// The saved objects of the cell jobs (coupling/jobs/cell_jobs.hpp): each format's bytes are
// written and read by exactly one pair of functions here, so that a change of format is made in
// one place. Readers throw UserError(kIo) on a file that is not of their format.
//   triaxial packing  packing.bin        (dem::packing_to_blob of the cell packing)
//   triaxial result   test_<σ3>kPa.bin   one finished test (rows and derived numbers)
//   py-cell state     depth_<H>m/checkpoint.bin   the cell's engine checkpoint + curve rows
#pragma once

#include <string>
#include <vector>

#include "dem/cells/cell_common.hpp"
#include "dem/cells/pile_segment_cell.hpp"
#include "dem/cells/triaxial_cell.hpp"

namespace dembeam::coupling {

/// One row of a recorded p–y curve of a py-cell job.
struct CurveRow {
  double y, p, p_mean, inertial, ufr, sigma_top, steps, wall_s;
};

std::string triaxial_packing_to_blob(const dem::TriaxialPacking& p);
dem::TriaxialPacking triaxial_packing_from_blob(const std::string& b);

std::string triaxial_result_to_blob(const dem::TriaxialResult& r);
dem::TriaxialResult triaxial_result_from_blob(const std::string& b);

/// A py-cell depth's checkpoint: the cell's own checkpoint, the curve rows so far, the wall time.
std::string py_cell_state_to_blob(const std::string& cell_blob, const std::vector<CurveRow>& rows, double wall);
void py_cell_state_from_blob(const std::string& b, std::string* cell_blob, std::vector<CurveRow>* rows,
                             double* wall);
/// What the case fixes in a py-cell state restored into `cell`: at most `n_samples` rows, row k
/// (1-based) at the offset of its push to min(y_max, k × sample_every) (within the round-off of
/// the kinematic pile, 1e-9 D), finite values, push steps not decreasing, and the last row's y,
/// p and top-wall stress those of the cell's saved state, bit for bit. UserError (kIo) naming
/// the row otherwise. (The measured p of the earlier rows is data, guarded by the frame's
/// checksum only.)
void check_py_cell_rows(const std::vector<CurveRow>& rows, const dem::PileSegmentCell& cell, double sample_every_m,
                        double y_max_m, int n_samples);

}  // namespace dembeam::coupling
