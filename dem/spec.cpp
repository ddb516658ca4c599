#include "dem/spec.hpp"

#include <cmath>
#include <sstream>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "dem/contact_law.hpp"

namespace dembeam::dem {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void require(std::vector<Problem>& out, bool ok, const std::string& key, double v,
             const std::string& rule) {
  if (!ok || std::isnan(v)) out.push_back(Problem::of(key, num(v), rule));
}

}  // namespace

std::vector<Problem> ContactSpec::validate(const std::string& prefix) const {
  std::vector<Problem> out;
  const std::string k = prefix + ".";
  if (stiffness_mode == StiffnessMode::kBallModulus) {
    require(out, youngs_modulus > 0 && std::isfinite(youngs_modulus), k + "youngs_modulus",
            youngs_modulus, "must be finite and > 0 with stiffness_mode = ball_modulus");
    require(out, kt_over_kn >= 0 && std::isfinite(kt_over_kn), k + "kt_over_kn", kt_over_kn,
            "must be finite and >= 0");
  } else {
    require(out, kn > 0 && std::isfinite(kn), k + "kn", kn, "must be finite and > 0 [N/m]");
    require(out, kt >= 0 && std::isfinite(kt), k + "kt", kt, "must be finite and >= 0 [N/m]");
  }
  require(out, friction >= 0 && std::isfinite(friction), k + "friction", friction,
          "must be finite and >= 0");
  if (damping_mode == DampingMode::kGammaMeff) {
    require(out, gamma_n >= 0 && std::isfinite(gamma_n), k + "gamma_n", gamma_n, "must be >= 0 [1/s]");
    require(out, gamma_t >= 0 && std::isfinite(gamma_t), k + "gamma_t", gamma_t, "must be >= 0 [1/s]");
  } else {
    require(out, zeta_n >= 0 && zeta_n < 1, k + "zeta_n", zeta_n, "must be in [0, 1)");
    require(out, zeta_t >= 0 && zeta_t < 1, k + "zeta_t", zeta_t, "must be in [0, 1)");
  }
  require(out, rolling_friction >= 0 && std::isfinite(rolling_friction), k + "rolling_friction",
          rolling_friction, "must be >= 0");
  require(out, rolling_damping >= 0 && rolling_damping <= 1, k + "rolling_damping",
          rolling_damping, "must be in [0, 1]");
  if (rolling_damping > 0 && rolling_model == RollingModel::kConstantTorque)
    out.push_back(Problem::of(k + "rolling_damping", num(rolling_damping),
                              "must be 0 with the constant-torque rolling model (it has no rolling spring)"));
  require(out, density > 0 && std::isfinite(density), k + "density", density,
          "must be finite and > 0 [kg/m^3]");
  if (friction > 0 && kt <= 0 && stiffness_mode != StiffnessMode::kBallModulus)
    out.push_back(Problem::of(k + "kt", num(kt), "must be > 0 when friction > 0"));
  return out;
}

std::vector<Problem> EngineSpec::validate(const std::string& prefix) const {
  std::vector<Problem> out;
  const std::string k = prefix + ".";
  require(out, dt > 0 && std::isfinite(dt), k + "dt", dt, "must be finite and > 0 [s]");
  require(out, dt_safety > 0 && dt_safety <= 1, k + "dt_safety", dt_safety, "must be in (0, 1]");
  require(out, skin > 0 && std::isfinite(skin), k + "skin", skin, "must be finite and > 0 [m]");
  require(out, initial_overlap_tolerance >= 0 && std::isfinite(initial_overlap_tolerance),
          k + "initial_overlap_tolerance", initial_overlap_tolerance, "must be finite and >= 0 [-]");
  for (int i = 0; i < 3; ++i)
    require(out, std::isfinite(gravity[i]), k + "gravity[" + std::to_string(i) + "]", gravity[i],
            "must be finite [m/s^2]");
  require(out, local_damping >= 0 && local_damping < 1, k + "local_damping", local_damping,
          "must be in [0, 1)");
  require(out, threads >= 0, k + "threads", threads, "must be >= 0 (0 = OpenMP default)");
  require(out, blowup_step_fraction > 0, k + "blowup_step_fraction", blowup_step_fraction,
          "must be > 0");
  require(out, ke_limit >= 0, k + "ke_limit", ke_limit, "must be >= 0 (0 = off)");
  return out;
}

