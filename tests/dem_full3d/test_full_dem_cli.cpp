// `dembeam run` of a kind = "full_dem_pile" case (cases/full_dem_small): the zero first load
// step leaves the pile exactly at zero (head, profile, segment reactions); the physics outputs
// do not depend on the thread count (1 and 2); a run killed with SIGKILL after its first
// checkpoint and continued with --resume writes the uninterrupted run's outputs bit for bit.
// Columns that count work or time are left out of the comparison.
#include <catch2/catch.hpp>

#include "tests/support/cli_process.hpp"

#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include "tests/support/scratch.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kCase = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "full_dem_small" / "case.toml";

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  return dembeam::test::spawn_program(DEMBEAM_EXE, args, log);
}
using dembeam::test::wait_exit;

std::string physics_only(const fs::path& csv) {
  return dembeam::test::csv_without(csv, {"wall_s", "wall_dem_s", "wall_beam_s"});
}

std::string text_of(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Rows of a CSV (header dropped) whose first column is `step`, split into cells.
std::vector<std::vector<std::string>> rows_of_step(const fs::path& csv, const std::string& step, int column = 0) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<std::string>> out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (static_cast<int>(cells.size()) > column && cells[static_cast<std::size_t>(column)] == step)
      out.push_back(cells);
  }
  return out;
}

}  // namespace

TEST_CASE("full_dem_pile run: zero load is exactly zero, 1 and 2 threads agree, kill and --resume equal the "
          "uninterrupted run",
          "[cli][full3d][resume]") {
  const fs::path root = dembeam::test::scratch_path("full_dem");
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path one = root / "one", two = root / "two", killed = root / "killed";
  // the case on 2 threads: the same text but the threads key
  const fs::path case2 = root / "case2.toml";
  {
    std::string t = text_of(kCase);
    const std::string from = "threads = 1";
    REQUIRE(t.find(from) != std::string::npos);
    t.replace(t.find(from), from.size(), "threads = 2");
    std::ofstream(case2) << t;
  }
  REQUIRE(wait_exit(spawn({"run", kCase.string(), "-o", one.string(), "-q", "--no-plots"}, root / "one.log")) == 0);

  // zero load: exactly zero deflection everywhere and zero segment reactions
  const auto head1 = rows_of_step(one / "head.csv", "1");
  REQUIRE(head1.size() == 1);
  CHECK(head1[0][2] == "0");  // head_shear_N
  CHECK(head1[0][4] == "0");  // y_head_m
  const auto prof1 = rows_of_step(one / "profiles.csv", "1");
  REQUIRE(prof1.size() > 3);
  for (const auto& r : prof1) CHECK(r[2] == "0");  // y_m
  const auto p1 = rows_of_step(one / "p_curves.csv", "1", 3);
  REQUIRE(p1.size() == 3);  // three segments
  for (const auto& r : p1) {
    CHECK(r[4] == "0");  // y_m
    CHECK(r[5] == "0");  // p_N_m
  }
  // and the load moved it
  const auto head3 = rows_of_step(one / "head.csv", "3");
  REQUIRE(head3.size() == 1);
  CHECK(std::stod(head3[0][4]) > 0.0);

  REQUIRE(wait_exit(spawn({"run", case2.string(), "-o", two.string(), "-q", "--no-plots"}, root / "two.log")) == 0);
  for (const char* f : {"head.csv", "profiles.csv", "p_curves.csv", "heave.csv", "coupling_steps.csv"}) {
    INFO("1 vs 2 threads: " << f);
    CHECK(physics_only(two / f) == physics_only(one / f));
  }

  pid_t pid = spawn({"run", kCase.string(), "-o", killed.string(), "-q", "--no-plots"}, root / "killed.log");
  CHECK(dembeam::test::sigkill_when_exists(pid, killed / "full_dem_checkpoint.bin", 20) == 128 + SIGKILL);
  CHECK_FALSE(fs::exists(killed / "head.csv"));  // killed part-way
  CHECK(text_of(killed / "summary.json").find("\"complete\"") == std::string::npos);
  REQUIRE(wait_exit(spawn({"run", kCase.string(), "--resume", killed.string(), "-q", "--no-plots"},
                          root / "resume.log")) == 0);
  for (const char* f : {"head.csv", "profiles.csv", "p_curves.csv", "heave.csv", "coupling_steps.csv"}) {
    INFO("resumed: " << f);
    CHECK(physics_only(killed / f) == physics_only(one / f));
  }
  const std::string s = text_of(killed / "summary.json");
  CHECK(s.find("resumed_from") != std::string::npos);
  CHECK(dembeam::test::json_value(s, "max_moment_Nm") == dembeam::test::json_value(text_of(one / "summary.json"), "max_moment_Nm"));
  fs::remove_all(root);
}
