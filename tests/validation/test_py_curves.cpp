// `dembeam py-curves`: the Chiou caisson's fitted and API curves against the tables of
// docs/gravel_py.md (§3b), the diameter per depth, overrides, and bad input.
#include <unistd.h>
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>
#include "tests/support/scratch.hpp"

namespace fs = std::filesystem;

namespace {

int run(const std::string& args, std::string* out = nullptr) {
  std::string cmd = std::string("'") + DEMBEAM_EXE + "' " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::string s;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) s.append(buf, n);
  int st = ::pclose(p);
  if (out) *out = s;
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/// Rows of a CSV file as column name -> text.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& f) {
  std::ifstream in(f);
  std::string line;
  std::vector<std::string> cols;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& l) {
    std::vector<std::string> v;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(c);
    return v;
  };
  if (std::getline(in, line)) cols = split(line);
  while (std::getline(in, line)) {
    auto v = split(line);
    std::map<std::string, std::string> r;
    for (std::size_t i = 0; i < cols.size() && i < v.size(); ++i) r[cols[i]] = v[i];
    rows.push_back(r);
  }
  return rows;
}

fs::path scratch(const std::string& name) {
  fs::path d = dembeam::test::scratch_path("validation_" + name);
  fs::remove_all(d);
  return d;
}

const std::string kChiou = std::string(DEMBEAM_SOURCE_DIR) + "/cases/chiou2012/case.toml";

double col(const std::map<std::string, std::string>& r, const std::string& c) { return std::stod(r.at(c)); }

}  // namespace

TEST_CASE("py-curves: Chiou fitted curves match gravel_py.md", "[validation][py_curves]") {
  fs::path d = scratch("fitted");
  REQUIRE(run("py-curves '" + kChiou + "' --depths 1,2,4 --points 11 -q -o '" + d.string() + "'") == 0);
  auto s = read_csv(d / "py_curve_summary.csv");
  REQUIRE(s.size() == 3);
  const double pu[] = {1146.9e3, 2280.6e3, 4011.2e3}, E0[] = {21631e3, 43262e3, 86523e3},
               p01[] = {1095.3e3, 2180.2e3, 3905.3e3};
  for (int i = 0; i < 3; ++i) {
    CHECK(col(s[i], "diameter_m") == 5.0);
    CHECK(col(s[i], "p_u_N_m") == Approx(pu[i]).epsilon(1e-4));
    CHECK(col(s[i], "E0_N_m2") == Approx(E0[i]).epsilon(1e-4));
    CHECK(col(s[i], "p_at_y_max_N_m") == Approx(p01[i]).epsilon(1e-4));
  }
  CHECK(col(s[2], "equation") == 8.0);
  auto c = read_csv(d / "py_curves.csv");
  REQUIRE(c.size() == 33);
  CHECK(col(c[0], "y_m") == 0.0);
  CHECK(col(c[10], "y_m") == Approx(0.1));
}

TEST_CASE("py-curves: API override, K anchor and diameter", "[validation][py_curves]") {
  fs::path d = scratch("api");
  REQUIRE(run("py-curves '" + kChiou + "' --depths 1,2,4 --model api_sand --friction-angle 40 -q -o '" +
              d.string() + "'") == 0);
  auto s = read_csv(d / "py_curve_summary.csv");
  REQUIRE(s.size() == 3);
  CHECK(s[0].at("model") == "api_sand");
  CHECK(col(s[0], "p_u_N_m") == Approx(601e3).epsilon(2e-3));
  CHECK(col(s[1], "p_max_N_m") == Approx(3784e3).epsilon(2e-3));
  CHECK(col(s[2], "p_u_N_m") == Approx(3662e3).epsilon(2e-3));
  fs::path k = scratch("khigh");
  REQUIRE(run("py-curves '" + kChiou + "' --depths 2 --K-anchor 50 -q -o '" + k.string() + "'") == 0);
  CHECK(col(read_csv(k / "py_curve_summary.csv")[0], "K_kN_m3") == Approx(71.0));
  fs::path g = scratch("d4");
  REQUIRE(run("py-curves '" + kChiou + "' --depths 4,7 -q -o '" + g.string() + "'") == 0);
  auto s4 = read_csv(g / "py_curve_summary.csv");
  CHECK(col(s4[0], "diameter_m") == 5.0);  // 4 m is in the upper 6 m of 5 m diameter
  CHECK(col(s4[1], "diameter_m") == 4.0);
  fs::path e = scratch("d4b");
  REQUIRE(run("py-curves '" + kChiou + "' --depths 4 --diameter 4 -q -o '" + e.string() + "'") == 0);
  CHECK(col(read_csv(e / "py_curve_summary.csv")[0], "p_u_N_m") == Approx(3194.7e3).epsilon(1e-4));
}

TEST_CASE("py-curves: bad input is refused with exit code 2", "[validation][py_curves]") {
  std::string out;
  CHECK(run("py-curves '" + kChiou + "' --depths 13 -q -o " + scratch("bad").string(), &out) == 2);
  CHECK(out.find("below the pile toe") != std::string::npos);
  CHECK(run("py-curves '" + kChiou + "' --depths 1 --model api_sand -q -o " + scratch("bad").string(), &out) == 2);
  CHECK(out.find("--friction-angle") != std::string::npos);
  CHECK(run("py-curves '" + kChiou + "' --depths 1 --model clay -q -o " + scratch("bad").string(), &out) == 2);
  CHECK(run("py-curves '" + kChiou + "' --depths 1 --points 1 -q -o " + scratch("bad").string(), &out) == 2);
}
