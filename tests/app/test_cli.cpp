// The dembeam program as a user meets it: exit codes, messages, and what is (not) written.
#include <unistd.h>
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include "tests/support/scratch.hpp"

namespace fs = std::filesystem;

namespace {

struct Run {
  int code;
  std::string out;  // stdout + stderr
};

/// Run the dembeam executable with `args` (shell syntax), capturing output and exit code.
Run run_dembeam(const std::string& args) {
  std::string cmd = std::string("'") + DEMBEAM_EXE + "' " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  int st = ::pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st), out};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path scratch(const std::string& name) {
  fs::path d = dembeam::test::scratch_path("cli_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const fs::path kSrc = DEMBEAM_SOURCE_DIR;
const fs::path kGood = kSrc / "cases" / "seed_pile_126" / "case.toml";

}  // namespace

TEST_CASE("the version text names the git revision and the libraries", "[cli]") {
  Run r = run_dembeam("--version");
  CHECK(r.code == 0);
  CHECK(r.out.find("dembeam ") != std::string::npos);
  CHECK(r.out.find("git ") != std::string::npos);
  CHECK(r.out.find("SUNDIALS  6.4") != std::string::npos);
  CHECK(r.out.find("Eigen     3.4") != std::string::npos);
}

TEST_CASE("usage errors exit with code 2", "[cli]") {
  CHECK(run_dembeam("").code == 2);
  CHECK(run_dembeam("frobnicate").code == 2);
  CHECK(run_dembeam("run").code == 2);
  CHECK(run_dembeam("run --help").code == 0);
  CHECK(run_dembeam("check --help").code == 0);
}

TEST_CASE("check refuses a cell case's pile_friction = 1.5 with the cell spec's rule: file, line, key, value", "[cli]") {
  // the rule is PileCellSpec::validate's (<= 1), reported by the loader on the file's key; a
  // loader copy of it once accepted [0, 2] and the case failed at run time
  fs::path d = scratch("pile_friction");
  std::string text = slurp(kSrc / "cases" / "py_cell_small" / "case.toml");
  const std::size_t at = text.find("[cell]\n");
  REQUIRE(at != std::string::npos);
  text.insert(at + 7, "pile_friction = 1.5\n");
  int line = 1;
  for (std::size_t i = 0; i < at + 7; ++i) line += text[i] == '\n';
  { std::ofstream(d / "bad.toml") << text; }
  Run r = run_dembeam("check '" + (d / "bad.toml").string() + "'");
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find((d / "bad.toml").string() + ":" + std::to_string(line) +
                   ": key 'cell.pile_friction' = 1.5: must be -1 (the gravel's f) or in [0, 1]") != std::string::npos);
  CHECK(r.out.find("1 problem") != std::string::npos);
}

TEST_CASE("check prints a resolved case that checks again to itself", "[cli]") {
  fs::path d = scratch("check");
  Run r = run_dembeam("check '" + kGood.string() + "'");
  REQUIRE(r.code == 0);
  { std::ofstream(d / "resolved.toml") << r.out; }
  Run again = run_dembeam("check '" + (d / "resolved.toml").string() + "'");
  CHECK(again.code == 0);
  CHECK(again.out == r.out);
  fs::remove_all(d);
}

TEST_CASE("bad input: one clear message per problem, exit 2, no output folder", "[cli]") {
  fs::path d = scratch("bad");
  {
    std::ofstream f(d / "bad.toml");
    f << slurp(kGood) << "\n[extra]\nfoo = 1\n";
  }
  std::string text = slurp(d / "bad.toml");
  text.replace(text.find("diameter_m = 0.25"), 17, "diameter_m = -0.25");
  { std::ofstream(d / "bad.toml") << text; }
  fs::path out = d / "out";
  Run r = run_dembeam("run '" + (d / "bad.toml").string() + "' -o '" + out.string() + "' -q");
  CHECK(r.code == 2);
  CHECK(r.out.find("2 problems") != std::string::npos);
  CHECK(r.out.find("key 'pile.sections[0].diameter_m' = -0.25: must be > 0") != std::string::npos);
  CHECK(r.out.find("key 'extra'") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  for (const char* what : {"missing.toml", "."}) {
    Run m = run_dembeam(std::string("run '") + (d / what).string() + "' -o '" + out.string() + "'");
    CHECK(m.code == 2);
    CHECK_FALSE(fs::exists(out));
  }
  fs::remove_all(d);
}

TEST_CASE("run writes the resolved case, summary, tables and log", "[cli]") {
  fs::path d = scratch("run");
  fs::path out = d / "out";
  Run r = run_dembeam("run '" + kGood.string() + "' -o '" + out.string() + "' -q --no-plots");
  INFO(r.out);
  REQUIRE(r.code == 0);
  for (const char* f : {"resolved_case.toml", "summary.json", "run.log", "profiles.csv", "head.csv"})
    CHECK(fs::exists(out / f));
  std::string summary = slurp(out / "summary.json");
  CHECK(summary.find("\"status\": \"complete\"") != std::string::npos);
  CHECK(slurp(out / "head.csv").find("_N") != std::string::npos);  // units in column names
  // The same case again into the same folder is fine; a different case is refused (exit 3).
  CHECK(run_dembeam("run '" + kGood.string() + "' -o '" + out.string() + "' -q --no-plots").code == 0);
  fs::path other = kSrc / "cases" / "seed_pile_532" / "case.toml";
  Run clash = run_dembeam("run '" + other.string() + "' -o '" + out.string() + "' -q --no-plots");
  CHECK(clash.code == 3);
  CHECK(clash.out.find("holds another run") != std::string::npos);
  // An output path below a regular file cannot be created: exit 3 with the path named.
  { std::ofstream(d / "afile") << "x"; }
  Run bad_dir = run_dembeam("run '" + kGood.string() + "' -o '" + (d / "afile" / "sub").string() + "' -q");
  CHECK(bad_dir.code == 3);
  CHECK(bad_dir.out.find("afile") != std::string::npos);
  fs::remove_all(d);
}
