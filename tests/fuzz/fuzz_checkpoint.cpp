// libFuzzer target: the DEM checkpoint reader must accept exactly its own blobs and reject
// anything else (bad magic, wrong version, truncation, checksum mismatch, absurd counts) with a
// UserError — never a crash, an out-of-bounds read or a huge allocation. A blob it accepts must
// restore again after being written back (the blob carries struct padding, so it is compared
// by what it restores, not byte for byte). Run: scripts/fuzz.sh checkpoint SECONDS.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/check.hpp"
#include "dem/engine.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dembeam;
  static const dem::ContactSpec contact;
  static const dem::EngineSpec spec;
  dem::Engine engine(contact, spec);
  std::string blob(reinterpret_cast<const char*>(data), size);
  try {
    engine.restore(blob);
  } catch (const UserError&) {
    return 0;
  }
  dem::Engine again(contact, spec);
  try {
    again.restore(engine.checkpoint());
  } catch (const UserError&) {
    std::abort();  // a state we accepted must round-trip
  }
  return 0;
}
