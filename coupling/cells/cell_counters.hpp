// The work counters of a lateral cell (CellMonitors::moves, steps, work_s) across a resumed run.
//
// A cell's own state cannot hold them: Scheme B restores every cell to its step-start state
// before each coupling iteration and on every cut-back, and that work still counts. The schemes'
// checkpoints carry them instead (Scheme A's curve set, Scheme B's state): saved as the counters
// of the run so far, and on resume carried onto the resumed process's cells, so that the resumed
// run reports the work of the whole run, as the uninterrupted run does. (Work a killed process did
// after its last checkpoint is redone after the resume and counted once.)
#pragma once

#include "core/blob.hpp"
#include "coupling/cells/lateral_cell.hpp"

namespace dembeam::coupling {

struct CellCounters {
  long moves = 0;       ///< CellMonitors::moves
  long steps = 0;       ///< CellMonitors::steps
  double work_s = 0.0;  ///< CellMonitors::work_s [s]
};

inline CellCounters counters_of(const CellMonitors& m) { return {m.moves, m.steps, m.work_s}; }

/// The counters a resumed cell reports: those saved, plus the work since the resume.
struct CounterCarry {
  CellCounters saved;    ///< from the checkpoint
  CellCounters at_load;  ///< the live cell's counters right after its state was restored
  /// `live` with its counters = saved + (live − at_load) (exactly `saved` before any new work).
  CellMonitors apply(CellMonitors live) const {
    live.moves = saved.moves + (live.moves - at_load.moves);
    live.steps = saved.steps + (live.steps - at_load.steps);
    live.work_s = saved.work_s + (live.work_s - at_load.work_s);
    return live;
  }
};

/// Appends the counters to a payload (three 8-byte fields: moves, steps, work_s).
void put_counters(blob::BlobWriter& w, const CellCounters& c);
/// Reads them back; refused (BlobReader::fail, UserError kIo naming the reader's source) when
/// moves is outside [0, 2^31), steps outside [0, 2^53) (exact in a double, as the tables write
/// it) or work_s is not a finite non-negative number (-0 included).
CellCounters get_counters(blob::BlobReader& r);

}  // namespace dembeam::coupling
