// libFuzzer target of the Scheme B sub-step records (core/blob kind kSchemeBState: the hybrid's
// checkpoint_file under scheme = "partitioned"; the resume inside coupling run_scheme_b: the
// records replayed into the beam's springs, the step reports, the interface accelerator's state
// and every cell's state). The case is the tiny 6-step cycle on stand-in cells
// (tests/fuzz/saved_formats.hpp). Every input is tried as it is and re-sealed. A payload is
// refused with a UserError or the run continues from it without a crash.
#include "tests/fuzz/saved_formats.hpp"

using namespace dembeam;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::run_sealed(data, size, blob::Kind::kSchemeBState, [](const std::string& p) {
    if (p.empty()) return;  // an empty resume blob means "start from the beginning"
    (void)fuzz::tiny_scheme_b(p, nullptr);
  });
  return 0;
}
