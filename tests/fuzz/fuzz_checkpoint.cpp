// libFuzzer target: the DEM engine state reader must accept exactly its own states and reject
// anything else (absurd counts, invalid flags and enums, truncation, trailing bytes,
// inconsistent content) with a UserError — never a crash, an out-of-bounds read or a huge
// allocation. A state it accepts must restore again after being written back (the state carries
// struct padding, so it is compared by what it restores, not byte for byte). Run:
// scripts/fuzz.sh checkpoint SECONDS (its seeds are made by make_checkpoint_seeds from the
// current build).
//
// The state is one core/blob payload with no frame of its own (the saved object holding it
// frames it), so every input is tried as a payload as it is; an input that is a core/blob frame
// is tried as a saved engine state file (Engine::save_checkpoint: kind kDemEngineState) as it is
// and re-sealed — its payload framed again under the expected header, so that mutations of a
// frame's payload reach the parser behind the checksum.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "dem/engine.hpp"

namespace {

using namespace dembeam;

const blob::Expect kFrame{blob::Kind::kDemEngineState, dem::kEngineStateVersion, 0};

void try_restore(const std::string& payload) {
  static const dem::ContactSpec contact;
  static const dem::EngineSpec spec;
  dem::Engine engine(contact, spec);
  try {
    engine.restore(payload);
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

void try_file(const std::string& bytes) {
  std::string payload;
  try {
    payload = blob::unseal(bytes, kFrame, "fuzz.bin");
  } catch (const UserError&) {
    return;
  }
  try_restore(payload);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string in(reinterpret_cast<const char*>(data), size);
  try_restore(in);
  if (size >= blob::kHeaderBytes + blob::kTrailerBytes && std::memcmp(data, blob::kMagic, 8) == 0) {
    try_file(in);
    try_file(blob::seal(kFrame, in.substr(blob::kHeaderBytes, size - blob::kHeaderBytes - blob::kTrailerBytes)));
  }
  return 0;
}