std::vector<Problem> GravelSpec::validate(const std::string& prefix) const {
  std::vector<Problem> out;
  const std::string k = prefix + ".";
  require(out, d_min > 0, k + "d_min", d_min, "must be > 0");
  require(out, d_max > 0, k + "d_max", d_max, "must be > 0");
  // a rule between two fields is judged only when both are numbers (a NaN one has its problem)
  if (std::isfinite(d_min) && std::isfinite(d_max) && d_max < d_min)
    out.push_back(Problem::of(k + "d_max", num(d_max), "must be >= d_min (" + num(d_min) + " m)"));
  require(out, friction >= 0 && friction <= 2, k + "friction", friction, "must be in [0, 2]");
  require(out, density > 0, k + "density", density, "must be > 0");
  require(out, exponent > 0 && exponent < 5, k + "exponent", exponent, "must be in (0, 5)");
  require(out, rolling_friction >= 0 && rolling_friction <= 1, k + "rolling_friction",
          rolling_friction, "must be in [0, 1]");
  require(out, rolling_damping >= 0 && rolling_damping <= 1, k + "rolling_damping",
          rolling_damping, "must be in [0, 1]");
  if (rolling_damping > 0 && rolling_model == RollingModel::kConstantTorque)
    out.push_back(Problem::of(k + "rolling_damping", num(rolling_damping),
                              "must be 0 with the constant-torque rolling model (it has no rolling spring to damp)"));
  if (table_p.empty()) {
    out.push_back(Problem::of(k + "table_p", "[]", "needs at least one calibrated stress"));
  } else if (table_p.size() != table_k.size()) {
    out.push_back(Problem::of(k + "table_k", std::to_string(table_k.size()) + " values",
                              "must have one value per calibrated stress (" + std::to_string(table_p.size()) + ")"));
  } else {
    for (std::size_t i = 0; i < table_p.size(); ++i) {
      require(out, table_p[i] > 0, k + "table_p", table_p[i], "must be > 0");
      require(out, table_k[i] > 0, k + "table_k", table_k[i], "must be > 0");
      if (i > 0 && !(table_p[i] > table_p[i - 1]))
        out.push_back(Problem::of(k + "table_p", num(table_p[i]), "stresses must be strictly increasing"));
    }
  }
  return out;
}

double GravelSpec::stiffness_at(double p, double grain_multiplier) const {
  DB_CHECK(!table_p.empty(), "gravel " << name << " has no calibration");
  const double s = coarse_graining == CoarseGraining::kScaledStiffness ? grain_multiplier : 1.0;
  std::size_t best = 0;
  for (std::size_t i = 0; i < table_p.size(); ++i) {
    if (p == table_p[i]) return s * table_k[i];
    if (std::fabs(std::log(p / table_p[i])) < std::fabs(std::log(p / table_p[best]))) best = i;
  }
  return s * table_k[best] * std::pow(p / table_p[best], exponent);  // seed Eq 2
}

ContactSpec GravelSpec::contact_at(double p, double grain_multiplier) const {
  ContactSpec c;
  c.stiffness_mode = StiffnessMode::kBallSeries;
  c.kn = c.kt = stiffness_at(p, grain_multiplier);
  c.friction = friction;
  c.rolling_friction = rolling_friction;
  c.rolling_model = rolling_model;
  c.rolling_damping = rolling_damping;
  c.density = density;
  c.damping_mode = DampingMode::kCriticalRatio;
  c.projection = ShearProjection::kRotate;
  c.no_tension = true;
  return c;
}

GravelSpec named_gravel(const std::string& name) {
  GravelSpec g;
  g.name = name;
  if (name == "126") {  // seed Table 1, soil 126: 12.5–16 mm, f 0.25, a = 1.33
    g.d_min = 12.5e-3; g.d_max = 16e-3; g.friction = 0.25; g.exponent = 1.33;
    g.table_p = {50e3, 100e3}; g.table_k = {4.0e5, 1.0e6};
  } else if (name == "532") {  // seed Table 1, soil 532: 5–32 mm, f 0.24, a = 1.23
    g.d_min = 5e-3; g.d_max = 32e-3; g.friction = 0.24; g.exponent = 1.23;
    g.table_p = {50e3, 100e3, 200e3}; g.table_k = {6.0e5, 1.4e6, 2.2e6};
  } else {
    throw UserError("unknown gravel '" + name + "' (known: 126, 532)", exit_code::kBadInput);
  }
  g.density = 2600.0;
  return g;
}

LawParams resolve_law(const ContactSpec& s, bool wall, double wall_friction) {
  LawParams P;
  P.mu = wall ? wall_friction : s.friction;
  P.rotate = s.projection == ShearProjection::kRotate;
  P.no_tension = s.no_tension;
  P.mu_roll = wall ? 0.0 : s.rolling_friction;
  P.roll_spring = s.rolling_model == RollingModel::kElasticPlastic;
  P.roll_eta = s.rolling_damping;
  P.critical = s.damping_mode == DampingMode::kCriticalRatio;
  P.cn = P.critical ? s.zeta_n : s.gamma_n;
  P.ct = P.critical ? s.zeta_t : s.gamma_t;
  switch (s.stiffness_mode) {
    case StiffnessMode::kContact:
      P.kn = s.kn; P.kt = s.kt;
      break;
    case StiffnessMode::kBallSeries:  // two equal ball (or ball + wall) springs in series
      P.kn = 0.5 * s.kn; P.kt = 0.5 * s.kt;
      break;
    case StiffnessMode::kBallModulus:
      P.per_pair = true;
      P.e4 = 4.0 * s.youngs_modulus;
      P.kt_ratio = s.kt_over_kn;
      break;
  }
  if (P.kt <= 0 && !P.per_pair) P.kt = 1.0;  // frictionless: ξ is scaled to 0 anyway
  return P;
}

}  // namespace dembeam::dem
