// Case-file loading: good files map onto the typed specs; every bad-input rule produces its
// own message with file, line, key, value and rule; all problems are reported together; the
// resolved case loads again to the same specs.
#include <string>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "coupling/schema/case_loader.hpp"
#include "coupling/jobs/hybrid_job.hpp"
#include "tests/support/scratch.hpp"

using namespace dembeam;
using namespace dembeam::coupling;
namespace fs = std::filesystem;

namespace {

const char* kGood = R"(
[case]
name = "t1"
question = "unit test"

[pile]
stick_up_m = 1.0
elements = 40

[[pile.sections]]
length_m = 4.0
diameter_m = 0.5
bending_stiffness_Nm2 = 1.0e8

[[pile.sections]]
length_m = 8.0
diameter_m = 0.4
youngs_modulus_Pa = 3.0e10
wall_thickness_m = 0.05

[head]
condition = "rotational_spring"
rotational_stiffness_Nm_rad = 1.0e7

[soil]
water_table_depth_m = 2.0
[[soil.layers]]
top_m = 0.0
bottom_m = 3.0
model = "api_sand"
friction_angle_deg = 35.0
unit_weight_N_m3 = 18.0e3

[[soil.layers]]
top_m = 3.0
bottom_m = 20.0
model = "gravel_fitted"
gravel = "532"

[loading]
max_head_shear_N = 1.0e5
steps = 4
moment_arm_m = 2.0
)";

/// Load `text` and return the report; require failure.
ValidationReport problems_of(const std::string& text) {
  CaseLoad r = load_case_string(text, "bad.toml");
  REQUIRE_FALSE(r.report.ok());
  REQUIRE_FALSE(r.spec.has_value());
  return r.report;
}

bool has_problem(const ValidationReport& rep, const std::string& key, const std::string& rule_part,
                 int line = -1) {
  for (const auto& p : rep.problems())
    if (p.key == key && p.rule.find(rule_part) != std::string::npos && p.file == "bad.toml" &&
        (line < 0 || p.line == line))
      return true;
  return false;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

}  // namespace

TEST_CASE("a good case file maps onto the typed specs", "[io][case]") {
  CaseLoad r = load_case_string(kGood, "good.toml");
  INFO(r.report.str());
  REQUIRE(r.report.ok());
  const auto& a = r.spec->analysis;
  CHECK(r.spec->name == "t1");
  CHECK(a.pile.stick_up_m == 1.0);
  REQUIRE(a.pile.sections.size() == 2);
  CHECK(a.pile.sections[1].wall_thickness_m == 0.05);
  CHECK(a.head.kind == beam::HeadKind::kRotationalSpring);
  CHECK(a.soil.water_table_depth_m == 2.0);
  REQUIRE(a.soil.layers.size() == 2);
  const auto* g = std::get_if<beam::py::GravelPy>(&a.soil.layers[1].model);
  REQUIRE(g);
  CHECK(g->gradation == beam::py::GravelPy::Gradation::kInhomogeneous);
  CHECK(g->d_min_mm == 5.0);
  CHECK(g->d_max_mm == 32.0);
  CHECK(g->porosity_real == 0.40);
  // γ from the grain density 2600 kg/m3 (docs/gravel_py.md A10): 2600 g (1 - n)
  CHECK(g->unit_weight_N_m3 == Approx(2600.0 * 9.81 * 0.6).epsilon(1e-15));
  REQUIRE(a.loading.head_shear_N.size() == 4);
  CHECK(a.loading.head_shear_N[0] == 2.5e4);
  CHECK(a.loading.head_shear_N[3] == 1.0e5);
  CHECK(a.loading.head_moment_Nm[3] == 2.0e5);
}

