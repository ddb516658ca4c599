// Cases of kind "full_dem_pile": the example case loads into the typed spec (the body's
// geometry from [pile], segments one per embedded element, the gravel of the cells' [gravel]
// rules) and its resolved case loads again to the same text; every bad key gives exactly one
// problem naming file, line, key, value and rule.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "coupling/schema/case_loader.hpp"

using namespace dembeam;
using namespace dembeam::coupling;
namespace fs = std::filesystem;

namespace {

const fs::path kCase = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "full_dem_small" / "case.toml";

std::string text_of(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The example case with `from` replaced by `to` (which must occur once).
std::string edited(const std::string& from, const std::string& to) {
  std::string t = text_of(kCase);
  const std::size_t at = t.find(from);
  REQUIRE(at != std::string::npos);
  REQUIRE(t.find(from, at + 1) == std::string::npos);
  return t.replace(at, from.size(), to);
}

/// The line (1-based) of the first occurrence of `s` in `text` at or after `from`.
int line_of(const std::string& text, const std::string& s, std::size_t from = 0) {
  const std::size_t at = text.find(s, from);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

}  // namespace

TEST_CASE("full_dem_pile case: the example loads, the body follows the pile, the resolved case is a fixed point",
          "[coupling][case][full3d]") {
  const CaseLoad l = load_case_file(kCase);
  INFO(l.report.str());
  REQUIRE(l.report.ok());
  const CaseSpec& s = *l.spec;
  CHECK(s.kind == CaseKind::kFullDemPile);
  const dem::SoilBodySpec& b = s.full_dem.run.body;
  CHECK(b.pile_diameter_m == 0.1);
  CHECK(b.embedded_m == s.analysis.pile.embedded_length());
  CHECK(b.stick_up_m == 0.05);
  CHECK(b.segments == 3);  // 0 in the file: one per embedded element (4 elements, 1 above ground)
  CHECK(b.grain_multiplier == 2.0);
  CHECK(b.gravel.d_max == dem::named_gravel("126").d_max);
  CHECK(b.front_D == 4.0);
  CHECK(b.side_D == 2.0);
  CHECK(s.full_dem.run.seed == 3);
  CHECK(s.full_dem.run.coupling.tol_force == FullDemPileSpec::default_coupling().tol_force);
  CHECK(s.analysis.soil.layers.empty());
  const std::string r1 = resolved_case_toml(s);
  const CaseLoad l2 = load_case_string(r1, "resolved.toml");
  INFO(l2.report.str());
  REQUIRE(l2.report.ok());
  CHECK(resolved_case_toml(*l2.spec) == r1);
  // the defaults are the reference's minimum extents
  const CaseLoad d = load_case_string(edited("front_D = 4.0\nbehind_D = 2.0\nside_D = 2.0\nbelow_toe_D = 1.0\n", ""),
                                      "defaults.toml");
  INFO(d.report.str());
  REQUIRE(d.report.ok());
  const dem::SoilBodySpec& db = d.spec->full_dem.run.body;
  CHECK(db.front_D == 8.0);
  CHECK(db.behind_D == 4.0);
  CHECK(db.side_D == 4.0);
  CHECK(db.below_toe_D == 2.0);
}

TEST_CASE("full_dem_pile case: one problem per bad key, with file, line, key, value and rule",
          "[coupling][case][full3d]") {
  struct Bad {
    std::string from, to, key, value, rule_part;
  };
  const std::vector<Bad> bad = {
      // the body's geometry rule (SoilBodySpec::validate), reported on its key
      {"front_D = 4.0", "front_D = 0.6", "full_dem.front_D", "0.6", "1/2 + d_max/D"},
      // a number rule of the loader (no second message from the body's rule on the same key)
      {"side_D = 2.0", "side_D = -1.0", "full_dem.side_D", "-1", "> 0"},
      {"seed = 3", "seed = 3\nporosity = 0.9", "full_dem.porosity", "0.9", "open interval"},
      {"seed = 3", "seed = 3\nsegments = 40", "full_dem.segments", "40", "station of its own"},
      {"seed = 3", "seed = 3\nwobble = 1", "full_dem.wobble", "1", "unknown key"},
      {"seed = 3", "seed = 3\nk0 = 2.5", "full_dem.k0", "2.5", "(0, 2]"},
      // dt_factor: the one rule of the cells and the body (dem::dt_factor_rule), at both bounds
      {"seed = 3", "seed = 3\ndt_factor = 0.0", "full_dem.dt_factor", "0", "must be in (0, 1]"},
      {"seed = 3", "seed = 3\ndt_factor = 1.0000000000000002", "full_dem.dt_factor", "", "must be in (0, 1]"},
      {"grain_multiplier = 2.0", "grain_multiplier = 50.0", "gravel.grain_multiplier", "50", "must be in ["},
      {"name = \"126\"", "name = \"127\"", "gravel.name", "127", "\"126\""},
      {"[output]", "[soil]\n[output]", "soil", "", "not used"},
      {"plots = false", "plots = false\ncritical_length = true", "output.critical_length", "", "not used"},
  };
  for (const Bad& b : bad) {
    const std::string text = edited(b.from, b.to);
    const CaseLoad l = load_case_string(text, "bad.toml");
    INFO(b.to << "\n" << l.report.str());
    REQUIRE_FALSE(l.report.ok());
    REQUIRE(l.report.problems().size() == 1);
    const Problem& p = l.report.problems().front();
    CHECK(p.file == "bad.toml");
    CHECK(p.key == b.key);
    if (!b.value.empty()) CHECK(p.value.find(b.value) != std::string::npos);
    CHECK(p.rule.find(b.rule_part) != std::string::npos);
    // the line of the offending key (a table's own line for a table)
    const std::string leaf = b.key.substr(b.key.rfind('.') + 1);
    const std::string needle = b.key.find('.') == std::string::npos ? "[" + leaf + "]" : leaf + " =";
    CHECK(p.line == line_of(text, needle, text.find(b.to)));
  }
  // two diameters: the body needs one
  const std::string two = edited("[output]", "[[pile.sections]]\nlength_m = 0.1\ndiameter_m = 0.2\n"
                                             "youngs_modulus_Pa = 2.1e11\nwall_thickness_m = 0.005\n[output]");
  const CaseLoad l = load_case_string(two, "two.toml");
  INFO(l.report.str());
  REQUIRE(l.report.problems().size() == 1);
  CHECK(l.report.problems().front().key == "pile.sections");
  CHECK(l.report.problems().front().rule.find("one diameter") != std::string::npos);
  // [gravel] and [full_dem] belong to kind full_dem_pile only
  const std::string pile = edited("kind = \"full_dem_pile\"", "kind = \"pile\"");
  const CaseLoad lp = load_case_string(pile, "pile.toml");
  bool gravel = false, full = false;
  for (const Problem& p : lp.report.problems()) {
    gravel = gravel || (p.key == "gravel" && p.rule.find("only used with") != std::string::npos);
    full = full || (p.key == "full_dem" && p.rule.find("only used with") != std::string::npos);
  }
  CHECK(gravel);
  CHECK(full);
}
