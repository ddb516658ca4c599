// Cell case schema: one place maps the TOML of a triaxial or pile-segment cell case
// onto the typed dem specs and checks every rule (core/toml_reader.hpp collects the problems).
#include "coupling/schema/cell_case_loader.hpp"

#include <cctype>
#include <cmath>
#include <sstream>

#include "core/output_dir.hpp"
#include "core/table_writer.hpp"

namespace dembeam::coupling {
namespace {

std::string fmt(double v) { return format_double(v); }
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::vector<std::string> kDistributions = {"uniform_by_volume", "uniform_by_number"};
const std::vector<std::string> kTopPressures = {"overburden", "calibrated_50kPa"};
const std::vector<std::string> kCoarseGrainingLaws = {"scaled_stiffness", "constant_stiffness"};
const std::vector<std::string> kRollingModels = {"elastic_plastic", "constant_torque"};
const std::vector<std::string> kSizeCorrections = {"none", "eq3"};

bool increasing(const std::vector<double>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1])) return false;
  return true;
}

// ---- [gravel] -------------------------------------------------------------------------------
void read_gravel(TomlSection g, std::string& preset, dem::GravelSpec& gs, dem::SizeDistribution& dist,
                 double& mult, SizeCorrectionLaw* size_correction) {
  preset = g.choice_or("name", {"126", "532", "custom"}, "126");
  const bool custom = preset == "custom";
  if (!custom) gs = dem::named_gravel(preset);
  // the rules of the numbers are GravelSpec::validate's (report_gravel_problems)
  auto num = [&](const char* key, double def) { return custom ? g.number(key) : g.number_or(key, def); };
  gs.name = custom ? g.string_or("label", "custom") : preset;
  if (!custom && g.has("label")) g.problem("label", "", "only used with name = \"custom\"");
  gs.d_min = num("d_min_mm", gs.d_min * 1e3) * 1e-3;
  gs.d_max = num("d_max_mm", gs.d_max * 1e3) * 1e-3;
  gs.friction = num("friction", gs.friction);
  gs.density = g.number_or("density_kg_m3", gs.density);
  gs.exponent = num("exponent_a", gs.exponent);
  const bool has_p = g.has("table_stress_Pa"), has_k = g.has("table_kn_N_m");
  if (custom || has_p || has_k) {
    if (has_p != has_k)
      g.problem(has_p ? "table_kn_N_m" : "table_stress_Pa", "",
                "table_stress_Pa and table_kn_N_m go together (seed Table 1: kn = ks at each "
                "calibrated confining stress)");
    if (custom && !has_p)
      g.problem("table_stress_Pa", "", "required key is missing (a custom gravel needs its "
                                       "calibrated stiffness table)");
    std::vector<double> p = g.numbers("table_stress_Pa");
    std::vector<double> k = g.numbers("table_kn_N_m");
    if (has_p && has_k) {
      gs.table_p = p;
      gs.table_k = k;
    }
  }
  std::string d = g.choice_or("distribution", kDistributions, "uniform_by_volume");
  dist = d == "uniform_by_number" ? dem::SizeDistribution::kUniformByNumber
                                  : dem::SizeDistribution::kUniformByVolume;
  mult = g.number_or("grain_multiplier", 1.0, in_closed(0.1, 20.0));
  const std::string law = g.choice_or("coarse_graining", kCoarseGrainingLaws, "scaled_stiffness");
  gs.coarse_graining = law == "constant_stiffness" ? dem::CoarseGraining::kConstantStiffness
                                                   : dem::CoarseGraining::kScaledStiffness;
  gs.rolling_friction = g.number_or("rolling_friction", 0.0);
  const std::string rm = g.choice_or("rolling_model", kRollingModels, "elastic_plastic");
  gs.rolling_model = rm == "constant_torque" ? dem::RollingModel::kConstantTorque
                                             : dem::RollingModel::kElasticPlastic;
  gs.rolling_damping = g.number_or("rolling_damping", 0.0);
  if (size_correction) {
    const std::string sc = g.choice_or("size_correction", kSizeCorrections, "none");
    *size_correction = sc == "eq3" ? SizeCorrectionLaw::kEq3 : SizeCorrectionLaw::kNone;
    if (*size_correction == SizeCorrectionLaw::kEq3 && custom)
      g.problem("size_correction", "\"eq3\"",
                "needs name = \"126\" or \"532\" (Eq 3's coefficients belong to those gradations)");
  }  // else (the full 3-D DEM pile) the key is unknown: finish() says so
  g.finish();
}

}  // namespace

void read_gravel_table(TomlSection g, std::string& preset, dem::GravelSpec& gravel,
                       dem::SizeDistribution& distribution, double& grain_multiplier,
                       SizeCorrectionLaw* size_correction) {
  read_gravel(std::move(g), preset, gravel, distribution, grain_multiplier, size_correction);
}

