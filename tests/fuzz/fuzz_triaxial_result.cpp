// libFuzzer target of a finished triaxial test (core/blob kind kTriaxialResult:
// test_<σ3>kPa.bin of triaxial jobs; coupling triaxial_result_from_blob). Every input is tried
// as it is and re-sealed (tests/fuzz/saved_formats.hpp). A payload is refused with a UserError
// or gives a result that is written back and reads again to the same bytes.
#include "coupling/jobs/cell_job_blobs.hpp"
#include "tests/fuzz/saved_formats.hpp"

using namespace dembeam;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::run_sealed(data, size, blob::Kind::kTriaxialResult, [](const std::string& p) {
    const std::string a = coupling::triaxial_result_to_blob(coupling::triaxial_result_from_blob(p));
    if (coupling::triaxial_result_to_blob(coupling::triaxial_result_from_blob(a)) != a) __builtin_trap();
  });
  return 0;
}
