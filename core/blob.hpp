// The one framed, versioned, checksummed format of every object dembeam saves (curve sets,
// sub-step records, curve rows, packings, cell states, DEM engine states on disk).
//
// Layout (little-endian, as written by this machine):
//   magic "DEMBEAM\x1a" (8 bytes) | u32 kind | u32 format version of the kind | u64 case hash |
//   u64 payload bytes | payload | u64 FNV-1a-64 of everything before it (header and payload).
//
// The case hash ties a saved object to the case that produced it (case_hash() of the resolved
// case text and of every case file it depends on): a file of another case is refused even when
// it is intact. Reading refuses, with a message naming the file, a 0-byte file, bad magic, another
// kind, another (newer or older) version, another case, a truncated file, trailing bytes and a
// checksum mismatch; the file is left as it is. Payload fields are written and read with
// BlobWriter / BlobReader, whose reads never run past the payload (a damaged length inside a
// re-sealed payload gives a UserError, never a huge allocation).
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace dembeam::blob {

/// What a saved object is. The number is stored; never renumber, only append.
enum class Kind : std::uint32_t {
  kTest = 1,            ///< tests only
  kCurveSet = 2,        ///< Scheme A curve set (coupling/schemes/scheme_a)
  kSchemeBState = 3,    ///< Scheme B sub-step records (coupling/schemes/scheme_b)
  kPyCellCurve = 4,     ///< py-cell curve rows and cell state of one depth
  kPacking = 5,         ///< a packed cell (dem/cells CellPacking)
  kCellState = 6,       ///< a DEM cell state (engine + cell)
  kTriaxialResult = 7,  ///< one triaxial test result
  kHybridCheckpoint = 8, ///< a hybrid run checkpoint (curve set or Scheme B state)
  kCacheEntry = 9,      ///< an entry of the cell cache (core/cache_store)
  kFullDemCheckpoint = 10, ///< a full 3-D DEM pile run checkpoint (Scheme B state, heave rows)
  kDemEngineState = 11  ///< a DEM engine state on its own (dem::Engine::save_checkpoint)
};
/// "Scheme A curve set", ... (messages).
std::string kind_name(Kind k);

inline constexpr char kMagic[8] = {'D', 'E', 'M', 'B', 'E', 'A', 'M', '\x1a'};
inline constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8 + 8;
inline constexpr std::size_t kTrailerBytes = 8;

/// FNV-1a, 64 bit (the checksum of the frame).
std::uint64_t fnv1a64(const char* data, std::size_t n, std::uint64_t h = 14695981039346656037ull);
inline std::uint64_t fnv1a64(std::string_view s) { return fnv1a64(s.data(), s.size()); }

/// The hash that binds saved objects to a case: FNV-1a-64 over the texts in order, each
/// preceded by its length (so ("ab","c") and ("a","bc") differ).
std::uint64_t case_hash(const std::vector<std::string_view>& texts);

/// What a reader expects.
struct Expect {
  Kind kind;
  std::uint32_t version;
  std::uint64_t case_hash;
};

/// Frame `payload`.
std::string seal(const Expect& e, std::string_view payload);
/// Check the frame of `bytes` against `e` and return the payload. Throws UserError (exit code
/// kIo) "<source>: <what is wrong>" on any refusal listed at the top.
std::string unseal(std::string_view bytes, const Expect& e, const std::string& source);
/// Recompute the payload length and checksum of a frame from its bytes (fuzzing and tests:
/// damage behind a valid checksum). No-op on fewer than header + trailer bytes.
void reseal(std::string& bytes);

/// seal() and write atomically (core/output_dir write_file_atomic).
void write_file(const std::filesystem::path& file, const Expect& e, std::string_view payload);
/// Read a whole file and unseal() it; the message names the file.
std::string read_file(const std::filesystem::path& file, const Expect& e);

/// Appends fields to a payload (trivially copyable values, vectors, strings).
struct BlobWriter {
  std::string b;
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    b.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T, class A>
  void vec(const std::vector<T, A>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    if (!v.empty()) b.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void str(std::string_view s) {
    put<std::uint64_t>(s.size());
    b.append(s.data(), s.size());
  }
};

/// Reads fields of a payload; any read past the end (or a count that cannot fit) throws
/// UserError (kIo) "<source>: <what> ends early / does not fit (inconsistent content)".
struct BlobReader {
  std::string_view b;
  std::string source;  ///< named in messages (the file)
  std::size_t pos = 0;

  [[noreturn]] void fail(const std::string& what) const;
  void need(std::size_t n) const {
    if (n > b.size() - pos) fail("payload ends early");
  }
  /// `count` items of `size` bytes must fit in what is left (no overflow of count * size).
  void need_items(std::uint64_t count, std::size_t size) const {
    if (size != 0 && count > (b.size() - pos) / size)
      fail("an array length of " + std::to_string(count) + " items does not fit");
  }
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, b.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  template <class T, class A>
  void vec(std::vector<T, A>& v) {
    const auto n = get<std::uint64_t>();
    need_items(n, sizeof(T));
    v.resize(n);
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), b.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
  }
  std::string str() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(b.substr(pos, n));
    pos += n;
    return s;
  }
  /// A bool byte must be 0 or 1.
  bool flag();
  /// Throws unless every byte was read.
  void finish() const;
};

}  // namespace dembeam::blob
