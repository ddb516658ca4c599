// core/cache_store: the content-addressed store of the cell cache. An entry comes back byte for
// byte; a damaged, truncated, foreign (another key's file under this name, a key collision) or
// other-version entry is never returned, the warning names the file, and put() rebuilds it;
// writers racing on one entry (threads here, processes in tests/hybrid/test_cell_cache_cli.cpp)
// never let a reader see a half-written entry. The folder is always a test folder.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/blob.hpp"
#include "core/cache_store.hpp"
#include "core/check.hpp"
#include "core/log.hpp"
#include "tests/support/scratch.hpp"

using namespace dembeam;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& tag) {
  const fs::path d = dembeam::test::scratch_path("cache_" + tag);
  fs::remove_all(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

/// Collects warnings while alive.
struct Warnings {
  std::vector<std::string> lines;
  std::mutex m;
  Warnings() {
    log::set_sink([this](log::Level lv, const std::string& s) {
      std::lock_guard<std::mutex> l(m);
      if (lv == log::Level::kWarn) lines.push_back(s);
    });
  }
  ~Warnings() { log::set_sink(nullptr); }
  bool named(const fs::path& f) {
    for (const auto& s : lines)
      if (s.find(f.string()) != std::string::npos) return true;
    return false;
  }
};

const std::string kKey = "[cache]\nstage = \"test\"\ndepth_m = 1.5\n";
const cache::EntryMeta kMeta{"test", "engine 1", "depth_m = 1.5\ngrains = 12\n"};

std::string data(std::size_t n, char c) { return std::string(n, c) + "end"; }

}  // namespace

TEST_CASE("cache store: an entry comes back byte for byte, under the hash of its key", "[cache]") {
  const fs::path d = fresh_dir("roundtrip");
  const cache::Store s(d);
  CHECK_FALSE(s.get(kKey).has_value());  // a missing folder is an empty cache
  const std::string bytes = data(1000, '\0') + std::string("\x1a\xff", 2);
  REQUIRE(s.put(kKey, kMeta, bytes));
  const auto e = s.get(kKey);
  REQUIRE(e.has_value());
  CHECK(e->data == bytes);
  CHECK(e->key_text == kKey);
  CHECK(e->info.stage == "test");
  CHECK(e->info.engine == "engine 1");
  CHECK(e->info.summary_value("grains") == "12");
  CHECK(e->info.id == cache::key_id(kKey));
  CHECK(e->info.file == d / (cache::key_id(kKey) + ".entry"));
  CHECK_FALSE(s.get(kKey + " ").has_value());  // another key: another entry
  const auto all = s.list();
  REQUIRE(all.size() == 1);
  CHECK(all[0].problem.empty());
  CHECK(all[0].bytes == fs::file_size(e->info.file));
  const auto [info, key] = s.read(e->info.id.substr(0, 6));
  CHECK(key == kKey);
  CHECK_THROWS_AS(s.read("zzzz"), UserError);
  CHECK_THROWS_AS(s.read("ab"), UserError);  // too short to name an entry
  CHECK(s.remove(e->info.id));
  CHECK(s.list().empty());
  fs::remove_all(d);
}

TEST_CASE("cache store: damaged, truncated, foreign and other-version entries are reported, never used, rebuilt",
          "[cache]") {
  const fs::path d = fresh_dir("damage");
  const cache::Store s(d);
  const std::string good = data(300, 'x');
  REQUIRE(s.put(kKey, kMeta, good));
  const fs::path f = d / (cache::key_id(kKey) + ".entry");
  const std::string sound = slurp(f);
  const std::string other_key = "[cache]\nstage = \"test\"\ndepth_m = 2.5\n";
  REQUIRE(s.put(other_key, kMeta, data(300, 'y')));
  const std::string foreign = slurp(d / (cache::key_id(other_key) + ".entry"));

  std::vector<std::pair<std::string, std::string>> damage;
  damage.push_back({"0 bytes", ""});
  damage.push_back({"truncated", sound.substr(0, sound.size() / 2)});
  std::string flipped = sound;
  flipped[flipped.size() / 2] ^= 0x20;
  damage.push_back({"a flipped byte (checksum)", flipped});
  damage.push_back({"trailing bytes", sound + "zz"});
  damage.push_back({"another key's entry under this name", foreign});
  {
    // the same key text framed by a newer format version
    std::string newer = sound;
    const std::uint32_t v = cache::kEntryVersion + 1;
    std::memcpy(newer.data() + 12, &v, 4);
    blob::reseal(newer);
    damage.push_back({"a newer format version", newer});
  }
  {
    // a key collision: a sound frame under this id whose stored key text is another one
    const std::string pl = sound.substr(blob::kHeaderBytes, sound.size() - blob::kHeaderBytes - blob::kTrailerBytes);
    blob::BlobReader r{pl, "x"};
    blob::BlobWriter w;
    w.str(r.str()), w.str(r.str());
    r.str();
    w.str(other_key);
    std::string rest(r.b.substr(r.pos));
    w.b += rest;
    std::uint64_t h = 0;
    std::memcpy(&h, sound.data() + 16, 8);
    damage.push_back({"a key collision", blob::seal({blob::Kind::kCacheEntry, cache::kEntryVersion, h}, w.b)});
  }
  for (const auto& [what, bytes] : damage) {
    INFO(what);
    spit(f, bytes);
    Warnings w;
    CHECK_FALSE(s.get(kKey).has_value());
    CHECK(w.named(f));
    const auto listed = s.list();
    bool flagged = false;
    for (const auto& e : listed)
      if (e.file == f) flagged = !e.problem.empty();
    CHECK(flagged);
    REQUIRE(s.put(kKey, kMeta, good));  // the rebuild replaces it
    const auto e = s.get(kKey);
    REQUIRE(e.has_value());
    CHECK(e->data == good);
  }
  fs::remove_all(d);
}

TEST_CASE("cache store: writers racing on one entry never show a reader a half-written entry", "[cache]") {
  const fs::path d = fresh_dir("race");
  const cache::Store s(d);
  // two versions of the entry, both large enough that a write takes many system calls' time
  const std::string a = data(1 << 20, 'a'), b = data(1 << 20, 'b');
  std::atomic<bool> stop{false};
  std::atomic<int> bad{0}, seen{0};
  std::thread reader([&] {
    while (!stop) {
      if (auto e = s.get(kKey)) {
        ++seen;
        if (e->data != a && e->data != b) ++bad;
      }
    }
  });
  std::vector<std::thread> writers;
  std::atomic<int> failed{0};
  for (int t = 0; t < 2; ++t)
    writers.emplace_back([&, t] {
      for (int k = 0; k < 20; ++k)
        if (!s.put(kKey, kMeta, t == 0 ? a : b)) ++failed;
    });
  for (auto& w : writers) w.join();
  stop = true;
  reader.join();
  CHECK(failed == 0);
  CHECK(bad == 0);
  const auto e = s.get(kKey);
  REQUIRE(e.has_value());
  CHECK((e->data == a || e->data == b));
  CHECK(s.stale_temporaries(0).empty());  // every temporary was renamed into place
  fs::remove_all(d);
}

TEST_CASE("cache store: the folder by flag, $DEMBEAM_CACHE (off), $XDG_CACHE_HOME, $HOME, and ages", "[cache]") {
  struct Env {
    std::string name;
    std::string old;
    bool had;
    explicit Env(const char* n) : name(n) {
      const char* v = std::getenv(n);
      had = v != nullptr;
      if (v) old = v;
    }
    ~Env() { had ? ::setenv(name.c_str(), old.c_str(), 1) : ::unsetenv(name.c_str()); }
  } e1("DEMBEAM_CACHE"), e2("XDG_CACHE_HOME"), e3("HOME");
  ::setenv("HOME", "/home/u", 1);
  ::unsetenv("XDG_CACHE_HOME");
  ::unsetenv("DEMBEAM_CACHE");
  CHECK(cache::default_dir() == fs::path("/home/u/.cache/dembeam"));
  ::setenv("XDG_CACHE_HOME", "/xdg", 1);
  CHECK(cache::default_dir() == fs::path("/xdg/dembeam"));
  ::setenv("DEMBEAM_CACHE", "/c", 1);
  CHECK(cache::default_dir() == fs::path("/c"));
  CHECK(cache::resolve_dir("/flag", false) == fs::path("/flag"));
  CHECK(cache::resolve_dir("", true).empty());
  ::setenv("DEMBEAM_CACHE", "off", 1);
  CHECK(cache::default_dir().empty());
  CHECK(cache::resolve_dir("", false).empty());
  CHECK(cache::resolve_dir("/flag", false) == fs::path("/flag"));

  CHECK(cache::parse_age("30d") == 30 * 86400);
  CHECK(cache::parse_age("12h") == 12 * 3600);
  CHECK(cache::parse_age("45m") == 45 * 60);
  CHECK(cache::parse_age("2w") == 14 * 86400);
  CHECK(cache::parse_age("90s") == 90);
  for (const char* bad : {"", "d", "3", "3x", "-3d", "1.5d", "d3"}) CHECK(cache::parse_age(bad) == -1);
}