void report_gravel_problem(TomlSection& g, const std::string& field, const Problem& q,
                           const ValidationReport& report) {
  // the [gravel] key of each GravelSpec field, and the file's unit over the spec's
  struct Key {
    const char* field;
    const char* key;
    double scale;
  };
  static const Key keys[] = {{"d_min", "d_min_mm", 1e3},
                             {"d_max", "d_max_mm", 1e3},
                             {"friction", "friction", 1.0},
                             {"density", "density_kg_m3", 1.0},
                             {"exponent", "exponent_a", 1.0},
                             {"rolling_friction", "rolling_friction", 1.0},
                             {"rolling_damping", "rolling_damping", 1.0},
                             {"table_p", "table_stress_Pa", 1.0},
                             {"table_k", "table_kn_N_m", 1.0}};
  std::string key = field;
  std::string value = q.value;
  for (const Key& k : keys)
    if (field == k.field) {
      key = k.key;
      if (k.scale != 1.0) {
        char* end = nullptr;
        const double v = std::strtod(q.value.c_str(), &end);
        if (end && *end == '\0' && !q.value.empty()) value = fmt(v * k.scale);
      }
    }
  if (!report.has("gravel." + key)) g.problem(key, value, q.rule);
}

namespace {

/// The problems of a cell spec's validate() (`prefix` "cell" or "triaxial") on the keys of the
/// file they come from: `<prefix>.gravel.*` and grain_multiplier on [gravel], local_damping and
/// dt_factor on [numerics], depth_m on [cell] depths_m, every other key on [<prefix>]. A key
/// with a problem already (a NaN read, say) keeps that one message.
void report_cell_spec_problems(TomlSection root, const std::vector<Problem>& problems, const std::string& prefix,
                               const ValidationReport& report) {
  TomlSection g = root.section("gravel"), n = root.section("numerics"), own = root.section(prefix);
  for (const Problem& q : problems) {
    if (q.key.rfind(prefix + ".", 0) != 0) continue;
    const std::string key = q.key.substr(prefix.size() + 1);
    if (key.rfind("gravel.", 0) == 0) {
      report_gravel_problem(g, key.substr(7), q, report);
    } else if (key == "grain_multiplier") {
      if (!report.has("gravel." + key)) g.problem(key, q.value, q.rule);
    } else if (key == "local_damping" || key == "dt_factor") {
      if (!report.has("numerics." + key)) n.problem(key, q.value, q.rule);
    } else {
      const std::string file_key = key == "depth_m" ? "depths_m" : key;
      if (!report.has(prefix + "." + file_key)) own.problem(file_key, q.value, q.rule);
    }
  }
}

}  // namespace

namespace {

// ---- [numerics] -----------------------------------------------------------------------------
struct Numerics {
  double local_damping = 0.7, dt_factor = 0.9;
  int threads = 1;
  dem::PackingControl packing;
  dem::ConsolidationControl consolidation;
};

/// [numerics] into a cell spec (dem::TriaxialSpec, dem::PileCellSpec).
template <class CellSpec>
void set_numerics(CellSpec& s, const Numerics& n) {
  s.local_damping = n.local_damping;
  s.dt_factor = n.dt_factor;
  s.threads = n.threads;
  s.packing = n.packing;
  s.consolidation = n.consolidation;
}

}  // namespace

void read_packing_keys(TomlSection& n, dem::PackingControl& packing) {
  packing.initial_scale = n.number_or("packing_initial_scale", packing.initial_scale, in_open(0.1, 1.0));
  packing.stages = static_cast<int>(n.integer_or("packing_stages", packing.stages, 1, 1000));
  packing.steps_per_stage =
      static_cast<int>(n.integer_or("packing_steps_per_stage", packing.steps_per_stage, 1, 10000000));
  packing.relax_steps = static_cast<int>(n.integer_or("packing_relax_steps", packing.relax_steps, 0, 100000000));
  packing.relax_ufr = n.number_or("packing_relax_ufr", packing.relax_ufr, in_open(0.0, 1.0));
  packing.relax_stress_ratio =
      n.number_or("packing_relax_stress_ratio", packing.relax_stress_ratio, NumberRule{[](double x) {
        return x >= 0 && x < 1 ? std::string() : std::string("must be 0 (off) or in (0, 1)"); }});
  packing.friction = n.number_or("packing_friction", packing.friction, NumberRule{[](double x) {
    return x == -1.0 || (x >= 0 && x <= 2) ? std::string() : std::string("must be -1 (the gravel's f) or in [0, 2]"); }});
  packing.control.coarse_fraction =
      n.number_or("packing_coarse_fraction", packing.control.coarse_fraction, NumberRule{[](double x) {
        return x >= 0 && x < 1 ? std::string() : std::string("must be 0 (no coarse search) or in (0, 1)"); }});
}

