// cases/README.md documents every key the case loaders know, and only those (its part "Schema
// of kinds pile, hybrid and full_dem_pile" for load_case_file, "Schema of kinds py_cell and triaxial" for
// load_cell_case_file): a key a loader asks for that its
// README does not document fails, and so does a documented key the loader never asks for
// (which it would refuse as unknown). The loaders' keys are found by asking them
// (KeyRecorder) while they load every case of cases/ and the probes below, which cover the
// branches (soil models, loading modes, head conditions, custom gravel, calibration) that
// read keys of their own. Every value a choice key allows must be named in its row.
#include <unistd.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/toml_reader.hpp"
#include "coupling/schema/case_loader.hpp"
#include "coupling/schema/cell_case_loader.hpp"
#include "tests/support/scratch.hpp"

using namespace dembeam;
using namespace dembeam::coupling;
namespace fs = std::filesystem;

namespace {

const fs::path kCases = fs::path(DEMBEAM_SOURCE_DIR) / "cases";

/// What a README documents: key paths ("pile.sections[].length_m"), the tables (headings),
/// and the text of each key's row (for the choice values).
struct Documented {
  std::set<std::string> keys;
  std::set<std::string> tables;
  std::map<std::string, std::string> row;
};

/// The README's parts are its level-2 headings. In a part, a level-3 heading whose first code
/// span is `[t]` or `[[t]]` opens table t ("t[]" for an array of tables); level-4 headings keep
/// it; any other level-2 or level-3 heading closes it. In a table row, every code span of the
/// first cell that is a bare identifier is a key.
std::map<std::string, Documented> parse_readme(const fs::path& file) {
  std::ifstream in(file);
  REQUIRE(in.good());
  std::map<std::string, Documented> parts;
  std::string part, section;
  const std::regex table_span(R"(`\[(\[?)([A-Za-z0-9_.]+)\]\]?`)"), span(R"(`([^`]*)`)"),
      ident(R"([A-Za-z_][A-Za-z0-9_]*)");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      part = line.substr(3);
      section.clear();
      continue;
    }
    if (line.rfind("### ", 0) == 0) {
      section.clear();
      std::smatch t;
      if (std::regex_search(line, t, table_span)) {
        section = t[2].str() + (t[1].length() ? "[]" : "");
        parts[part].tables.insert(section);
      }
      continue;
    }
    if (section.empty() || line.rfind("|", 0) != 0) continue;
    const std::string first = line.substr(1, line.find('|', 1) - 1);
    for (auto it = std::sregex_iterator(first.begin(), first.end(), span);
         it != std::sregex_iterator(); ++it) {
      const std::string k = (*it)[1].str();
      if (!std::regex_match(k, ident)) continue;
      parts[part].keys.insert(section + "." + k);
      parts[part].row[section + "." + k] = line;
    }
  }
  return parts;
}

/// What the loaders asked for, split into leaf keys and tables, per README.
struct Asked {
  std::set<std::string> paths;
  std::map<std::string, std::set<std::string>> choices;

  void add(const std::set<std::string>& p) { paths.insert(p.begin(), p.end()); }
  void add(const std::map<std::string, std::set<std::string>>& c) {
    for (const auto& [k, v] : c) choices[k].insert(v.begin(), v.end());
  }
  /// A path with a longer path under it is a table; "t[]" when its children are array items.
  void split(std::set<std::string>& keys, std::set<std::string>& tables) const {
    for (const std::string& p : paths) {
      bool table = false, array = false;
      for (const std::string& q : paths) {
        if (q.rfind(p + ".", 0) == 0) table = true;
        if (q.rfind(p + "[].", 0) == 0) table = array = true;
      }
      if (table)
        tables.insert(array ? p + "[]" : p);
      else
        keys.insert(p);
    }
  }
};

// Branches the cases of cases/ do not take. Each probe loads without a problem.
const char* kPilePrologue = R"(
[case]
name = "probe"
[pile]
[[pile.sections]]
length_m = 10.0
diameter_m = 1.0
youngs_modulus_Pa = 2e11
wall_thickness_m = 0.02
)";

