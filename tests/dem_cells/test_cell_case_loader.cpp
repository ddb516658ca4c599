// Cell case loader (coupling/schema/cell_case_loader.cpp): the shipped cases load, the resolved TOML
// round-trips, and every bad-input rule produces its message with the key and a line number.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "coupling/schema/cell_case_loader.hpp"

using namespace dembeam;
using namespace dembeam::coupling;

namespace {

const char* kTriaxial = R"(
[case]
name = "t"
kind = "triaxial"
[triaxial]
confining_Pa = [50e3, 100e3]
)";

const char* kPy = R"(
[case]
name = "p"
kind = "py_cell"
[cell]
depths_m = [1.0, 3.0]
)";

std::string all_problems(const CellCaseLoad& l) { return l.report.str(); }

}  // namespace

TEST_CASE("cell loader: minimal cases load with the seed's defaults", "[cells][loader]") {
  CellCaseLoad t = load_cell_case_string(kTriaxial, "t.toml");
  INFO(all_problems(t));
  REQUIRE(t.report.ok());
  CHECK(t.spec->kind == CellCaseKind::kTriaxial);
  CHECK(t.spec->triaxial.gravel.friction == 0.25);          // Table 1, soil 126
  CHECK(t.spec->triaxial.kn_at(0) == 4.0e5);                // Table 1 at 50 kPa
  CellCaseLoad p = load_cell_case_string(kPy, "p.toml");
  INFO(all_problems(p));
  REQUIRE(p.report.ok());
  CHECK(p.spec->cell.pile_diameter_m == 0.25);               // seed §3.1
  CHECK(p.spec->cell.front_m == 1.2);
  CHECK(p.spec->cell.side_m == 0.7);
  CHECK(p.spec->cell.height_m == 0.2);
  CHECK(p.spec->cell.behind_m >= 2 * 0.25);                  // ≥ 2D default
  CHECK(p.spec->push.y_max_m == 0.1);                        // seed p_u at 0.1 m
  CHECK(p.spec->push.control.inertial_number_max == 1e-3);
  CHECK(p.spec->depths_m == std::vector<double>{1.0, 3.0});
}

TEST_CASE("cell loader: resolved TOML round-trips", "[cells][loader]") {
  for (const char* text : {kTriaxial, kPy}) {
    CellCaseLoad a = load_cell_case_string(text, "a.toml");
    REQUIRE(a.report.ok());
    const std::string r1 = resolved_cell_case_toml(*a.spec);
    CellCaseLoad b = load_cell_case_string(r1, "resolved.toml");
    INFO(r1 << "\n" << all_problems(b));
    REQUIRE(b.report.ok());
    CHECK(resolved_cell_case_toml(*b.spec) == r1);
  }
  // with calibration and a custom gravel
  const std::string cal = std::string(kTriaxial) + R"(
[calibration]
target_modulus_Pa = [2e7, 3e7]
target_peak_deviator_Pa = [1e5, 2e5]
[gravel]
name = "custom"
label = "mine"
d_min_mm = 10
d_max_mm = 20
friction = 0.3
exponent_a = 1.1
table_stress_Pa = [50e3, 100e3]
table_kn_N_m = [3e5, 7e5]
)";
  CellCaseLoad a = load_cell_case_string(cal, "c.toml");
  INFO(all_problems(a));
  REQUIRE(a.report.ok());
  const std::string r1 = resolved_cell_case_toml(*a.spec);
  CellCaseLoad b = load_cell_case_string(r1, "resolved.toml");
  REQUIRE(b.report.ok());
  CHECK(resolved_cell_case_toml(*b.spec) == r1);
  CHECK(b.spec->triaxial.gravel.name == "mine");
}

