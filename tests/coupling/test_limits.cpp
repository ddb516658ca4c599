// Up-front limits ([limits], coupling/schema/limits.hpp): a case whose estimated memory, DEM work
// or output rows exceed the budget is refused when it loads (`dembeam check` and `run`: exit 2),
// with the estimate in the message, before anything is built; [limits] raises the budget.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "coupling/schema/case_loader.hpp"
#include "coupling/schema/cell_case_loader.hpp"

using namespace dembeam;
using namespace dembeam::coupling;

namespace {

std::string sig3(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

const Problem* find(const ValidationReport& rep, const std::string& key) {
  for (const Problem& p : rep.problems())
    if (p.key == key) return &p;
  return nullptr;
}

// 100 x 100 x 2.6 m of soil 126 at porosity 0.43: about 1e10 grains
const char* kHugeCell = R"(
[case]
name = "huge"
kind = "py_cell"
[cell]
front_m = 50.0
behind_m = 50.0
side_m = 50.0
height_m = 2.6
depths_m = [1.0]
)";

const char* kPile = R"(
[case]
name = "rows"
[pile]
elements = 2000
[[pile.sections]]
length_m = 3.0
diameter_m = 0.25
youngs_modulus_Pa = 2.0e11
[soil]
[[soil.layers]]
top_m = 0.0
bottom_m = 3.0
model = "api_sand"
friction_angle_deg = 35.0
unit_weight_N_m3 = 18.0e3
[loading]
max_head_shear_N = 1.0e4
steps = 5000
)";

}  // namespace

TEST_CASE("a cell of 1e10 grains is refused at load with the estimate in the message", "[io][limits]") {
  CellCaseLoad l = load_cell_case_string(kHugeCell, "huge.toml");
  REQUIRE_FALSE(l.report.ok());
  const Problem* p = find(l.report, "limits.max_memory_GB");
  REQUIRE(p != nullptr);
  INFO(p->str());
  // the estimate, derived here from the number density of the by-volume draw (∝ d⁻³ on
  // [12.5, 16] mm): N = V_s / E[πd³/6], E[d³] = 2 (b − a) / (a⁻² − b⁻²)
  const double a = 12.5e-3, b = 16e-3;
  const double soil = 100.0 * 100.0 * 2.6 - std::numbers::pi * 0.125 * 0.125 * 2.6;
  const double n = 0.57 * soil / (std::numbers::pi / 6.0 * 2.0 * (b - a) / (1 / (a * a) - 1 / (b * b)));
  CHECK(n > 0.9e10);
  CHECK(n < 1.1e10);
  CHECK(p->file == "huge.toml");
  CHECK(p->value == "16");  // the default budget [GB]
  CHECK(p->rule.find(sig3(n) + " grains a cell") != std::string::npos);
  CHECK(p->rule.find("raise [limits] max_memory_GB") != std::string::npos);
  const double gb = n * bytes_per_grain(false) / 1e9;
  CHECK(p->rule.find("needs an estimated " + sig3(gb) + " GB") != std::string::npos);
  // the override: a budget above the estimate loads (nothing is built by loading)
  const std::string raised = std::string(kHugeCell) + "[limits]\nmax_memory_GB = 1e6\nmax_grain_steps = 1e20\n";
  CellCaseLoad ok = load_cell_case_string(raised, "huge.toml");
  INFO(ok.report.str());
  CHECK(ok.report.ok());
}

