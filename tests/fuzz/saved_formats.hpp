// Shared pieces of the fuzz targets of dembeam's saved formats (one target per format, each in
// core/blob's frame): the re-sealing driver, the fixed frame every target expects, and the
// tiny cases whose real saved objects are the seeds (make_saved_seeds) and the references of the
// semantic target (fuzz_resume_semantic).
//
// Re-sealing: a mutated frame almost never carries a matching FNV-1a checksum, so on its own the
// fuzzer would only exercise the frame checks. Every input is therefore tried twice: as it is
// (the frame's checks), and with its payload (the bytes between the header and the trailer of a
// frame, or the whole input when it is not one) sealed again under the expected header, so that
// every mutation reaches the payload parser behind the checksum.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "coupling/cells/cell_executor.hpp"
#include "coupling/jobs/full_dem_job.hpp"
#include "coupling/schemes/interface_acceleration.hpp"
#include "coupling/schemes/scheme_a.hpp"
#include "coupling/schemes/scheme_b.hpp"
#include "tests/hybrid/hybrid_fixtures.hpp"

namespace dembeam::fuzz {

/// The case hash of every seed and every target's expected frame.
inline constexpr std::uint64_t kCaseHash = 0x5eed5eed12345678ull;
/// The frame a target expects: the kind at the format version this build writes.
inline blob::Expect expect(blob::Kind k) {
  std::uint32_t v = 1;
  if (k == blob::Kind::kCurveSet) v = coupling::kCurveSetFormat;
  if (k == blob::Kind::kSchemeBState) v = coupling::kSchemeBStateFormat;
  if (k == blob::Kind::kFullDemCheckpoint) v = coupling::kFullDemCheckpointFormat;
  return {k, v, kCaseHash};
}

/// The payload of a frame, or the whole input when it does not start with the magic.
inline std::string payload_of(const std::string& in) {
  if (in.size() >= blob::kHeaderBytes + blob::kTrailerBytes && std::memcmp(in.data(), blob::kMagic, 8) == 0)
    return in.substr(blob::kHeaderBytes, in.size() - blob::kHeaderBytes - blob::kTrailerBytes);
  return in;
}

/// Run `parse(payload)` on the input as it is and re-sealed. `parse` throws UserError on a
/// refused payload (caught here); anything else escaping, a crash, UB or a leak is a finding.
template <class Parse>
void run_sealed(const std::uint8_t* data, std::size_t size, blob::Kind kind, Parse&& parse) {
  const std::string in(reinterpret_cast<const char*>(data), size);
  const blob::Expect e = expect(kind);
  try {
    parse(blob::unseal(in, e, "fuzz.bin"));
  } catch (const UserError&) {
  }
  const std::string sealed = blob::seal(e, payload_of(in));
  try {
    parse(blob::unseal(sealed, e, "fuzz.bin"));
  } catch (const UserError&) {
  }
}

// ---- the tiny Scheme A / Scheme B cases (stand-in cells: microseconds per cell move) ----------

/// The seed pile, 10 elements, 3 load steps to 3 kN (Scheme A) or a 6-step cycle ±3 kN (Scheme B).
inline beam::PileAnalysisSpec tiny_scheme_a_spec() { return coupling::testing::seed_pile(10, 3, 3e3); }
inline beam::PileAnalysisSpec tiny_scheme_b_spec() {
  auto s = coupling::testing::seed_pile(10, 1, 3e3);
  s.loading.head_shear_N = {1.5e3, 3e3, 0.0, -3e3, 0.0, 3e3};
  s.loading.head_moment_Nm.assign(6, 0.0);
  return s;
}
inline const std::vector<double>& tiny_depths() {
  static const std::vector<double> z{0.5, 1.5, 3.0};
  return z;
}
inline std::shared_ptr<coupling::CurveSet> tiny_curve_set() {
  const auto spec = tiny_scheme_a_spec();
  return std::make_shared<coupling::CurveSet>(
      coupling::testing::make_cells(spec.soil, tiny_depths(), coupling::StandInCell::Path::kMasing));
}
inline std::unique_ptr<coupling::LocalCellExecutor> tiny_executor() {
  const auto spec = tiny_scheme_b_spec();
  return std::make_unique<coupling::LocalCellExecutor>(
      coupling::testing::make_cells(spec.soil, tiny_depths(), coupling::StandInCell::Path::kMasing), 1);
}
inline coupling::SchemeBSpec tiny_scheme_b_options() {
  coupling::SchemeBSpec o;
  o.acceleration.method = coupling::Acceleration::kIqnIls;
  o.acceleration.reuse_steps = 1;  // columns carried across steps: the accelerator state is saved
  return o;
}
/// Scheme B of the tiny case, resumed from `resume` when not empty; `saves` (may be null)
/// receives every step's checkpoint payload.
inline coupling::SchemeBResult tiny_scheme_b(const std::string& resume, std::vector<std::string>* saves) {
  const auto spec = tiny_scheme_b_spec();
  const beam::py::SoilProfile soil = spec.soil;
  const beam::SpringFactory between = [soil](double z, double D) { return beam::py::make_spring(soil, z, D); };
  coupling::SchemeBCheckpoint ck;
  ck.resume = resume;
  if (saves) ck.save = [saves](const std::string& b) { saves->push_back(b); };
  auto ex = tiny_executor();
  return coupling::run_scheme_b(spec, *ex, between, tiny_scheme_b_options(), &ck);
}

}  // namespace dembeam::fuzz