TEST_CASE("cell loader: consolidation_servo selects the servo, and a case without it resolves as before",
          "[cells][loader]") {
  CellCaseLoad d = load_cell_case_string(kPy, "p.toml");
  REQUIRE(d.report.ok());
  CHECK(d.spec->cell.consolidation.servo == dem::ConsolidationServo::kPfc);
  const std::string r = resolved_cell_case_toml(*d.spec);
  CHECK(r.find("consolidation_servo") == std::string::npos);  // the cache key of before
  CellCaseLoad a = load_cell_case_string(std::string(kPy) + "[numerics]\nconsolidation_servo = \"adaptive\"\n", "a.toml");
  INFO(all_problems(a));
  REQUIRE(a.report.ok());
  CHECK(a.spec->cell.consolidation.servo == dem::ConsolidationServo::kAdaptive);
  const std::string ra = resolved_cell_case_toml(*a.spec);
  CellCaseLoad b = load_cell_case_string(ra, "resolved.toml");
  REQUIRE(b.report.ok());
  CHECK(b.spec->cell.consolidation.servo == dem::ConsolidationServo::kAdaptive);
  CHECK(ra != r);
}

TEST_CASE("cell loader: size_correction is named in the resolved case", "[cells][loader]") {
  CellCaseLoad a = load_cell_case_string(kPy, "a.toml");
  REQUIRE(a.report.ok());
  CHECK(a.spec->size_correction == SizeCorrectionLaw::kNone);
  CHECK(resolved_cell_case_toml(*a.spec).find("size_correction = 'none'") != std::string::npos);
  const std::string text = std::string(kPy) + "[gravel]\ngrain_multiplier = 2\nsize_correction = \"eq3\"\n";
  CellCaseLoad b = load_cell_case_string(text, "b.toml");
  INFO(all_problems(b));
  REQUIRE(b.report.ok());
  CHECK(b.spec->size_correction == SizeCorrectionLaw::kEq3);
  const std::string r = resolved_cell_case_toml(*b.spec);
  CHECK(r.find("size_correction = 'eq3'") != std::string::npos);
  CellCaseLoad c = load_cell_case_string(r, "resolved.toml");
  REQUIRE(c.report.ok());
  CHECK(c.spec->size_correction == SizeCorrectionLaw::kEq3);
}

TEST_CASE("cell loader: shipped cases load", "[cells][loader]") {
  for (const char* c : {"cases/triaxial_126/case.toml", "cases/triaxial_532/case.toml",
                        "cases/py_cell_126/case.toml", "cases/py_cell_532/case.toml",
                        "cases/py_cell_small/case.toml", "cases/triaxial_532_by_number/case.toml"}) {
    CellCaseLoad l = load_cell_case_file(std::string(DEMBEAM_SOURCE_DIR) + "/" + c);
    INFO(c << "\n" << all_problems(l));
    CHECK(l.report.ok());
  }
}

