// libFuzzer target of the cell packing (core/blob kind kPacking: packing.bin of py-cell and
// triaxial jobs, the packing entries of the cell cache; dem::packing_from_blob). Every input is
// tried as it is and re-sealed (tests/fuzz/saved_formats.hpp). A payload is refused with a
// UserError or gives a packing that is written back to the same bytes and reads again equal.
#include "dem/cells/pile_segment_cell.hpp"
#include "tests/fuzz/saved_formats.hpp"

using namespace dembeam;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::run_sealed(data, size, blob::Kind::kPacking, [](const std::string& p) {
    const dem::CellPacking a = dem::packing_from_blob(p);
    const dem::CellPacking b = dem::packing_from_blob(dem::packing_to_blob(a));
    if (dem::packing_to_blob(b) != dem::packing_to_blob(a)) __builtin_trap();  // an accepted packing round-trips
  });
  return 0;
}
