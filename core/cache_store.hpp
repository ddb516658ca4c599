// A content-addressed store of saved objects (the DEM cell cache: packings, consolidated cell
// states, pushed curves). An entry is found by its key text, the canonical description of
// everything its content depends on; the file name is the FNV-1a-64 hash of that text
// (DIR/<16 hex digits>.entry). Every entry is one core/blob frame (kind kCacheEntry, case hash =
// the key hash) whose payload holds the stage, the engine version, the whole key text, a short
// summary (key = value lines, for `dembeam cache list`), the creation time and the data.
//
// Integrity: an entry that is truncated, damaged (checksum), of another format version, framed
// for another key, or whose stored key text differs from the one asked (a hash collision, a
// file copied under another name) is never used: get() logs a warning naming the file and
// returns nothing, so the caller rebuilds the object and put() replaces the entry.
// Concurrency: put() writes a temporary file of a name unique to the process and thread in the
// cache folder, flushes it and renames it over the entry (atomic on POSIX), so a reader sees the
// old entry, the new one or none, never a half-written one; two runs filling the same entry both
// succeed, the last rename wins. A successful get() sets the file's modification time (the
// "used" time that `clear --older-than` reads).
// A cache is an optimisation: put() failing (read-only folder, disk full) is a warning, never
// an error of the run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace dembeam::cache {

/// Format version of an entry (the payload layout); entries of another version are ignored.
inline constexpr std::uint32_t kEntryVersion = 1;

/// Where the cache lives unless a command says otherwise: $DEMBEAM_CACHE when set (the value
/// "off" disables the cache), else $XDG_CACHE_HOME/dembeam, else $HOME/.cache/dembeam. Empty
/// when the cache is off or no location can be found.
std::filesystem::path default_dir();

/// The folder a run uses: `--cache DIR` when given, none with `--no-cache`, else default_dir().
/// Empty = no cache.
std::filesystem::path resolve_dir(const std::string& cache_flag, bool no_cache);

/// FNV-1a-64 of a key text, as 16 lowercase hex digits (the entry's file name).
std::string key_id(const std::string& key_text);

/// What list() and read() tell of an entry.
struct EntryInfo {
  std::string id;              ///< 16 hex digits
  std::filesystem::path file;  ///< the entry file
  std::uint64_t bytes = 0;     ///< file size
  std::int64_t used = 0;       ///< file modification time (last written or used) [unix s]
  std::string problem;         ///< empty when the entry is sound, else why it is not used
  std::string stage;           ///< "packing", "consolidated", "curve", ...
  std::string engine;          ///< engine version the entry was made with
  std::string summary;         ///< "key = value" lines
  std::int64_t created = 0;    ///< when it was written [unix s]
  /// The value of `key` in summary ("" when absent).
  std::string summary_value(const std::string& key) const;
};

/// A sound entry.
struct Entry {
  EntryInfo info;
  std::string key_text;
  std::string data;
};

/// Unseal and parse the bytes of the entry file `file` whose name gives `id` (16 hex digits):
/// the frame (kind, version, case hash = id, checksum), the fields and the key text's hash.
/// Throws UserError (kIo) naming the file on any problem. (What get() and read() use.)
Entry parse_entry(const std::filesystem::path& file, const std::string& id, const std::string& bytes);

/// What put() stores besides the data.
struct EntryMeta {
  std::string stage;
  std::string engine;
  std::string summary;
};

class Store {
 public:
  /// A store in folder `dir` (created by the first put()).
  explicit Store(std::filesystem::path dir);
  const std::filesystem::path& dir() const { return dir_; }

  /// The entry of `key_text`, when present and sound. A damaged or foreign entry is reported
  /// (warning naming the file and the reason) and ignored.
  std::optional<Entry> get(const std::string& key_text) const;
  /// Store `data` under `key_text` (atomic replace). False, with a warning, when it cannot be
  /// written.
  bool put(const std::string& key_text, const EntryMeta& meta, const std::string& data) const;

  /// Every entry file of the folder (sound or not), sorted by id; the data is not kept.
  std::vector<EntryInfo> list() const;
  /// The entry whose id starts with `id_prefix` (at least 4 hex digits). Throws UserError
  /// (kBadInput) when none or several match; a damaged entry comes back with `problem` set.
  std::pair<EntryInfo, std::string> read(const std::string& id_prefix) const;
  /// Remove an entry file by id (exact). True when it was there.
  bool remove(const std::string& id) const;
  /// Temporary files of writers that died (older than `age_s` seconds); removed by clear.
  std::vector<std::filesystem::path> stale_temporaries(std::int64_t age_s) const;

 private:
  std::filesystem::path dir_;
};

/// "30d", "12h", "45m", "90s", "2w" (a number and a unit) in seconds; -1 when malformed.
std::int64_t parse_age(const std::string& text);

}  // namespace dembeam::cache