TEST_CASE("cell loader: every bad-input rule has its message", "[cells][loader]") {
  struct Bad {
    std::string base, extra, key, rule;
  };
  const std::string T = kTriaxial, P = kPy;
  const std::vector<Bad> bad = {
      {"[case]\nname = \"x\"\n", "", "case.kind", "required"},
      {"[case]\nkind = \"triaxial\"\n", "", "case.name", "required"},
      {"[case]\nname = \"a b\"\nkind = \"triaxial\"\n", "", "case.name", "letters"},
      {"[case]\nname = \"x\"\nkind = \"shear\"\n", "", "case.kind", "one of"},
      {T, "[gravel]\nname = \"999\"\n", "gravel.name", "one of"},
      {T, "[gravel]\nd_min_mm = 20\nd_max_mm = 10\n", "gravel.d_max_mm", "must be >= d_min"},
      {T, "[gravel]\nfriction = -1\n", "gravel.friction", ""},
      {T, "[gravel]\nname = \"custom\"\nd_min_mm = 5\nd_max_mm = 6\nfriction = 0.2\nexponent_a = 1\n",
       "gravel.table_stress_Pa", "required"},
      {T, "[gravel]\ntable_stress_Pa = [50e3]\n", "gravel.table_kn_N_m", "go together"},
      {T, "[gravel]\ntable_stress_Pa = [50e3, 100e3]\ntable_kn_N_m = [1e5]\n", "gravel.table_kn_N_m",
       "one value per"},
      {T, "[gravel]\ntable_stress_Pa = [100e3, 50e3]\ntable_kn_N_m = [1e5, 2e5]\n", "gravel.table_stress_Pa",
       "increasing"},
      {T, "[gravel]\nlabel = \"x\"\n", "gravel.label", "only used with"},
      {T, "[gravel]\ndistribution = \"fuller\"\n", "gravel.distribution", "one of"},
      {T, "[gravel]\ngrain_multiplier = 0\n", "gravel.grain_multiplier", ""},
      {T, "[gravel]\ncolour = \"grey\"\n", "gravel.colour", "unknown"},
      {P, "[gravel]\nsize_correction = \"eq4\"\n", "gravel.size_correction", "one of"},
      {P, "[gravel]\nname = \"custom\"\nd_min_mm = 5\nd_max_mm = 6\nfriction = 0.2\nexponent_a = 1\n"
          "table_stress_Pa = [5e4]\ntable_kn_N_m = [1e5]\nsize_correction = \"eq3\"\n",
       "gravel.size_correction", "needs name = \"126\" or \"532\""},
      {T, "[gravel]\nsize_correction = \"eq3\"\n", "gravel.size_correction", "only used with kind = \"py_cell\""},
      {"[case]\nname = \"t\"\nkind = \"triaxial\"\n[triaxial]\nconfining_Pa = []\n", "", "triaxial.confining_Pa",
       "at least one"},
      {"[case]\nname = \"t\"\nkind = \"triaxial\"\n[triaxial]\nconfining_Pa = [100e3, 50e3]\n", "",
       "triaxial.confining_Pa", "increasing"},
      {"[case]\nname = \"t\"\nkind = \"triaxial\"\n[triaxial]\nconfining_Pa = [-5.0]\n", "", "triaxial.confining_Pa", ""},
      {"[case]\nname = \"t\"\nkind = \"triaxial\"\n[triaxial]\nkn_N_m = [1e5]\n", "", "triaxial.kn_N_m",
       "one value per"},
      {"[case]\nname = \"t\"\nkind = \"triaxial\"\n[triaxial]\nporosity = 0.9\n", "", "triaxial.porosity", ""},
      {"[case]\nname = \"t\"\nkind = \"triaxial\"\n[triaxial]\nsize_m = 0.03\n", "", "triaxial.size_m",
       "4 largest grain"},
      {"[case]\nname = \"t\"\nkind = \"triaxial\"\n[triaxial]\nmodulus_strain = 0.2\nmax_axial_strain = 0.1\n", "",
       "triaxial.modulus_strain", "must be < max_axial_strain"},
      {"[case]\nname = \"t\"\nkind = \"triaxial\"\n[triaxial]\nsamples = 3\n", "", "triaxial.samples", ""},
      {"[case]\nname = \"t\"\nkind = \"triaxial\"\n[triaxial]\nfriction = 5\n", "", "triaxial.friction", "must be -1"},
      {"[case]\nname = \"t\"\nkind = \"triaxial\"\n[triaxial]\ninertial_number = 0.5\n", "", "triaxial.inertial_number", ""},
      {T, "[calibration]\ntolerance = 0.1\n", "calibration.target_modulus_Pa", "required"},
      {T, "[calibration]\ntarget_modulus_Pa = [1e7]\n", "calibration.target_modulus_Pa", "one value per"},
      {T, "[calibration]\ntarget_modulus_Pa = [1e7, 2e7]\ntarget_peak_deviator_Pa = [1e5]\n",
       "calibration.target_peak_deviator_Pa", "one value per"},
      {T, "[calibration]\ntarget_modulus_Pa = [1e7, 2e7]\nfriction_start = 0\n", "calibration.friction_start",
       "must be -1"},
      {T, "[cell]\ndepths_m = [1.0]\n", "cell", "not used with kind = \"triaxial\""},
      {T, "[push]\ny_max_m = 0.1\n", "push", "not used with kind = \"triaxial\""},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\nfront_m = 1\n", "", "cell.depths_m", "required"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = []\n", "", "cell.depths_m", "at least one"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [3.0, 1.0]\n", "", "cell.depths_m", "increasing"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [0.5]\ntop_pressure = \"calibrated_50kPa\"\n", "",
       "cell.depths_m", "must be >= 1 m"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [1.0]\ntop_pressure = \"atm\"\n", "",
       "cell.top_pressure", "one of"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [1.0]\nfront_m = 0.1\n", "", "cell.front_m",
       "must be > pile_diameter_m / 2"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [1.0]\nside_m = 0.1\n", "", "cell.side_m",
       "must be > pile_diameter_m / 2"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [1.0]\nbehind_m = 0.1\n", "", "cell.behind_m",
       "must be > pile_diameter_m / 2"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [1.0]\nheight_m = 0.01\n", "", "cell.height_m",
       "1.5 largest grain"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [1.0]\nk0 = 0\n", "", "cell.k0", "(0, 3]"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [1.0]\npile_friction = 3\n", "",
       "cell.pile_friction", "must be -1"},
      {"[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [1.0]\nhalf_symmetry = 1\n", "",
       "cell.half_symmetry", ""},
      {P, "[push]\nsample_every_m = 0.2\n", "push.sample_every_m", "must be <= y_max_m"},
      {P, "[push]\nk_window_m = 0.0005\n", "push.k_window_m", "must be >= sample_every_m"},
      {P, "[push]\npu_band_m = 0.2\n", "push.pu_band_m", "must be < y_max_m"},
      {P, "[push]\ninertial_number_max = 0\n", "push.inertial_number_max", ""},
      {P, "[push]\nvelocity_m_s = -1\n", "push.velocity_m_s", ""},
      {P, "[triaxial]\nsize_m = 0.3\n", "triaxial", "not used with kind = \"py_cell\""},
      {P, "[numerics]\nlocal_damping = 1.0\n", "numerics.local_damping", "[0, 1)"},
      {P, "[numerics]\nthreads = -1\n", "numerics.threads", ""},
      {P, "[numerics]\npacking_friction = -0.5\n", "numerics.packing_friction", "must be -1"},
      {P, "[numerics]\ndt_factor = 2\n", "numerics.dt_factor", ""},
      {P, "[numerics]\nconsolidation_servo = \"newton\"\n", "numerics.consolidation_servo", ""},
      {T, "[numerics]\nconsolidation_servo = \"adaptive\"\n", "numerics.consolidation_servo", "unknown"},
      {P, "[output]\nvtk_every = -1\n", "output.vtk_every", ""},
      {P, "[outptu]\nplots = false\n", "outptu", "unknown"},
  };
  for (const Bad& b : bad) {
    CellCaseLoad l = load_cell_case_string(b.base + b.extra, "bad.toml");
    const std::string msg = all_problems(l);
    INFO("input:\n" << b.base << b.extra << "\nproblems:\n" << msg);
    CHECK(!l.report.ok());
    CHECK(!l.spec.has_value());
    bool found = false;
    for (const Problem& p : l.report.problems())
      if (p.key == b.key && p.rule.find(b.rule) != std::string::npos && p.file == "bad.toml") found = true;
    CHECK(found);
  }
  // syntax errors and unreadable files become problems, never exceptions
  CHECK(!load_cell_case_string("[case\nname=", "x.toml").report.ok());
  CHECK(!load_cell_case_file("/nonexistent/case.toml").report.ok());
}

