// libFuzzer target: the DEM checkpoint reader must accept exactly its own blobs and reject
// anything else (bad magic, wrong version, truncation, checksum mismatch, absurd counts) with a
// UserError — never a crash, an out-of-bounds read or a huge allocation. A blob it accepts must
// restore again after being written back (the blob carries struct padding, so it is compared
// by what it restores, not byte for byte). Run: scripts/fuzz.sh checkpoint SECONDS (its seeds
// are made by make_checkpoint_seeds from the current build).
//
// A mutated blob almost never carries a matching FNV-1a checksum, so on its own the fuzzer would
// only exercise the header checks. Every input that starts with the checkpoint magic is
// therefore tried twice: as it is, and "re-sealed" — its length field and checksum recomputed
// for the bytes given — so that mutations reach the payload parser behind the checksum.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/check.hpp"
#include "dem/engine.hpp"

namespace {

constexpr std::size_t kHead = 8 + 4 + 8;  // magic | u32 version | u64 payload bytes

/// The blob with its payload length and checksum made consistent with its size.
std::string reseal(std::string b) {
  dembeam::dem::reseal_checkpoint(b);
  return b;
}

void try_restore(const std::string& blob) {
  using namespace dembeam;
  static const dem::ContactSpec contact;
  static const dem::EngineSpec spec;
  dem::Engine engine(contact, spec);
  try {
    engine.restore(blob);
  } catch (const UserError&) {
    return;
  }
  dem::Engine again(contact, spec);
  try {
    again.restore(engine.checkpoint());
  } catch (const UserError&) {
    std::abort();  // a state we accepted must round-trip
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string blob(reinterpret_cast<const char*>(data), size);
  try_restore(blob);
  if (size >= kHead + 8 && std::memcmp(data, "DBDEMCKP", 8) == 0) try_restore(reseal(blob));
  return 0;
}