const char* kProbeAllModels = R"(
[head]
condition = "rotational_spring"
rotational_stiffness_Nm_rad = 1e8
[soil]
p_multiplier_depth_m = [0.0, 5.0]
p_multiplier = [1.0, 0.8]
[[soil.layers]]
top_m = 0.0
bottom_m = 1.0
model = "linear"
modulus_N_m2 = 1e6
[[soil.layers]]
top_m = 1.0
bottom_m = 2.0
model = "api_sand"
friction_angle_deg = 35
unit_weight_N_m3 = 10e3
[[soil.layers]]
top_m = 2.0
bottom_m = 3.0
model = "reese_sand"
friction_angle_deg = 35
unit_weight_N_m3 = 10e3
[[soil.layers]]
top_m = 3.0
bottom_m = 4.0
model = "matlock_clay"
undrained_strength_Pa = 50e3
unit_weight_N_m3 = 8e3
[[soil.layers]]
top_m = 4.0
bottom_m = 5.0
model = "table"
y_m = [0.0, 0.01]
p_N_m = [0.0, 1e4]
[[soil.layers]]
top_m = 5.0
bottom_m = 10.0
model = "gravel_fitted"
gravel = "custom"
gradation = "inhomogeneous"
d_min_mm = 5
d_max_mm = 32
porosity = 0.4
unit_weight_N_m3 = 15e3
[loading]
head_shear_N = [1e3, 2e3]
head_moment_Nm = [0.0, 0.0]
[[loading.distributed]]
from_z_m = 0.0
to_z_m = 1.0
q_N_m = 100.0
)";

const char* kProbeRampArm = R"(
[soil]
[[soil.layers]]
top_m = 0.0
bottom_m = 10.0
model = "gravel_fitted"
gravel = "126"
[loading]
max_head_shear_N = 2e3
steps = 4
moment_arm_m = 1.0
)";

// The two forms of displacement control, on one linear soil.
const std::string kLinearSoil = R"(
[soil]
[[soil.layers]]
top_m = 0.0
bottom_m = 10.0
model = "linear"
modulus_gradient_N_m3 = 1e6
)";
const std::string kProbeDisplacementList =
    kLinearSoil + "[loading]\ncontrol = \"displacement\"\nhead_deflection_m = [0.001, 0.002]\n";
const std::string kProbeDisplacementRamp =
    kLinearSoil + "[loading]\ncontrol = \"displacement\"\nmax_head_deflection_m = 0.01\nsteps = 5\n";

const char* kProbeCustomGravelCalibration = R"(
[case]
name = "probe_cells"
kind = "triaxial"
[gravel]
name = "custom"
label = "probe gravel"
d_min_mm = 10
d_max_mm = 12
friction = 0.3
exponent_a = 1.2
table_stress_Pa = [50e3, 100e3]
table_kn_N_m = [4e5, 1e6]
[triaxial]
size_m = 0.1
confining_Pa = [50e3, 100e3]
[calibration]
target_modulus_Pa = [50e6, 80e6]
target_peak_deviator_Pa = [150e3, 300e3]
)";

struct Recorded {
  Asked pile;   ///< load_case_file's own keys (kinds pile and hybrid)
  Asked cells;  ///< load_cell_case_file's keys (kinds py_cell and triaxial, and hybrid cell cases)
};

/// Keys of one load, the file's own to `own`, those of the files it loads to `nested`.
template <class Load>
void record(const std::string& name, Asked& own, Asked& nested, Load load) {
  KeyRecorder rec;
  const auto report = load();
  INFO(name << ":\n" << report.str());
  CHECK(report.ok());
  for (const auto& [file, keys] : rec.keys) (file == name ? own : nested).add(keys);
  for (const auto& [file, c] : rec.choices) (file == name ? own : nested).add(c);
}

Recorded record_all() {
  Recorded r;
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(kCases))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 10);
  for (const fs::path& f : files) {
    const std::string kind = peek_case_kind(f);
    if (kind == "pile" || kind == "hybrid" || kind == "full_dem_pile")
      record(f.string(), r.pile, r.cells, [&] { return load_case_file(f).report; });
    else
      record(f.string(), r.cells, r.pile, [&] { return load_cell_case_file(f).report; });
  }
  int k = 0;
  for (const std::string& body :
       {std::string(kProbeAllModels), std::string(kProbeRampArm), kProbeDisplacementList, kProbeDisplacementRamp}) {
    const std::string name = "probe_" + std::to_string(k++) + ".toml";
    record(name, r.pile, r.cells,
           [&] { return load_case_string(kPilePrologue + body, name).report; });
  }
  {  // the full 3-D DEM pile with a custom gravel (the [gravel] keys of the custom branch)
    std::ifstream in(kCases / "full_dem_small" / "case.toml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string t = ss.str();
    const std::string from = "name = \"126\"\ngrain_multiplier = 2.0\n";
    REQUIRE(t.find(from) != std::string::npos);
    t.replace(t.find(from), from.size(),
              "name = \"custom\"\nlabel = \"probe\"\nd_min_mm = 25\nd_max_mm = 32\nfriction = 0.25\n"
              "exponent_a = 1.33\ntable_stress_Pa = [50e3]\ntable_kn_N_m = [8e5]\n");
    record("probe_full_dem.toml", r.pile, r.cells, [&] { return load_case_string(t, "probe_full_dem.toml").report; });
  }
  record("probe_cells.toml", r.cells, r.pile, [&] {
    return load_cell_case_string(kProbeCustomGravelCalibration, "probe_cells.toml").report;
  });
  return r;
}