TEST_CASE("cell loader: porosity_target_state and its consolidated control: one message per bad value",
          "[cells][loader]") {
  const std::string head = "[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\n";
  struct Bad {
    std::string cell, extra, key, rule;
  };
  const std::vector<Bad> bad = {
      {"depths_m = [1.5]\nporosity_target_state = \"consolidate\"\n", "", "cell.porosity_target_state",
       "one of"},
      {"depths_m = [1.0, 3.0]\nporosity_target_state = \"consolidated\"\n", "", "cell.porosity_target_state",
       "needs one depth in depths_m (2 given)"},
      {"depths_m = [1.5]\nporosity_target_state = \"consolidated\"\n", "[numerics]\npacking_friction = 0.5\n",
       "cell.porosity_target_state", "needs the porosity control (packing_friction = -1)"},
      {"depths_m = [1.5]\nporosity_target_state = \"consolidated\"\nconsolidated_porosity_tolerance = 0.05\n", "",
       "cell.consolidated_porosity_tolerance", "(0, 0.05)"},
      {"depths_m = [1.5]\nporosity_target_state = \"consolidated\"\nconsolidated_porosity_trials = 1\n", "",
       "cell.consolidated_porosity_trials", ""},
  };
  for (const Bad& b : bad) {
    const CellCaseLoad l = load_cell_case_string(head + b.cell + b.extra, "bad.toml");
    INFO("input:\n" << head << b.cell << b.extra << "\nproblems:\n" << all_problems(l));
    CHECK_FALSE(l.spec.has_value());
    REQUIRE(l.report.problems().size() == 1);
    const Problem& p = l.report.problems().front();
    CHECK(p.key == b.key);
    CHECK(p.file == "bad.toml");
    CHECK(p.line > 0);
    CHECK(p.rule.find(b.rule) != std::string::npos);
  }
  // the default is the packing's target, named in the resolved case; "consolidated" round-trips
  const CellCaseLoad d = load_cell_case_string(kPy, "p.toml");
  REQUIRE(d.spec.has_value());
  CHECK(d.spec->cell.porosity_target.state == dem::PorosityTargetState::kPacked);
  CHECK(resolved_cell_case_toml(*d.spec).find("porosity_target_state = 'packed'") != std::string::npos);
  const CellCaseLoad c = load_cell_case_string(
      head + "depths_m = [1.5]\nporosity_target_state = \"consolidated\"\nconsolidated_porosity_tolerance = 0.002\n",
      "c.toml");
  REQUIRE(c.spec.has_value());
  CHECK(c.spec->cell.porosity_target.state == dem::PorosityTargetState::kConsolidated);
  CHECK(c.spec->cell.porosity_target.tolerance == 0.002);
  const CellCaseLoad r = load_cell_case_string(resolved_cell_case_toml(*c.spec), "resolved.toml");
  REQUIRE(r.spec.has_value());
  CHECK(resolved_cell_case_toml(*r.spec) == resolved_cell_case_toml(*c.spec));
}