void write_packing_keys(toml::table& t, const dem::PackingControl& pk) {
  t.insert_or_assign("packing_initial_scale", pk.initial_scale);
  t.insert_or_assign("packing_stages", pk.stages);
  t.insert_or_assign("packing_steps_per_stage", pk.steps_per_stage);
  t.insert_or_assign("packing_relax_steps", pk.relax_steps);
  t.insert_or_assign("packing_relax_ufr", pk.relax_ufr);
  t.insert_or_assign("packing_relax_stress_ratio", pk.relax_stress_ratio);
  t.insert_or_assign("packing_friction", pk.friction);
  t.insert_or_assign("packing_coarse_fraction", pk.control.coarse_fraction);
}

namespace {

void read_numerics(TomlSection n, Numerics& v, bool triaxial) {
  // local_damping and dt_factor: the cell spec's rules (report_cell_spec_problems)
  v.local_damping = n.number_or("local_damping", v.local_damping);
  v.dt_factor = n.number_or("dt_factor", v.dt_factor);
  v.threads = static_cast<int>(n.integer_or("threads", v.threads, 0, 256));
  read_packing_keys(n, v.packing);
  v.consolidation.stress_tolerance =
      n.number_or("consolidation_stress_tolerance", v.consolidation.stress_tolerance, in_open(0.0, 0.5));
  v.consolidation.ufr_tolerance =
      n.number_or("consolidation_ufr", v.consolidation.ufr_tolerance, in_open(0.0, 1.0));
  v.consolidation.max_steps =
      n.integer_or("consolidation_max_steps", v.consolidation.max_steps, 100, 1000000000L);
  v.consolidation.pile_force_tolerance = n.number_or(
      "consolidation_pile_force_tolerance", v.consolidation.pile_force_tolerance, in_open(0.0, 0.5));
  // the pile-segment cell stops at stress + kinetic energy, the triaxial at held equilibrium
  const std::string crit = n.choice_or("consolidation_criterion", {"energy", "equilibrium"},
                                       triaxial ? "equilibrium" : "energy");
  v.consolidation.criterion =
      crit == "energy" ? dem::ConsolidationCriterion::kEnergy : dem::ConsolidationCriterion::kEquilibrium;
  v.consolidation.kinetic_energy_ratio = n.number_or(
      "consolidation_kinetic_energy_ratio", v.consolidation.kinetic_energy_ratio, in_open(0.0, 1.0));
  if (!triaxial) {  // the pile-segment cell's consolidation at depth (a triaxial case: unknown key)
    const std::string servo = n.choice_or("consolidation_servo", {"pfc", "adaptive"}, "pfc");
    v.consolidation.servo = servo == "adaptive" ? dem::ConsolidationServo::kAdaptive : dem::ConsolidationServo::kPfc;
  }
  n.finish();
}

// ---- [triaxial] / [calibration] -------------------------------------------------------------
void read_triaxial(TomlSection t, dem::TriaxialSpec& s) {
  // the rules of these numbers are TriaxialSpec::validate's (report_cell_spec_problems)
  s.size_m = t.number_or("size_m", s.size_m);
  s.porosity = t.number_or("porosity", s.porosity);
  if (t.has("confining_Pa")) s.confining_Pa = t.numbers("confining_Pa");
  s.kn_N_m = t.numbers("kn_N_m");
  s.friction = t.number_or("friction", -1.0);
  s.inertial_number = t.number_or("inertial_number", s.inertial_number);
  s.max_axial_strain = t.number_or("max_axial_strain", s.max_axial_strain);
  s.modulus_strain = t.number_or("modulus_strain", s.modulus_strain);
  s.samples = static_cast<int>(t.integer_or("samples", s.samples, 10, 1000000));
  t.finish();
}

void read_calibration(TomlSection c, CellCalibrationSpec& cal, std::size_t n_confining) {
  cal.enabled = true;
  cal.target_modulus_Pa = c.numbers("target_modulus_Pa", positive());
  if (!c.has("target_modulus_Pa"))
    c.problem("target_modulus_Pa", "", "required key is missing (one target initial modulus per "
                                       "confining stress)");
  else if (cal.target_modulus_Pa.size() != n_confining)
    c.problem("target_modulus_Pa", std::to_string(cal.target_modulus_Pa.size()) + " values",
              "must have one value per confining stress (" + std::to_string(n_confining) + ")");
  cal.target_peak_deviator_Pa = c.numbers("target_peak_deviator_Pa", non_negative());
  if (c.has("target_peak_deviator_Pa") && cal.target_peak_deviator_Pa.size() != n_confining)
    c.problem("target_peak_deviator_Pa", std::to_string(cal.target_peak_deviator_Pa.size()) + " values",
              "must have one value per confining stress (" + std::to_string(n_confining) + ")");
  cal.target_peak_friction_angle_deg = c.numbers("target_peak_friction_angle_deg", in_open(0.0, 90.0));
  if (c.has("target_peak_friction_angle_deg")) {
    if (c.has("target_peak_deviator_Pa"))
      c.problem("target_peak_friction_angle_deg", "",
                "give either target_peak_deviator_Pa or target_peak_friction_angle_deg, not both");
    else if (cal.target_peak_friction_angle_deg.size() != n_confining)
      c.problem("target_peak_friction_angle_deg",
                std::to_string(cal.target_peak_friction_angle_deg.size()) + " values",
                "must have one value per confining stress (" + std::to_string(n_confining) + ")");
  }
  auto& k = cal.control;
  const std::string adjust =
      c.choice_or("adjust", {"friction", "rolling_friction", "friction_and_rolling"}, "friction");
  k.adjust = adjust == "rolling_friction"       ? dem::StrengthParameter::kRollingFriction
             : adjust == "friction_and_rolling" ? dem::StrengthParameter::kFrictionAndRolling
                                                : dem::StrengthParameter::kFriction;
  const std::string modulus = c.choice_or("modulus", {"initial", "secant_50"}, "initial");
  k.modulus = modulus == "secant_50" ? dem::ModulusMeasure::kSecant50 : dem::ModulusMeasure::kInitial;
  k.friction_max = c.number_or("friction_max", k.friction_max, NumberRule{[](double x) {
    return x > 0 && x <= 2 ? std::string() : std::string("must be in (0, 2]"); }});
  k.rolling_max = c.number_or("rolling_max", k.rolling_max, NumberRule{[](double x) {
    return x > 0 && x <= 1 ? std::string() : std::string("must be in (0, 1]"); }});
  k.rolling_start = c.number_or("rolling_start", -1.0, NumberRule{[](double x) {
    return x == -1.0 || (x > 0 && x <= 1) ? std::string() : std::string("must be -1 (the gravel's μ_r) or in (0, 1]"); }});
  k.max_iterations = static_cast<int>(c.integer_or("max_iterations", k.max_iterations, 1, 100));
  k.tolerance = c.number_or("tolerance", k.tolerance, in_open(0.0, 1.0));
  k.kn_start_N_m = c.number_or("kn_start_N_m", 0.0, non_negative());
  k.friction_start = c.number_or("friction_start", -1.0, NumberRule{[](double x) {
    return x == -1.0 || (x > 0 && x <= 2) ? std::string() : std::string("must be -1 (the gravel's f) or in (0, 2]"); }});
  c.finish();
}

// ---- [cell] / [push] ------------------------------------------------------------------------
void read_cell(TomlSection c, dem::PileCellSpec& s, std::vector<double>& depths) {
  // the rules of these numbers are PileCellSpec::validate's (report_cell_spec_problems, at
  // every depth)
  s.pile_diameter_m = c.number_or("pile_diameter_m", s.pile_diameter_m);
  s.front_m = c.number_or("front_m", s.front_m);
  s.side_m = c.number_or("side_m", s.side_m);
  s.behind_m = c.number_or("behind_m", s.behind_m);
  s.height_m = c.number_or("height_m", s.height_m);
  s.half_symmetry = c.boolean_or("half_symmetry", false);
  s.porosity = c.number_or("porosity", s.porosity);
  depths = c.numbers("depths_m");
  if (!c.has("depths_m")) c.problem("depths_m", "", "required key is missing (depths H of the cells, m)");
  else if (depths.empty()) c.problem("depths_m", "[]", "needs at least one depth");
  else if (!increasing(depths)) c.problem("depths_m", "", "depths must be strictly increasing");
  std::string tp = c.choice_or("top_pressure", kTopPressures, "overburden");
  s.top_pressure = tp == "calibrated_50kPa" ? dem::TopPressure::kCalibrated50 : dem::TopPressure::kOverburden;
  s.unit_weight_N_m3 = c.number_or("unit_weight_N_m3", 0.0);
  s.k0 = c.number_or("k0", s.k0);
  s.packing_stress_Pa = c.number_or("packing_stress_Pa", s.packing_stress_Pa);
  s.stiffness_stress_Pa = c.number_or("stiffness_stress_Pa", 0.0);
  s.pile_friction = c.number_or("pile_friction", -1.0);
  s.pile_servo = c.boolean_or("pile_servo", true);
  s.lateral_wall_friction = c.number_or("lateral_wall_friction", -1.0);
  s.wall_zone_m = c.number_or("wall_zone_m", 0.0);
  // the rules of the consolidated control's numbers are the spec's (PileCellSpec::validate)
  const std::string state = c.choice_or("porosity_target_state", {"packed", "consolidated"}, "packed");
  s.porosity_target.state =
      state == "consolidated" ? dem::PorosityTargetState::kConsolidated : dem::PorosityTargetState::kPacked;
  s.porosity_target.tolerance = c.number_or("consolidated_porosity_tolerance", s.porosity_target.tolerance);
  s.porosity_target.max_trials = static_cast<int>(
      c.integer_or("consolidated_porosity_trials", s.porosity_target.max_trials, 2, 20));
  // the porosity target per depth: two arrays of one length (rules: PileCellSpec::validate)
  const std::vector<double> pz = c.numbers("porosity_profile_depths_m"), pn = c.numbers("porosity_profile");
  if (pz.size() != pn.size())
    c.problem(pz.empty() ? "porosity_profile" : "porosity_profile_depths_m", std::to_string(pz.size()),
              "porosity_profile_depths_m and porosity_profile need the same number of values (" +
                  std::to_string(pz.size()) + " and " + std::to_string(pn.size()) + " given)");
  else
    for (std::size_t i = 0; i < pz.size(); ++i) s.porosity_profile.push_back({pz[i], pn[i]});
  // without a depth (a packing's report, a surface block's default target): the shallowest value
  if (!s.porosity_profile.empty() && !c.has("porosity")) s.porosity = s.porosity_profile.front()[1];
  if (!s.porosity_profile.empty() && c.has("porosity"))
    c.problem("porosity", format_double(s.porosity),
              "give either porosity or porosity_profile (the target at each depth), not both");
  if (state == "consolidated" && depths.size() > 1)
    c.problem("porosity_target_state", "consolidated",
              "needs one depth in depths_m (" + std::to_string(depths.size()) +
                  " given): the packing is made for the consolidation at that depth");
  c.finish();
}

void read_push(TomlSection p, PushCurveSpec& s) {
  s.y_max_m = p.number_or("y_max_m", s.y_max_m, positive());
  s.sample_every_m = p.number_or("sample_every_m", s.sample_every_m, positive());
  if (std::isfinite(s.y_max_m) && std::isfinite(s.sample_every_m) && !(s.sample_every_m <= s.y_max_m))
    p.problem("sample_every_m", fmt(s.sample_every_m), "must be <= y_max_m (" + fmt(s.y_max_m) + ")");
  s.control.inertial_number_max = p.number_or("inertial_number_max", s.control.inertial_number_max, in_open(0.0, 0.1));
  s.control.velocity_m_s = p.number_or("velocity_m_s", 0.0, non_negative());
  s.control.relax = p.boolean_or("relax", false);
  s.control.relax_ufr = p.number_or("relax_ufr", s.control.relax_ufr, in_open(0.0, 1.0));
  s.control.relax_max_steps = p.integer_or("relax_max_steps", s.control.relax_max_steps, 0, 1000000000L);
  s.k_window_m = p.number_or("k_window_m", s.k_window_m, positive());
  if (std::isfinite(s.k_window_m) && std::isfinite(s.sample_every_m) && s.k_window_m < s.sample_every_m)
    p.problem("k_window_m", fmt(s.k_window_m),
              "must be >= sample_every_m (" + fmt(s.sample_every_m) + "): the K fit needs samples");
  s.pu_band_m = p.number_or("pu_band_m", s.pu_band_m, non_negative());
  if (std::isfinite(s.pu_band_m) && std::isfinite(s.y_max_m) && !(s.pu_band_m < s.y_max_m))
    p.problem("pu_band_m", fmt(s.pu_band_m), "must be < y_max_m (" + fmt(s.y_max_m) + ")");
  s.checkpoint_every = static_cast<int>(p.integer_or("checkpoint_every", s.checkpoint_every, 0, 1000000));
  p.finish();
}

void unused_section(TomlSection root, const char* key, const char* kind) {
  if (root.has(key)) root.problem(key, "", std::string("section not used with kind = \"") + kind + "\"");
}

CellCaseLoad load_document(TomlDocument& doc) {
  CellCaseLoad out;
  if (doc.parsed()) {
    CellCaseSpec spec;
    TomlSection root = doc.root();
    TomlSection c = root.section("case", true);
    spec.name = c.string("name");
    if (c.present()) {
      const std::string rule = case_name_problem(spec.name);  // one rule (core/output_dir)
      if (!rule.empty()) c.problem("name", '"' + spec.name + '"', rule);
    }
    spec.question = c.string_or("question", "");
    std::string kind = c.choice("kind", {"triaxial", "py_cell"});
    spec.kind = kind == "py_cell" ? CellCaseKind::kPyCell : CellCaseKind::kTriaxial;
    spec.seed = static_cast<std::uint64_t>(c.integer_or("seed", 1, 0, 1L << 62));
    c.finish();

    dem::GravelSpec gravel = dem::named_gravel("126");
    dem::SizeDistribution dist = dem::SizeDistribution::kUniformByVolume;
    double mult = 1.0;
    read_gravel_table(root.section("gravel"), spec.gravel_preset, gravel, dist, mult, &spec.size_correction);
    if (kind == "triaxial" && spec.size_correction != SizeCorrectionLaw::kNone)
      root.section("gravel").problem("size_correction", "\"" + to_string(spec.size_correction) + "\"",
                                     "only used with kind = \"py_cell\" (it maps p-y curves)");
    Numerics num;
    read_numerics(root.section("numerics"), num, kind == "triaxial");
    TomlSection o = root.section("output");
    spec.output.plots = o.boolean_or("plots", true);
    spec.output.vtk = o.boolean_or("vtk", true);
    spec.output.vtk_every = static_cast<int>(o.integer_or("vtk_every", 0, 0, 1000000));
    o.finish();

    if (kind == "triaxial") {
      auto& t = spec.triaxial;
      t.gravel = gravel;
      t.distribution = dist;
      t.grain_multiplier = mult;
      read_triaxial(root.section("triaxial"), t);
      if (root.has("calibration")) {
        read_calibration(root.section("calibration"), spec.calibration, t.confining_Pa.size());
        auto& cal = spec.calibration;
        if (cal.target_peak_friction_angle_deg.size() == t.confining_Pa.size()) {
          cal.target_peak_deviator_Pa.clear();
          for (std::size_t i = 0; i < t.confining_Pa.size(); ++i)
            cal.target_peak_deviator_Pa.push_back(
                dem::peak_deviator_of_angle(t.confining_Pa[i], cal.target_peak_friction_angle_deg[i]));
        }
      }
      set_numerics(t, num);
      report_cell_spec_problems(root, t.validate("triaxial"), "triaxial", doc.report());
      unused_section(root, "cell", "triaxial");
      unused_section(root, "push", "triaxial");
    } else if (kind == "py_cell") {
      auto& s = spec.cell;
      s.gravel = gravel;
      s.distribution = dist;
      s.grain_multiplier = mult;
      read_cell(root.section("cell"), s, spec.depths_m);
      read_push(root.section("push"), spec.push);
      set_numerics(s, num);
      // the spec's rules at every depth (its depth-dependent ones included); depth_m = the first
      for (auto d = spec.depths_m.rbegin(); d != spec.depths_m.rend(); ++d) {
        s.depth_m = *d;
        report_cell_spec_problems(root, s.validate("cell"), "cell", doc.report());
      }
      if (spec.depths_m.empty()) report_cell_spec_problems(root, s.validate("cell"), "cell", doc.report());
      unused_section(root, "triaxial", "py_cell");
      unused_section(root, "calibration", "py_cell");
    }
    spec.limits = read_limits(root.section("limits"));
    // the estimates, on a spec whose every rule holds (no NaN): nothing is allocated
    if (doc.report().ok()) {
      CostEstimate e = kind == "triaxial"
                           ? estimate_triaxial(spec.triaxial)
                           : estimate_cells(spec.cell, spec.depths_m, spec.push.y_max_m, spec.push.control, 1);
      // rows of the curves: samples × depths (py_cell), samples × confining stresses (triaxial)
      const double samples = kind == "triaxial" ? spec.triaxial.samples
                                                : std::ceil(spec.push.y_max_m / spec.push.sample_every_m - 1e-9);
      const double curves = kind == "triaxial" ? spec.triaxial.confining_Pa.size() : spec.depths_m.size();
      e.output_rows = samples * curves;
      e.rows_basis = format_double(samples) + " samples x " + format_double(curves) +
                     (kind == "triaxial" ? " confining stresses" : " depths");
      check_limits(root.section("limits"), spec.limits, e);
    }
    root.finish();
    if (doc.report().ok()) out.spec = std::move(spec);
  }
  out.report = doc.report();
  return out;
}

}  // namespace