TEST_CASE("the resolved case loads again to the same specs", "[io][case]") {
  for (const char* name : {"seed_pile_126", "seed_pile_532", "api_sand_pile", "chiou2012",
                           "hybrid_seed_126"}) {
    fs::path f = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / name / "case.toml";
    CaseLoad r = load_case_file(f);
    INFO(f.string() << "\n" << r.report.str());
    REQUIRE(r.report.ok());
    std::string once = resolved_case_toml(*r.spec);
    CaseLoad again = load_case_string(once, "resolved.toml");
    INFO(once << "\n" << again.report.str());
    REQUIRE(again.report.ok());
    CHECK(resolved_case_toml(*again.spec) == once);
    // A few fields compared exactly (round-trip of every double to the bit).
    const auto& p0 = r.spec->analysis.pile;
    const auto& p1 = again.spec->analysis.pile;
    REQUIRE(p0.sections.size() == p1.sections.size());
    for (std::size_t i = 0; i < p0.sections.size(); ++i) {
      CHECK(p0.sections[i].diameter_m == p1.sections[i].diameter_m);
      CHECK(p0.sections[i].wall_thickness_m == p1.sections[i].wall_thickness_m);
    }
    CHECK(r.spec->analysis.loading.head_shear_N == again.spec->analysis.loading.head_shear_N);
    CHECK(r.spec->analysis.soil.layers.size() == again.spec->analysis.soil.layers.size());
  }
  CaseLoad r = load_case_string(kGood, "good.toml");
  REQUIRE(r.report.ok());
  std::string once = resolved_case_toml(*r.spec);
  CaseLoad again = load_case_string(once, "resolved.toml");
  INFO(once << again.report.str());
  REQUIRE(again.report.ok());
  CHECK(resolved_case_toml(*again.spec) == once);
  const auto* g0 = std::get_if<beam::py::GravelPy>(&r.spec->analysis.soil.layers[1].model);
  const auto* g1 = std::get_if<beam::py::GravelPy>(&again.spec->analysis.soil.layers[1].model);
  REQUIRE(g1);
  CHECK(g0->unit_weight_N_m3 == g1->unit_weight_N_m3);
}