TEST_CASE("cell loader: porosity_profile gives each depth its consolidated target, one message per bad value",
          "[cells][loader]") {
  const std::string head = "[case]\nname = \"p\"\nkind = \"py_cell\"\n[cell]\ndepths_m = [1.5]\n";
  const std::string cons = "porosity_target_state = \"consolidated\"\n";
  const std::string prof = "porosity_profile_depths_m = [0.5, 1.0, 3.0]\nporosity_profile = [0.40, 0.39, 0.37]\n";
  struct Bad {
    std::string cell, key, rule;
  };
  const std::vector<Bad> bad = {
      {prof, "cell.porosity_profile", "needs porosity_target_state = \"consolidated\""},
      {cons + "porosity_profile_depths_m = [0.5, 1.0]\nporosity_profile = [0.40]\n", "cell.porosity_profile_depths_m",
       "the same number of values (2 and 1 given)"},
      {cons + "porosity_profile = [0.40]\n", "cell.porosity_profile", "the same number of values (0 and 1 given)"},
      {cons + prof + "porosity = 0.4\n", "cell.porosity", "not both"},
      {cons + "porosity_profile_depths_m = [1.0, 0.5]\nporosity_profile = [0.40, 0.39]\n",
       "cell.porosity_profile_depths_m", "strictly increasing"},
      {cons + "porosity_profile_depths_m = [0.5, 1.0]\nporosity_profile = [0.40, 0.8]\n", "cell.porosity_profile",
       "(0.2, 0.7)"},
  };
  for (const Bad& b : bad) {
    const CellCaseLoad l = load_cell_case_string(head + b.cell, "bad.toml");
    INFO("input:\n" << head << b.cell << "\nproblems:\n" << all_problems(l));
    CHECK_FALSE(l.spec.has_value());
    REQUIRE(l.report.problems().size() == 1);
    const Problem& p = l.report.problems().front();
    CHECK(p.key == b.key);
    CHECK(p.file == "bad.toml");
    CHECK(p.rule.find(b.rule) != std::string::npos);
  }
  const CellCaseLoad c = load_cell_case_string(head + cons + prof, "c.toml");
  REQUIRE(c.spec.has_value());
  const dem::PileCellSpec& s = c.spec->cell;
  REQUIRE(s.porosity_profile.size() == 3);
  // linear between the points (exact at a point and at a midpoint), the end values beyond them
  CHECK(s.porosity_at(0.2) == 0.40);
  CHECK(s.porosity_at(0.5) == 0.40);
  CHECK(s.porosity_at(1.0) == 0.39);
  CHECK(s.porosity_at(2.0) == Approx(0.38).margin(1e-15));
  CHECK(s.porosity_at(5.0) == 0.37);
  // the cell at a depth is the cell of that one target: its spec equals one without a profile
  const dem::PileCellSpec a = s.at_depth(2.0);
  CHECK(a.depth_m == 2.0);
  CHECK(a.porosity == s.porosity_at(2.0));
  CHECK(a.porosity_profile.empty());
  dem::PileCellSpec plain = s;
  plain.porosity_profile.clear();
  plain.porosity = s.porosity_at(2.0), plain.depth_m = 2.0;
  CHECK(a.unit_weight() == plain.unit_weight());
  CHECK(a.vertical_stress_Pa() == plain.vertical_stress_Pa());
  CHECK(a.vertical_stress_Pa() != s.at_depth(0.5).vertical_stress_Pa() * 4.0);  // γ follows each depth's target
  // without a depth the shallowest value; no profile: at_depth moves the depth only
  CHECK(s.porosity == 0.40);
  const CellCaseLoad d = load_cell_case_string(kPy, "p.toml");
  REQUIRE(d.spec.has_value());
  CHECK(d.spec->cell.at_depth(2.0).porosity == d.spec->cell.porosity);
  // the resolved case writes the profile (and no porosity) and is a fixed point
  const std::string res = resolved_cell_case_toml(*c.spec);
  INFO(res);
  CHECK(res.find("porosity_profile_depths_m = [") != std::string::npos);
  CHECK(res.find("\nporosity = ") == std::string::npos);
  const CellCaseLoad r = load_cell_case_string(res, "resolved.toml");
  REQUIRE(r.spec.has_value());
  CHECK(resolved_cell_case_toml(*r.spec) == res);
  CHECK(r.spec->cell.porosity_profile == s.porosity_profile);
}