CellCaseLoad load_cell_case_file(const std::filesystem::path& file) {
  auto doc = TomlDocument::load_file(file);
  return load_document(*doc);
}

CellCaseLoad load_cell_case_string(const std::string& text, const std::string& name) {
  auto doc = TomlDocument::load_string(text, name);
  return load_document(*doc);
}

std::string to_string(CellCaseKind k) { return k == CellCaseKind::kPyCell ? "py_cell" : "triaxial"; }
std::string to_string(dem::SizeDistribution d) {
  return d == dem::SizeDistribution::kUniformByNumber ? "uniform_by_number" : "uniform_by_volume";
}
std::string to_string(dem::CoarseGraining c) {
  return c == dem::CoarseGraining::kConstantStiffness ? "constant_stiffness" : "scaled_stiffness";
}
std::string to_string(dem::TopPressure t) {
  return t == dem::TopPressure::kCalibrated50 ? "calibrated_50kPa" : "overburden";
}
std::string to_string(dem::StrengthParameter a) {
  switch (a) {
    case dem::StrengthParameter::kRollingFriction: return "rolling_friction";
    case dem::StrengthParameter::kFrictionAndRolling: return "friction_and_rolling";
    case dem::StrengthParameter::kFriction: break;
  }
  return "friction";
}
std::string to_string(dem::CalibrationOutcome o) {
  switch (o) {
    case dem::CalibrationOutcome::kConverged: return "converged";
    case dem::CalibrationOutcome::kNotConverged: return "not_converged";
    case dem::CalibrationOutcome::kAboveReach: return "above_reach";
    case dem::CalibrationOutcome::kBelowReach: return "below_reach";
    case dem::CalibrationOutcome::kFailed: break;
  }
  return "failed";
}

