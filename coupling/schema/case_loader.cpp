// Case-file schema: one place maps TOML onto typed structs and checks every rule.
#include "coupling/schema/case_loader.hpp"

#include <cctype>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/output_dir.hpp"
#include "core/table_writer.hpp"
#include "beam/pile_mesh.hpp"
#include "core/check.hpp"
#include "coupling/schema/cell_case_loader.hpp"

namespace dembeam::coupling {
namespace {

using beam::py::kInf;
using beam::py::kNaN;

constexpr double kGravity = 9.81;

std::string fmt(double v) { return format_double(v); }

// ---- soil models ----------------------------------------------------------------------------

beam::py::PyModel read_model(TomlSection& s, const std::string& model) {
  using namespace beam::py;
  const auto phi_rule = in_open(0.0, 60.0);
  if (model == "linear") {
    LinearPy m;
    m.modulus_N_m2 = s.number_or("modulus_N_m2", 0.0, non_negative());
    m.modulus_gradient_N_m3 = s.number_or("modulus_gradient_N_m3", 0.0, non_negative());
    m.unit_weight_N_m3 = s.number_or("unit_weight_N_m3", 0.0, non_negative());
    if (m.modulus_N_m2 == 0.0 && m.modulus_gradient_N_m3 == 0.0)
      s.problem("modulus_N_m2", "0", "a linear layer needs modulus_N_m2 > 0 or "
                                     "modulus_gradient_N_m3 > 0 (zero stiffness)");
    return m;
  }
  if (model == "api_sand" || model == "reese_sand") {
    double phi = s.number("friction_angle_deg", phi_rule);
    double gamma = s.number("unit_weight_N_m3", positive());
    double k = s.number_or("k_N_m3", kNaN, positive());
    bool cyclic = s.boolean_or("cyclic", false);
    if (model == "api_sand") return ApiSandPy{phi, gamma, k, cyclic};
    return ReeseSandPy{phi, gamma, k, cyclic};
  }
  if (model == "matlock_clay") {
    MatlockClayPy m;
    m.undrained_strength_Pa = s.number("undrained_strength_Pa", positive());
    m.strength_gradient_Pa_m = s.number_or("strength_gradient_Pa_m", 0.0, non_negative());
    m.unit_weight_N_m3 = s.number("unit_weight_N_m3", positive());
    m.eps50 = s.number_or("eps50", 0.02, in_open(0.0, 1.0));
    m.J = s.number_or("J", 0.5, in_closed(0.25, 0.5));
    m.small_y_linear_y50 = s.number_or("small_y_linear_y50", 0.01, in_open(0.0, 1.0));
    m.cyclic = s.boolean_or("cyclic", false);
    return m;
  }
  if (model == "table") {
    TablePy t;
    t.y_m = s.numbers("y_m", non_negative());
    t.p_N_m = s.numbers("p_N_m", non_negative());
    t.unit_weight_N_m3 = s.number_or("unit_weight_N_m3", 0.0, non_negative());
    if (t.y_m.size() < 2)
      s.problem("y_m", "", "a table needs at least 2 points (y = 0 first)");
    else if (t.y_m.size() != t.p_N_m.size())
      s.problem("p_N_m", std::to_string(t.p_N_m.size()) + " values",
                "must have as many values as y_m (" + std::to_string(t.y_m.size()) + ")");
    else {
      if (t.y_m[0] != 0.0 || t.p_N_m[0] != 0.0)
        s.problem("y_m", fmt(t.y_m[0]), "the table must start at y = 0 with p = 0");
      for (std::size_t i = 1; i < t.y_m.size(); ++i) {
        if (!(t.y_m[i] > t.y_m[i - 1])) {
          s.problem("y_m", fmt(t.y_m[i]), "y_m must be strictly increasing");
          break;
        }
      }
      for (std::size_t i = 1; i < t.p_N_m.size(); ++i) {
        if (t.p_N_m[i] < t.p_N_m[i - 1]) {
          s.problem("p_N_m", fmt(t.p_N_m[i]),
                    "p_N_m must not decrease (monotone backbone; softening curves belong "
                    "to DEM cells or the gravel equations)");
          break;
        }
      }
    }
    return t;
  }
  // gravel_fitted: the seed's Eq 3–8 (see docs/gravel_py.md)
  GravelPy g;
  std::string preset = s.choice_or("gravel", {"126", "532", "custom"}, "custom");
  if (preset == "126") {
    g.gradation = GravelPy::Gradation::kHomogeneous;
    g.d_min_mm = 12.5;
    g.d_max_mm = 16.0;
    g.porosity_real = 0.43;
  } else if (preset == "532") {
    g.gradation = GravelPy::Gradation::kInhomogeneous;
    g.d_min_mm = 5.0;
    g.d_max_mm = 32.0;
    g.porosity_real = 0.40;
  }
  const bool custom = preset == "custom";
  std::string grad = custom ? s.choice("gradation", {"homogeneous", "inhomogeneous"})
                            : s.choice_or("gradation", {"homogeneous", "inhomogeneous"},
                                          g.gradation == GravelPy::Gradation::kHomogeneous
                                              ? "homogeneous"
                                              : "inhomogeneous");
  g.gradation = grad == "inhomogeneous" ? GravelPy::Gradation::kInhomogeneous
                                        : GravelPy::Gradation::kHomogeneous;
  g.d_min_mm = custom ? s.number("d_min_mm", positive())
                      : s.number_or("d_min_mm", g.d_min_mm, positive());
  g.d_max_mm = custom ? s.number("d_max_mm", positive())
                      : s.number_or("d_max_mm", g.d_max_mm, positive());
  if (g.d_min_mm > g.d_max_mm)
    s.problem("d_max_mm", fmt(g.d_max_mm), "must be >= d_min_mm (" + fmt(g.d_min_mm) + ")");
  g.porosity_real = custom ? s.number("porosity", in_open(0.0, 1.0))
                           : s.number_or("porosity", g.porosity_real, in_open(0.0, 1.0));
  g.porosity_dem = s.number_or("porosity_dem", g.porosity_real, in_open(0.0, 1.0));
  // Seed's "dry density 2.6e3 kg/m3" read as the grain density (docs/gravel_py.md A10).
  double gamma_default = std::isfinite(g.porosity_real)
                             ? 2600.0 * kGravity * (1.0 - g.porosity_real)
                             : kNaN;
  g.unit_weight_N_m3 = custom ? s.number("unit_weight_N_m3", positive())
                              : s.number_or("unit_weight_N_m3", gamma_default, positive());
  g.K_anchor_kN_m3 = s.number_or("K_anchor_kN_m3", 2.5, positive());
  g.K_kN_m3 = s.number_or("K_kN_m3", kNaN, positive());
  g.C1 = s.number_or("C1", kNaN, positive());
  g.C2 = s.number_or("C2", kNaN, positive());
  g.C3 = s.number_or("C3", kNaN, positive());
  g.beta = s.number_or("beta", kNaN, positive());
  g.mu = s.number_or("mu", kNaN, positive());
  std::string pol = s.choice_or("beta_mu_policy", {"branch", "eq3", "eq4", "interp"}, "branch");
  g.beta_mu_policy = pol == "eq3"    ? GravelPy::BetaMuPolicy::kEq3
                     : pol == "eq4"  ? GravelPy::BetaMuPolicy::kEq4
                     : pol == "interp" ? GravelPy::BetaMuPolicy::kInterp
                                       : GravelPy::BetaMuPolicy::kBranch;
  g.base_gradation_unity = s.boolean_or("base_gradation_unity", true);
  std::string cs = s.choice_or("const_scaling", {"literal", "stress", "depth"}, "literal");
  g.const_scaling = cs == "stress"  ? GravelPy::ConstScaling::kStress
                    : cs == "depth" ? GravelPy::ConstScaling::kDepth
                                    : GravelPy::ConstScaling::kLiteral;
  g.eq78_continuity = s.boolean_or("eq78_continuity", false);
  return g;
}

const std::vector<std::string> kModels = {"linear", "api_sand", "reese_sand", "matlock_clay",
                                          "table", "gravel_fitted"};

// ---- sections -------------------------------------------------------------------------------

constexpr long kMaxElements = 2000;
constexpr double kMinModulus = 1e5, kMaxModulus = 1e13;  // Pa
constexpr double kMaxStiffnessSpan = 1e8;

void read_pile(TomlSection pile, beam::PileSpec& p) {
  p.stick_up_m = pile.number_or("stick_up_m", 0.0, non_negative());
  // 2000 elements bound the memory of the stored curves (~0.2 GB). Round-off does not limit
  // them: element forces are formed from element deformations and a stalled iterate is
  // refined (beam/static_solver.hpp); a 3 m pile reaches scaled residuals of 2e-11 at 2000
  // elements and 3e-11 at 4000 (build/tools/beam/beam_residual_floor).
  p.elements = static_cast<int>(pile.integer_or("elements", 100, 1, kMaxElements));
  p.gauss_points = static_cast<int>(pile.integer_or("gauss_points", 3, 1, 5));
  p.axial_load_N = pile.number_or("axial_load_N", 0.0, non_negative());
  p.toe_shear_spring_N_m = pile.number_or("toe_shear_spring_N_m", 0.0, non_negative());
  p.toe_moment_spring_Nm_rad = pile.number_or("toe_moment_spring_Nm_rad", 0.0, non_negative());
  auto secs = pile.sections("sections");
  if (secs.empty())
    pile.problem("sections", "", "at least one [[pile.sections]] table is required");
  for (auto& s : secs) {
    beam::SectionSpec sec;
    sec.length_m = s.number("length_m", positive());
    sec.diameter_m = s.number("diameter_m", positive());
    bool has_ei = s.has("bending_stiffness_Nm2");
    bool has_e = s.has("youngs_modulus_Pa");
    if (has_ei && has_e)
      s.problem("youngs_modulus_Pa", "", "give bending_stiffness_Nm2 or youngs_modulus_Pa, not both");
    if (!has_ei && !has_e)
      s.problem("bending_stiffness_Nm2", "",
                "required key is missing (give bending_stiffness_Nm2, or youngs_modulus_Pa "
                "with an optional wall_thickness_m)");
    sec.bending_stiffness_Nm2 = s.number_or("bending_stiffness_Nm2", kNaN, positive());
    sec.youngs_modulus_Pa = s.number_or("youngs_modulus_Pa", kNaN, positive());
    sec.wall_thickness_m = s.number_or("wall_thickness_m", 0.0, non_negative());
    // Moduli outside every pile material make the system ill-conditioned far beyond double
    // precision (E = 1e35 Pa converged at u = 0): refused with the rule, for E and for the
    // modulus implied by a given EI on the solid section of the diameter.
    if (has_e && std::isfinite(sec.youngs_modulus_Pa) &&
        !(sec.youngs_modulus_Pa >= kMinModulus && sec.youngs_modulus_Pa <= kMaxModulus))
      s.problem("youngs_modulus_Pa", fmt(sec.youngs_modulus_Pa),
                "must be within [" + fmt(kMinModulus) + ", " + fmt(kMaxModulus) +
                    "] Pa (softer than any pile material, or stiffer than diamond at 1.2e12 Pa)");
    if (has_ei && std::isfinite(sec.bending_stiffness_Nm2) && std::isfinite(sec.diameter_m)) {
      const double i_solid = std::numbers::pi * std::pow(sec.diameter_m, 4) / 64.0;
      const double e_eff = sec.bending_stiffness_Nm2 / i_solid;
      // a tube has I below the solid section's: allow its wall down to 1/1000 of the diameter
      if (!(e_eff >= kMinModulus * 4e-3 && e_eff <= kMaxModulus))
        s.problem("bending_stiffness_Nm2", fmt(sec.bending_stiffness_Nm2),
                  "implies a modulus of " + fmt(e_eff) + " Pa on the solid section of diameter_m; it must be within [" +
                      fmt(kMinModulus * 4e-3) + ", " + fmt(kMaxModulus) + "] Pa");
    }
    if (has_ei && s.has("wall_thickness_m"))
      s.problem("wall_thickness_m", fmt(sec.wall_thickness_m),
                "only used with youngs_modulus_Pa (EI is given directly)");
    if (sec.wall_thickness_m > 0 && std::isfinite(sec.diameter_m) &&
        sec.wall_thickness_m >= 0.5 * sec.diameter_m)
      s.problem("wall_thickness_m", fmt(sec.wall_thickness_m),
                "must be < diameter_m / 2 (" + fmt(0.5 * sec.diameter_m) +
                    "); use 0 for a solid section");
    s.finish();
    p.sections.push_back(sec);
  }
  double ei_lo = kInf, ei_hi = 0.0;
  for (const auto& s : p.sections) {
    const double ei = s.bending_stiffness();
    if (std::isfinite(ei) && ei > 0.0) ei_lo = std::min(ei_lo, ei), ei_hi = std::max(ei_hi, ei);
  }
  if (ei_hi > 0.0 && ei_hi / ei_lo > kMaxStiffnessSpan)
    pile.problem("sections", "EI from " + fmt(ei_lo) + " to " + fmt(ei_hi) + " N m^2",
                 "the sections' bending stiffnesses may span at most a factor " + fmt(kMaxStiffnessSpan) +
                     " (beyond it the system is too ill-conditioned to solve)");
  double total = 0;
  for (const auto& s : p.sections) total += s.length_m;
  if (std::isfinite(total) && !p.sections.empty() && !(total > p.stick_up_m))
    pile.problem("stick_up_m", fmt(p.stick_up_m),
                 "must be less than the total length of the sections (" + fmt(total) +
                     " m): nothing would be embedded");
  pile.finish();
}

void read_head(TomlSection head, beam::HeadSpec& h) {
  std::string c = head.choice_or("condition", {"free", "fixed", "rotational_spring"}, "free");
  h.kind = c == "fixed"               ? beam::HeadKind::kFixed
           : c == "rotational_spring" ? beam::HeadKind::kRotationalSpring
                                      : beam::HeadKind::kFree;
  if (h.kind == beam::HeadKind::kRotationalSpring)
    h.rotational_stiffness_Nm_rad = head.number("rotational_stiffness_Nm_rad", positive());
  else if (head.has("rotational_stiffness_Nm_rad"))
    head.problem("rotational_stiffness_Nm_rad", "",
                 "only used with condition = \"rotational_spring\"");
  head.finish();
}

void read_soil(TomlSection soil, beam::py::SoilProfile& sp, double embedded) {
  sp.water_table_depth_m = soil.number_or("water_table_depth_m", kInf, any_including_inf());
  if (sp.water_table_depth_m < 0)
    soil.problem("water_table_depth_m", fmt(sp.water_table_depth_m),
                 "must be >= 0 (depth below the ground surface; inf = no water table)");
  sp.p_multiplier_depth_m = soil.numbers("p_multiplier_depth_m", non_negative());
  sp.p_multiplier_value = soil.numbers("p_multiplier", positive());
  if (sp.p_multiplier_depth_m.size() != sp.p_multiplier_value.size())
    soil.problem("p_multiplier", std::to_string(sp.p_multiplier_value.size()) + " values",
                 "must have as many values as p_multiplier_depth_m (" +
                     std::to_string(sp.p_multiplier_depth_m.size()) + ")");
  for (std::size_t i = 1; i < sp.p_multiplier_depth_m.size(); ++i)
    if (!(sp.p_multiplier_depth_m[i] > sp.p_multiplier_depth_m[i - 1])) {
      soil.problem("p_multiplier_depth_m", fmt(sp.p_multiplier_depth_m[i]),
                   "depths must be strictly increasing");
      break;
    }
  auto layers = soil.sections("layers");
  if (layers.empty())
    soil.problem("layers", "", "at least one [[soil.layers]] table is required");
  double expected_top = 0.0;
  for (auto& l : layers) {
    beam::py::SoilLayer layer;
    layer.top_m = l.number("top_m", non_negative());
    layer.bottom_m = l.number("bottom_m", positive());
    layer.p_multiplier = l.number_or("p_multiplier", 1.0, positive());
    if (layer.bottom_m <= layer.top_m)
      l.problem("bottom_m", fmt(layer.bottom_m), "must be > top_m (" + fmt(layer.top_m) + ")");
    if (std::isfinite(layer.top_m) && std::abs(layer.top_m - expected_top) > 1e-9)
      l.problem("top_m", fmt(layer.top_m),
                "layers must be contiguous from the ground surface: expected top_m = " +
                    fmt(expected_top));
    if (std::isfinite(embedded) && layer.top_m >= embedded)
      l.problem("top_m", fmt(layer.top_m),
                "depth below the pile toe (embedded length " + fmt(embedded) +
                    " m): the layer touches no pile");
    if (std::isfinite(layer.bottom_m)) expected_top = layer.bottom_m;
    std::string model = l.choice("model", kModels);
    if (!model.empty()) layer.model = read_model(l, model);
    l.finish();
    sp.layers.push_back(layer);
  }
  if (!layers.empty() && std::isfinite(embedded) && expected_top < embedded - 1e-9)
    soil.problem("layers", "bottom " + fmt(expected_top) + " m",
                 "the layers must reach the pile toe (embedded length " + fmt(embedded) +
                     " m)");
  soil.finish();
}

std::vector<double> ramp(double max_value, long steps) {
  std::vector<double> v;
  for (long i = 1; i <= steps; ++i) v.push_back(max_value * static_cast<double>(i) / steps);
  return v;
}

void read_loading(TomlSection ld, beam::LoadingSpec& L, const beam::PileSpec& pile,
                  const beam::HeadSpec& head) {
  std::string c = ld.choice_or("control", {"force", "displacement"}, "force");
  L.control = c == "displacement" ? beam::ControlKind::kDisplacement : beam::ControlKind::kForce;
  const bool force = L.control == beam::ControlKind::kForce;
  auto list_or_ramp = [&](const std::string& list_key, const std::string& max_key,
                          std::vector<double>& out) {
    bool has_list = ld.has(list_key), has_max = ld.has(max_key);
    if (has_list && has_max)
      ld.problem(max_key, "", "give " + list_key + " or " + max_key + " with steps, not both");
    if (has_list) {
      out = ld.numbers(list_key);
      if (out.empty()) ld.problem(list_key, "[]", "needs at least one load step");
    } else if (has_max) {
      double m = ld.number(max_key);
      long n = ld.integer_or("steps", 20, 1, 100000);
      if (std::isfinite(m)) {
        if (m == 0) ld.problem(max_key, "0", "must not be 0");
        out = ramp(m, n);
      }
    } else {
      ld.problem(list_key, "", "required key is missing (give " + list_key + " = [...], or " +
                                   max_key + " with steps)");
    }
  };
  if (force) {
    list_or_ramp("head_shear_N", "max_head_shear_N", L.head_shear_N);
    bool has_m = ld.has("head_moment_Nm"), has_arm = ld.has("moment_arm_m");
    if (has_m && has_arm)
      ld.problem("moment_arm_m", "", "give head_moment_Nm or moment_arm_m, not both");
    if (has_m) {
      L.head_moment_Nm = ld.numbers("head_moment_Nm");
      if (L.head_moment_Nm.size() != L.head_shear_N.size())
        ld.problem("head_moment_Nm", std::to_string(L.head_moment_Nm.size()) + " values",
                   "must have one value per load step (" +
                       std::to_string(L.head_shear_N.size()) + ")");
    }
    const double arm = has_m ? 0.0 : ld.number_or("moment_arm_m", 0.0);
    if (!has_m)
      for (double h : L.head_shear_N) L.head_moment_Nm.push_back(h * arm);
    // the message names the key's own value: a moment of the list, or the arm (not a moment)
    if (head.kind == beam::HeadKind::kFixed)
      for (double m : L.head_moment_Nm)
        if (m != 0.0) {
          if (has_m)
            ld.problem("head_moment_Nm", fmt(m), "a fixed head (zero rotation) takes no applied moment");
          else
            ld.problem("moment_arm_m", fmt(arm),
                       "a fixed head (zero rotation) takes no applied moment (the arm gives " + fmt(m) +
                           " N m at the first loaded step)");
          break;
        }
  } else {
    list_or_ramp("head_deflection_m", "max_head_deflection_m", L.head_deflection_m);
    for (const char* k : {"head_shear_N", "max_head_shear_N", "head_moment_Nm", "moment_arm_m"})
      if (ld.has(k)) ld.problem(k, "", "not used with control = \"displacement\"");
  }
  const double top = -pile.stick_up_m;
  const double toe = pile.embedded_length();
  for (auto& d : ld.sections("distributed")) {
    beam::DistributedLoad q;
    q.from_z_m = d.number("from_z_m");
    q.to_z_m = d.number("to_z_m");
    q.q_N_m = d.number("q_N_m");
    if (q.to_z_m <= q.from_z_m)
      d.problem("to_z_m", fmt(q.to_z_m), "must be > from_z_m (" + fmt(q.from_z_m) + ")");
    if (std::isfinite(top) && q.from_z_m < top - 1e-12)
      d.problem("from_z_m", fmt(q.from_z_m),
                "above the pile head (z = " + fmt(top) + " m; z is depth below ground)");
    if (std::isfinite(toe) && q.to_z_m > toe + 1e-12)
      d.problem("to_z_m", fmt(q.to_z_m), "depth below the pile toe (" + fmt(toe) + " m)");
    d.finish();
    L.distributed.push_back(q);
  }
  ld.finish();
}

void read_solver(TomlSection s, beam::SolverSpec& v) {
  v.residual_tolerance = s.number_or("residual_tolerance", v.residual_tolerance, in_open(0, 1));
  v.step_tolerance = s.number_or("step_tolerance", v.step_tolerance, in_open(0, 1));
  v.max_iterations = static_cast<int>(s.integer_or("max_iterations", v.max_iterations, 1, 10000));
  v.max_cutbacks = static_cast<int>(s.integer_or("max_cutbacks", v.max_cutbacks, 0, 60));
  v.line_search = s.boolean_or("line_search", v.line_search);
  v.max_deflection_m = s.number_or("max_deflection_m", v.max_deflection_m, positive());
  s.finish();
}


// ---- [hybrid] -------------------------------------------------------------------------------

/// Scheme B's controls (acceleration, tolerances, iterations, cut-backs, interface stiffness):
/// the same keys in [hybrid] (scheme = "partitioned") and [full_dem].
void read_partitioned(TomlSection& h, SchemeBSpec& b) {
  const std::string acc =
      h.choice_or("acceleration", {"iqn_ils", "aitken", "constant", "none"}, "iqn_ils");
  b.acceleration.method = acc == "aitken"     ? Acceleration::kAitken
                          : acc == "constant" ? Acceleration::kConstant
                          : acc == "none"     ? Acceleration::kNone
                                              : Acceleration::kIqnIls;
  b.acceleration.omega0 = h.number_or("omega0", b.acceleration.omega0, in_open(0.0, 2.0));
  b.acceleration.omega_max = h.number_or("omega_max", b.acceleration.omega_max, positive());
  b.acceleration.max_columns =
      static_cast<int>(h.integer_or("max_columns", b.acceleration.max_columns, 1, 10000));
  b.acceleration.reuse_steps =
      static_cast<int>(h.integer_or("reuse_steps", b.acceleration.reuse_steps, 0, 1000));
  b.acceleration.filter = h.number_or("filter", b.acceleration.filter, in_open(0.0, 1.0));
  b.acceleration.max_update_ratio =
      h.number_or("max_update_ratio", b.acceleration.max_update_ratio, non_negative());
  b.tol_displacement = h.number_or("tol_displacement", b.tol_displacement, in_open(0.0, 1.0));
  b.tol_force = h.number_or("tol_force", b.tol_force, in_open(0.0, 1.0));
  b.max_iterations = static_cast<int>(h.integer_or("max_iterations", b.max_iterations, 1, 100000));
  b.max_cutbacks = static_cast<int>(h.integer_or("max_cutbacks", b.max_cutbacks, 0, 60));
  b.interface_stiffness_factor =
      h.number_or("interface_stiffness_factor", b.interface_stiffness_factor, positive());
}

/// The near-surface block of a hybrid ([hybrid] surface_block_*; coupling/cells/surface_block.hpp):
/// its grains, coarse graining, pile diameter, stiffness stress, radius expansion and porosity
/// control, seed and push bound are the cell case's, its porosity target too unless given; its
/// extents, the control's parameter and the compaction stress are its own keys.
void read_surface_block(TomlSection& h, HybridSpec& y, bool cells_loaded, double toe) {
  SurfaceBlockSpec& sb = y.surface_block;
  static const char* const kKeys[] = {"surface_block_segments",      "surface_block_front_D",
                                      "surface_block_behind_D",      "surface_block_side_D",
                                      "surface_block_below_toe_D",   "surface_block_porosity_parameter",
                                      "surface_block_packing_stress_Pa", "surface_block_porosity"};
  sb.depth_m = h.number_or("surface_block_depth_m", 0.0, non_negative());
  if (!(sb.depth_m > 0.0)) {
    sb.depth_m = 0.0;
    for (const char* k : kKeys)
      if (h.has(k)) h.problem(k, fmt(h.number_or(k, 0.0)), "only used with surface_block_depth_m > 0");  // read: not unknown
    return;
  }
  const std::string depth = fmt(sb.depth_m);
  if (y.scheme != HybridSpec::Scheme::kMonotonic)
    h.problem("surface_block_depth_m", depth, "works with scheme = \"monotonic\" (Scheme A)");
  if (y.placement != HybridSpec::Placement::kExplicit)
    h.problem("surface_block_depth_m", depth, "works with placement = \"explicit\"");
  if (y.cell_kind != HybridSpec::CellKind::kDem)
    h.problem("surface_block_depth_m", depth, "works with cells = \"dem\" (its grains are the cell case's)");
  if (std::isfinite(toe) && sb.depth_m > toe)
    h.problem("surface_block_depth_m", depth, "must not exceed the pile's embedded length " + fmt(toe) + " m");
  dem::SoilBodySpec& b = sb.body;
  const dem::PileCellSpec& c = y.dem_cell;
  b.gravel = c.gravel, b.distribution = c.distribution, b.grain_multiplier = c.grain_multiplier;
  b.porosity = c.porosity, b.pile_diameter_m = c.pile_diameter_m, b.k0 = c.k0;
  b.local_damping = c.local_damping, b.dt_factor = c.dt_factor, b.stiffness_stress_Pa = c.stiffness_stress_Pa;
  b.packing = c.packing;  // the cell case's radius expansion and porosity control
  b.embedded_m = sb.depth_m, b.stick_up_m = 0.0, b.threads = 1;
  sb.seed = y.dem_seed;
  sb.move.inertial_number_max = y.dem_options.push.inertial_number_max;
  sb.move.relax_ufr = y.dem_options.push.relax_ufr;
  sb.move.max_move_D = 0.0;  // the block moves by one grid step at a time
  const int segments = std::max(2, static_cast<int>(std::lround(sb.depth_m / c.pile_diameter_m)));
  b.segments = static_cast<int>(h.integer_or("surface_block_segments", segments, 2, 100000));
  b.front_D = h.number_or("surface_block_front_D", b.front_D, positive());
  b.behind_D = h.number_or("surface_block_behind_D", b.behind_D, positive());
  b.side_D = h.number_or("surface_block_side_D", b.side_D, positive());
  b.below_toe_D = h.number_or("surface_block_below_toe_D", b.below_toe_D, positive());
  if (h.has("surface_block_porosity_parameter"))
    b.porosity_parameter = h.number_or("surface_block_porosity_parameter", 0.0, in_closed(-1.0, 1.0));
  b.packing_stress_Pa = h.number_or("surface_block_packing_stress_Pa", 0.0, non_negative());
  // the block's own porosity target: the slice cells' may then differ (the body's rule, "in
  // (0.2, 0.7)" as the cells', is reported on this key below)
  b.porosity = h.number_or("surface_block_porosity", c.porosity);
  if (!cells_loaded) return;  // the cell case's problem is reported on cell_case
  for (const Problem& q : b.validate("body")) {
    const std::string k = q.key.rfind("body.", 0) == 0 ? q.key.substr(5) : q.key;
    const std::string own = "surface_block_" + k;
    bool mine = false;
    for (const char* kk : kKeys) mine = mine || own == kk;
    if (mine) h.problem(own, q.value, q.rule);
    else h.problem("surface_block_depth_m", depth, "the block's " + k + " = " + q.value + " (from the cell case): " + q.rule);
  }
  for (double z : y.cell_depths_m)
    if (z <= sb.used_bottom_m()) {
      h.problem("cell_depths_m", fmt(z),
                "lies in the surface block's depths [0, " + fmt(sb.used_bottom_m()) +
                    "] m (surface_block_depth_m less its lowest segment): the block's curves are used there; "
                    "give only deeper cells");
      break;
    }
}

/// The fidelity keys of [hybrid] (coupling/schemes/fidelity_refinement.hpp): a ladder of grain
/// multipliers for DEM cells of Scheme A at explicit depths, without a surface block.
void read_fidelity(TomlSection& h, HybridSpec& y) {
  FidelitySpec& f = y.fidelity;
  const std::string mode = h.choice_or("fidelity", {"fixed", "adaptive", "uniform"}, "fixed");
  f.mode = mode == "adaptive" ? FidelitySpec::Mode::kAdaptive
           : mode == "uniform" ? FidelitySpec::Mode::kUniform
                               : FidelitySpec::Mode::kFixed;
  if (h.has("fidelity_multipliers")) {
    f.multipliers = h.numbers("fidelity_multipliers", at_least(1.0));
    if (f.multipliers.size() < 2)
      h.problem("fidelity_multipliers", "", "needs two grain multipliers at least (an error needs two fidelities)");
    for (std::size_t k = 1; k < f.multipliers.size(); ++k)
      if (!(f.multipliers[k] < f.multipliers[k - 1])) {
        h.problem("fidelity_multipliers", fmt(f.multipliers[k]), "must decrease strictly (coarse to fine)");
        break;
      }
  }
  f.tolerance = h.number_or("fidelity_tolerance", f.tolerance, in_open(0.0, 1.0));
  f.order = h.number_or("fidelity_order", f.order, in_open(0.0, 10.0));
  f.epsilon = h.number_or("fidelity_epsilon", f.epsilon, in_open(0.0, 0.5));
  f.scale_height = h.choice_or("fidelity_height", {"scaled", "fixed"}, "scaled") == "scaled";
  if (f.mode == FidelitySpec::Mode::kFixed) return;
  if (y.scheme != HybridSpec::Scheme::kMonotonic)
    h.problem("fidelity", '"' + mode + '"', "fidelity refinement works with scheme = \"monotonic\"");
  else if (y.placement != HybridSpec::Placement::kExplicit)
    h.problem("fidelity", '"' + mode + '"', "fidelity refinement needs placement = \"explicit\"");
  else if (y.cell_kind != HybridSpec::CellKind::kDem)
    h.problem("fidelity", '"' + mode + '"', "fidelity refinement needs cells = \"dem\" (a stand-in has one fidelity)");
  else if (y.surface_block.active())
    h.problem("fidelity", '"' + mode + '"', "fidelity refinement works without a surface block");
}

void read_hybrid(TomlSection h, CaseSpec& spec, const std::filesystem::path& case_dir) {
  HybridSpec& y = spec.hybrid;
  const std::string scheme = h.choice_or("scheme", {"monotonic", "partitioned"}, "monotonic");
  y.scheme = scheme == "partitioned" ? HybridSpec::Scheme::kPartitioned
                                     : HybridSpec::Scheme::kMonotonic;
  const std::string placement =
      h.choice_or("placement", {"explicit", "adaptive", "every_station"}, "explicit");
  y.placement = placement == "adaptive"        ? HybridSpec::Placement::kAdaptive
                : placement == "every_station" ? HybridSpec::Placement::kEveryStation
                                               : HybridSpec::Placement::kExplicit;
  const double toe = spec.analysis.pile.sections.empty() ? kNaN
                                                         : spec.analysis.pile.embedded_length();
  if (y.placement == HybridSpec::Placement::kExplicit) {
    y.cell_depths_m = h.numbers("cell_depths_m", positive());
    if (y.cell_depths_m.empty())
      h.problem("cell_depths_m", "", "required with placement = \"explicit\": depths of the cells");
    for (std::size_t i = 0; i < y.cell_depths_m.size(); ++i) {
      if (i > 0 && !(y.cell_depths_m[i] > y.cell_depths_m[i - 1])) {
        h.problem("cell_depths_m", fmt(y.cell_depths_m[i]), "depths must be strictly increasing");
        break;
      }
      if (std::isfinite(toe) && y.cell_depths_m[i] > toe) {
        h.problem("cell_depths_m", fmt(y.cell_depths_m[i]),
                  "depth below the pile toe (embedded length " + fmt(toe) + " m)");
        break;
      }
    }
  } else if (h.has("cell_depths_m")) {
    h.problem("cell_depths_m", "", "only used with placement = \"explicit\"");
  }
  if (y.placement == HybridSpec::Placement::kAdaptive &&
      y.scheme == HybridSpec::Scheme::kPartitioned)
    h.problem("placement", "\"adaptive\"", "adaptive placement works with scheme = \"monotonic\"");
  y.adaptive.tolerance = h.number_or("adaptive_tolerance", y.adaptive.tolerance, in_open(0.0, 1.0));
  y.adaptive.max_cells = static_cast<int>(h.integer_or("adaptive_max_cells", y.adaptive.max_cells, 1, 1000));
  y.adaptive.min_spacing_D = h.number_or("adaptive_min_spacing_D", y.adaptive.min_spacing_D, non_negative());

  const std::string cells = h.choice_or("cells", {"dem", "stand_in"}, "dem");
  y.cell_kind = cells == "stand_in" ? HybridSpec::CellKind::kStandIn : HybridSpec::CellKind::kDem;
  const std::string path = h.choice_or("stand_in_path", {"elastic", "masing"}, "masing");
  y.stand_in_path = path == "elastic" ? StandInCell::Path::kElastic : StandInCell::Path::kMasing;
  bool cells_loaded = false;  // the cell case loaded: the surface block's grains are its
  if (y.cell_kind == HybridSpec::CellKind::kDem) {
    std::string rel = h.string("cell_case");
    if (!rel.empty()) {
      std::filesystem::path f(rel);
      if (f.is_relative()) f = case_dir / f;
      f = f.lexically_normal();
      spec.cell_case_file = f.string();
      CellCaseLoad cl = load_cell_case_file(f);
      if (!cl.report.ok()) {
        h.problem("cell_case", '"' + rel + '"',
                  "the cell case does not load:\n    " + cl.report.str());
      } else if (cl.spec->kind != CellCaseKind::kPyCell) {
        h.problem("cell_case", '"' + rel + '"', "must be a kind = \"py_cell\" case");
      } else {
        cells_loaded = true;
        y.dem_cell = cl.spec->cell;
        y.dem_seed = cl.spec->seed;
        y.dem_options.push = cl.spec->push.control;
        y.size_correction = size_correction(cl.spec->size_correction, y.dem_cell.gravel, y.dem_cell.grain_multiplier);
        const auto& secs = spec.analysis.pile.sections;
        if (!secs.empty() && std::isfinite(secs.back().diameter_m)) {
          double d_max = 0, d_min = 1e300;
          for (const auto& sct : secs) {
            d_max = std::max(d_max, sct.diameter_m);
            d_min = std::min(d_min, sct.diameter_m);
          }
          if (d_max != d_min || y.dem_cell.pile_diameter_m != d_max)
            h.problem("cell_case", '"' + rel + '"',
                      "its pile_diameter_m (" + fmt(y.dem_cell.pile_diameter_m) +
                          " m) must equal the pile's diameter (" + fmt(d_max) +
                          " m, one diameter along the pile)");
        }
      }
    }
  } else if (h.has("cell_case")) {
    h.problem("cell_case", "", "only used with cells = \"dem\"");
  }
  y.dem_options.inertial_flag_factor =
      h.number_or("inertial_flag_factor", y.dem_options.inertial_flag_factor, at_least(1.0));
  y.dem_options.require_relaxed = h.boolean_or("require_relaxed", y.dem_options.require_relaxed);
  read_surface_block(h, y, cells_loaded, toe);

  y.grid.first_step_D = h.number_or("grid_first_step_D", y.grid.first_step_D, positive());
  y.grid.growth = h.number_or("grid_growth", y.grid.growth, in_closed(1.0, 10.0));
  y.grid.max_step_D = h.number_or("grid_max_step_D", y.grid.max_step_D, positive());
  y.grid.limit_D = h.number_or("grid_limit_D", y.grid.limit_D, positive());
  if (y.grid.max_step_D < y.grid.first_step_D)
    h.problem("grid_max_step_D", fmt(y.grid.max_step_D),
              "must be >= grid_first_step_D (" + fmt(y.grid.first_step_D) + ")");

  read_fidelity(h, y);
  read_partitioned(h, y.partitioned);
  y.threads = static_cast<int>(h.integer_or("threads", y.threads, 0, 4096));
  if (h.has("cell_cache_file"))  // removed: the cell cache (coupling/cells/cell_cache.hpp) does its work
    h.problem("cell_cache_file", '"' + h.string_or("cell_cache_file", "") + '"',
              "was removed: DEM cells (packings, consolidated states, Scheme A curves) are now cached "
              "for every run in the cell cache (`dembeam cache`, `dembeam run --cache DIR`); delete "
              "this key");
  h.finish();
}

/// [gravel] and [full_dem] of kind "full_dem_pile". The pile's geometry (diameter, embedded
/// length, stick-up) comes from [pile]; the body's own rules (SoilBodySpec::validate, the
/// agreement of body and beam in FullDemPileSpec::validate) are reported on the key they name.
void read_full_dem(TomlSection g, TomlSection f, TomlSection pile, CaseSpec& spec, const ValidationReport& rep) {
  // a key with a problem already has its message: a derived rule on its NaN would repeat it
  const auto reported = [&rep](const std::string& prefix) {
    for (const Problem& q : rep.problems())
      if (q.key.rfind(prefix, 0) == 0) return true;
    return false;
  };
  FullDemCaseSpec& fd = spec.full_dem;
  FullDemPileSpec& r = fd.run;
  dem::SoilBodySpec& b = r.body;
  read_gravel_table(g, fd.gravel_preset, b.gravel, b.distribution, b.grain_multiplier);
  r.seed = static_cast<std::uint64_t>(f.integer_or("seed", 1, 0, 1L << 62));
  b.threads = static_cast<int>(f.integer_or("threads", 1, 0, 4096));
  b.porosity = f.number_or("porosity", b.porosity, in_open(0.2, 0.7));
  b.segments = static_cast<int>(f.integer_or("segments", 0, 0, 100000));
  b.front_D = f.number_or("front_D", b.front_D, positive());
  b.behind_D = f.number_or("behind_D", b.behind_D, positive());
  b.side_D = f.number_or("side_D", b.side_D, positive());
  b.below_toe_D = f.number_or("below_toe_D", b.below_toe_D, positive());
  b.k0 = f.number_or("k0", b.k0, positive());
  b.local_damping = f.number_or("local_damping", b.local_damping, non_negative());
  b.dt_factor = f.number_or("dt_factor", b.dt_factor);  // the rule: SoilBodySpec::validate
  b.settle_ufr = f.number_or("settle_ufr", b.settle_ufr, in_open(0.0, 1.0));
  b.settle_max_steps = f.integer_or("settle_max_steps", b.settle_max_steps, 1, 1000000000000L);
  read_packing_keys(f, b.packing);
  if (f.has("porosity_parameter"))
    b.porosity_parameter = f.number_or("porosity_parameter", 0.0, in_closed(-1.0, 1.0));
  b.packing_stress_Pa = f.number_or("packing_stress_Pa", 0.0, non_negative());
  b.stiffness_per_grain = f.choice_or("stiffness_rule", {"mid_embedment", "depth"}, "mid_embedment") == "depth";
  r.move.inertial_number_max = f.number_or("inertial_number_max", r.move.inertial_number_max, in_open(0.0, 0.1));
  r.move.relax_ufr = f.number_or("relax_ufr", r.move.relax_ufr, in_open(0.0, 1.0));
  r.move.relax_max_steps = f.integer_or("relax_max_steps", r.move.relax_max_steps, 0, 1000000000000L);
  r.move.probe_m = f.number_or("probe_m", 0.0, non_negative());
  r.move.max_move_D = f.number_or("max_move_D", r.move.max_move_D, non_negative());
  r.coupling = FullDemPileSpec::default_coupling();
  read_partitioned(f, r.coupling);
  fd.vtk = f.boolean_or("vtk", false);
  f.finish();
  // the pile's geometry
  const beam::PileSpec& p = spec.analysis.pile;
  if (p.sections.empty() || reported("pile") || reported("gravel")) return;
  b.pile_diameter_m = p.sections.front().diameter_m;
  b.embedded_m = p.embedded_length();
  b.stick_up_m = p.stick_up_m;
  for (const beam::SectionSpec& sc : p.sections)
    if (sc.diameter_m != b.pile_diameter_m) {
      pile.problem("sections", fmt(sc.diameter_m),
                   "kind = \"full_dem_pile\" needs one diameter along the pile (the first section's is " +
                       fmt(b.pile_diameter_m) + " m)");
      return;
    }
  // segments: one per embedded beam element by default; every segment bound to its own station
  const beam::PileMesh mesh = beam::build_pile_mesh(p);
  if (b.segments == 0)
    for (const beam::BeamElement& e : mesh.elements) b.segments += e.embedded ? 1 : 0;
  FullDemPileSpec whole = r;  // the agreement of body and beam, judged on the whole run
  whole.analysis = spec.analysis;
  for (const Problem& q : whole.validate()) {
    const std::string& k = q.key;
    if (k.rfind("body.gravel.", 0) == 0) {
      report_gravel_problem(g, k.substr(12), q, rep);
    } else if (k == "body.grain_multiplier") {
      if (!reported("gravel.grain_multiplier")) g.problem("grain_multiplier", q.value, q.rule);
    } else if (k == "body.pile_diameter_m" || k == "body.embedded_m" || k == "body.stick_up_m") {
      pile.problem("sections", q.value, q.rule);
    } else {
      const std::string key = k.rfind("body.", 0) == 0 ? k.substr(5) : k;
      if (!reported("full_dem." + key)) f.problem(key, q.value, q.rule);
    }
  }
  if (reported("full_dem") || reported("gravel")) return;
  try {
    std::vector<int> station;
    std::vector<double> weight;
    bind_segments(mesh, b, &station, &weight);
  } catch (const UserError& e) {
    f.problem("segments", std::to_string(b.segments),
              std::string("each segment needs a beam station of its own (more [pile] elements or fewer "
                          "segments): ") + e.what());
  }
}

/// The up-front estimates of a valid case against its [limits]: the output rows of the load
/// list on the mesh; a hybrid's DEM cells (every cell alive at once, each pushed to the curve
/// grid's limit, Scheme A, or to the solver's deflection bound, Scheme B); the full body.
void check_case_limits(TomlSection limits, const CaseSpec& spec) {
  CostEstimate e = estimate_pile_output(spec.analysis);
  const auto add = [&e](const CostEstimate& d) {
    e.grains += d.grains;
    e.bytes += d.bytes;
    e.grain_steps += d.grain_steps;
    e.grains_basis = d.grains_basis;
    e.steps_basis = d.steps_basis;
  };
  if (spec.kind == CaseKind::kHybrid && spec.hybrid.cell_kind == HybridSpec::CellKind::kDem) {
    const HybridSpec& y = spec.hybrid;
    const double D = y.dem_cell.pile_diameter_m;
    const double toe = spec.analysis.pile.embedded_length();
    std::vector<double> depths = y.cell_depths_m;
    if (y.placement == HybridSpec::Placement::kAdaptive) {
      depths.clear();
      for (int i = 1; i <= y.adaptive.max_cells; ++i) depths.push_back(toe * i / y.adaptive.max_cells);
    } else if (y.placement == HybridSpec::Placement::kEveryStation) {
      depths.clear();
      for (double z : beam::build_pile_mesh(spec.analysis.pile).z_m)
        if (z > 0.0) depths.push_back(z);
    }
    const double y_bound = std::isnan(spec.analysis.solver.max_deflection_m) ? 2.0 * D
                                                                             : spec.analysis.solver.max_deflection_m;
    const double push = y.scheme == HybridSpec::Scheme::kMonotonic ? y.grid.limit_D * D : y_bound;
    add(estimate_cells(y.dem_cell, depths, push, y.dem_options.push, depths.size()));
    if (y.surface_block.active()) add(estimate_body(y.surface_block.body));
  } else if (spec.kind == CaseKind::kFullDemPile) {
    add(estimate_body(spec.full_dem.run.body));
  }
  check_limits(limits, spec.limits, e);
}

CaseLoad load_document(TomlDocument& doc) {
  CaseLoad out;
  if (doc.parsed()) {
    CaseSpec spec;
    TomlSection root = doc.root();
    TomlSection c = root.section("case", true);
    spec.name = c.string("name");
    if (c.present()) {
      const std::string rule = case_name_problem(spec.name);  // one rule (core/output_dir)
      if (!rule.empty()) c.problem("name", '"' + spec.name + '"', rule);
    }
    spec.question = c.string_or("question", "");
    const std::string kind = c.choice_or("kind", {"pile", "hybrid", "full_dem_pile"}, "pile");
    spec.kind = kind == "hybrid" ? CaseKind::kHybrid : kind == "full_dem_pile" ? CaseKind::kFullDemPile : CaseKind::kPile;
    c.finish();

    const bool full_dem = spec.kind == CaseKind::kFullDemPile;
    read_pile(root.section("pile", true), spec.analysis.pile);
    read_head(root.section("head"), spec.analysis.head);
    double embedded = spec.analysis.pile.sections.empty() ? kNaN
                                                          : spec.analysis.pile.embedded_length();
    if (!full_dem) {
      read_soil(root.section("soil", true), spec.analysis.soil, embedded);
    } else if (root.has("soil")) {
      root.section("soil");
      root.problem("soil", "", "not used with [case] kind = \"full_dem_pile\" (the soil is the DEM body of "
                               "[gravel] and [full_dem])");
    }
    read_loading(root.section("loading", true), spec.analysis.loading, spec.analysis.pile,
                 spec.analysis.head);
    read_solver(root.section("solver"), spec.analysis.solver);
    if (spec.kind == CaseKind::kHybrid) {
      const std::filesystem::path dir =
          std::filesystem::absolute(std::filesystem::path(doc.file())).parent_path();
      read_hybrid(root.section("hybrid", true), spec, dir);
    } else if (root.has("hybrid")) {
      root.section("hybrid");
      root.problem("hybrid", "", "only used with [case] kind = \"hybrid\"");
    }
    if (full_dem) {
      read_full_dem(root.section("gravel", true), root.section("full_dem", true), root.section("pile"), spec, doc.report());
    } else {
      for (const char* t : {"gravel", "full_dem"})
        if (root.has(t)) {
          root.section(t);
          root.problem(t, "", "only used with [case] kind = \"full_dem_pile\"");
        }
    }
    TomlSection o = root.section("output");
    spec.output.plots = o.boolean_or("plots", true);
    if (!full_dem) {
      spec.output.critical_length = o.boolean_or("critical_length", true);
    } else {
      spec.output.critical_length = false;
      if (o.has("critical_length") && (o.boolean_or("critical_length", false), true))
        o.problem("critical_length", "", "not used with kind = \"full_dem_pile\" (the study needs formula springs)");
    }
    o.finish();
    spec.limits = read_limits(root.section("limits"));
    if (doc.report().ok()) check_case_limits(root.section("limits"), spec);
    root.finish();
    if (doc.report().ok()) out.spec = std::move(spec);
  }
  out.report = doc.report();
  return out;
}

}  // namespace

CaseLoad load_case_file(const std::filesystem::path& file) {
  auto doc = TomlDocument::load_file(file);
  return load_document(*doc);
}

CaseLoad load_case_string(const std::string& text, const std::string& name) {
  auto doc = TomlDocument::load_string(text, name);
  return load_document(*doc);
}

std::string peek_case_kind(const std::filesystem::path& file) {
  auto doc = TomlDocument::load_file(file);
  if (!doc->parsed()) return "";
  TomlSection c = doc->root().section("case");
  if (!c.present()) return "pile";
  const std::string kind = c.string_or("kind", "pile");
  return kind;
}

std::string to_string(beam::HeadKind k) {
  switch (k) {
    case beam::HeadKind::kFree: return "free";
    case beam::HeadKind::kFixed: return "fixed";
    case beam::HeadKind::kRotationalSpring: return "rotational_spring";
  }
  return "?";
}
std::string to_string(beam::ControlKind k) {
  return k == beam::ControlKind::kDisplacement ? "displacement" : "force";
}
std::string to_string(CaseKind k) {
  return k == CaseKind::kHybrid ? "hybrid" : k == CaseKind::kFullDemPile ? "full_dem_pile" : "pile";
}

// ---- resolved TOML --------------------------------------------------------------------------

namespace {

toml::array arr(const std::vector<double>& v) {
  toml::array a;
  for (double x : v) a.push_back(x);
  return a;
}
void put(toml::table& t, const char* key, double v) {
  if (!std::isnan(v)) t.insert_or_assign(key, v);  // NaN = "derived": left out
}

toml::table model_table(const beam::py::PyModel& model) {
  using namespace beam::py;
  toml::table t;
  std::visit(
      [&t](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, LinearPy>) {
          t.insert_or_assign("model", "linear");
          put(t, "modulus_N_m2", m.modulus_N_m2);
          put(t, "modulus_gradient_N_m3", m.modulus_gradient_N_m3);
          put(t, "unit_weight_N_m3", m.unit_weight_N_m3);
        } else if constexpr (std::is_same_v<M, ApiSandPy> || std::is_same_v<M, ReeseSandPy>) {
          t.insert_or_assign("model", std::is_same_v<M, ApiSandPy> ? "api_sand" : "reese_sand");
          put(t, "friction_angle_deg", m.friction_angle_deg);
          put(t, "unit_weight_N_m3", m.unit_weight_N_m3);
          put(t, "k_N_m3", m.k_N_m3);
          t.insert_or_assign("cyclic", m.cyclic);
        } else if constexpr (std::is_same_v<M, MatlockClayPy>) {
          t.insert_or_assign("model", "matlock_clay");
          put(t, "undrained_strength_Pa", m.undrained_strength_Pa);
          put(t, "strength_gradient_Pa_m", m.strength_gradient_Pa_m);
          put(t, "unit_weight_N_m3", m.unit_weight_N_m3);
          put(t, "eps50", m.eps50);
          put(t, "J", m.J);
          put(t, "small_y_linear_y50", m.small_y_linear_y50);
          t.insert_or_assign("cyclic", m.cyclic);
        } else if constexpr (std::is_same_v<M, TablePy>) {
          t.insert_or_assign("model", "table");
          t.insert_or_assign("y_m", arr(m.y_m));
          t.insert_or_assign("p_N_m", arr(m.p_N_m));
          put(t, "unit_weight_N_m3", m.unit_weight_N_m3);
        } else {
          t.insert_or_assign("model", "gravel_fitted");
          t.insert_or_assign("gravel", "custom");
          t.insert_or_assign("gradation", m.gradation == GravelPy::Gradation::kHomogeneous
                                              ? "homogeneous"
                                              : "inhomogeneous");
          put(t, "d_min_mm", m.d_min_mm);
          put(t, "d_max_mm", m.d_max_mm);
          put(t, "porosity", m.porosity_real);
          put(t, "porosity_dem", m.porosity_dem);
          put(t, "unit_weight_N_m3", m.unit_weight_N_m3);
          put(t, "K_anchor_kN_m3", m.K_anchor_kN_m3);
          put(t, "K_kN_m3", m.K_kN_m3);
          put(t, "C1", m.C1);
          put(t, "C2", m.C2);
          put(t, "C3", m.C3);
          put(t, "beta", m.beta);
          put(t, "mu", m.mu);
          const char* pol[] = {"branch", "eq3", "eq4", "interp"};
          t.insert_or_assign("beta_mu_policy", pol[static_cast<int>(m.beta_mu_policy)]);
          t.insert_or_assign("base_gradation_unity", m.base_gradation_unity);
          const char* cs[] = {"literal", "stress", "depth"};
          t.insert_or_assign("const_scaling", cs[static_cast<int>(m.const_scaling)]);
          t.insert_or_assign("eq78_continuity", m.eq78_continuity);
        }
      },
      model);
  return t;
}

void put_partitioned(toml::table& h, const SchemeBSpec& b) {
    const char* ac[] = {"none", "constant", "aitken", "iqn_ils"};
    h.insert_or_assign("acceleration", ac[static_cast<int>(b.acceleration.method)]);
    h.insert_or_assign("omega0", b.acceleration.omega0);
    h.insert_or_assign("omega_max", b.acceleration.omega_max);
    h.insert_or_assign("max_columns", b.acceleration.max_columns);
    h.insert_or_assign("reuse_steps", b.acceleration.reuse_steps);
    h.insert_or_assign("filter", b.acceleration.filter);
    h.insert_or_assign("max_update_ratio", b.acceleration.max_update_ratio);
    h.insert_or_assign("tol_displacement", b.tol_displacement);
    h.insert_or_assign("tol_force", b.tol_force);
    h.insert_or_assign("max_iterations", b.max_iterations);
    h.insert_or_assign("max_cutbacks", b.max_cutbacks);
    h.insert_or_assign("interface_stiffness_factor", b.interface_stiffness_factor);
}

}  // namespace