TEST_CASE("each bad-input rule gives its own message", "[io][case][validation]") {
  std::string g = kGood;
  SECTION("unknown key, with its line") {
    auto rep = problems_of(replace(g, "elements = 40", "elements = 40\nelemnets = 41"));
    CHECK(has_problem(rep, "pile.elemnets", "unknown key", 9));
  }
  SECTION("unknown table") {
    auto rep = problems_of(g + "\n[sovler]\nmax_iterations = 3\n");
    CHECK(has_problem(rep, "sovler", "unknown key"));
  }
  SECTION("wrong type") {
    auto rep = problems_of(replace(g, "diameter_m = 0.5", "diameter_m = \"0.5\""));
    CHECK(has_problem(rep, "pile.sections[0].diameter_m", "must be a number, not a string", 12));
  }
  SECTION("missing required value") {
    auto rep = problems_of(replace(g, "length_m = 4.0\n", ""));
    CHECK(has_problem(rep, "pile.sections[0].length_m", "required key is missing"));
  }
  SECTION("missing required table") {
    auto rep = problems_of(replace(g, "[case]\nname = \"t1\"\nquestion = \"unit test\"\n", ""));
    CHECK(has_problem(rep, "case", "required table is missing"));
  }
  SECTION("negative length") {
    auto rep = problems_of(replace(g, "length_m = 4.0", "length_m = -4.0"));
    CHECK(has_problem(rep, "pile.sections[0].length_m", "must be > 0", 11));
  }
  SECTION("zero diameter") {
    auto rep = problems_of(replace(g, "diameter_m = 0.5", "diameter_m = 0.0"));
    CHECK(has_problem(rep, "pile.sections[0].diameter_m", "must be > 0"));
  }
  SECTION("zero stiffness") {
    auto rep = problems_of(replace(g, "bending_stiffness_Nm2 = 1.0e8", "bending_stiffness_Nm2 = 0"));
    CHECK(has_problem(rep, "pile.sections[0].bending_stiffness_Nm2", "must be > 0"));
  }
  SECTION("both EI and E") {
    auto rep = problems_of(replace(g, "bending_stiffness_Nm2 = 1.0e8",
                                   "bending_stiffness_Nm2 = 1.0e8\nyoungs_modulus_Pa = 2e11"));
    CHECK(has_problem(rep, "pile.sections[0].youngs_modulus_Pa", "not both"));
  }
  SECTION("wall thicker than the radius") {
    auto rep = problems_of(replace(g, "wall_thickness_m = 0.05", "wall_thickness_m = 0.2"));
    CHECK(has_problem(rep, "pile.sections[1].wall_thickness_m", "diameter_m / 2"));
  }
  SECTION("porosity outside (0,1)") {
    auto rep = problems_of(replace(g, "gravel = \"532\"", "gravel = \"532\"\nporosity = 1.2"));
    CHECK(has_problem(rep, "soil.layers[1].porosity", "open interval (0, 1)"));
  }
  SECTION("friction angle out of range") {
    auto rep = problems_of(replace(g, "friction_angle_deg = 35.0", "friction_angle_deg = -5"));
    CHECK(has_problem(rep, "soil.layers[0].friction_angle_deg", "open interval (0, 60)"));
  }
  SECTION("layer below the pile toe") {
    auto rep = problems_of(g + "\n[[soil.layers]]\ntop_m = 20.0\nbottom_m = 30.0\nmodel = \"linear\"\n"
                               "modulus_N_m2 = 1e6\n");
    CHECK(has_problem(rep, "soil.layers[2].top_m", "below the pile toe"));
  }
  SECTION("distributed load below the toe") {
    auto rep = problems_of(g + "\n[[loading.distributed]]\nfrom_z_m = 5.0\nto_z_m = 12.0\n"
                               "q_N_m = 1000\n");
    CHECK(has_problem(rep, "loading.distributed[0].to_z_m", "below the pile toe"));
  }
  SECTION("layers with a gap") {
    auto rep = problems_of(replace(g, "top_m = 3.0", "top_m = 4.0"));
    CHECK(has_problem(rep, "soil.layers[1].top_m", "contiguous"));
  }
  SECTION("layers not reaching the toe") {
    auto rep = problems_of(replace(g, "bottom_m = 20.0", "bottom_m = 9.0"));
    CHECK(has_problem(rep, "soil.layers", "must reach the pile toe"));
  }
  SECTION("nothing embedded") {
    auto rep = problems_of(replace(g, "stick_up_m = 1.0", "stick_up_m = 12.0"));
    CHECK(has_problem(rep, "pile.stick_up_m", "nothing would be embedded"));
  }
  SECTION("choice not in the vocabulary") {
    auto rep = problems_of(replace(g, "condition = \"rotational_spring\"", "condition = \"pinned\""));
    CHECK(has_problem(rep, "head.condition", "must be one of"));
  }
  SECTION("integer out of range") {
    auto rep = problems_of(replace(g, "elements = 40", "elements = 0"));
    CHECK(has_problem(rep, "pile.elements", "integer in [1, 2000]"));
  }
  SECTION("non-finite number") {
    auto rep = problems_of(replace(g, "max_head_shear_N = 1.0e5", "max_head_shear_N = inf"));
    CHECK(has_problem(rep, "loading.max_head_shear_N", "must be finite"));
  }
  SECTION("fixed head with a moment") {
    auto rep = problems_of(replace(replace(g, "condition = \"rotational_spring\"", "condition = \"fixed\""),
                                   "rotational_stiffness_Nm_rad = 1.0e7\n", ""));
    CHECK(has_problem(rep, "loading.moment_arm_m", "fixed head"));
    // the value named is the arm (2 m), not the first step's moment (2.5e4 N x 2 m = 5e4 N m)
    bool arm_named = false;
    for (const Problem& p : rep.problems())
      if (p.key == "loading.moment_arm_m") arm_named = p.value == "2" && p.str().find("= 2: ") != std::string::npos;
    CHECK(arm_named);
    // with a moment list, the value named is the moment
    auto rep2 = problems_of(replace(replace(replace(g, "condition = \"rotational_spring\"", "condition = \"fixed\""),
                                            "rotational_stiffness_Nm_rad = 1.0e7\n", ""),
                                    "moment_arm_m = 2.0", "head_moment_Nm = [0.0, 3.0e3, 0.0, 0.0]"));
    bool moment_named = false;
    for (const Problem& p : rep2.problems())
      if (p.key == "loading.head_moment_Nm") moment_named = p.value == "3000" && p.rule.find("fixed head") != std::string::npos;
    CHECK(moment_named);
  }
  SECTION("table not increasing") {
    auto rep = problems_of(replace(g, "model = \"api_sand\"\nfriction_angle_deg = 35.0\nunit_weight_N_m3 = 18.0e3",
                                   "model = \"table\"\ny_m = [0.0, 0.02, 0.01]\np_N_m = [0.0, 1e3, 2e3]"));
    CHECK(has_problem(rep, "soil.layers[0].y_m", "strictly increasing"));
  }
  SECTION("all problems of a file are reported together") {
    std::string bad = replace(replace(replace(g, "length_m = 4.0", "length_m = -4.0"),
                                      "friction_angle_deg = 35.0", "friction_angle_deg = 95"),
                              "elements = 40", "elements = 40\nwhat = 1");
    auto rep = problems_of(bad);
    CHECK(rep.problems().size() >= 3);
    CHECK(has_problem(rep, "pile.sections[0].length_m", "must be > 0"));
    CHECK(has_problem(rep, "soil.layers[0].friction_angle_deg", "open interval"));
    CHECK(has_problem(rep, "pile.what", "unknown key"));
    // The message names the file, line, key, value and rule.
    std::string text = rep.str();
    CHECK(text.find("bad.toml:12: key 'pile.sections[0].length_m' = -4.0: must be > 0") !=
          std::string::npos);
  }
}