// ---- resolved TOML --------------------------------------------------------------------------
namespace {
toml::array arr(const std::vector<double>& v) {
  toml::array a;
  for (double x : v) a.push_back(x);
  return a;
}
}  // namespace

toml::table gravel_table_toml(const std::string& preset, const dem::GravelSpec& g, dem::SizeDistribution distribution,
                              double grain_multiplier, const SizeCorrectionLaw* size_correction) {
  toml::table gt{{"name", preset},
                 {"d_min_mm", g.d_min * 1e3},
                 {"d_max_mm", g.d_max * 1e3},
                 {"friction", g.friction},
                 {"density_kg_m3", g.density},
                 {"exponent_a", g.exponent},
                 {"table_stress_Pa", arr(g.table_p)},
                 {"table_kn_N_m", arr(g.table_k)},
                 {"distribution", to_string(distribution)},
                 {"grain_multiplier", grain_multiplier},
                 {"coarse_graining", to_string(g.coarse_graining)},
                 {"rolling_friction", g.rolling_friction},
                 {"rolling_model", g.rolling_model == dem::RollingModel::kConstantTorque
                                       ? "constant_torque" : "elastic_plastic"},
                 {"rolling_damping", g.rolling_damping}};
  if (preset == "custom") gt.insert_or_assign("label", g.name);
  if (size_correction) gt.insert_or_assign("size_correction", to_string(*size_correction));
  return gt;
}