TEST_CASE("cell loader: dt_factor follows the cell specs' one rule at both of its bounds", "[cells][loader]") {
  // the loader writes no rule of its own: it reports the spec's (dem::dt_factor_rule), so the two
  // paths agree on either side of each bound
  const std::vector<std::pair<double, bool>> values = {
      {0.0, false}, {-0.5, false}, {1e-4, true}, {1.0, true}, {std::nextafter(1.0, 2.0), false}};
  for (const auto& [v, ok] : values) {
    std::ostringstream text;
    text.precision(17);
    text << std::scientific << v;  // a TOML float
    for (const bool tri : {false, true}) {
      INFO("dt_factor = " << text.str() << (tri ? ", triaxial" : ", py_cell"));
      // the spec's own validate, on a case that loads
      const CellCaseLoad base = load_cell_case_string(tri ? kTriaxial : kPy, "ok.toml");
      REQUIRE(base.report.ok());
      std::vector<Problem> spec_problems;
      if (tri) {
        dem::TriaxialSpec t = base.spec->triaxial;
        t.dt_factor = v;
        spec_problems = t.validate("triaxial");
      } else {
        dem::PileCellSpec c = base.spec->cell;
        c.dt_factor = v;
        spec_problems = c.validate("cell");
      }
      const std::string spec_key = tri ? "triaxial.dt_factor" : "cell.dt_factor";
      bool spec_refused = false;
      for (const Problem& p : spec_problems)
        if (p.key == spec_key && p.rule == "must be in (0, 1]") spec_refused = true;
      CHECK(spec_problems.size() == (ok ? 0u : 1u));
      CHECK(spec_refused == !ok);
      // the loader (the budget of [limits] raised: a small dt_factor makes the default cell a
      // costly one, and this is the dt rule's test, not the budget's)
      const CellCaseLoad l = load_cell_case_string(std::string(tri ? kTriaxial : kPy) +
                                                       "[limits]\nmax_grain_steps = 1.0e20\n[numerics]\ndt_factor = " +
                                                       text.str() + "\n", "dt.toml");
      INFO(all_problems(l));
      CHECK(l.report.ok() == ok);
      if (ok) {
        REQUIRE(l.spec.has_value());
        CHECK((tri ? l.spec->triaxial.dt_factor : l.spec->cell.dt_factor) == v);
      } else {
        REQUIRE(l.report.problems().size() == 1);
        const Problem& p = l.report.problems().front();
        CHECK(p.key == "numerics.dt_factor");
        CHECK(p.rule == "must be in (0, 1]");
        CHECK(p.file == "dt.toml");
        CHECK(p.line > 0);
      }
    }
  }
}