TEST_CASE("unreadable inputs get a clear message, never a crash", "[io][case][validation]") {
  fs::path dir = dembeam::test::scratch_path("case_loader");
  fs::create_directories(dir);
  auto rule_of = [](const fs::path& f) {
    CaseLoad r = load_case_file(f);
    REQUIRE_FALSE(r.report.ok());
    REQUIRE(r.report.problems().size() == 1);
    CHECK(r.report.problems()[0].file == f.string());
    return r.report.problems()[0].rule;
  };
  CHECK(rule_of(dir / "does_not_exist.toml") == "no such file");
  CHECK(rule_of(dir).find("is a directory") != std::string::npos);
  { std::ofstream(dir / "empty.toml") << "  \n"; }
  CHECK(rule_of(dir / "empty.toml").find("empty") != std::string::npos);
  {
    std::ofstream f(dir / "junk.toml", std::ios::binary);
    for (int i = 0; i < 256; ++i) f.put(static_cast<char>(i));
  }
  CHECK(rule_of(dir / "junk.toml").find("not text") != std::string::npos);
  { std::ofstream(dir / "syntax.toml") << "[case]\nname = \"x\nquestion = 3\n"; }
  CaseLoad r = load_case_file(dir / "syntax.toml");
  REQUIRE(r.report.problems().size() == 1);
  CHECK(r.report.problems()[0].rule.find("TOML syntax error") != std::string::npos);
  CHECK(r.report.problems()[0].line == 2);
  fs::remove_all(dir);
}