std::string resolved_cell_case_toml(const CellCaseSpec& spec) {
  toml::table root;
  root.insert_or_assign("case", toml::table{{"name", spec.name},
                                            {"question", spec.question},
                                            {"kind", to_string(spec.kind)},
                                            {"seed", static_cast<std::int64_t>(spec.seed)}});
  const bool tri = spec.kind == CellCaseKind::kTriaxial;
  root.insert_or_assign("gravel", gravel_table_toml(spec.gravel_preset, tri ? spec.triaxial.gravel : spec.cell.gravel,
                                                    tri ? spec.triaxial.distribution : spec.cell.distribution,
                                                    tri ? spec.triaxial.grain_multiplier : spec.cell.grain_multiplier,
                                                    &spec.size_correction));
  const dem::PackingControl& pk = tri ? spec.triaxial.packing : spec.cell.packing;
  const dem::ConsolidationControl& cc = tri ? spec.triaxial.consolidation : spec.cell.consolidation;
  toml::table num{{"local_damping", tri ? spec.triaxial.local_damping : spec.cell.local_damping},
                  {"dt_factor", tri ? spec.triaxial.dt_factor : spec.cell.dt_factor},
                  {"threads", tri ? spec.triaxial.threads : spec.cell.threads},
                  {"consolidation_stress_tolerance", cc.stress_tolerance},
                  {"consolidation_ufr", cc.ufr_tolerance},
                  {"consolidation_max_steps", static_cast<std::int64_t>(cc.max_steps)},
                  {"consolidation_pile_force_tolerance", cc.pile_force_tolerance},
                  {"consolidation_criterion",
                   cc.criterion == dem::ConsolidationCriterion::kEnergy ? "energy" : "equilibrium"},
                  {"consolidation_kinetic_energy_ratio", cc.kinetic_energy_ratio}};
  write_packing_keys(num, pk);
  // written only when set, so that a case without it resolves (and caches) as before
  if (cc.servo != dem::ConsolidationServo::kPfc) num.insert_or_assign("consolidation_servo", "adaptive");
  root.insert_or_assign("numerics", std::move(num));
  if (tri) {
    const auto& t = spec.triaxial;
    toml::table tt{{"size_m", t.size_m},
                   {"porosity", t.porosity},
                   {"confining_Pa", arr(t.confining_Pa)},
                   {"friction", t.friction},
                   {"inertial_number", t.inertial_number},
                   {"max_axial_strain", t.max_axial_strain},
                   {"modulus_strain", t.modulus_strain},
                   {"samples", t.samples}};
    if (!t.kn_N_m.empty()) tt.insert_or_assign("kn_N_m", arr(t.kn_N_m));
    root.insert_or_assign("triaxial", std::move(tt));
    if (spec.calibration.enabled) {
      const auto& c = spec.calibration;
      toml::table ct{{"target_modulus_Pa", arr(c.target_modulus_Pa)},
                     {"max_iterations", c.control.max_iterations},
                     {"tolerance", c.control.tolerance},
                     {"kn_start_N_m", c.control.kn_start_N_m},
                     {"friction_start", c.control.friction_start},
                     {"adjust", to_string(c.control.adjust)},
                     {"modulus", c.control.modulus == dem::ModulusMeasure::kSecant50 ? "secant_50" : "initial"},
                     {"friction_max", c.control.friction_max},
                     {"rolling_max", c.control.rolling_max},
                     {"rolling_start", c.control.rolling_start}};
      if (!c.target_peak_friction_angle_deg.empty())
        ct.insert_or_assign("target_peak_friction_angle_deg", arr(c.target_peak_friction_angle_deg));
      else if (!c.target_peak_deviator_Pa.empty())
        ct.insert_or_assign("target_peak_deviator_Pa", arr(c.target_peak_deviator_Pa));
      root.insert_or_assign("calibration", std::move(ct));
    }
  } else {
    const auto& s = spec.cell;
    root.insert_or_assign("cell", toml::table{{"pile_diameter_m", s.pile_diameter_m},
                                              {"front_m", s.front_m},
                                              {"side_m", s.side_m},
                                              {"behind_m", s.behind_m},
                                              {"height_m", s.height_m},
                                              {"half_symmetry", s.half_symmetry},
                                              {"porosity", s.porosity},
                                              {"depths_m", arr(spec.depths_m)},
                                              {"top_pressure", to_string(s.top_pressure)},
                                              {"unit_weight_N_m3", s.unit_weight_N_m3},
                                              {"k0", s.k0},
                                              {"packing_stress_Pa", s.packing_stress_Pa},
                                              {"stiffness_stress_Pa", s.stiffness_stress_Pa},
                                              {"pile_friction", s.pile_friction},
                                              {"pile_servo", s.pile_servo},
                                              {"lateral_wall_friction", s.lateral_wall_friction},
                                              {"wall_zone_m", s.wall_zone_m},
                                              {"porosity_target_state",
                                               s.porosity_target.state == dem::PorosityTargetState::kConsolidated
                                                   ? "consolidated" : "packed"},
                                              {"consolidated_porosity_tolerance", s.porosity_target.tolerance},
                                              {"consolidated_porosity_trials", s.porosity_target.max_trials}});
    if (!s.porosity_profile.empty()) {  // written only when given (the case without resolves as before)
      toml::array z, n;
      for (const auto& q : s.porosity_profile) z.push_back(q[0]), n.push_back(q[1]);
      auto* ct = root["cell"].as_table();
      ct->insert_or_assign("porosity_profile_depths_m", std::move(z));
      ct->insert_or_assign("porosity_profile", std::move(n));
      ct->erase("porosity");
    }
    const auto& p = spec.push;
    root.insert_or_assign("push", toml::table{{"y_max_m", p.y_max_m},
                                              {"sample_every_m", p.sample_every_m},
                                              {"inertial_number_max", p.control.inertial_number_max},
                                              {"velocity_m_s", p.control.velocity_m_s},
                                              {"relax", p.control.relax},
                                              {"relax_ufr", p.control.relax_ufr},
                                              {"relax_max_steps", static_cast<std::int64_t>(p.control.relax_max_steps)},
                                              {"k_window_m", p.k_window_m},
                                              {"pu_band_m", p.pu_band_m},
                                              {"checkpoint_every", p.checkpoint_every}});
  }
  root.insert_or_assign("output", toml::table{{"plots", spec.output.plots},
                                              {"vtk", spec.output.vtk},
                                              {"vtk_every", spec.output.vtk_every}});
  root.insert_or_assign("limits", limits_toml(spec.limits));
  std::ostringstream os;
  os << "# dembeam resolved cell case: every default filled in. `dembeam "
     << (tri ? "triaxial" : "py-cell") << "` accepts this file.\n";
  os << toml::toml_formatter(root, toml::toml_formatter::default_flags &
                                       ~toml::format_flags::indentation) << "\n";
  return os.str();
}

}  // namespace dembeam::coupling
