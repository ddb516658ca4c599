#include "core/cache_store.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/log.hpp"

namespace dembeam::cache {
namespace fs = std::filesystem;

namespace {

constexpr const char* kSuffix = ".entry";

std::string hex16(std::uint64_t h) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

bool parse_hex16(const std::string& s, std::uint64_t* out) {
  if (s.size() != 16) return false;
  std::uint64_t v = 0;
  for (char c : s) {
    int d;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else return false;
    v = (v << 4) | static_cast<std::uint64_t>(d);
  }
  *out = v;
  return true;
}

bool read_bytes(const fs::path& f, std::string* out) {
  std::ifstream in(f, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return static_cast<bool>(in) || in.eof();
}

}  // namespace

Entry parse_entry(const fs::path& file, const std::string& id, const std::string& bytes) {
  std::uint64_t h = 0;
  if (!parse_hex16(id, &h))
    throw UserError(file.string() + ": not a cache entry name (16 hex digits expected)", exit_code::kIo);
  const std::string payload =
      blob::unseal(bytes, {blob::Kind::kCacheEntry, kEntryVersion, h}, file.string());
  blob::BlobReader r{payload, file.string()};
  Entry e;
  e.info.id = id;
  e.info.file = file;
  e.info.stage = r.str();
  e.info.engine = r.str();
  e.key_text = r.str();
  e.info.summary = r.str();
  e.info.created = r.get<std::int64_t>();
  e.data = r.str();
  r.finish();
  if (key_id(e.key_text) != id)
    throw UserError(file.string() + ": holds the entry of another key (its key text hashes to " +
                        key_id(e.key_text) + ")", exit_code::kIo);
  return e;
}

namespace {

void fill_stat(EntryInfo& info) {
  struct stat st {};
  if (::stat(info.file.c_str(), &st) == 0) {
    info.bytes = static_cast<std::uint64_t>(st.st_size);
    info.used = static_cast<std::int64_t>(st.st_mtime);
  }
}

/// A temporary name unique to this process, thread and call, in the entry's folder.
fs::path temporary_for(const fs::path& file) {
  static std::atomic<unsigned long> counter{0};
  const std::size_t tid = std::hash<std::thread::id>{}(std::this_thread::get_id());
  char b[96];
  std::snprintf(b, sizeof b, ".%ld.%zx.%lu.tmp", static_cast<long>(::getpid()), tid, counter++);
  fs::path t = file.parent_path() / ("." + file.filename().string());
  t += b;
  return t;
}

/// Write `bytes` to `file` through a unique temporary name (flush, fsync, rename). Returns the
/// error text, empty on success.
std::string write_unique(const fs::path& file, const std::string& bytes) {
  const fs::path tmp = temporary_for(file);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return "cannot create " + tmp.string() + ": " + std::strerror(errno);
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  std::string err;
  while (left > 0 && err.empty()) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = std::string("cannot write: ") + std::strerror(errno);
      break;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (err.empty() && ::fsync(fd) != 0 && errno != EINVAL) err = std::string("cannot flush: ") + std::strerror(errno);
  if (::close(fd) != 0 && err.empty()) err = std::string("cannot close: ") + std::strerror(errno);
  if (err.empty() && ::rename(tmp.c_str(), file.c_str()) != 0)
    err = std::string("cannot rename into place: ") + std::strerror(errno);
  if (!err.empty()) ::unlink(tmp.c_str());
  return err;
}

}  // namespace

std::string EntryInfo::summary_value(const std::string& key) const {
  std::istringstream in(summary);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos && line.compare(0, eq, key) == 0) return line.substr(eq + 3);
  }
  return "";
}

fs::path default_dir() {
  if (const char* d = std::getenv("DEMBEAM_CACHE"); d && *d) {
    if (std::string(d) == "off") return {};
    return fs::path(d);
  }
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x && fs::path(x).is_absolute())
    return fs::path(x) / "dembeam";
  if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".cache" / "dembeam";
  return {};
}

fs::path resolve_dir(const std::string& cache_flag, bool no_cache) {
  if (no_cache) return {};
  if (!cache_flag.empty()) return fs::path(cache_flag);
  return default_dir();
}

std::string key_id(const std::string& key_text) { return hex16(blob::fnv1a64(key_text)); }

Store::Store(fs::path dir) : dir_(std::move(dir)) {}

std::optional<Entry> Store::get(const std::string& key_text) const {
  const std::string id = key_id(key_text);
  const fs::path file = dir_ / (id + kSuffix);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  std::string bytes;
  if (!read_bytes(file, &bytes)) {
    DB_WARN("cache: cannot read " << file.string() << "; the entry is not used and is rebuilt");
    return std::nullopt;
  }
  try {
    Entry e = parse_entry(file, id, bytes);
    if (e.key_text != key_text)
      throw UserError(file.string() + ": holds the entry of another key (a hash collision)", exit_code::kIo);
    ::utimensat(AT_FDCWD, file.c_str(), nullptr, 0);  // "used" now
    fill_stat(e.info);
    return e;
  } catch (const UserError& err) {
    DB_WARN("cache: ignoring entry " << err.what() << "; it is rebuilt");
    return std::nullopt;
  }
}

