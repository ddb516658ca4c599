#include "core/blob.hpp"

#include <fstream>
#include <sstream>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/output_dir.hpp"

namespace dembeam::blob {
namespace {

[[noreturn]] void refuse(const std::string& source, const std::string& what) {
  throw UserError(source + ": " + what + "; the file is left as it is", exit_code::kIo);
}

template <class T>
T load(std::string_view b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}

std::string hex(std::uint64_t h) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

std::string kind_name(Kind k) {
  switch (k) {
    case Kind::kTest: return "test object";
    case Kind::kCurveSet: return "Scheme A curve set";
    case Kind::kSchemeBState: return "Scheme B sub-step record";
    case Kind::kPyCellCurve: return "py-cell curve";
    case Kind::kPacking: return "cell packing";
    case Kind::kCellState: return "DEM cell state";
    case Kind::kTriaxialResult: return "triaxial test result";
    case Kind::kHybridCheckpoint: return "hybrid checkpoint";
    case Kind::kCacheEntry: return "cell cache entry";
    case Kind::kFullDemCheckpoint: return "full 3-D DEM pile checkpoint";
    case Kind::kDemEngineState: return "DEM engine state";
  }
  return "object of unknown kind " + std::to_string(static_cast<std::uint32_t>(k));
}

std::uint64_t fnv1a64(const char* d, std::size_t n, std::uint64_t h) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(d[i]);
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t case_hash(const std::vector<std::string_view>& texts) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::string_view t : texts) {
    const std::uint64_t n = t.size();
    h = fnv1a64(reinterpret_cast<const char*>(&n), sizeof n, h);
    h = fnv1a64(t.data(), t.size(), h);
  }
  return h;
}

std::string seal(const Expect& e, std::string_view payload) {
  std::string out(kMagic, 8);
  const auto kind = static_cast<std::uint32_t>(e.kind);
  const std::uint64_t len = payload.size();
  out.append(reinterpret_cast<const char*>(&kind), 4);
  out.append(reinterpret_cast<const char*>(&e.version), 4);
  out.append(reinterpret_cast<const char*>(&e.case_hash), 8);
  out.append(reinterpret_cast<const char*>(&len), 8);
  out.append(payload.data(), payload.size());
  const std::uint64_t h = fnv1a64(out.data(), out.size());
  out.append(reinterpret_cast<const char*>(&h), 8);
  return out;
}

std::string unseal(std::string_view b, const Expect& e, const std::string& source) {
  const std::string what = kind_name(e.kind);
  if (b.empty()) refuse(source, "empty file (0 bytes), not a " + what);
  if (b.size() < 8 || std::memcmp(b.data(), kMagic, 8) != 0)
    refuse(source, "not a dembeam saved object (bad magic number; files written by versions "
                   "before the framed format are not readable: start a new run)");
  if (b.size() < kHeaderBytes + kTrailerBytes)
    refuse(source, "truncated (" + std::to_string(b.size()) + " bytes, shorter than the " +
                       std::to_string(kHeaderBytes + kTrailerBytes) + "-byte frame)");
  const auto kind = load<std::uint32_t>(b, 8);
  const auto ver = load<std::uint32_t>(b, 12);
  const auto hash = load<std::uint64_t>(b, 16);
  const auto len = load<std::uint64_t>(b, 24);
  if (kind != static_cast<std::uint32_t>(e.kind))
    refuse(source, "holds a " + kind_name(static_cast<Kind>(kind)) + ", expected a " + what);
  if (ver > e.version)
    refuse(source, what + " format version " + std::to_string(ver) +
                       " is newer than this build reads (" + std::to_string(e.version) + ")");
  if (ver < e.version)
    refuse(source, what + " format version " + std::to_string(ver) +
                       " is older than this build reads (" + std::to_string(e.version) +
                       "): start a new run");
  const std::uint64_t room = b.size() - kHeaderBytes - kTrailerBytes;
  if (len > room)
    refuse(source, "truncated: the header announces " + std::to_string(len) +
                       " payload bytes, the file holds " + std::to_string(room));
  if (len < room)
    refuse(source, "trailing garbage: " + std::to_string(room - len) +
                       " bytes after the announced end");
  const auto sum = load<std::uint64_t>(b, kHeaderBytes + len);
  if (fnv1a64(b.data(), kHeaderBytes + len) != sum)
    refuse(source, "checksum mismatch (FNV-1a-64): the file is damaged");
  if (hash != e.case_hash)
    refuse(source, "written for another case (case hash " + hex(hash) + ", this case " +
                       hex(e.case_hash) + "): a case file changed since it was written");
  return std::string(b.substr(kHeaderBytes, len));
}

void reseal(std::string& b) {
  if (b.size() < kHeaderBytes + kTrailerBytes) return;
  const std::uint64_t len = b.size() - kHeaderBytes - kTrailerBytes;
  std::memcpy(b.data() + 24, &len, 8);
  const std::uint64_t h = fnv1a64(b.data(), kHeaderBytes + len);
  std::memcpy(b.data() + kHeaderBytes + len, &h, 8);
}

void write_file(const std::filesystem::path& file, const Expect& e, std::string_view payload) {
  write_file_atomic(file, seal(e, payload));
}

std::string read_file(const std::filesystem::path& file, const Expect& e) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError("cannot read '" + file.string() + "'", exit_code::kIo);
  std::ostringstream ss;
  ss << in.rdbuf();
  return unseal(ss.str(), e, file.string());
}

void BlobReader::fail(const std::string& what) const {
  throw UserError(source + ": " + what + " (inconsistent content); the file is left as it is",
                  exit_code::kIo);
}

bool BlobReader::flag() {
  const auto v = get<std::uint8_t>();
  if (v > 1) fail("a flag byte of " + std::to_string(v));
  return v != 0;
}

void BlobReader::finish() const {
  if (pos != b.size()) fail(std::to_string(b.size() - pos) + " unread bytes at the end of the payload");
}

}  // namespace dembeam::blob
