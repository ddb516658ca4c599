// `mpiexec -np 2 dembeam run CASE` of a hybrid with DEM cells (cases/hybrid_small: two small
// cells, one per rank) writes the bytes of a one-process `dembeam run CASE`: Scheme A (each rank
// pushes its own cells' curves on demand, coupling/schemes/mpi_curve_host.hpp) and Scheme B
// (coupling/cells/mpi_cell_executor.hpp). And a Scheme A run killed in one process resumes over
// two ranks to the uninterrupted result (the checkpoint's cell states sent to their owners).
// Compared byte for byte: every table of the pile answer and of the cells; the tables with
// wall-time columns without those columns (wall_s, work_s, wall_cells_s, wall_beam_s).
#include <catch2/catch.hpp>

#include "tests/support/cli_process.hpp"

#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>
#include "tests/support/scratch.hpp"

namespace fs = std::filesystem;

namespace {

using dembeam::test::wait_exit;

std::string text(const fs::path& f) {
  std::ifstream s(f, std::ios::binary);
  REQUIRE(s);
  std::stringstream ss;
  ss << s.rdbuf();
  return ss.str();
}

/// `dembeam ARGS` in one process, or `mpiexec -np RANKS dembeam ARGS`; its exit code.
int run_dembeam(int ranks, std::vector<std::string> args, const fs::path& log) {
  if (ranks == 0) return wait_exit(dembeam::test::spawn_program(DEMBEAM_EXE, args, log));
  std::vector<std::string> a = {"--allow-run-as-root", "--oversubscribe", MPIEXEC_NUMPROC_FLAG, std::to_string(ranks),
                                DEMBEAM_EXE};
  a.insert(a.end(), args.begin(), args.end());
  return wait_exit(dembeam::test::spawn_program(MPIEXEC, a, log));
}

/// Every output of `b` equals `a`'s, the timing columns left out (and the work counts when
/// `work_counts` is false).
void same_outputs(const fs::path& a, const fs::path& b, bool work_counts = true) {
  for (const char* f : {"head.csv", "profiles.csv", "py_visited.csv", "py_curves.csv", "cell_curves.csv",
                        "comparison.csv", "fitted/head.csv", "fitted/profiles.csv", "fitted/py_curves.csv"}) {
    INFO(b.filename().string() << ": " << f);
    CHECK(text(b / f) == text(a / f));
  }
  if (fs::exists(a / "head_stiffness.csv")) CHECK(text(b / "head_stiffness.csv") == text(a / "head_stiffness.csv"));
  std::set<std::string> timing = {"wall_s", "work_s", "wall_cells_s", "wall_beam_s"};
  // A resumed run did part of its cells' work before the kill: its counts differ.
  if (!work_counts) timing.insert({"moves", "steps", "cell_moves"});
  for (const char* f : {"cell_monitors.csv", "coupling_steps.csv"}) {
    INFO(b.filename().string() << ": " << f);
    CHECK(dembeam::test::csv_without(b / f, timing) == dembeam::test::csv_without(a / f, timing));
  }
  if (fs::exists(a / "solver_steps.csv"))
    CHECK(dembeam::test::csv_without(b / "solver_steps.csv", timing) ==
          dembeam::test::csv_without(a / "solver_steps.csv", timing));
}

fs::path fresh_root(const std::string& name) {
  const fs::path root = dembeam::test::scratch_path("mpi_cli_" + name);
  fs::remove_all(root);
  fs::create_directories(root);
  return root;
}

fs::path small_case(const std::string& name) {
  return fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_small" / (name + ".toml");
}

}  // namespace

TEST_CASE("over 2 MPI ranks a Scheme A hybrid with DEM cells writes the bytes of one process, and a killed "
          "one-process run resumes over 2 ranks to them",
          "[cli][mpi][hybrid]") {
  const fs::path kase = small_case("monotonic"), root = fresh_root("a");
  const fs::path one = root / "one", two = root / "two", killed = root / "killed";
  REQUIRE(run_dembeam(0, {"run", kase.string(), "-o", one.string(), "-q", "--no-plots", "--no-cache"}, root / "one.log") == 0);
  REQUIRE(run_dembeam(2, {"run", kase.string(), "-o", two.string(), "-q", "--no-plots", "--no-cache"}, root / "two.log") == 0);
  same_outputs(one, two);

  // Killed in one process after its first checkpoint, resumed over 2 ranks.
  const pid_t pid = dembeam::test::spawn_program(DEMBEAM_EXE, {"run", kase.string(), "-o", killed.string(), "-q",
                                                               "--no-plots", "--no-cache"}, root / "killed.log");
  CHECK(dembeam::test::sigkill_when_exists(pid, killed / "hybrid_checkpoint.bin", 20) == 128 + SIGKILL);
  CHECK_FALSE(fs::exists(killed / "head.csv"));
  REQUIRE(run_dembeam(2, {"run", kase.string(), "--resume", killed.string(), "-q", "--no-plots", "--no-cache"}, root / "resume.log") ==
          0);
  CHECK(text(killed / "hybrid_summary.json").find("resumed_from") != std::string::npos);
  same_outputs(one, killed, false);
  fs::remove_all(root);
}

TEST_CASE("over 2 MPI ranks a Scheme B hybrid with DEM cells writes the bytes of one process", "[cli][mpi][hybrid]") {
  const fs::path kase = small_case("partitioned"), root = fresh_root("b");
  REQUIRE(run_dembeam(0, {"run", kase.string(), "-o", (root / "one").string(), "-q", "--no-plots", "--no-cache"}, root / "one.log") == 0);
  REQUIRE(run_dembeam(2, {"run", kase.string(), "-o", (root / "two").string(), "-q", "--no-plots", "--no-cache"}, root / "two.log") == 0);
  same_outputs(root / "one", root / "two");
  fs::remove_all(root);
}

TEST_CASE("over MPI ranks a pile case and a py-cell case are refused with the rule, exit 2", "[cli][mpi]") {
  const fs::path root = fresh_root("refuse");
  const fs::path pile = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "seed_pile_126" / "case.toml";
  CHECK(run_dembeam(2, {"run", pile.string(), "-o", (root / "pile").string(), "-q"}, root / "pile.log") == 2);
  CHECK(text(root / "pile.log").find("only a hybrid case runs over MPI ranks") != std::string::npos);
  CHECK_FALSE(fs::exists(root / "pile"));
  const fs::path cell = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_small" / "cells.toml";
  CHECK(run_dembeam(2, {"py-cell", cell.string(), "-o", (root / "cell").string(), "-q"}, root / "cell.log") == 2);
  CHECK(text(root / "cell.log").find("runs in one process") != std::string::npos);
  CHECK_FALSE(fs::exists(root / "cell"));
  fs::remove_all(root);
}