bool Store::put(const std::string& key_text, const EntryMeta& meta, const std::string& data) const {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) {
    DB_WARN("cache: cannot create the cache folder " << dir_.string() << ": " << ec.message()
                                                    << "; nothing is cached");
    return false;
  }
  const std::string id = key_id(key_text);
  std::uint64_t h = 0;
  parse_hex16(id, &h);
  blob::BlobWriter w;
  w.str(meta.stage);
  w.str(meta.engine);
  w.str(key_text);
  w.str(meta.summary);
  w.put<std::int64_t>(static_cast<std::int64_t>(std::time(nullptr)));
  w.str(data);
  const fs::path file = dir_ / (id + kSuffix);
  const std::string err = write_unique(file, blob::seal({blob::Kind::kCacheEntry, kEntryVersion, h}, w.b));
  if (!err.empty()) {
    DB_WARN("cache: cannot write " << file.string() << ": " << err << "; the entry is not cached");
    return false;
  }
  return true;
}

std::vector<EntryInfo> Store::list() const {
  std::vector<EntryInfo> out;
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) return out;
  for (const auto& de : fs::directory_iterator(dir_, ec)) {
    const std::string name = de.path().filename().string();
    if (name.size() <= std::strlen(kSuffix) || name.front() == '.' ||
        name.compare(name.size() - std::strlen(kSuffix), std::string::npos, kSuffix) != 0)
      continue;
    EntryInfo info;
    info.id = name.substr(0, name.size() - std::strlen(kSuffix));
    info.file = de.path();
    std::string bytes;
    if (!read_bytes(info.file, &bytes)) {
      info.problem = "cannot be read";
    } else {
      try {
        Entry e = parse_entry(info.file, info.id, bytes);
        info = e.info;
      } catch (const UserError& err) {
        info.problem = err.what();
      }
    }
    fill_stat(info);
    out.push_back(std::move(info));
  }
  std::sort(out.begin(), out.end(), [](const EntryInfo& a, const EntryInfo& b) { return a.id < b.id; });
  return out;
}

std::pair<EntryInfo, std::string> Store::read(const std::string& prefix) const {
  if (prefix.size() < 4)
    throw UserError("cache: an entry id needs at least 4 of its 16 hex digits ('" + prefix + "')",
                    exit_code::kBadInput);
  std::vector<EntryInfo> hits;
  for (EntryInfo& e : list())
    if (e.id.compare(0, prefix.size(), prefix) == 0) hits.push_back(std::move(e));
  if (hits.empty())
    throw UserError("cache: no entry " + prefix + " in " + dir_.string() + " (see `dembeam cache list`)",
                    exit_code::kBadInput);
  if (hits.size() > 1)
    throw UserError("cache: " + std::to_string(hits.size()) + " entries start with " + prefix +
                        " (give more digits)", exit_code::kBadInput);
  EntryInfo info = hits.front();
  std::string key_text;
  if (info.problem.empty()) {
    std::string bytes;
    read_bytes(info.file, &bytes);
    try {
      key_text = parse_entry(info.file, info.id, bytes).key_text;
    } catch (const UserError& err) {
      info.problem = err.what();
    }
  }
  return {info, key_text};
}

bool Store::remove(const std::string& id) const {
  std::error_code ec;
  return fs::remove(dir_ / (id + kSuffix), ec);
}

std::vector<fs::path> Store::stale_temporaries(std::int64_t age_s) const {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) return out;
  const std::int64_t now = std::time(nullptr);
  for (const auto& de : fs::directory_iterator(dir_, ec)) {
    const std::string name = de.path().filename().string();
    if (name.front() != '.' || name.size() < 4 || name.compare(name.size() - 4, 4, ".tmp") != 0) continue;
    struct stat st {};
    if (::stat(de.path().c_str(), &st) == 0 && now - static_cast<std::int64_t>(st.st_mtime) >= age_s)
      out.push_back(de.path());
  }
  return out;
}

std::int64_t parse_age(const std::string& t) {
  if (t.size() < 2) return -1;
  const char unit = t.back();
  const std::string num = t.substr(0, t.size() - 1);
  if (num.empty() || num.find_first_not_of("0123456789") != std::string::npos || num.size() > 9) return -1;
  const std::int64_t n = std::stoll(num);
  switch (unit) {
    case 's': return n;
    case 'm': return n * 60;
    case 'h': return n * 3600;
    case 'd': return n * 86400;
    case 'w': return n * 7 * 86400;
    default: return -1;
  }
}

}  // namespace dembeam::cache
