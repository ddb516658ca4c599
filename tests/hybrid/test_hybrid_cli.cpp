// `dembeam run --resume`: a hybrid run (small DEM cells, cases/hybrid_small) killed with SIGKILL
// part-way and continued with --resume ends with the outputs of an uninterrupted run, number for
// number — Scheme A (cells' curves and DEM states) and Scheme B (the whole coupling state, the
// beam's path-dependent springs replayed), and with the uninterrupted run's work counters (the
// cells' moves and DEM steps, cell moves per step, prefetches, dry solves, coupling iterations:
// saved in the checkpoint and carried over). Only the timing columns are left out of the
// comparison (wall_s, work_s, wall_*: a resumed run did part of the work before the kill).
#include <catch2/catch.hpp>

#include "tests/support/cli_process.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>
#include "tests/support/scratch.hpp"

namespace fs = std::filesystem;

namespace {

/// Start dembeam with `args` (stdout/stderr to `log`).
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  return dembeam::test::spawn_program(DEMBEAM_EXE, args, log);
}
using dembeam::test::wait_exit;

/// CSV text without the timing columns.
std::string without_timings(const fs::path& csv) {
  return dembeam::test::csv_without(csv, {"wall_s", "work_s", "wall_cells_s", "wall_beam_s"});
}

std::string text_of(const fs::path& p) {
  std::ifstream s(p);
  std::stringstream ss;
  ss << s.rdbuf();
  return ss.str();
}

void kill_and_resume(const std::string& case_name) {
  const fs::path kase = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_small" / (case_name + ".toml");
  const fs::path root = dembeam::test::scratch_path("hybrid_resume_" + case_name);
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path full = root / "full", killed = root / "killed";
  REQUIRE(wait_exit(spawn({"run", kase.string(), "-o", full.string(), "-q", "--no-plots"}, root / "full.log")) == 0);

  pid_t pid = spawn({"run", kase.string(), "-o", killed.string(), "-q", "--no-plots"}, root / "killed.log");
  const fs::path ckpt = killed / "hybrid_checkpoint.bin";
  CHECK(dembeam::test::sigkill_when_exists(pid, ckpt, 20) == 128 + SIGKILL);
  CHECK_FALSE(fs::exists(killed / "head.csv"));  // killed before its outputs: really part-way
  {
    std::ifstream s(killed / "summary.json");
    std::stringstream ss;
    ss << s.rdbuf();
    CHECK(ss.str().find("\"complete\"") == std::string::npos);
  }
  REQUIRE(wait_exit(spawn({"run", kase.string(), "--resume", killed.string(), "-q", "--no-plots"},
                          root / "resume.log")) == 0);
  for (const char* f : {"head.csv", "profiles.csv", "py_visited.csv", "py_curves.csv", "cell_curves.csv",
                        "cell_monitors.csv", "coupling_steps.csv", "comparison.csv", "fitted/head.csv"}) {
    INFO(case_name << ": " << f);
    CHECK(without_timings(killed / f) == without_timings(full / f));
  }
  {
    const std::string a = text_of(full / "summary.json"), b = text_of(killed / "summary.json");
    for (const char* k : {"cell_moves", "prefetches", "lazy_cell_moves", "dry_solves", "coupling_iterations",
                          "steps_converged", "head_deflection_hybrid_m"}) {
      INFO(case_name << ": summary.json " << k);
      CHECK(dembeam::test::json_value(b, k) == dembeam::test::json_value(a, k));
    }
    if (case_name == "monotonic") CHECK(dembeam::test::json_value(a, "cell_moves") != "0");
  }
  // the small cells reach their porosity target (0.43): the run says so (a missed one is warned)
  CHECK(dembeam::test::json_value(text_of(full / "hybrid_summary.json"), "porosity_target_reached") == "true");
  {
    std::ifstream s(killed / "hybrid_summary.json");
    std::stringstream ss;
    ss << s.rdbuf();
    CHECK(ss.str().find("resumed_from") != std::string::npos);
  }
  fs::remove_all(root);
}

}  // namespace

TEST_CASE("a Scheme A hybrid run killed with SIGKILL resumes to the uninterrupted result", "[cli][resume][hybrid]") {
  kill_and_resume("monotonic");
}

TEST_CASE("a Scheme B hybrid run killed with SIGKILL resumes to the uninterrupted result", "[cli][resume][hybrid]") {
  kill_and_resume("partitioned");
}