TEST_CASE("a load list of 1e7 rows is refused at load with the estimate in the message", "[io][limits]") {
  CaseLoad l = load_case_string(kPile, "rows.toml");
  REQUIRE_FALSE(l.report.ok());
  const Problem* p = find(l.report, "limits.max_output_rows");
  REQUIRE(p != nullptr);
  INFO(p->str());
  CHECK(p->rule.find("writes an estimated 1e+07 rows (5e+03 load steps x 2e+03 nodes") != std::string::npos);
  CHECK(l.report.problems().size() == 1);  // 2.6 GB of stored rows: within the memory budget
  const std::string raised = std::string(kPile) + "[limits]\nmax_output_rows = 2e7\n";
  CaseLoad ok = load_case_string(raised, "rows.toml");
  INFO(ok.report.str());
  REQUIRE(ok.report.ok());
  CHECK(ok.spec->limits.max_output_rows == 2e7);
  // the resolved case carries the budget and loads again to it
  CaseLoad again = load_case_string(resolved_case_toml(*ok.spec), "resolved.toml");
  REQUIRE(again.report.ok());
  CHECK(again.spec->limits.max_output_rows == 2e7);
  // a bad budget is a rule of its own
  CaseLoad bad = load_case_string(std::string(kPile) + "[limits]\nmax_output_rows = -1\n", "rows.toml");
  CHECK(find(bad.report, "limits.max_output_rows") != nullptr);
}

TEST_CASE("a push that takes 1e12 steps (kn 1e20) is refused with the work estimate", "[io][limits]") {
  const std::string stiff = std::string(kHugeCell).replace(std::string(kHugeCell).find("[cell]"), 6,
                                                           "[gravel]\nname = \"custom\"\nd_min_mm = 12.5\n"
                                                           "d_max_mm = 16.0\nfriction = 0.25\nexponent_a = 1.0\n"
                                                           "table_stress_Pa = [50e3]\ntable_kn_N_m = [1e20]\n[cell]");
  const std::string small = [&] {
    std::string s = stiff;
    for (auto [from, to] : {std::pair<std::string, std::string>{"front_m = 50.0", "front_m = 0.3"},
                            {"behind_m = 50.0", "behind_m = 0.15"},
                            {"side_m = 50.0", "side_m = 0.2"},
                            {"height_m = 2.6", "height_m = 0.08"}})
      s.replace(s.find(from), from.size(), to);
    return s;
  }();
  CellCaseLoad l = load_cell_case_string(small, "stiff.toml");
  REQUIRE_FALSE(l.report.ok());
  const Problem* p = find(l.report, "limits.max_grain_steps");
  REQUIRE(p != nullptr);
  INFO(p->str());
  CHECK(p->rule.find("push steps over 1 cell(s)") != std::string::npos);
  CHECK(find(l.report, "limits.max_memory_GB") == nullptr);
}

TEST_CASE("absurd depths and stresses warn: the rule and the committed cases", "[io][limits]") {
  dem::PileCellSpec c;  // soil 126, porosity 0.43, K0 0.5; Table 1 up to 100 kPa
  const std::vector<std::string> deep = cell_stress_warnings(c, {1.0, 5.0, 1e6});
  REQUIRE(deep.size() == 1);
  INFO(deep[0]);
  // σ_v = ρ_s g (1 − n) H = 2600 × 9.81 × 0.57 × 1e6 m = 1.45e10 Pa: both rules
  CHECK(deep[0].find("cell at 1e+06 m") != std::string::npos);
  CHECK(deep[0].find("vertical stress 1.45e+10 Pa") != std::string::npos);
  CHECK(deep[0].find("gravel grains crush") != std::string::npos);
  CHECK(deep[0].find("more than 10 x the largest calibrated stress") != std::string::npos);
  // the Eq 2 rule alone: p just above 10 x 100 kPa (σ_v = 1.5 p / (1 + 2 K0) × 3 ... H = 3 p / (2 γ))
  const double gamma = 2600.0 * 9.81 * 0.57;
  const double h_edge = 3.0 * 1e6 / (2.0 * gamma);  // p = 1 MPa
  CHECK(cell_stress_warnings(c, {0.99 * h_edge}).empty());
  const std::vector<std::string> edge = cell_stress_warnings(c, {1.01 * h_edge});
  REQUIRE(edge.size() == 1);
  CHECK(edge[0].find("crush") == std::string::npos);
  // the body at its toe
  dem::SoilBodySpec b;
  CHECK(body_stress_warnings(b).empty());
  b.embedded_m = 1e6;
  CHECK(body_stress_warnings(b).size() == 1);
  // no committed cell case warns
  for (const char* f : {"py_cell_126/case.toml", "py_cell_532/case.toml", "py_cell_small/case.toml",
                        "hybrid_small/cells.toml", "hybrid_seed_126/cells.toml"}) {
    CellCaseLoad l = load_cell_case_file(std::string(DEMBEAM_SOURCE_DIR) + "/cases/" + f);
    REQUIRE(l.report.ok());
    CHECK(cell_stress_warnings(l.spec->cell, l.spec->depths_m).empty());
  }
  for (const char* f : {"hybrid_small/monotonic.toml", "hybrid_seed_126/case.toml"}) {
    CaseLoad l = load_case_file(std::string(DEMBEAM_SOURCE_DIR) + "/cases/" + f);
    REQUIRE(l.report.ok());
    CHECK(cell_stress_warnings(l.spec->hybrid.dem_cell, l.spec->hybrid.cell_depths_m).empty());
  }
}

