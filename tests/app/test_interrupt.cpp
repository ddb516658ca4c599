// `dembeam run` stops cleanly on SIGINT / SIGTERM: the signal handler only sets a
// flag; the pile loop and the hybrid loops (Scheme A between load steps and cell extensions,
// Scheme B between load steps, after the step's checkpoint) poll it, write what they have and
// return exit code 6 (README "Exit codes") with summary.json "incomplete" and the reason
// "interrupted by SIGINT" (SIGTERM). A hybrid run interrupted so continues with --resume to the
// result of an uninterrupted run, number for number, its work counters included (timing columns
// excepted, as in tests/hybrid/test_hybrid_cli.cpp).
#include <catch2/catch.hpp>

#include "tests/support/cli_process.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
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

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

using dembeam::test::json_value;

/// Data rows of a CSV file (header excluded).
std::size_t csv_rows(const fs::path& p) {
  std::istringstream in(slurp(p));
  std::string line;
  std::size_t n = 0;
  std::getline(in, line);
  while (std::getline(in, line)) ++n;
  return n;
}

/// CSV text without the timing columns.
std::string without_timings(const fs::path& csv) {
  return dembeam::test::csv_without(csv, {"wall_s", "work_s", "wall_cells_s", "wall_beam_s"});
}

fs::path scratch(const std::string& name) {
  fs::path d = dembeam::test::scratch_path("interrupt_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Waits (up to 10 min on a loaded machine) until `ready()` holds while `pid` runs; fails if it
/// ends first.
void wait_until(pid_t pid, const std::function<bool()>& ready) {
  for (int i = 0; i < 30000; ++i) {
    if (ready()) return;
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) FAIL("the run ended before it could be interrupted");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  FAIL("the run never reached the point to interrupt it");
}

/// The seed pile with 4000 force steps of 2.5 N (measured: 2 837 steps converged 1 s after the
/// start; 8.4 s for the whole run with its outputs).
std::string long_pile_case() {
  std::string t = slurp(fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "seed_pile_126" / "case.toml");
  const std::size_t at = t.find("steps = 20");
  REQUIRE(at != std::string::npos);
  t.replace(at, 10, "steps = 4000");
  return t + "\n[output]\nplots = false\ncritical_length = true\n";
}

void pile_interrupted_by(int sig, const std::string& name) {
  const fs::path d = scratch("pile_" + name);
  {
    std::ofstream f(d / "case.toml");
    f << long_pile_case();
  }
  const fs::path out = d / "out";
  pid_t pid = spawn({"run", (d / "case.toml").string(), "-o", out.string(), "-q"}, d / "run.out");
  // a few load steps converged (run.log logs every step)
  wait_until(pid, [&] { return contains(slurp(out / "run.log"), "load step 20/4000"); });
  ::kill(pid, sig);
  const int code = wait_exit(pid);
  const std::string log = slurp(d / "run.out");
  INFO(log);
  CHECK(code == 6);
  CHECK(contains(log, "interrupted by " + name));
  const std::string s = slurp(out / "summary.json");
  INFO(s);
  CHECK(json_value(s, "status") == "incomplete");
  CHECK(json_value(s, "exit_code") == "6");
  const std::string reason = json_value(s, "status_reason");
  CHECK(contains(reason, "interrupted by " + name));
  CHECK(contains(reason, "stopped before load step"));
  // what it has: every converged step in head.csv (step 0 + steps_converged), fewer than asked
  const int converged = std::atoi(json_value(s, "steps_converged").c_str());
  CHECK(converged >= 20);
  CHECK(converged < 4000);
  CHECK(contains(reason, "stopped before load step " + std::to_string(converged + 1) + " of 4000"));
  CHECK(csv_rows(out / "head.csv") == static_cast<std::size_t>(converged + 1));
  CHECK(csv_rows(out / "critical_length.csv") == 0);  // the study is skipped on an interrupt
  fs::remove_all(d);
}

void hybrid_interrupt_and_resume(const std::string& case_name) {
  const fs::path kase = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_small" / (case_name + ".toml");
  const fs::path root = scratch("hybrid_" + case_name);
  const fs::path full = root / "full", cut = root / "interrupted";
  REQUIRE(wait_exit(spawn({"run", kase.string(), "-o", full.string(), "-q", "--no-plots"}, root / "full.log")) == 0);

  pid_t pid = spawn({"run", kase.string(), "-o", cut.string(), "-q", "--no-plots"}, root / "interrupted.log");
  wait_until(pid, [&] { return fs::exists(cut / "hybrid_checkpoint.bin"); });
  ::kill(pid, SIGINT);
  const int code = wait_exit(pid);
  {
    const std::string log = slurp(root / "interrupted.log");
    INFO(log);
    CHECK(code == 6);
    CHECK(contains(log, "interrupted by SIGINT"));
    CHECK(contains(log, "--resume " + cut.string()));
  }
  for (const char* f : {"summary.json", "hybrid_summary.json"}) {
    const std::string s = slurp(cut / f);
    INFO(f << ": " << s);
    CHECK(json_value(s, "status") == "incomplete");
    CHECK(contains(json_value(s, "status_reason"), "interrupted by SIGINT"));
  }
  CHECK(json_value(slurp(cut / "summary.json"), "exit_code") == "6");
  REQUIRE(fs::exists(cut / "hybrid_checkpoint.bin"));
  // what it has: the converged steps, fewer than the uninterrupted run's
  REQUIRE(fs::exists(cut / "head.csv"));
  CHECK(csv_rows(cut / "head.csv") < csv_rows(full / "head.csv"));

  REQUIRE(wait_exit(spawn({"run", kase.string(), "--resume", cut.string(), "-q", "--no-plots"},
                          root / "resume.log")) == 0);
  for (const char* f : {"head.csv", "profiles.csv", "py_visited.csv", "py_curves.csv", "cell_curves.csv",
                        "cell_monitors.csv", "coupling_steps.csv", "comparison.csv", "fitted/head.csv"}) {
    INFO(case_name << ": " << f);
    CHECK(without_timings(cut / f) == without_timings(full / f));
  }
  const std::string s = slurp(cut / "summary.json");
  CHECK(json_value(s, "status") == "complete");
  CHECK(json_value(s, "exit_code") == "0");
  for (const char* k : {"head_deflection_hybrid_m", "cell_moves", "prefetches", "lazy_cell_moves", "dry_solves",
                        "coupling_iterations"}) {
    INFO(case_name << ": summary.json " << k);
    CHECK(json_value(s, k) == json_value(slurp(full / "summary.json"), k));
  }
  CHECK(contains(slurp(cut / "hybrid_summary.json"), "resumed_from"));
  fs::remove_all(root);
}

}  // namespace

TEST_CASE("SIGINT stops a pile run at the next load step: converged steps written, exit 6", "[cli][interrupt]") {
  pile_interrupted_by(SIGINT, "SIGINT");
}

TEST_CASE("SIGTERM stops a pile run at the next load step: converged steps written, exit 6", "[cli][interrupt]") {
  pile_interrupted_by(SIGTERM, "SIGTERM");
}

TEST_CASE("SIGINT stops a Scheme A hybrid run (exit 6, checkpoint) - --resume ends as the uninterrupted run",
          "[cli][interrupt][resume][hybrid]") {
  hybrid_interrupt_and_resume("monotonic");
}

TEST_CASE("SIGINT stops a Scheme B hybrid run (exit 6, checkpoint) - --resume ends as the uninterrupted run",
          "[cli][interrupt][resume][hybrid]") {
  hybrid_interrupt_and_resume("partitioned");
}

TEST_CASE("SIGINT stops a py-cell inside its packing (polled every few hundred steps), exit 6",
          "[cli][interrupt][cells]") {
  // soil 126 at grains x2 in the seed's full cell: ~23 000 grains, several minutes of packing;
  // the signal is sent as soon as the packing has started, so a run that could only stop after
  // its packing (as before) would leave packing.bin behind
  const fs::path d = scratch("py_cell_packing");
  {
    std::ofstream f(d / "case.toml");
    f << "[case]\nname = \"interrupt_packing\"\nkind = \"py_cell\"\nseed = 1\n"
         "[gravel]\nname = \"126\"\ngrain_multiplier = 2.0\n"
         "[cell]\nporosity = 0.41\ndepths_m = [1.0]\n"
         "[push]\ny_max_m = 0.1\nsample_every_m = 0.002\n"
         "[output]\nvtk = false\nplots = false\n";
  }
  const fs::path out = d / "out";
  pid_t pid = spawn({"py-cell", (d / "case.toml").string(), "-o", out.string(), "-q"}, d / "run.out");
  wait_until(pid, [&] { return contains(slurp(out / "run.log"), "packing: radius expansion"); });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(pid, SIGINT);
  const int code = wait_exit(pid);
  const std::string log = slurp(d / "run.out");
  INFO(log);
  CHECK(code == 6);
  CHECK(contains(log, "interrupted by SIGINT: stopped during the packing"));
  CHECK_FALSE(fs::exists(out / "packing.bin"));  // nothing half-written, no packing finished
  const std::string s = slurp(out / "summary.json");
  INFO(s);
  CHECK(json_value(s, "status") == "incomplete");
  CHECK(json_value(s, "exit_code") == "6");
  CHECK(contains(json_value(s, "status_reason"), "stopped during the packing"));
  CHECK(contains(json_value(s, "status_reason"), "run the case again"));
  fs::remove_all(d);
}

TEST_CASE("a py-cell at 1e6 m depth warns in run.log and summary.json (stress beyond the gravel's range)",
          "[cli][interrupt][cells]") {
  // sigma_v ~ 1.45e10 Pa: the warning is written before the packing starts; the run is then
  // stopped (the physics of such a cell is not the point)
  const fs::path d = scratch("py_cell_deep");
  {
    std::ofstream f(d / "case.toml");
    f << "[case]\nname = \"deep\"\nkind = \"py_cell\"\nseed = 1\n"
         "[gravel]\nname = \"126\"\ngrain_multiplier = 2.0\n"
         "[cell]\npile_diameter_m = 0.1\nfront_m = 0.3\nside_m = 0.2\nbehind_m = 0.15\nheight_m = 0.08\n"
         "depths_m = [1.0e6]\n"
         "[push]\ny_max_m = 0.04\nsample_every_m = 0.002\nk_window_m = 0.004\npu_band_m = 0.004\n"
         "[output]\nvtk = false\nplots = false\n";
  }
  const fs::path out = d / "out";
  pid_t pid = spawn({"py-cell", (d / "case.toml").string(), "-o", out.string(), "-q"}, d / "run.out");
  wait_until(pid, [&] { return contains(slurp(out / "run.log"), "packing: radius expansion"); });
  ::kill(pid, SIGINT);
  const int code = wait_exit(pid);
  CHECK(code == 6);
  const std::string log = slurp(out / "run.log");
  INFO(log);
  CHECK(contains(log, "warning: cell at 1e+06 m: the vertical stress 1.45e+10 Pa"));
  const std::string s = slurp(out / "summary.json");
  INFO(s);
  CHECK(contains(s, "\"warnings\""));
  CHECK(contains(s, "where gravel grains crush"));
  CHECK(json_value(s, "status") == "incomplete");
  fs::remove_all(d);
}

TEST_CASE("SIGINT after the last load step: the run says so (exit 6, incomplete), never a silent complete",
          "[cli][interrupt]") {
  // the long pile's 4000 steps converge in ~2 s, its critical-length study and outputs (profiles.csv
  // of 4000 steps) take several more: the signal lands there
  const fs::path d = scratch("pile_after_last");
  {
    std::ofstream f(d / "case.toml");
    f << long_pile_case();
  }
  const fs::path out = d / "out";
  pid_t pid = spawn({"run", (d / "case.toml").string(), "-o", out.string(), "-q"}, d / "run.out");
  wait_until(pid, [&] { return contains(slurp(out / "run.log"), "load step 4000/4000"); });
  ::kill(pid, SIGINT);
  const int code = wait_exit(pid);
  const std::string log = slurp(d / "run.out");
  INFO(log);
  CHECK(code == 6);
  const std::string s = slurp(out / "summary.json");
  INFO(s);
  CHECK(json_value(s, "status") == "incomplete");
  CHECK(json_value(s, "exit_code") == "6");
  const std::string reason = json_value(s, "status_reason");
  CHECK(contains(reason, "interrupted by SIGINT"));
  // stopped in the study (the steps' outputs written) or while writing a long table (none
  // half-written: the files are written whole)
  CHECK((contains(reason, "after the last load step: every load step converged") || contains(reason, "while writing")));
  if (contains(reason, "after the last load step")) CHECK(csv_rows(out / "head.csv") == 4001);
  fs::remove_all(d);
}

TEST_CASE("SIGINT inside a py-cell push: the truncated curve is marked incomplete, no K or p_u, exit 6",
          "[cli][interrupt][cells]") {
  // cases/py_cell_small at one depth in two samples of 2 cm (5.4 s of pushing); the signal
  // comes once the depth is consolidated, i.e. inside the first push (or, at the latest, the second)
  std::string t = slurp(fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "py_cell_small" / "case.toml");
  for (auto [from, to] : {std::pair<std::string, std::string>{"depths_m = [1.0, 3.0]", "depths_m = [1.0]"},
                          {"sample_every_m = 0.001", "sample_every_m = 0.02"},
                          {"checkpoint_every = 10", "checkpoint_every = 1"},
                          {"k_window_m = 0.004", "k_window_m = 0.02"},
                          {"pu_band_m = 0.004", "pu_band_m = 0.02"}}) {
    const std::size_t at = t.find(from);
    REQUIRE(at != std::string::npos);
    t.replace(at, from.size(), to);
  }
  const fs::path d = scratch("py_cell_push");
  {
    std::ofstream f(d / "case.toml");
    f << t << "\n[output]\nvtk = false\nplots = false\n";
  }
  const fs::path out = d / "out";
  pid_t pid = spawn({"py-cell", (d / "case.toml").string(), "-o", out.string(), "-q"}, d / "run.out");
  wait_until(pid, [&] { return contains(slurp(out / "run.log"), "depth_1m: consolidated"); });
  ::kill(pid, SIGINT);
  const int code = wait_exit(pid);
  const std::string log = slurp(d / "run.out");
  INFO(log);
  CHECK(code == 6);
  const std::string s = slurp(out / "summary.json");
  INFO(s);
  CHECK(json_value(s, "status") == "incomplete");
  CHECK(json_value(s, "exit_code") == "6");
  CHECK(contains(json_value(s, "status_reason"), "interrupted by SIGINT"));
  CHECK(contains(json_value(s, "status_reason"), "--resume"));
  CHECK(json_value(s, "curve_complete") == "false");
  CHECK(json_value(s, "K_slope_N_m2") == "null");
  CHECK(json_value(s, "p_u_N_m") == "null");
  // summary.csv: the depth's row says 0 or 1 of 2 samples, curve_complete 0, K and p_u empty
  const std::string csv = dembeam::test::csv_without(out / "summary.csv", {});
  CHECK(csv_rows(out / "summary.csv") == 1);
  CHECK(contains(csv, ",2,0,"));  // samples_requested, curve_complete
  fs::remove_all(d);
}
