// The cell cache end to end (`dembeam run --cache DIR`, `dembeam cache ...`) on the small
// Scheme A hybrid of cases/hybrid_small: two processes filling one empty cache at once both
// succeed with the same outputs; a run served from the cache, with one of its curve entries
// damaged (reported, rebuilt, never used), gives the outputs of the first run number for number;
// another load path that pushes the cells further (served points, then the cached end states
// pushed on) gives the outputs of a fresh --no-cache run. Columns that count work or time are
// left out of the comparisons. `cache list|info|clear` and their exit codes. The cache folder is
// always a test folder.
#include <catch2/catch.hpp>

#include "tests/support/cli_process.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>
#include "tests/support/scratch.hpp"

namespace fs = std::filesystem;

namespace {

using dembeam::test::wait_exit;

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  return dembeam::test::spawn_program(DEMBEAM_EXE, args, log);
}
int run(const std::vector<std::string>& args, const fs::path& log) { return wait_exit(spawn(args, log)); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string physics_only(const fs::path& csv) {
  return dembeam::test::csv_without(csv, {"wall_s", "work_s", "wall_cells_s", "wall_beam_s"});
}

const char* kTables[] = {"head.csv", "profiles.csv", "py_visited.csv", "py_curves.csv", "cell_curves.csv",
                         "cell_monitors.csv", "coupling_steps.csv", "comparison.csv", "head_stiffness.csv"};

void same_outputs(const fs::path& a, const fs::path& b) {
  for (const char* f : kTables) {
    INFO(a.filename().string() << " vs " << b.filename().string() << ": " << f);
    CHECK(physics_only(a / f) == physics_only(b / f));
  }
}

long json_int(const std::string& text, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("\"" + key + "\":\\s*(-?[0-9]+)"))) return -1;
  return std::stol(m[1]);
}

}  // namespace

