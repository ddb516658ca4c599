// A run killed with SIGKILL part-way and continued with --resume ends with output identical to
// an uninterrupted run (same thread count): every number of the p–y curves and of the summary
// table, timing columns (wall_s) excepted.
#include <catch2/catch.hpp>

#include "tests/support/cli_process.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>
#include "tests/support/scratch.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kCase = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "py_cell_small" / "case.toml";

/// Start dembeam with `args` (stdout/stderr to `log`).
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  return dembeam::test::spawn_program(DEMBEAM_EXE, args, log, true);
}
using dembeam::test::wait_exit;

/// CSV text without its wall_s column(s).
std::string without_timing(const fs::path& csv) { return dembeam::test::csv_without(csv, {"wall_s"}); }

}  // namespace

TEST_CASE("a py-cell run killed with SIGKILL resumes to the uninterrupted result", "[cli][resume]") {
  fs::path root = dembeam::test::scratch_path("kill_resume");
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path full = root / "full", killed = root / "killed";

  // 1. Uninterrupted reference.
  pid_t ref = spawn({"py-cell", kCase.string(), "-o", full.string(), "-q", "--no-plots"},
                    root / "full.log");
  REQUIRE(wait_exit(ref) == 0);

  // 2. The same run, killed as soon as its first mid-push checkpoint exists.
  pid_t pid = spawn({"py-cell", kCase.string(), "-o", killed.string(), "-q", "--no-plots"},
                    root / "killed.log");
  const fs::path ckpt = killed / "depth_1m" / "checkpoint.bin";
  CHECK(dembeam::test::sigkill_when_exists(pid, ckpt, 100) == 128 + SIGKILL);
  {
    std::ifstream s(killed / "summary.json");
    std::stringstream ss;
    ss << s.rdbuf();
    CHECK(ss.str().find("\"complete\"") == std::string::npos);  // never presented as complete
  }

  // 3. Resume and compare.
  pid_t res = spawn({"py-cell", kCase.string(), "--resume", killed.string(), "-q", "--no-plots"},
                    root / "resume.log");
  REQUIRE(wait_exit(res) == 0);
  for (const char* f : {"depth_1m/curve.csv", "depth_3m/curve.csv", "summary.csv"}) {
    INFO(f);
    CHECK(without_timing(killed / f) == without_timing(full / f));
  }
  fs::remove_all(root);
}