TEST_CASE("a segment fewer than 8 grains high warns once, with the height that does not, unless measured clear of the walls", "[io][limits]") {
  dem::PileCellSpec c;  // soil 126: d̄ = (12.5 + 16) / 2 mm
  const double d = 0.5 * (0.0125 + 0.016);
  c.grain_multiplier = 3.0;
  c.height_m = 0.999 * kMinSegmentGrains * 3.0 * d;  // just under 8 grains of × 3
  const std::string w = segment_height_warning(c);
  INFO(w);
  CHECK(w.find("fewer than 8") != std::string::npos);
  CHECK(w.find("at least 0.342 m high") != std::string::npos);  // 8 × 3 × 14.25 mm
  const std::vector<std::string> all = cell_warnings(c, {1.0, 2.0, 3.0});
  REQUIRE(all.size() == 1);  // the height rule once, not once per depth
  CHECK(all[0] == w);
  // measured clear of the walls' loose layers (a wall zone of one mean grain diameter) the thin
  // segment does not warn; a narrower zone, not measured to remove the bias, still does
  c.wall_zone_m = 3.0 * d;
  CHECK(segment_height_warning(c).empty());
  c.wall_zone_m = 0.999 * 3.0 * d;
  CHECK(segment_height_warning(c).find("at least one mean grain diameter, 0.0428 m") != std::string::npos);
  c.wall_zone_m = 0;
  c.height_m = 1.001 * kMinSegmentGrains * 3.0 * d;
  CHECK(segment_height_warning(c).empty());
  CHECK(cell_warnings(c, {1.0, 2.0}).empty());
  // the stress rule and the height rule together
  c.height_m = 0.1;
  CHECK(cell_warnings(c, {1.0, 1e6}).size() == 2);
  // the seed's cell (0.2 m of true grains, 14 grains high) does not warn; the default hybrid's
  // coarse cell (0.1875 m of grains × 3, 4.4 grains high) measured clear of the walls does not;
  // the fidelity example's whole-segment cell (0.1 m of grains × 2.5, 2.8 grains high) does
  CellCaseLoad seed = load_cell_case_file(std::string(DEMBEAM_SOURCE_DIR) + "/cases/py_cell_126/case.toml");
  REQUIRE(seed.report.ok());
  CHECK(segment_height_warning(seed.spec->cell).empty());
  CaseLoad hybrid = load_case_file(std::string(DEMBEAM_SOURCE_DIR) + "/cases/hybrid_seed_126/case.toml");
  REQUIRE(hybrid.report.ok());
  const dem::PileCellSpec& cell = hybrid.spec->hybrid.dem_cell;
  REQUIRE(cell.height_m < kMinSegmentGrains * cell.grain_multiplier * d);  // thin, but clear of the walls
  REQUIRE(cell.wall_zone_m >= cell.grain_multiplier * d);
  CHECK(segment_height_warning(cell).empty());
  CaseLoad fidelity = load_case_file(std::string(DEMBEAM_SOURCE_DIR) + "/cases/hybrid_seed_126/fidelity.toml");
  REQUIRE(fidelity.report.ok());
  CHECK(segment_height_warning(fidelity.spec->hybrid.dem_cell).find("2.81 mean grain diameters high") !=
        std::string::npos);
}
