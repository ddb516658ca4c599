// libFuzzer target of a cell cache entry (core/blob kind kCacheEntry, case hash = the entry's
// id: core/cache_store parse_entry — frame, fields, key text against the file name — and then
// the entry's data as the cell cache reads it for its stage: a packing (dem::packing_from_blob),
// a consolidated start or a curve (coupling read_consolidated_entry / read_curve_entry) with the
// pile-segment cell restored from the state inside). The entry's id is the case hash of the
// input's own frame header; every input is tried as it is and re-sealed under that id (so a
// mutated key text is refused by its hash). Refused with a UserError, or read.
#include <cstdio>

#include "core/cache_store.hpp"
#include "coupling/cells/cell_cache.hpp"
#include "dem/cells/pile_segment_cell.hpp"
#include "tests/fuzz/saved_formats.hpp"

using namespace dembeam;

namespace {

std::string hex16(std::uint64_t h) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

void read_entry(const std::string& bytes, std::uint64_t h) {
  static const dem::PileCellSpec spec = [] {
    dem::PileCellSpec s = dem::PileSegmentCell::small_spec("126");
    s.depth_m = 2.0;
    return s;
  }();
  const std::string id = hex16(h);
  const cache::Entry e = cache::parse_entry("fuzz/" + id + ".entry", id, bytes);
  if (e.info.stage == "packing") {
    (void)dem::packing_from_blob(e.data);
  } else if (e.info.stage == "consolidated") {
    (void)dem::PileSegmentCell::from_checkpoint(spec, coupling::read_consolidated_entry(e.data, "fuzz").second);
  } else {
    (void)dem::PileSegmentCell::from_checkpoint(spec, coupling::read_curve_entry(e.data, "fuzz").end_state);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string in(reinterpret_cast<const char*>(data), size);
  std::uint64_t h = 0;
  if (size >= blob::kHeaderBytes) std::memcpy(&h, data + 16, 8);
  try {
    read_entry(in, h);
  } catch (const UserError&) {
  }
  try {
    read_entry(blob::seal({blob::Kind::kCacheEntry, cache::kEntryVersion, h}, fuzz::payload_of(in)), h);
  } catch (const UserError&) {
  }
  return 0;
}
