// core/blob: the framed, versioned, checksummed format of every saved object. Every refusal
// (0 bytes, bad magic, another kind, newer and older version, another case, truncated, trailing
// garbage, checksum mismatch) is a UserError with exit code kIo whose message names the file,
// and the file is left byte for byte as it was.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "tests/support/scratch.hpp"

using namespace dembeam;
namespace fs = std::filesystem;

namespace {

const blob::Expect kE{blob::Kind::kTest, 3, blob::case_hash({"[case]\nname = \"a\"\n"})};

std::string payload() {
  blob::BlobWriter w;
  w.put<double>(6.69e-3);
  w.vec(std::vector<double>{1.0, -2.5, 1e300});
  w.str("curve");
  w.put<std::uint8_t>(1);
  return w.b;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path scratch(const std::string& name) {
  const fs::path d = dembeam::test::scratch_path("blob");
  fs::create_directories(d);
  return d / name;
}

/// Write `bytes` to a file, read it with `e`: must throw UserError kIo naming the file and
/// containing `expect`, and leave the file unchanged.
void refused(const std::string& bytes, const blob::Expect& e, const std::string& expect) {
  const fs::path f = scratch("obj.bin");
  {
    std::ofstream o(f, std::ios::binary | std::ios::trunc);
    o << bytes;
  }
  try {
    (void)blob::read_file(f, e);
    FAIL("accepted: " << expect);
  } catch (const UserError& err) {
    const std::string msg = err.what();
    CHECK(err.exit_code() == exit_code::kIo);
    CHECK(msg.find(f.string()) != std::string::npos);
    CHECK(msg.find(expect) != std::string::npos);
    INFO(msg);
  }
  CHECK(slurp(f) == bytes);
}

}  // namespace

TEST_CASE("blob: a sealed object round-trips through a file and its payload reads back", "[core][blob]") {
  const fs::path f = scratch("ok.bin");
  blob::write_file(f, kE, payload());
  const std::string p = blob::read_file(f, kE);
  REQUIRE(p == payload());
  blob::BlobReader r{p, f.string()};
  CHECK(r.get<double>() == 6.69e-3);
  std::vector<double> v;
  r.vec(v);
  CHECK(v == std::vector<double>{1.0, -2.5, 1e300});
  CHECK(r.str() == "curve");
  CHECK(r.flag());
  r.finish();
  CHECK(fs::file_size(f) == blob::kHeaderBytes + payload().size() + blob::kTrailerBytes);
}

TEST_CASE("blob: every kind of damage is refused with the file named and the file kept", "[core][blob]") {
  const std::string good = blob::seal(kE, payload());
  SECTION("0 bytes") { refused("", kE, "empty file (0 bytes)"); }
  SECTION("bad magic (an old unframed file)") {
    std::string b = good;
    b[0] = 'X';
    refused(b, kE, "bad magic");
    refused("DBDEMCKP\x04\0\0\0", kE, "bad magic");
  }
  SECTION("another kind") {
    refused(blob::seal({blob::Kind::kPacking, kE.version, kE.case_hash}, payload()), kE,
            "holds a cell packing, expected a test object");
  }
  SECTION("newer version") {
    refused(blob::seal({kE.kind, kE.version + 1, kE.case_hash}, payload()), kE, "is newer than this build");
  }
  SECTION("older version") {
    refused(blob::seal({kE.kind, kE.version - 1, kE.case_hash}, payload()), kE, "is older than this build");
  }
  SECTION("another case") {
    const blob::Expect other{kE.kind, kE.version, blob::case_hash({"[case]\nname = \"b\"\n"})};
    refused(blob::seal(other, payload()), kE, "written for another case");
  }
  SECTION("truncated: every strict prefix") {
    for (std::size_t n = 1; n < good.size(); ++n) {
      const fs::path f = scratch("prefix.bin");
      { std::ofstream o(f, std::ios::binary | std::ios::trunc); o << good.substr(0, n); }
      CHECK_THROWS_AS(blob::read_file(f, kE), UserError);
    }
    refused(good.substr(0, good.size() - 1), kE, "truncated");
    refused(good.substr(0, 20), kE, "truncated");
  }
  SECTION("trailing garbage") { refused(good + "x", kE, "trailing garbage: 1 bytes"); }
  SECTION("checksum mismatch: every single-bit flip of the file is refused") {
    int refused_n = 0;
    for (std::size_t i = 0; i < good.size(); ++i)
      for (int bit = 0; bit < 8; ++bit) {
        std::string b = good;
        b[i] = static_cast<char>(b[i] ^ (1 << bit));
        try {
          (void)blob::unseal(b, kE, "mem");
        } catch (const UserError&) {
          ++refused_n;
        }
      }
    CHECK(refused_n == static_cast<int>(8 * good.size()));
    std::string b = good;
    b[blob::kHeaderBytes + 3] = static_cast<char>(b[blob::kHeaderBytes + 3] ^ 0x10);
    refused(b, kE, "checksum mismatch");
  }
}

TEST_CASE("blob: reseal makes damage reach the payload reader, which never reads past the end", "[core][blob]") {
  std::string b = blob::seal(kE, payload());
  // the vector's count (after the first double) set to 2^61: fits no payload
  const std::uint64_t huge = 1ull << 61;
  std::memcpy(b.data() + blob::kHeaderBytes + 8, &huge, 8);
  blob::reseal(b);
  const std::string p = blob::unseal(b, kE, "f.bin");
  blob::BlobReader r{p, "f.bin"};
  (void)r.get<double>();
  std::vector<double> v;
  try {
    r.vec(v);
    FAIL("a count of 2^61 was accepted");
  } catch (const UserError& e) {
    CHECK(std::string(e.what()).find("f.bin") != std::string::npos);
    CHECK(e.exit_code() == exit_code::kIo);
  }
  blob::BlobReader r2{p.substr(0, 4), "g.bin"};
  CHECK_THROWS_AS(r2.get<double>(), UserError);
  blob::BlobReader r3{std::string_view("\x02", 1), "h.bin"};
  CHECK_THROWS_AS(r3.flag(), UserError);
  blob::BlobReader r4{std::string_view("ab", 2), "i.bin"};
  (void)r4.get<char>();
  CHECK_THROWS_AS(r4.finish(), UserError);
}

TEST_CASE("blob: the case hash separates texts and their boundaries", "[core][blob]") {
  CHECK(blob::case_hash({"ab", "c"}) != blob::case_hash({"a", "bc"}));
  CHECK(blob::case_hash({"friction = 0.25"}) != blob::case_hash({"friction = 0.6"}));
  CHECK(blob::case_hash({"x"}) == blob::case_hash({"x"}));
  // FNV-1a-64 reference values (the published test vectors)
  CHECK(blob::fnv1a64("") == 0xcbf29ce484222325ull);
  CHECK(blob::fnv1a64("a") == 0xaf63dc4c8601ec8cull);
  CHECK(blob::fnv1a64("foobar") == 0x85944171f73967e8ull);
}