TEST_CASE("cell cache: concurrent fills, a damaged entry rebuilt, another load path served and pushed on - "
          "the outputs of fresh runs",
          "[cli][cache][hybrid]") {
  const fs::path src = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_small";
  const fs::path root = dembeam::test::scratch_path("cell_cache");
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path cache = root / "cache", kase = src / "monotonic.toml";
  const std::vector<std::string> q = {"-q", "--no-plots"};
  auto args = [&](std::vector<std::string> a) {
    a.insert(a.end(), q.begin(), q.end());
    return a;
  };

  // two runs fill the empty cache at the same time
  const pid_t p1 = spawn(args({"run", kase.string(), "-o", (root / "a1").string(), "--cache", cache.string()}), root / "a1.log");
  const pid_t p2 = spawn(args({"run", kase.string(), "-o", (root / "a2").string(), "--cache", cache.string()}), root / "a2.log");
  REQUIRE(wait_exit(p1) == 0);
  REQUIRE(wait_exit(p2) == 0);
  same_outputs(root / "a1", root / "a2");

  // damage one curve entry: the next run reports it, does not use it, rebuilds it
  fs::path curve;
  for (const auto& e : fs::directory_iterator(cache)) {
    const std::string s = slurp(e.path());
    if (e.path().extension() == ".entry" && s.find("stage = 'curve'") != std::string::npos) curve = e.path();
  }
  REQUIRE(!curve.empty());
  {
    std::string s = slurp(curve);
    s[s.size() / 2] ^= 0x01;
    std::ofstream(curve, std::ios::binary | std::ios::trunc) << s;
  }
  REQUIRE(run(args({"run", kase.string(), "-o", (root / "b").string(), "--cache", cache.string()}), root / "b.log") == 0);
  same_outputs(root / "a1", root / "b");
  const std::string blog = slurp(root / "b" / "run.log");
  CHECK(blog.find("ignoring entry " + curve.string()) != std::string::npos);
  const std::string bsum = slurp(root / "b" / "hybrid_summary.json");
  CHECK(json_int(bsum, "points_served") > 0);    // the sound entries were used
  CHECK(json_int(bsum, "curves_written") == 1);  // the damaged one was rebuilt
  CHECK(json_int(bsum, "packings_made") == 0);
  REQUIRE(run({"cache", "list", "--cache", cache.string()}, root / "list.log") == 0);
  CHECK(slurp(root / "list.log").find("damaged") == std::string::npos);

  // another load path, further than the cached curves: served, then pushed on
  const fs::path other = root / "other";
  fs::create_directories(other);
  fs::copy_file(src / "cells.toml", other / "cells.toml");
  {
    std::string t = slurp(kase);
    t = std::regex_replace(t, std::regex("max_head_shear_N = 600.0"), "max_head_shear_N = 900.0");
    t = std::regex_replace(t, std::regex("\nsteps = 4"), "\nsteps = 6");
    std::ofstream(other / "case.toml") << t;
  }
  REQUIRE(run(args({"run", (other / "case.toml").string(), "-o", (root / "c").string(), "--cache", cache.string()}),
              root / "c.log") == 0);
  REQUIRE(run(args({"run", (other / "case.toml").string(), "-o", (root / "d").string(), "--no-cache"}), root / "d.log") == 0);
  same_outputs(root / "c", root / "d");
  const std::string csum = slurp(root / "c" / "hybrid_summary.json");
  CHECK(json_int(csum, "points_served") > 0);
  CHECK(json_int(csum, "points_pushed") > 0);
  CHECK(json_int(csum, "cell_starts_made") == 0);  // no consolidation: the cached end states went on
  CHECK(slurp(root / "d" / "hybrid_summary.json").find("none (--no-cache)") != std::string::npos);

  // cache list / info / clear
  REQUIRE(run({"cache", "list", "--cache", cache.string()}, root / "list2.log") == 0);
  const std::string list = slurp(root / "list2.log");
  for (const char* stage : {"packing", "consolidated", "curve"}) CHECK(list.find(stage) != std::string::npos);
  std::smatch m;
  REQUIRE(std::regex_search(list, m, std::regex("\n([0-9a-f]{16})  curve")));
  REQUIRE(run({"cache", "info", m[1].str().substr(0, 8), "--cache", cache.string()}, root / "info.log") == 0);
  const std::string info = slurp(root / "info.log");
  CHECK(info.find("stage = 'curve'") != std::string::npos);
  CHECK(info.find("\nporosity = 0.4") != std::string::npos);  // the resolved cell case
  CHECK(run({"cache", "info", "0000000000000000", "--cache", cache.string()}, root / "info2.log") == 2);
  CHECK(run({"cache", "clear", "--older-than", "soon", "--cache", cache.string()}, root / "clear0.log") == 2);
  REQUIRE(run({"cache", "clear", "--older-than", "1d", "--cache", cache.string()}, root / "clear1.log") == 0);
  CHECK(slurp(root / "clear1.log").find("removed 0 entries") != std::string::npos);  // all used just now
  REQUIRE(run({"cache", "clear", "--cache", cache.string()}, root / "clear2.log") == 0);
  REQUIRE(run({"cache", "list", "--cache", cache.string()}, root / "list3.log") == 0);
  CHECK(slurp(root / "list3.log").find(": 0 entries") != std::string::npos);
  fs::remove_all(root);
}

