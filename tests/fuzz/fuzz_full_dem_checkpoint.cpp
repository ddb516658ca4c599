// libFuzzer target of the full 3-D DEM pile run's checkpoint (core/blob kind
// kFullDemCheckpoint; coupling full_dem_checkpoint_unpack: the grain surfaces of the converged
// steps and the Scheme B checkpoint inside, which is then resumed on the tiny stand-in case of
// tests/fuzz/saved_formats.hpp — the 3-D body's own state is a DEM engine checkpoint, fuzzed by
// fuzz_checkpoint). Every input is tried as it is and re-sealed. A payload is refused with a
// UserError or unpacks to surfaces that pack back to the same bytes.
#include "coupling/jobs/full_dem_job.hpp"
#include "tests/fuzz/saved_formats.hpp"

using namespace dembeam;

namespace {
constexpr std::size_t kBins = 8;  // surface bins of the seeds' body
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::run_sealed(data, size, blob::Kind::kFullDemCheckpoint, [](const std::string& p) {
    std::vector<std::vector<double>> surfaces;
    const std::string b = coupling::full_dem_checkpoint_unpack(p, kBins, &surfaces);
    const std::string q = coupling::full_dem_checkpoint_pack(surfaces, b);
    if (p.compare(0, q.size(), q) != 0) __builtin_trap();
    if (!b.empty()) (void)fuzz::tiny_scheme_b(b, nullptr);
  });
  return 0;
}
