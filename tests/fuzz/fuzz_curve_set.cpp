// libFuzzer target of the Scheme A curve set (core/blob kind kCurveSet: the hybrid's
// checkpoint_file under scheme = "monotonic"; coupling CurveSet::load, every cell's points and
// state, the work counters and the run's progress). The cells are the tiny case's stand-in cells (tests/fuzz/saved_formats.hpp); the DEM
// cell state inside is fuzzed by fuzz_py_cell_state and fuzz_checkpoint. Every input is tried
// as it is and re-sealed. A payload is refused with a UserError or loads a set whose save()
// loads again into a fresh set and saves to the same bytes.
#include "tests/fuzz/saved_formats.hpp"

using namespace dembeam;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::run_sealed(data, size, blob::Kind::kCurveSet, [](const std::string& p) {
    auto set = fuzz::tiny_curve_set();
    const coupling::SchemeAProgress pr = set->load(p);
    const std::string a = set->save(pr);
    auto again = fuzz::tiny_curve_set();
    coupling::SchemeAProgress pr2;
    try {
      pr2 = again->load(a);
    } catch (const UserError&) {
      __builtin_trap();  // a set we accepted must round-trip
    }
    if (again->save(pr2) != a) __builtin_trap();
  });
  return 0;
}
