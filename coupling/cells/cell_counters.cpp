#include "coupling/cells/cell_counters.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace dembeam::coupling {

void put_counters(blob::BlobWriter& w, const CellCounters& c) {
  w.put<std::int64_t>(c.moves), w.put<std::int64_t>(c.steps), w.put<double>(c.work_s);
}

CellCounters get_counters(blob::BlobReader& r) {
  CellCounters c;
  const auto moves = r.get<std::int64_t>();
  const auto steps = r.get<std::int64_t>();
  const auto work = r.get<double>();
  if (moves < 0 || moves > std::numeric_limits<int>::max()) r.fail("a cell's move count of " + std::to_string(moves));
  if (steps < 0 || steps >= (std::int64_t{1} << 53)) r.fail("a cell's DEM step count of " + std::to_string(steps));
  if (!std::isfinite(work) || std::signbit(work)) r.fail("a cell's work time of " + std::to_string(work) + " s");
  c.moves = static_cast<long>(moves), c.steps = static_cast<long>(steps), c.work_s = work;
  return c;
}

}  // namespace dembeam::coupling
