// core/: number formatting round-trips, JSON/CSV writers, atomic files under a size limit.
#include <string>
#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/interrupt.hpp"
#include "core/output_dir.hpp"
#include "core/table_writer.hpp"
#include "tests/support/scratch.hpp"

using namespace dembeam;
namespace fs = std::filesystem;

TEST_CASE("format_double round-trips every double exactly", "[core]") {
  std::mt19937_64 rng(12345);
  std::uniform_int_distribution<std::uint64_t> bits;
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    std::uint64_t b = bits(rng);
    double x;
    std::memcpy(&x, &b, sizeof x);
    if (!std::isfinite(x)) continue;
    double y = std::strtod(format_double(x).c_str(), nullptr);
    std::uint64_t c;
    std::memcpy(&c, &y, sizeof c);
    REQUIRE(c == b);
    ++checked;
  }
  CHECK(checked > 19000);
  CHECK(format_double(std::nan("")) == "nan");
  CHECK(format_double(-HUGE_VAL) == "-inf");
}

TEST_CASE("CSV tables keep their shape", "[core]") {
  CsvTable t({"z_m", "M_Nm"});
  t.add_row({0.5, -1e3});
  CHECK(t.str() == "z_m,M_Nm\n0.5,-1000\n");
  CHECK_THROWS_AS(t.add_row({1.0}), InternalError);
}

TEST_CASE("JSON writer escapes strings and writes NaN as null", "[core]") {
  Json j = Json::object();
  j["a"] = 1.5;
  j["s"] = "quote\" backslash\\ newline\n";
  j["nan"] = std::nan("");
  j["list"] = std::vector<double>{1, 2};
  j["nested"]["ok"] = true;
  std::string s = j.dump(0);
  CHECK(s == "{\"a\":1.5,\"s\":\"quote\\\" backslash\\\\ newline\\n\",\"nan\":null,"
             "\"list\":[1, 2],\"nested\":{\"ok\":true}}\n");
}

TEST_CASE("atomic writes leave no partial file, even at a file-size limit", "[core][io]") {
  fs::path d = dembeam::test::scratch_path("core_atomic");
  fs::remove_all(d);
  OutputDir out(d);
  out.write("a.txt", "hello");
  {
    std::ifstream in(d / "a.txt");
    std::string s;
    in >> s;
    CHECK(s == "hello");
  }
  CHECK_FALSE(fs::exists(d / "a.txt.tmp"));

  // In a child process with RLIMIT_FSIZE = 4 KiB, writing 64 KiB must fail with UserError
  // (kIo) and leave neither the file nor its temporary behind.
  pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    install_interrupt_handlers();  // ignores SIGXFSZ, as the CLI does
    struct rlimit rl{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &rl);
    int code = 10;
    try {
      out.write("big.txt", std::string(1 << 16, 'x'));
    } catch (const UserError& e) {
      code = e.exit_code() == exit_code::kIo &&
                     std::string(e.what()).find("big.txt") != std::string::npos
                 ? 0
                 : 11;
    }
    ::_exit(code);
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  REQUIRE(WIFEXITED(st));
  CHECK(WEXITSTATUS(st) == 0);
  CHECK_FALSE(fs::exists(d / "big.txt"));
  CHECK_FALSE(fs::exists(d / "big.txt.tmp"));

  // A folder that cannot be created (a file is in the way) is a clear kIo error.
  CHECK_THROWS_AS(OutputDir(d / "a.txt" / "sub"), UserError);
  fs::remove_all(d);
}