TEST_CASE("hybrid cases: [hybrid] rules and the cell case they point to", "[io][case][hybrid]") {
  fs::path f = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_seed_126" / "case.toml";
  CaseLoad good = load_case_file(f);
  INFO(good.report.str());
  REQUIRE(good.report.ok());
  CHECK(good.spec->kind == CaseKind::kHybrid);
  CHECK(good.spec->hybrid.cell_depths_m == std::vector<double>{0.75, 1.5, 2.5});
  CHECK(good.spec->hybrid.dem_cell.pile_diameter_m == 0.25);
  CHECK(good.spec->hybrid.dem_cell.grain_multiplier == 3.0);  // from cells.toml
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // The loader resolves cell_case relative to the case file: the variants go to a folder of
  // this process's own with a copy of the cell case (never into cases/, which other tests walk
  // and which a second build of the same tree may be testing at the same time).
  const fs::path dir = dembeam::test::scratch_path("hybrid_rules");
  fs::create_directories(dir);
  fs::copy_file(f.parent_path() / "cells.toml", dir / "cells.toml", fs::copy_options::overwrite_existing);
  auto load_variant = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    auto pos = t.find(from);
    REQUIRE(pos != std::string::npos);
    t.replace(pos, from.size(), to);
    fs::path tmp = dir / "variant_under_test.toml";
    { std::ofstream(tmp) << t; }
    CaseLoad r = load_case_file(tmp);
    fs::remove(tmp);
    REQUIRE_FALSE(r.report.ok());
    return r.report;
  };
  auto has = [](const ValidationReport& rep, const std::string& key, const std::string& part) {
    for (const auto& p : rep.problems())
      if (p.key == key && p.rule.find(part) != std::string::npos) return true;
    return false;
  };
  CHECK(has(load_variant("cell_depths_m = [0.75, 1.5, 2.5]", "cell_depths_m = [0.75, 6.0]"),
            "hybrid.cell_depths_m", "below the pile toe"));
  CHECK(has(load_variant("cell_depths_m = [0.75, 1.5, 2.5]", "cell_depths_m = [1.5, 0.75]"),
            "hybrid.cell_depths_m", "strictly increasing"));
  CHECK(has(load_variant("diameter_m = 0.25", "diameter_m = 0.3"), "hybrid.cell_case",
            "must equal the pile's diameter"));
  CHECK(has(load_variant("cell_case = \"cells.toml\"", "cell_case = \"missing.toml\""),
            "hybrid.cell_case", "does not load"));
  CHECK(has(load_variant("scheme = \"monotonic\"", "scheme = \"monotone\""), "hybrid.scheme",
            "must be one of"));
  fs::remove_all(dir);
}