std::string resolved_case_toml(const CaseSpec& spec) {
  const auto& a = spec.analysis;
  toml::table root;
  root.insert_or_assign("case", toml::table{{"name", spec.name},
                                            {"question", spec.question},
                                            {"kind", to_string(spec.kind)}});
  toml::table pile{{"stick_up_m", a.pile.stick_up_m},
                   {"elements", a.pile.elements},
                   {"gauss_points", a.pile.gauss_points},
                   {"axial_load_N", a.pile.axial_load_N},
                   {"toe_shear_spring_N_m", a.pile.toe_shear_spring_N_m},
                   {"toe_moment_spring_Nm_rad", a.pile.toe_moment_spring_Nm_rad}};
  toml::array secs;
  for (const auto& s : a.pile.sections) {
    toml::table t{{"length_m", s.length_m}, {"diameter_m", s.diameter_m}};
    if (!std::isnan(s.bending_stiffness_Nm2)) {
      t.insert_or_assign("bending_stiffness_Nm2", s.bending_stiffness_Nm2);
    } else {
      put(t, "youngs_modulus_Pa", s.youngs_modulus_Pa);
      t.insert_or_assign("wall_thickness_m", s.wall_thickness_m);
    }
    secs.push_back(std::move(t));
  }
  pile.insert_or_assign("sections", std::move(secs));
  root.insert_or_assign("pile", std::move(pile));

  toml::table head{{"condition", to_string(a.head.kind)}};
  if (a.head.kind == beam::HeadKind::kRotationalSpring)
    head.insert_or_assign("rotational_stiffness_Nm_rad", a.head.rotational_stiffness_Nm_rad);
  root.insert_or_assign("head", std::move(head));

  toml::table soil;
  soil.insert_or_assign("water_table_depth_m", a.soil.water_table_depth_m);
  if (!a.soil.p_multiplier_depth_m.empty()) {
    soil.insert_or_assign("p_multiplier_depth_m", arr(a.soil.p_multiplier_depth_m));
    soil.insert_or_assign("p_multiplier", arr(a.soil.p_multiplier_value));
  }
  toml::array layers;
  for (const auto& l : a.soil.layers) {
    toml::table t{{"top_m", l.top_m}, {"bottom_m", l.bottom_m}, {"p_multiplier", l.p_multiplier}};
    for (auto&& [k, v] : model_table(l.model)) t.insert_or_assign(k, v);
    layers.push_back(std::move(t));
  }
  soil.insert_or_assign("layers", std::move(layers));
  if (spec.kind != CaseKind::kFullDemPile) root.insert_or_assign("soil", std::move(soil));

  toml::table ld{{"control", to_string(a.loading.control)}};
  if (a.loading.control == beam::ControlKind::kForce) {
    ld.insert_or_assign("head_shear_N", arr(a.loading.head_shear_N));
    ld.insert_or_assign("head_moment_Nm", arr(a.loading.head_moment_Nm));
  } else {
    ld.insert_or_assign("head_deflection_m", arr(a.loading.head_deflection_m));
  }
  if (!a.loading.distributed.empty()) {
    toml::array d;
    for (const auto& q : a.loading.distributed)
      d.push_back(toml::table{{"from_z_m", q.from_z_m}, {"to_z_m", q.to_z_m}, {"q_N_m", q.q_N_m}});
    ld.insert_or_assign("distributed", std::move(d));
  }
  root.insert_or_assign("loading", std::move(ld));

  toml::table solver{{"residual_tolerance", a.solver.residual_tolerance},
                     {"step_tolerance", a.solver.step_tolerance},
                     {"max_iterations", a.solver.max_iterations},
                     {"max_cutbacks", a.solver.max_cutbacks},
                     {"line_search", a.solver.line_search}};
  put(solver, "max_deflection_m", a.solver.max_deflection_m);  // absent = 2 x largest diameter
  root.insert_or_assign("solver", std::move(solver));
  if (spec.kind == CaseKind::kHybrid) {
    const HybridSpec& y = spec.hybrid;
    toml::table h;
    h.insert_or_assign("scheme", y.scheme == HybridSpec::Scheme::kPartitioned ? "partitioned"
                                                                             : "monotonic");
    const char* pl[] = {"explicit", "adaptive", "every_station"};
    h.insert_or_assign("placement", pl[static_cast<int>(y.placement)]);
    if (y.placement == HybridSpec::Placement::kExplicit)
      h.insert_or_assign("cell_depths_m", arr(y.cell_depths_m));
    h.insert_or_assign("adaptive_tolerance", y.adaptive.tolerance);
    h.insert_or_assign("adaptive_max_cells", y.adaptive.max_cells);
    h.insert_or_assign("adaptive_min_spacing_D", y.adaptive.min_spacing_D);
    const bool dem = y.cell_kind == HybridSpec::CellKind::kDem;
    h.insert_or_assign("cells", dem ? "dem" : "stand_in");
    h.insert_or_assign("stand_in_path",
                       y.stand_in_path == StandInCell::Path::kElastic ? "elastic" : "masing");
    if (dem) h.insert_or_assign("cell_case", spec.cell_case_file);
    h.insert_or_assign("inertial_flag_factor", y.dem_options.inertial_flag_factor);
    h.insert_or_assign("require_relaxed", y.dem_options.require_relaxed);
    h.insert_or_assign("grid_first_step_D", y.grid.first_step_D);
    h.insert_or_assign("grid_growth", y.grid.growth);
    h.insert_or_assign("grid_max_step_D", y.grid.max_step_D);
    h.insert_or_assign("grid_limit_D", y.grid.limit_D);
    put_partitioned(h, y.partitioned);
    h.insert_or_assign("threads", y.threads);
    if (y.fidelity.mode != FidelitySpec::Mode::kFixed) {  // written only when used (resolved texts of other cases unchanged)
      const FidelitySpec& f = y.fidelity;
      h.insert_or_assign("fidelity", to_string(f.mode));
      h.insert_or_assign("fidelity_multipliers", arr(f.multipliers));
      h.insert_or_assign("fidelity_tolerance", f.tolerance);
      h.insert_or_assign("fidelity_order", f.order);
      h.insert_or_assign("fidelity_epsilon", f.epsilon);
      h.insert_or_assign("fidelity_height", f.scale_height ? "scaled" : "fixed");
    }
    if (y.surface_block.active()) {  // written only when used (resolved texts of other cases unchanged)
      const dem::SoilBodySpec& b = y.surface_block.body;
      h.insert_or_assign("surface_block_depth_m", y.surface_block.depth_m);
      h.insert_or_assign("surface_block_segments", b.segments);
      h.insert_or_assign("surface_block_front_D", b.front_D);
      h.insert_or_assign("surface_block_behind_D", b.behind_D);
      h.insert_or_assign("surface_block_side_D", b.side_D);
      h.insert_or_assign("surface_block_below_toe_D", b.below_toe_D);
      if (std::isfinite(b.porosity_parameter)) h.insert_or_assign("surface_block_porosity_parameter", b.porosity_parameter);
      h.insert_or_assign("surface_block_packing_stress_Pa", b.packing_stress_Pa);
      if (b.porosity != y.dem_cell.porosity) h.insert_or_assign("surface_block_porosity", b.porosity);
    }
    root.insert_or_assign("hybrid", std::move(h));
  }
  if (spec.kind == CaseKind::kFullDemPile) {
    const FullDemCaseSpec& fd = spec.full_dem;
    const dem::SoilBodySpec& b = fd.run.body;
    root.insert_or_assign("gravel", gravel_table_toml(fd.gravel_preset, b.gravel, b.distribution, b.grain_multiplier));
    const dem::PackingControl& pk = b.packing;
    toml::table f{{"seed", static_cast<std::int64_t>(fd.run.seed)},
                  {"threads", b.threads},
                  {"porosity", b.porosity},
                  {"segments", b.segments},
                  {"front_D", b.front_D},
                  {"behind_D", b.behind_D},
                  {"side_D", b.side_D},
                  {"below_toe_D", b.below_toe_D},
                  {"k0", b.k0},
                  {"local_damping", b.local_damping},
                  {"dt_factor", b.dt_factor},
                  {"settle_ufr", b.settle_ufr},
                  {"settle_max_steps", static_cast<std::int64_t>(b.settle_max_steps)},
                  {"inertial_number_max", fd.run.move.inertial_number_max},
                  {"relax_ufr", fd.run.move.relax_ufr},
                  {"relax_max_steps", static_cast<std::int64_t>(fd.run.move.relax_max_steps)},
                  {"probe_m", fd.run.move.probe_m},
                  {"max_move_D", fd.run.move.max_move_D},
                  {"vtk", fd.vtk}};
    f.insert_or_assign("packing_stress_Pa", b.packing_stress_Pa);
    f.insert_or_assign("stiffness_rule", b.stiffness_per_grain ? "depth" : "mid_embedment");
    if (std::isfinite(b.porosity_parameter)) f.insert_or_assign("porosity_parameter", b.porosity_parameter);
    put_partitioned(f, fd.run.coupling);
    write_packing_keys(f, pk);
    root.insert_or_assign("full_dem", std::move(f));
    root.insert_or_assign("output", toml::table{{"plots", spec.output.plots}});
  } else {
    root.insert_or_assign("output", toml::table{{"plots", spec.output.plots},
                                                {"critical_length", spec.output.critical_length}});
  }
  root.insert_or_assign("limits", limits_toml(spec.limits));
  std::ostringstream os;
  os << "# dembeam resolved case: every default filled in. `dembeam run` accepts this file.\n";
  os << toml::toml_formatter(root, toml::toml_formatter::default_flags &
                                       ~toml::format_flags::indentation) << "\n";
  return os.str();
}

}  // namespace dembeam::coupling
