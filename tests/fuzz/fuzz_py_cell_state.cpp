// libFuzzer target of a py-cell depth's checkpoint (core/blob kind kPyCellCurve:
// depth_<H>m/checkpoint.bin; coupling py_cell_state_from_blob, then the pile-segment cell and
// its DEM engine restored from the embedded cell state, as `dembeam py-cell --resume` does).
// Every input is tried as it is and re-sealed (tests/fuzz/saved_formats.hpp). A payload is
// refused with a UserError or restores a cell whose checkpoint restores again.
#include "coupling/jobs/cell_job_blobs.hpp"
#include "dem/cells/pile_segment_cell.hpp"
#include "tests/fuzz/saved_formats.hpp"

using namespace dembeam;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dem::PileCellSpec spec = [] {
    dem::PileCellSpec s = dem::PileSegmentCell::small_spec("126");
    s.depth_m = 2.0;
    return s;
  }();
  fuzz::run_sealed(data, size, blob::Kind::kPyCellCurve, [](const std::string& p) {
    std::string cell_blob;
    std::vector<coupling::CurveRow> rows;
    double wall = 0;
    coupling::py_cell_state_from_blob(p, &cell_blob, &rows, &wall);
    const dem::PileSegmentCell cell = dem::PileSegmentCell::from_checkpoint(spec, cell_blob);
    try {
      (void)dem::PileSegmentCell::from_checkpoint(spec, cell.checkpoint());
    } catch (const UserError&) {
      __builtin_trap();  // a state we accepted must round-trip
    }
  });
  return 0;
}