TEST_CASE("hybrid cases: the fidelity keys and where refinement works", "[io][case][hybrid]") {
  const fs::path src = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_seed_126";
  CaseLoad good = load_case_file(src / "fidelity.toml");
  INFO(good.report.str());
  REQUIRE(good.report.ok());
  const FidelitySpec& f = good.spec->hybrid.fidelity;
  CHECK(f.mode == FidelitySpec::Mode::kAdaptive);
  CHECK(f.multipliers == std::vector<double>{4.0, 3.0, 2.5, 2.0});
  CHECK(f.tolerance == 0.1);
  CHECK(f.scale_height);
  {  // a rung's cell: grains x s; its segment and wall zones at the cell case's heights in grains
    HybridSpec h = good.spec->hybrid;
    h.dem_cell.wall_zone_m = 0.25 * h.dem_cell.height_m;
    const double s0 = h.dem_cell.grain_multiplier, s = 2.0 * s0;
    const dem::PileCellSpec r = fidelity_rung_cell(h, s);
    CHECK(r.grain_multiplier == s);
    CHECK(r.height_m == Approx(2.0 * h.dem_cell.height_m).epsilon(1e-15));
    CHECK(r.wall_zone_m == Approx(2.0 * h.dem_cell.wall_zone_m).epsilon(1e-15));
    CHECK(r.front_m == h.dem_cell.front_m);
    h.fidelity.scale_height = false;  // "fixed": the cell case's heights at every rung
    const dem::PileCellSpec fixed = fidelity_rung_cell(h, s);
    CHECK(fixed.grain_multiplier == s);
    CHECK(fixed.height_m == h.dem_cell.height_m);
    CHECK(fixed.wall_zone_m == h.dem_cell.wall_zone_m);
  }
  // without the keys: one fidelity, the cell case's
  CaseLoad plain = load_case_file(src / "case.toml");
  REQUIRE(plain.report.ok());
  CHECK(plain.spec->hybrid.fidelity.mode == FidelitySpec::Mode::kFixed);
  std::ifstream in(src / "fidelity.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const fs::path dir = dembeam::test::scratch_path("fidelity_rules");
  fs::create_directories(dir);
  fs::copy_file(src / "fidelity_cells.toml", dir / "fidelity_cells.toml", fs::copy_options::overwrite_existing);
  auto problem = [&](const std::string& from, const std::string& to, const std::string& key, const std::string& part) {
    std::string t = text;
    const auto pos = t.find(from);
    REQUIRE(pos != std::string::npos);
    t.replace(pos, from.size(), to);
    const fs::path tmp = dir / "variant_under_test.toml";
    { std::ofstream(tmp) << t; }
    const CaseLoad r = load_case_file(tmp);
    fs::remove(tmp);
    INFO(r.report.str());
    for (const auto& p : r.report.problems())
      if (p.key == key && p.rule.find(part) != std::string::npos) return true;
    return false;
  };
  const std::string ladder = "fidelity_multipliers = [4.0, 3.0, 2.5, 2.0]";
  CHECK(problem(ladder, "fidelity_multipliers = [4.0, 2.0, 3.0]", "hybrid.fidelity_multipliers", "decrease strictly"));
  CHECK(problem(ladder, "fidelity_multipliers = [3.0]", "hybrid.fidelity_multipliers", "two grain multipliers"));
  CHECK(problem(ladder, "fidelity_multipliers = [3.0, 0.5]", "hybrid.fidelity_multipliers[1]", ">= 1"));
  CHECK(problem("fidelity_tolerance = 0.1", "fidelity_tolerance = 0", "hybrid.fidelity_tolerance", ""));
  CHECK(problem("fidelity = \"adaptive\"", "fidelity = \"finest\"", "hybrid.fidelity", "must be one of"));
  CHECK(problem("scheme = \"monotonic\"", "scheme = \"partitioned\"", "hybrid.fidelity", "scheme = \"monotonic\""));
  fs::remove_all(dir);
}

TEST_CASE("hybrid cases: the cells' size correction comes from their cell case", "[io][case][hybrid]") {
  const fs::path src = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_seed_126";
  // fidelity.toml's cells (fidelity_cells.toml) name no correction; case.toml's (cells.toml) eq3
  CaseLoad plain = load_case_file(src / "fidelity.toml");
  REQUIRE(plain.report.ok());
  CHECK(plain.spec->hybrid.size_correction.identity());
  CaseLoad r = load_case_file(src / "case.toml");
  INFO(r.report.str());
  REQUIRE(r.report.ok());
  const SizeCorrection& c = r.spec->hybrid.size_correction;
  CHECK(c.law == SizeCorrectionLaw::kEq3);
  REQUIRE(r.spec->hybrid.dem_cell.grain_multiplier == 3.0);
  // Eq 3 for soil 126 (d = 14.25 mm) at grains x 3
  CHECK(c.a == Approx((0.00526 * 14.25 + 0.925) / (0.00526 * 3.0 * 14.25 + 0.925)).epsilon(1e-14));
  CHECK(c.b == Approx((0.00935 * 14.25 + 0.867) / (0.00935 * 3.0 * 14.25 + 0.867)).epsilon(1e-14));
}

TEST_CASE("inputs beyond what the solver can resolve are refused with the rule", "[io][case][validation]") {
  const std::string g = kGood;
  SECTION("E above any material (1e35 converged at u = 0, 1e308 ended in an internal error)") {
    for (const char* e : {"1.0e35", "1.0e308", "1.0e14"}) {
      auto rep = problems_of(replace(g, "youngs_modulus_Pa = 3.0e10", std::string("youngs_modulus_Pa = ") + e));
      CHECK(has_problem(rep, "pile.sections[1].youngs_modulus_Pa", "must be within [100000, 10000000000000] Pa"));
    }
    auto rep = problems_of(replace(g, "youngs_modulus_Pa = 3.0e10", "youngs_modulus_Pa = 10.0"));
    CHECK(has_problem(rep, "pile.sections[1].youngs_modulus_Pa", "must be within"));
  }
  SECTION("an EI implying such a modulus") {
    auto rep = problems_of(replace(g, "bending_stiffness_Nm2 = 1.0e8", "bending_stiffness_Nm2 = 1.0e40"));
    CHECK(has_problem(rep, "pile.sections[0].bending_stiffness_Nm2", "implies a modulus of"));
  }
  SECTION("sections whose EI span more than 1e8") {
    // section 2: E 3e10 on a 0.4 m tube of 0.05 m wall, EI about 3.5e7; section 1 EI 1e-2 of it
    // is still a legal modulus only with a tiny diameter: use EI = 3e-2 at D = 0.01 m
    auto rep = problems_of(replace(replace(g, "bending_stiffness_Nm2 = 1.0e8", "bending_stiffness_Nm2 = 3.0e-2"),
                                   "diameter_m = 0.5", "diameter_m = 0.01"));
    CHECK(has_problem(rep, "pile.sections", "may span at most a factor 100000000"));
  }
  SECTION("more elements than double precision resolves") {
    auto rep = problems_of(replace(g, "elements = 40", "elements = 100000"));
    CHECK(has_problem(rep, "pile.elements", "integer in [1, 2000]"));
  }
  SECTION("a p-multiplier of 0 (it failed at run time)") {
    auto rep = problems_of(replace(g, "model = \"api_sand\"", "model = \"api_sand\"\np_multiplier = 0.0"));
    CHECK(has_problem(rep, "soil.layers[0].p_multiplier", "must be > 0"));
  }
}

TEST_CASE("hybrid cases: the surface block's keys, its grains from the cell case, one problem per bad key",
          "[io][case][hybrid]") {
  const fs::path src = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_small";
  CaseLoad good = load_case_file(src / "surface_block.toml");
  INFO(good.report.str());
  REQUIRE(good.report.ok());
  const coupling::SurfaceBlockSpec& sb = good.spec->hybrid.surface_block;
  REQUIRE(sb.active());
  CHECK(sb.depth_m == 0.3);
  CHECK(sb.body.segments == 3);  // round(depth / D)
  CHECK(sb.body.embedded_m == 0.3);
  CHECK(sb.body.front_D == 3.0);
  CHECK(sb.body.porosity_parameter == 1.0);
  CHECK(sb.body.packing_stress_Pa == 0.0);
  // from cells.toml: grains, multiplier, porosity, diameter, seed, radius expansion
  const dem::PileCellSpec& c = good.spec->hybrid.dem_cell;
  CHECK(sb.body.grain_multiplier == 2.0);
  CHECK(sb.body.grain_multiplier == c.grain_multiplier);
  CHECK(sb.body.porosity == c.porosity);
  CHECK(sb.body.pile_diameter_m == 0.1);
  CHECK(sb.body.packing.stages == c.packing.stages);
  CHECK(sb.seed == 7);
  CHECK(sb.bin_depths_m().size() == 2);
  CHECK(sb.used_bottom_m() == Approx(0.2).epsilon(1e-15));
  // the resolved case is a fixed point and keeps the block
  const std::string once = resolved_case_toml(*good.spec);
  CHECK(once.find("surface_block_segments = 3") != std::string::npos);
  // (the resolved text names the cell case by its absolute path, so it loads from anywhere)
  CaseLoad again = load_case_string(once, "resolved.toml");
  INFO(once << again.report.str());
  REQUIRE(again.report.ok());
  CHECK(resolved_case_toml(*again.spec) == once);
  // a case without the block writes none of its keys
  CaseLoad plain = load_case_file(src / "monotonic.toml");
  REQUIRE(plain.report.ok());
  CHECK_FALSE(plain.spec->hybrid.surface_block.active());
  CHECK(resolved_case_toml(*plain.spec).find("surface_block") == std::string::npos);
  // variants, in a folder of this process's own with a copy of the cell case
  std::ifstream in(src / "surface_block.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const fs::path dir = dembeam::test::scratch_path("surface_block_keys");
  fs::create_directories(dir);
  fs::copy_file(src / "cells.toml", dir / "cells.toml", fs::copy_options::overwrite_existing);
  auto load_variant = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    auto pos = t.find(from);
    REQUIRE(pos != std::string::npos);
    t.replace(pos, from.size(), to);
    fs::path tmp = dir / "variant_under_test.toml";
    { std::ofstream(tmp) << t; }
    CaseLoad r = load_case_file(tmp);
    fs::remove(tmp);
    REQUIRE_FALSE(r.report.ok());
    return r.report;
  };
  auto one = [](const ValidationReport& rep, const std::string& key, const std::string& part) {
    INFO(rep.str());
    int n = 0;
    for (const auto& p : rep.problems()) n += p.key == key && p.rule.find(part) != std::string::npos;
    return n == 1 && rep.problems().size() == 1;
  };
  CHECK(one(load_variant("scheme = \"monotonic\"", "scheme = \"partitioned\""), "hybrid.surface_block_depth_m",
            "monotonic"));
  CHECK(one(load_variant("cell_depths_m = [1.0]", "cell_depths_m = [0.15, 1.0]"), "hybrid.cell_depths_m",
            "lies in the surface block"));
  {  // (the cell at 1.0 m then lies in the block too: its own problem)
    const ValidationReport rep = load_variant("surface_block_depth_m = 0.3", "surface_block_depth_m = 2.5");
    int n = 0;
    for (const auto& p : rep.problems())
      n += p.key == "hybrid.surface_block_depth_m" && p.rule.find("embedded length") != std::string::npos;
    CHECK(n == 1);
  }
  CHECK(one(load_variant("surface_block_front_D = 3.0", "surface_block_front_D = 0.6"), "hybrid.surface_block_front_D",
            "must exceed"));
  CHECK(one(load_variant("surface_block_depth_m = 0.3", "surface_block_depth_m = 0.3\nsurface_block_segments = 1"),
            "hybrid.surface_block_segments", ""));
  CHECK(one(load_variant("surface_block_depth_m = 0.3", "surface_block_depth_m = 0.3\nsurface_block_porosity = 0.75"),
            "hybrid.surface_block_porosity", "(0.2, 0.7)"));
  {  // the block's own porosity target: the slice cells keep the cell case's; resolved, a fixed point
    std::string t = text;
    const std::string from = "surface_block_depth_m = 0.3";
    t.replace(t.find(from), from.size(), from + "\nsurface_block_porosity = 0.39");
    const fs::path tmp = dir / "own_porosity.toml";
    { std::ofstream(tmp) << t; }
    CaseLoad own = load_case_file(tmp);
    INFO(own.report.str());
    REQUIRE(own.report.ok());
    CHECK(own.spec->hybrid.surface_block.body.porosity == 0.39);
    CHECK(own.spec->hybrid.dem_cell.porosity == c.porosity);
    CHECK(c.porosity != 0.39);
    const std::string r1 = resolved_case_toml(*own.spec);
    CHECK(r1.find("surface_block_porosity = 0.39") != std::string::npos);
    CaseLoad own2 = load_case_string(r1, "resolved.toml");
    REQUIRE(own2.report.ok());
    CHECK(own2.spec->hybrid.surface_block.body.porosity == 0.39);
    CHECK(resolved_case_toml(*own2.spec) == r1);
    CHECK(once.find("surface_block_porosity =") == std::string::npos);  // not given: the cell case's, not written
    fs::remove(tmp);
  }
  // without the block, each of its keys given is one problem of its own
  {
    const ValidationReport rep = load_variant("surface_block_depth_m = 0.3", "surface_block_depth_m = 0.0");
    int n = 0;
    for (const auto& p : rep.problems()) n += p.rule.find("only used with surface_block_depth_m > 0") != std::string::npos;
    CHECK(n == 5);  // front, behind, side, below_toe, porosity_parameter
    CHECK(rep.problems().size() == 5);
  }
  fs::remove_all(dir);
}