TEST_CASE("cell cache: py-cell runs served from it, a longer push continued, a shorter one served - the outputs "
          "of fresh runs",
          "[cli][cache][py_cell]") {
  const fs::path src = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "py_cell_small" / "case.toml";
  const fs::path root = dembeam::test::scratch_path("py_cell_cache");
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path cache = root / "cache";
  const std::string base = slurp(src);
  REQUIRE(base.find("y_max_m = 0.04 ") != std::string::npos);
  auto with_y_max = [&](const std::string& y) {
    const fs::path f = root / ("case_" + y + ".toml");
    std::ofstream(f) << std::regex_replace(base, std::regex("y_max_m = 0\\.04 "), "y_max_m = " + y + " ");
    return f;
  };
  const fs::path short_case = with_y_max("0.006"), long_case = with_y_max("0.010");
  auto py = [&](const fs::path& kase, const std::string& out, bool use_cache) {
    std::vector<std::string> a = {"py-cell", kase.string(), "-o", (root / out).string(), "-q", "--no-plots"};
    if (use_cache) a.insert(a.end(), {"--cache", cache.string()});
    else a.push_back("--no-cache");
    return run(a, root / (out + ".log"));
  };
  const std::set<std::string> timing = {"wall_s"};
  auto same = [&](const std::string& a, const std::string& b) {
    for (const char* f : {"summary.csv", "depth_1m/curve.csv", "depth_3m/curve.csv", "depth_1m/initial.json"}) {
      INFO(a << " vs " << b << ": " << f);
      const fs::path fa = root / a / f, fb = root / b / f;
      if (fa.extension() == ".csv") CHECK(dembeam::test::csv_without(fa, timing) == dembeam::test::csv_without(fb, timing));
      else CHECK(slurp(fa) == slurp(fb));
    }
  };
  // into an empty cache, and without one: the same outputs
  REQUIRE(py(long_case, "long_fill", true) == 0);
  REQUIRE(py(long_case, "long_fresh", false) == 0);
  same("long_fill", "long_fresh");
  const std::string fill = slurp(root / "long_fill" / "summary.json");
  CHECK(json_int(fill, "packings_made") == 1);
  CHECK(json_int(fill, "cell_starts_made") == 2);
  CHECK(json_int(fill, "curves_written") == 2);
  CHECK(json_int(fill, "points_served") == 0);
  CHECK(slurp(root / "long_fresh" / "summary.json").find("none (--no-cache)") != std::string::npos);

  // again: every point served, no DEM work
  REQUIRE(py(long_case, "long_served", true) == 0);
  same("long_fill", "long_served");
  for (const char* f : {"vtk/particles_0000.vtu", "vtk/contacts_0000.vtu", "vtk/particles_0010.vtu"}) {
    INFO(f);  // the snapshots of a served cell: restored from the consolidated and the end state
    REQUIRE(fs::file_size(root / "long_served" / "depth_3m" / f) > 1000);
    CHECK(slurp(root / "long_fill" / "depth_3m" / f) == slurp(root / "long_served" / "depth_3m" / f));
  }
  const std::string served = slurp(root / "long_served" / "summary.json");
  CHECK(json_int(served, "packings_served") == 1);
  CHECK(json_int(served, "cell_starts_made") == 0);
  CHECK(json_int(served, "points_served") == 20);  // 10 samples at each of 2 depths
  CHECK(json_int(served, "points_pushed") == 0);
  CHECK(json_int(served, "curves_written") == 0);

  // a shorter push: served, equal to a fresh short run
  REQUIRE(py(short_case, "short_served", true) == 0);
  REQUIRE(py(short_case, "short_fresh", false) == 0);
  same("short_served", "short_fresh");
  CHECK(json_int(slurp(root / "short_served" / "summary.json"), "points_pushed") == 0);

  // a longer push than the cache holds: served, then the cached end state pushed on
  const fs::path longer = with_y_max("0.014");
  REQUIRE(py(longer, "longer_cached", true) == 0);
  REQUIRE(py(longer, "longer_fresh", false) == 0);
  same("longer_cached", "longer_fresh");
  const std::string on = slurp(root / "longer_cached" / "summary.json");
  CHECK(json_int(on, "points_served") == 20);
  CHECK(json_int(on, "points_pushed") == 8);
  CHECK(json_int(on, "cell_starts_made") == 0);
  CHECK(json_int(on, "curves_written") == 2);
  fs::remove_all(root);
}