TEST_CASE("cell loader: the number rules of [cell], [triaxial] and [gravel] are the specs' own, at both sides of each bound",
          "[cells][loader]") {
  // the loader has no copy of these rules: it reports the spec's validate() on the file's key, so
  // a value the spec refuses is refused at load (with file, line, key, value, rule) and one it
  // accepts loads. pile_friction = 1.5 is the case where a copy in the loader ([0, 2]) and the
  // spec (<= 1) disagreed: it loaded and failed at run time.
  struct Probe {
    bool tri;
    std::string table, key, value;
    bool ok;
    std::string spec_key, file_key;  // the spec's key, the file's
  };
  const std::vector<Probe> probes = {
      {false, "cell", "pile_friction", "1.5", false, "cell.pile_friction", "cell.pile_friction"},
      {false, "cell", "pile_friction", "1.0", true, "cell.pile_friction", ""},
      {false, "cell", "pile_friction", "-1.0", true, "cell.pile_friction", ""},
      {false, "cell", "pile_friction", "-0.5", false, "cell.pile_friction", "cell.pile_friction"},
      {false, "cell", "lateral_wall_friction", "1.5", false, "cell.lateral_wall_friction", "cell.lateral_wall_friction"},
      {false, "cell", "lateral_wall_friction", "0.0", true, "cell.lateral_wall_friction", ""},
      {false, "cell", "lateral_wall_friction", "-0.5", false, "cell.lateral_wall_friction", "cell.lateral_wall_friction"},
      // 0.2 m segment, d_max 16 mm: a window of at least 24 mm leaves wall_zone_m <= 0.088 m
      {false, "cell", "wall_zone_m", "0.088", true, "cell.wall_zone_m", ""},
      {false, "cell", "wall_zone_m", "0.089", false, "cell.wall_zone_m", "cell.wall_zone_m"},
      {false, "cell", "wall_zone_m", "-0.01", false, "cell.wall_zone_m", "cell.wall_zone_m"},
      {false, "cell", "k0", "3.0", true, "cell.k0", ""},
      {false, "cell", "k0", "3.5", false, "cell.k0", "cell.k0"},
      {false, "cell", "porosity", "0.7", false, "cell.porosity", "cell.porosity"},
      {false, "cell", "porosity", "0.69", true, "cell.porosity", ""},
      {false, "cell", "front_m", "0.125", false, "cell.front_m", "cell.front_m"},  // D = 0.25 m: > D/2
      {false, "cell", "front_m", "0.13", true, "cell.front_m", ""},
      {false, "gravel", "friction", "2.5", false, "cell.gravel.friction", "gravel.friction"},
      {false, "gravel", "d_max_mm", "1.0", false, "cell.gravel.d_max", "gravel.d_max_mm"},
      {true, "triaxial", "porosity", "0.2", false, "triaxial.porosity", "triaxial.porosity"},
      {true, "triaxial", "friction", "2.5", false, "triaxial.friction", "triaxial.friction"},
      {true, "triaxial", "friction", "2.0", true, "triaxial.friction", ""},
      {true, "gravel", "exponent_a", "5.0", false, "triaxial.gravel.exponent", "gravel.exponent_a"},
  };
  for (const Probe& p : probes) {
    INFO("[" << p.table << "] " << p.key << " = " << p.value << (p.tri ? " (triaxial)" : " (py_cell)"));
    std::string text = p.tri ? kTriaxial : kPy;
    // the table may be in the base text already: the key goes right under its header
    const std::string header = "[" + p.table + "]\n";
    const std::size_t at = text.find(header);
    const std::string line = p.key + " = " + p.value + "\n";
    if (at == std::string::npos) text += header + line;
    else text.insert(at + header.size(), line);
    int key_line = 1;
    for (std::size_t i = 0; i < text.find(line); ++i) key_line += text[i] == '\n';
    const CellCaseLoad l = load_cell_case_string(text, "probe.toml");
    INFO(all_problems(l));
    CHECK(l.report.ok() == p.ok);
    if (p.ok) continue;
    REQUIRE(l.report.problems().size() == 1);
    const Problem& q = l.report.problems().front();
    CHECK(q.file == "probe.toml");
    CHECK(q.line == key_line);
    CHECK(q.key == p.file_key);
    CHECK(std::stod(q.value) == std::stod(p.value));  // in the file's unit (d_max_mm in mm)
    // the rule is the spec's: the same text its validate() gives on the same spec
    const CellCaseLoad base = load_cell_case_string(p.tri ? kTriaxial : kPy, "ok.toml");
    REQUIRE(base.report.ok());
    bool same_rule = false;
    std::vector<Problem> spec_problems;
    if (p.tri) {
      dem::TriaxialSpec t = base.spec->triaxial;
      if (p.key == "porosity") t.porosity = std::stod(p.value);
      if (p.key == "friction") t.friction = std::stod(p.value);
      if (p.key == "exponent_a") t.gravel.exponent = std::stod(p.value);
      spec_problems = t.validate("triaxial");
    } else {
      dem::PileCellSpec c = base.spec->cell;
      const double v = std::stod(p.value);
      if (p.key == "pile_friction") c.pile_friction = v;
      if (p.key == "k0") c.k0 = v;
      if (p.key == "lateral_wall_friction") c.lateral_wall_friction = v;
      if (p.key == "wall_zone_m") c.wall_zone_m = v;
      if (p.key == "porosity") c.porosity = v;
      if (p.key == "front_m") c.front_m = v;
      if (p.table == "gravel" && p.key == "friction") c.gravel.friction = v;
      if (p.key == "d_max_mm") c.gravel.d_max = v * 1e-3;
      spec_problems = c.validate("cell");
    }
    for (const Problem& sp : spec_problems)
      if (sp.key == p.spec_key && sp.rule == q.rule) same_rule = true;
    CHECK(same_rule);
  }
}