void check_part(const std::map<std::string, Documented>& parts, const std::string& part,
                const Asked& asked) {
  INFO("cases/README.md, part \"" << part << "\"");
  REQUIRE(parts.count(part) == 1);
  const Documented& doc = parts.at(part);
  std::set<std::string> keys, tables;
  asked.split(keys, tables);
  for (const std::string& k : keys) {
    INFO("the loader knows `" << k << "`, which the README does not document");
    CHECK(doc.keys.count(k) == 1);
  }
  for (const std::string& k : doc.keys) {
    INFO("the README documents `" << k << "`, which the loader does not know (it refuses it)");
    CHECK(keys.count(k) == 1);
  }
  for (const std::string& t : tables) {
    INFO("the loader reads the table [" << t << "], which has no heading in the README");
    CHECK(doc.tables.count(t) == 1);
  }
  for (const std::string& t : doc.tables) {
    INFO("the README has a heading for [" << t << "], which the loader does not read");
    CHECK(tables.count(t) == 1);
  }
  for (const auto& [k, values] : asked.choices) {
    const auto row = doc.row.find(k);
    if (row == doc.row.end()) continue;  // reported above
    for (const std::string& v : values) {
      INFO("`" << k << "` allows \"" << v << "\", which its README row does not name");
      CHECK((row->second.find("\"" + v + "\"") != std::string::npos ||
             row->second.find("`" + v + "`") != std::string::npos));
    }
  }
}

}  // namespace

TEST_CASE("cases/README.md documents exactly the loaders' keys", "[coupling][docs]") {
  const Recorded r = record_all();
  REQUIRE(r.pile.paths.count("hybrid.scheme") == 1);     // the recorder sees the loaders
  REQUIRE(r.cells.paths.count("push.y_max_m") == 1);
  const auto parts = parse_readme(kCases / "README.md");
  check_part(parts, "Schema of kinds pile, hybrid and full_dem_pile", r.pile);
  check_part(parts, "Schema of kinds py_cell and triaxial", r.cells);
}

TEST_CASE("the README check itself: an undocumented key and a stray documented key fail", "[coupling][docs]") {
  // The parser on a README with one key too few and one too many, against a real load.
  const fs::path dir = dembeam::test::scratch_path("docs_check");
  fs::create_directories(dir);
  const fs::path md = dir / "README.md";
  {
    std::ofstream o(md);
    o << "# x\n\n## Part\n\n### `[solver]`\n| key | default | rule |\n|---|---|---|\n"
         "| `residual_tolerance`, `step_tolerance` | 1e-10 | |\n| `max_iterations` | 50 | |\n"
         "| `max_cutbacks` | 10 | |\n| `line_search` | true | |\n| `not_a_key` | 0 | |\n"
         "## Outputs\n| `ignored` | outside a table section |\n";
  }
  const auto parts = parse_readme(md);
  REQUIRE(parts.count("Part") == 1);
  const Documented& d = parts.at("Part");
  CHECK(d.tables == std::set<std::string>{"solver"});
  CHECK(d.keys == std::set<std::string>{"solver.residual_tolerance", "solver.step_tolerance",
                                        "solver.max_iterations", "solver.max_cutbacks",
                                        "solver.line_search", "solver.not_a_key"});
  Asked asked;
  {
    KeyRecorder rec;
    const CaseLoad l = load_case_string(std::string(kPilePrologue) + kProbeDisplacementList, "p.toml");
    REQUIRE(l.report.ok());
    asked.add(rec.keys.at("p.toml"));
  }
  std::set<std::string> keys, tables;
  asked.split(keys, tables);
  std::set<std::string> solver;
  for (const std::string& k : keys)
    if (k.rfind("solver.", 0) == 0) solver.insert(k);
  // the loader knows max_deflection_m (undocumented here) and not not_a_key (documented here)
  CHECK(solver.count("solver.max_deflection_m") == 1);
  CHECK(d.keys.count("solver.max_deflection_m") == 0);
  CHECK(solver.count("solver.not_a_key") == 0);
  CHECK(tables.count("pile.sections[]") == 1);
  CHECK(tables.count("soil.layers[]") == 1);
  fs::remove_all(dir);
}
