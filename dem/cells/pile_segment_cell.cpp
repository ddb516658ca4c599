#include "dem/cells/pile_segment_cell.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/table_writer.hpp"

namespace dembeam::dem {
namespace {

constexpr double kG = 9.81;
constexpr char kMagic[] = "DBPILECELL2";  // 2: p0 and its noise

PlaneWall plane(const std::string& name, Eigen::Vector3d point, Eigen::Vector3d normal,
                double friction) {
  PlaneWall w;
  w.name = name;
  w.point = point;
  w.normal = normal;
  w.friction = friction;
  return w;
}

}  // namespace

// ---------------------------------------------------------------- spec
double PileCellSpec::porosity_at(double z) const {
  const auto& q = porosity_profile;
  if (q.empty()) return porosity;
  if (z <= q.front()[0]) return q.front()[1];
  if (z >= q.back()[0]) return q.back()[1];
  std::size_t i = 1;
  while (q[i][0] < z) ++i;
  const double t = (z - q[i - 1][0]) / (q[i][0] - q[i - 1][0]);
  return q[i - 1][1] + t * (q[i][1] - q[i - 1][1]);
}

PileCellSpec PileCellSpec::at_depth(double z) const {
  PileCellSpec s = *this;
  s.depth_m = z;
  if (!porosity_profile.empty()) {
    s.porosity = porosity_at(z);
    s.porosity_profile.clear();
  }
  return s;
}

double PileCellSpec::unit_weight() const {
  return unit_weight_N_m3 > 0 ? unit_weight_N_m3 : gravel.density * kG * (1.0 - porosity);
}

double PileCellSpec::vertical_stress_Pa() const {
  const double g = unit_weight();
  if (top_pressure == TopPressure::kCalibrated50) return 50e3 + g * (depth_m - 1.0);
  return g * depth_m;
}

double PileCellSpec::mean_stress_Pa() const {
  return (1.0 + 2.0 * k0) * vertical_stress_Pa() / 3.0;
}

Box PileCellSpec::box() const {
  Box b;
  const double ymin = half_symmetry ? 0.0 : -side_m;
  if (push_sign > 0) {
    b.lo = {-behind_m, ymin, 0.0};
    b.hi = {front_m, side_m, height_m};
  } else {
    b.lo = {-front_m, ymin, 0.0};
    b.hi = {behind_m, side_m, height_m};
  }
  return b;
}

std::vector<Problem> PileCellSpec::validate(const std::string& prefix) const {
  std::vector<Problem> out = gravel.validate(prefix + ".gravel");
  const std::string k = prefix + ".";
  // a rule on a derived bound is judged only when the bound is a number (a NaN input has its
  // own problem)
  require_rule(out, grain_multiplier > 0, k + "grain_multiplier", grain_multiplier, "must be > 0");
  // one rule for every porosity target (porosity, each porosity_profile value)
  const auto porosity_in_range = [&out](const std::string& key, double n) {
    require_rule(out, n > 0.2 && n < 0.7, key, n, "must be in (0.2, 0.7): radius expansion without prestress");
  };
  porosity_in_range(k + "porosity", porosity);
  require_rule(out, pile_diameter_m > 0, k + "pile_diameter_m", pile_diameter_m, "must be > 0");
  const double r = 0.5 * pile_diameter_m;
  const std::string beyond = "must be > pile_diameter_m / 2 (" + format_double(r) +
                             "): extents are measured from the pile centre";
  for (const auto& [key, v] : {std::pair{"front_m", front_m}, {"side_m", side_m}, {"behind_m", behind_m}})
    require_rule(out, !std::isfinite(r) || v > r, k + key, v, beyond);
  require_rule(out, height_m > 0, k + "height_m", height_m, "must be > 0");
  const double dmax = gravel.d_max * grain_multiplier;
  require_rule(out, !std::isfinite(dmax) || !(height_m > 0) || height_m >= 1.5 * dmax, k + "height_m", height_m,
               "must be >= 1.5 largest grain diameters (" + format_double(1.5 * dmax) + " m)");
  require_rule(out, lateral_wall_friction == -1.0 || (lateral_wall_friction >= 0 && lateral_wall_friction <= 1.0),
               k + "lateral_wall_friction", lateral_wall_friction, "must be -1 (the gravel's f) or in [0, 1]");
  require_rule(out, wall_zone_m >= 0, k + "wall_zone_m", wall_zone_m, "must be >= 0 (0: the whole segment)");
  if (std::isfinite(dmax) && height_m > 0 && wall_zone_m > 0)
    require_rule(out, height_m - 2.0 * wall_zone_m >= 1.5 * dmax, k + "wall_zone_m", wall_zone_m,
                 "must leave a window height_m - 2 wall_zone_m >= 1.5 largest grain diameters (" +
                     format_double(1.5 * dmax) + " m)");
  require_rule(out, push_sign == 1 || push_sign == -1, k + "push_sign", push_sign, "must be +1 or -1");
  require_rule(out, depth_m > 0, k + "depth_m", depth_m, "must be > 0");
  require_rule(out, unit_weight_N_m3 >= 0, k + "unit_weight_N_m3", unit_weight_N_m3, "must be >= 0");
  require_rule(out, k0 > 0 && k0 <= 3, k + "k0", k0, "must be in (0, 3]");
  require_rule(out, packing_stress_Pa > 0, k + "packing_stress_Pa", packing_stress_Pa, "must be > 0");
  require_rule(out, stiffness_stress_Pa >= 0, k + "stiffness_stress_Pa", stiffness_stress_Pa,
               "must be >= 0 (0: the depth's mean stress)");
  require_rule(out, pile_friction == -1.0 || (pile_friction >= 0 && pile_friction <= 1.0), k + "pile_friction",
               pile_friction, "must be -1 (the gravel's f) or in [0, 1]");
  require_rule(out, local_damping >= 0 && local_damping < 1, k + "local_damping", local_damping,
               "must be in [0, 1)");
  const std::string dt_rule = dt_factor_rule(dt_factor);
  require_rule(out, dt_rule.empty(), k + "dt_factor", dt_factor, dt_rule);
  if (porosity_target.state == PorosityTargetState::kConsolidated) {
    require_rule(out, porosity_target.tolerance > 0 && porosity_target.tolerance < 0.05,
                 k + "consolidated_porosity_tolerance", porosity_target.tolerance, "must be in (0, 0.05)");
    if (packing.friction != -1.0)
      out.push_back(Problem::of(k + "porosity_target_state", "consolidated",
                                "needs the porosity control (packing_friction = -1): the packing is re-targeted by it"));
  }
  if (!porosity_profile.empty()) {
    if (porosity_target.state != PorosityTargetState::kConsolidated)
      out.push_back(Problem::of(k + "porosity_profile", format_double(porosity_profile.front()[1]),
                                "needs porosity_target_state = \"consolidated\" (one packing per depth)"));
    for (std::size_t i = 0; i < porosity_profile.size(); ++i) {
      const auto& [z, n] = porosity_profile[i];
      porosity_in_range(k + "porosity_profile", n);
      require_rule(out, z >= 0 && (i == 0 || z > porosity_profile[i - 1][0]), k + "porosity_profile_depths_m", z,
                   "must be >= 0 and strictly increasing");
    }
  }
  if (top_pressure == TopPressure::kCalibrated50 && depth_m > 0)
    require_rule(out, depth_m >= 1.0, k + "depth_m", depth_m,
                 "must be >= 1 m with top_pressure = \"calibrated_50kPa\" (50 kPa + γ(H − 1))");
  return out;
}

// ---------------------------------------------------------------- engine
std::unique_ptr<Engine> make_cell_engine(const GravelSpec& gravel, double p_Pa,
                                         double grain_multiplier,
                                         double local_damping, double skin_m, int threads,
                                         bool spatial_sort, double overlap_tolerance) {
  EngineSpec es;
  es.initial_overlap_tolerance = overlap_tolerance;
  es.skin = skin_m;
  es.local_damping = local_damping;
  es.threads = threads;
  es.spatial_sort = spatial_sort;
  es.dt = 1e-9;  // replaced by set_stable_dt once the grains exist
  return std::make_unique<Engine>(gravel.contact_at(p_Pa, grain_multiplier), es);
}

CellPacking mirror_packing(const CellPacking& p, int axis) {
  DB_CHECK(axis == 0 || axis == 1, "mirror axis " << axis);
  CellPacking m = p;
  m.x.row(axis) = -p.x.row(axis);
  m.box.lo[axis] = -p.box.hi[axis];
  m.box.hi[axis] = -p.box.lo[axis];
  return m;
}

// ---------------------------------------------------------------- cell
PileSegmentCell::PileSegmentCell(PileSegmentCell&&) noexcept = default;
PileSegmentCell& PileSegmentCell::operator=(PileSegmentCell&&) noexcept = default;
PileSegmentCell::~PileSegmentCell() = default;

PileCellSpec PileSegmentCell::small_spec(const std::string& gravel) {
  PileCellSpec s;
  s.gravel = named_gravel(gravel);
  s.grain_multiplier = gravel == "126" ? 2.0 : 1.0;
  s.pile_diameter_m = 0.1;
  s.front_m = 0.3;
  s.side_m = 0.2;
  s.behind_m = 0.15;
  s.height_m = 0.08;
  s.packing.stages = 8;
  s.packing.steps_per_stage = 200;
  s.packing.relax_steps = 2000;
  s.consolidation.max_steps = 40000;
  return s;
}

namespace {

/// The six planes of a cell (or five + the mirror plane) around `b`; returns their indices.
void add_cell_walls(Engine& e, const Box& b, const PileCellSpec& s, int idx[6]) {
  const double f = s.lateral_wall_friction >= 0 ? s.lateral_wall_friction : s.gravel.friction;
  const Eigen::Vector3d ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  idx[0] = e.add_plane(plane("bottom", b.lo, ez, 0.0));  // frictionless (seed §3.1)
  idx[1] = e.add_plane(plane("top", b.hi, -ez, 0.0));
  // front / back by push direction
  if (s.push_sign > 0) {
    idx[2] = e.add_plane(plane("front", b.hi, -ex, f));
    idx[3] = e.add_plane(plane("back", b.lo, ex, f));
  } else {
    idx[2] = e.add_plane(plane("front", b.lo, ex, f));
    idx[3] = e.add_plane(plane("back", b.hi, -ex, f));
  }
  idx[4] = e.add_plane(plane(s.half_symmetry ? "mirror" : "side_lo", b.lo, ey,
                             s.half_symmetry ? 0.0 : f));
  idx[5] = e.add_plane(plane("side_hi", b.hi, -ey, f));
}

}  // namespace

void PileSegmentCell::update_areas_cb(Engine&, void* self) {
  static_cast<PileSegmentCell*>(self)->update_areas();
}

void PileSegmentCell::update_areas() {
  auto& P = engine_->planes();
  const Box b = engine_->domain();
  const Eigen::Vector3d e = b.hi - b.lo;
  const double R = 0.5 * spec_.pile_diameter_m;
  const double pile_area = (spec_.half_symmetry ? 0.5 : 1.0) * std::numbers::pi * R * R;
  P[top_].area = P[bottom_].area = e[0] * e[1] - pile_area;
  P[front_].area = P[back_].area = e[1] * e[2];
  P[left_].area = (e[0] - (spec_.half_symmetry ? spec_.pile_diameter_m : 0.0)) * e[2];
  P[right_].area = e[0] * e[2];
}

CellPacking PileSegmentCell::make_packing(const PileCellSpec& spec, std::uint64_t seed) {
  const auto pr = spec.validate();
  if (!pr.empty())
    throw UserError("invalid pile cell:\n" + format_problems(pr), exit_code::kBadInput);
  if (spec.porosity_target.state == PorosityTargetState::kConsolidated) return make_consolidated_target(spec, seed);
  return make_packed(spec, seed, nullptr);
}

CellPacking PileSegmentCell::make_consolidated_target(const PileCellSpec& spec, std::uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  const ConsolidatedPorosityControl& cc = spec.porosity_target;
  DB_CHECK(cc.max_trials >= 1, "consolidated porosity control: max_trials " << cc.max_trials);
  const double target = spec.porosity;
  ConsolidatedPorosityReport rep;
  rep.active = true;
  rep.target = target;
  rep.tolerance = cc.tolerance;
  rep.depth_m = spec.depth_m;
  PileCellSpec ps = spec;  // the packing's spec: its own target; the consolidation keeps `spec` (σ_v of γ(n))
  ps.porosity_target.state = PorosityTargetState::kPacked;
  const double repack_tolerance = std::min(spec.packing.control.tolerance, 0.5 * cc.tolerance);
  std::vector<PorosityTrial> compactions;  // every compaction so far: where a repacking starts
  std::optional<CellPacking> kept;
  double kept_error = std::numeric_limits<double>::infinity();
  std::int64_t steps = 0;
  double next = target;
  for (int k = 0; k < cc.max_trials; ++k) {
    ps.porosity = next;
    CellPacking pk;
    if (k == 0) {
      pk = make_packed(ps, seed, nullptr);
    } else {
      ps.packing.control.tolerance = repack_tolerance;
      const SearchStart start = crossing(compactions, next);
      pk = make_packed(ps, seed, &start);
    }
    compactions.insert(compactions.end(), pk.control.trials.begin(), pk.control.trials.end());
    const PileSegmentCell cell = from_packing(spec, pk);
    ConsolidatedPorosityTrial t;
    t.packing_target = next;
    t.packed_porosity = pk.porosity;
    t.packing_reached = pk.control.reached;
    t.consolidated_porosity = cell.monitors().porosity;
    t.consolidated = cell.consolidation().converged;
    t.steps = pk.steps + cell.consolidation().steps;
    steps += t.steps;
    rep.trials.push_back(t);
    const double err = std::fabs(t.consolidated_porosity - target);
    if (err < kept_error) {
      kept_error = err;
      rep.porosity = t.consolidated_porosity;
      kept = std::move(pk);
    }
    if (err <= cc.tolerance) break;
    // the next packing target: n_p + (target − n_c) / slope (slope dn_c/dn_p: the last two
    // trials' secant, else 1)
    double slope = 1.0;
    if (rep.trials.size() >= 2) {
      const ConsolidatedPorosityTrial& a = rep.trials[rep.trials.size() - 2];
      const double s = (t.consolidated_porosity - a.consolidated_porosity) / (t.packed_porosity - a.packed_porosity);
      if (std::isfinite(s) && s >= 0.25 && s <= 4.0) slope = s;
    }
    next = std::clamp(t.packed_porosity + (target - t.consolidated_porosity) / slope, 0.21, 0.69);
  }
  rep.reached = kept_error <= cc.tolerance;
  std::ostringstream m;
  m.precision(4);
  std::ostringstream tr;  // the trials
  tr.precision(4);
  tr << " (packing target, packed, consolidated:";
  for (std::size_t k = 0; k < rep.trials.size(); ++k) {
    const ConsolidatedPorosityTrial& t = rep.trials[k];
    tr << (k ? "; " : " ") << t.packing_target << ", " << t.packed_porosity << ", " << t.consolidated_porosity;
  }
  tr << ")";
  if (!rep.reached) {
    std::ostringstream rule;
    rule.precision(4);
    rule << "no packing within ± " << cc.tolerance << " after " << rep.trials.size() << " packings" << tr.str();
    m << porosity_target_missed(true, target, rep.porosity, rule.str());
  } else {
    m << "consolidated porosity " << rep.porosity << " at " << spec.depth_m << " m (target " << target << " ± "
      << cc.tolerance << ") after " << rep.trials.size() << " packings" << tr.str();
  }
  rep.message = m.str();
  CellPacking out = std::move(*kept);
  out.consolidated_control = std::move(rep);
  out.steps = steps;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

CellPacking PileSegmentCell::make_packed(const PileCellSpec& spec, std::uint64_t seed, const SearchStart* start) {
  const auto t0 = std::chrono::steady_clock::now();
  const double dmin = spec.gravel.d_min * spec.grain_multiplier;
  const Box region = spec.box();
  Exclusion ex;
  ex.active = true;
  ex.radius = 0.5 * spec.pile_diameter_m;
  Gradation g{spec.gravel.d_min, spec.gravel.d_max, spec.distribution, spec.grain_multiplier};
  const double dstep_max = 1e-3 * g.d_mean_m();  // servo: walls move ≤ 1e-3 d_mean a step
  const bool automatic = spec.packing.friction < 0;
  const PorosityControl& pc = spec.packing.control;
  const Box gbox = region;  // legacy growth box
  // a cell around `box` with the grains given (or none: to be grown)
  auto new_cell = [&](const Box& box) {
    PileSegmentCell c;
    c.spec_ = spec;
    c.engine_ = make_cell_engine(spec.gravel, spec.packing_stress_Pa, spec.grain_multiplier, spec.local_damping,
                                 0.2 * dmin, spec.threads, spec.spatial_sort, kGrownOverlapTolerance);
    int idx[6];
    add_cell_walls(*c.engine_, box, spec, idx);
    c.bottom_ = idx[0]; c.top_ = idx[1]; c.front_ = idx[2]; c.back_ = idx[3];
    c.left_ = idx[4]; c.right_ = idx[5];
    Engine& e = *c.engine_;
    e.pile().active = true;
    e.pile().radius = ex.radius;
    e.pile().centre = {0.0, 0.0, 0.5 * spec.height_m};
    e.pile().friction = spec.pile_friction >= 0 ? spec.pile_friction : spec.gravel.friction;
    return c;
  };
  // isotropic servo at the packing stress (the mirror plane and the bottom stay fixed)
  auto servo_consolidate = [&](PileSegmentCell& c, double rate) {
    Engine& e = *c.engine_;
    for (PlaneWall& w : e.planes()) {
      if (w.name == "mirror" || w.name == "bottom") continue;  // bottom fixed: z origin kept
      w.motion = WallMotion::kServo;
      w.target_stress = spec.packing_stress_Pa;
      w.servo_max_velocity = rate * dstep_max / e.dt();
    }
    // the compaction of the packing always under the PFC servo (its porosity depends on the
    // speed of the compression; the servo choice is the consolidation's at depth)
    ConsolidationControl packing_servo = spec.consolidation;
    packing_servo.servo = ConsolidationServo::kPfc;
    c.consolidation_ = consolidate(e, packing_servo, &update_areas_cb, &c);
    if (!c.consolidation_.step.ok())
      throw UserError("packing consolidation failed: " + c.consolidation_.step.cause,
                      exit_code::kNumericalFault);
    return c.consolidation_;
  };
  auto snapshot = [&](PileSegmentCell& c, CellPacking& out) {
    Engine& e = *c.engine_;
    e.zero_velocities();
    out.x = e.particles().x;
    out.r = e.particles().r;
    out.box = e.domain();
    out.stress_Pa = spec.packing_stress_Pa;
    out.converged = c.consolidation_.converged;
    out.porosity = c.monitors().porosity;
  };
  CellPacking out;
  PackingControl grow_ctrl = spec.packing;
  if (automatic) grow_ctrl.friction = spec.gravel.friction;
  std::int64_t steps = 0;
  // grows the grains of `reg` (the region, or the coarse cell's) in `box` (≠ reg: the
  // control's growth box); returns the cell
  auto grow = [&](const Box& reg, const Box& box) {
    PileSegmentCell c = new_cell(box);
    StepReport r = grow_grains(*c.engine_, reg, box, ex, g, spec.porosity, grow_ctrl, seed, spec.packing_stress_Pa);
    if (!r.ok()) throw UserError("packing failed: " + r.cause, exit_code::kNumericalFault);
    steps += c.engine_->counters().steps;
    c.engine_->zero_velocities();
    return c;
  };
  if (!automatic) {  // legacy: grown at the target in the region, servo with the gravel's f
    PileSegmentCell grown = grow(region, gbox);
    const std::int64_t s0 = grown.engine_->counters().steps;
    servo_consolidate(grown, 1.0);
    snapshot(grown, out);
    steps += grown.engine_->counters().steps - s0;
  } else {
    // trials (search_porosity): the servo at the packing stress with friction f, then again
    // with the gravel's
    const auto grown = [&](const Box& reg, const Box& box) {
      PileSegmentCell gc = grow(reg, box);
      return GrownGrains{gc.engine_->particles().x, gc.engine_->particles().r};
    };
    const auto compact = [&](const Box& box, const GrownGrains& grains, double f,
                             const KeepTrial& keep) {
      PileSegmentCell c = new_cell(box);
      Engine& e = *c.engine_;
      e.particles().add(grains.x, grains.r, spec.gravel.density);
      ContactSpec law = e.contact();
      ContactSpec comp = law;
      comp.friction = f;
      e.set_contact(comp);
      StepReport sr = set_stable_dt(e, kPackingDtFactor);
      if (sr.ok()) sr = e.initialize();
      if (!sr.ok()) throw UserError("packing trial: " + sr.cause, exit_code::kNumericalFault);
      PorosityTrial t;
      const bool c1 = servo_consolidate(c, 1.0).converged;
      e.set_contact(law);  // the gravel's f, then equilibrium again at the packing stress
      const bool c2 = servo_consolidate(c, 1.0).converged;
      t.converged = c1 && c2;
      t.steps = e.counters().steps;
      t.porosity = c.monitors().porosity;
      steps += t.steps;
      if (keep({t.porosity, e.particles().x, e.particles().r, e.domain()})) snapshot(c, out);
      return t;
    };
    // the cell's own friction: its engine's contact law at the packing stress
    const double f_cell = spec.gravel.contact_at(spec.packing_stress_Pa, spec.grain_multiplier).friction;
    out.control =
        search_porosity(region, ex, spec.porosity, f_cell, pc, g.multiplier * g.d_max_m, grown, compact, start);
  }
  out.steps = steps;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

PileSegmentCell PileSegmentCell::from_packing(const PileCellSpec& spec,
                                              const CellPacking& packing) {
  const auto pr = spec.validate();
  if (!pr.empty())
    throw UserError("invalid pile cell:\n" + format_problems(pr), exit_code::kBadInput);
  PileSegmentCell c;
  c.spec_ = spec;
  const double p = spec.contact_stiffness_stress_Pa();
  const double dmin = spec.gravel.d_min * spec.grain_multiplier;
  c.engine_ = make_cell_engine(spec.gravel, p, spec.grain_multiplier, spec.local_damping, 0.2 * dmin, spec.threads,
                               spec.spatial_sort);
  Engine& e = *c.engine_;
  int idx[6];
  add_cell_walls(e, packing.box, spec, idx);
  c.bottom_ = idx[0]; c.top_ = idx[1]; c.front_ = idx[2]; c.back_ = idx[3];
  c.left_ = idx[4]; c.right_ = idx[5];
  e.pile().active = true;
  e.pile().radius = 0.5 * spec.pile_diameter_m;
  e.pile().centre = {0.0, 0.0, 0.5 * spec.height_m};
  e.pile().friction = spec.pile_friction >= 0 ? spec.pile_friction : spec.gravel.friction;
  c.x0_ = 0.0;
  // grains from the packing, sizes unchanged (the radii are the packing's)
  e.particles().add(packing.x, packing.r, spec.gravel.density);
  StepReport r = set_stable_dt(e, spec.dt_factor);
  if (!r.ok()) throw UserError("cell time step: " + r.cause, exit_code::kNumericalFault);
  r = e.initialize();
  if (!r.ok()) throw UserError("cell initialise: " + r.cause, exit_code::kNumericalFault);
  const double sv = spec.vertical_stress_Pa();
  const double dmean = 0.5 * (spec.gravel.d_min + spec.gravel.d_max) * spec.grain_multiplier;
  const double vmax = 1e-3 * dmean / e.dt();
  for (int i = 1; i < 6; ++i) {
    PlaneWall& w = e.planes()[static_cast<std::size_t>(idx[i])];
    if (w.name == "mirror") continue;
    w.motion = WallMotion::kServo;
    w.target_stress = w.name == "top" ? sv : spec.k0 * sv;
    w.servo_max_velocity = vmax;
  }
  if (spec.pile_servo) {
    // The pile floats laterally (x; y too without the mirror plane) at zero net force of the
    // grains while the walls consolidate, so no lateral force is locked in by the unequal
    // soil in front and behind; its residual is judged against the lateral stress on the
    // pile's projected area, K0 σ_v D h.
    CylinderWall& pile = e.pile();
    pile.servo_axes = {1.0, spec.half_symmetry ? 0.0 : 1.0};
    pile.servo_max_velocity = vmax;
    pile.servo_force_scale = (spec.half_symmetry ? 0.5 : 1.0) * spec.k0 * sv *
                             spec.pile_diameter_m * spec.height_m;
  }
  c.consolidation_ = consolidate(e, spec.consolidation, &update_areas_cb, &c);
  // lateral walls fixed during the push (A18 choice); the top keeps its servo at σ_v
  for (int i = 2; i < 6; ++i) {
    PlaneWall& w = e.planes()[static_cast<std::size_t>(idx[i])];
    w.motion = WallMotion::kFixed;
    w.velocity.setZero();
  }
  CylinderWall& pile = e.pile();
  pile.servo_axes.setZero();
  pile.servo_force_scale = 0.0;
  pile.velocity.setZero();
  c.x0_ = pile.centre[0];  // y = 0 where the pile came to rest
  c.update_areas();
  if (!c.consolidation_.step.ok())
    throw UserError("cell consolidation failed: " + c.consolidation_.step.cause,
                    exit_code::kNumericalFault);
  // the residual lateral force at y = 0 (zero force only within the servo's tolerance, or
  // the locked-in force of a fixed pile): removed from every p the cell reports
  c.p0_ = c.p_raw_N_m();
  c.p0_noise_ = c.monitors().p_noise_N_m;
  return c;
}

PileSegmentCell PileSegmentCell::build(const PileCellSpec& spec, std::uint64_t seed) {
  return from_packing(spec, make_packing(spec, seed));
}

PileSegmentCell PileSegmentCell::from_checkpoint(const PileCellSpec& spec,
                                                 const std::string& blob) {
  PileSegmentCell c;
  c.spec_ = spec;
  const double dmin = spec.gravel.d_min * spec.grain_multiplier;
  c.engine_ = make_cell_engine(spec.gravel, spec.contact_stiffness_stress_Pa(), spec.grain_multiplier, spec.local_damping,
                               0.2 * dmin, spec.threads, spec.spatial_sort);
  c.restore(blob);
  const Engine& e = *c.engine_;
  c.bottom_ = plane_index(e, "bottom");
  c.top_ = plane_index(e, "top");
  c.front_ = plane_index(e, "front");
  c.back_ = plane_index(e, "back");
  c.left_ = plane_index(e, spec.half_symmetry ? "mirror" : "side_lo");
  c.right_ = plane_index(e, "side_hi");
  return c;
}

std::string packing_to_blob(const CellPacking& p) {
  BlobWriter w;
  w.b = "DBCELLPACK1";
  w.i64(p.r.size());
  for (Eigen::Index i = 0; i < p.r.size(); ++i) {
    w.f64(p.x(0, i)); w.f64(p.x(1, i)); w.f64(p.x(2, i)); w.f64(p.r[i]);
  }
  for (int k = 0; k < 3; ++k) { w.f64(p.box.lo[k]); w.f64(p.box.hi[k]); }
  w.f64(p.porosity); w.f64(p.stress_Pa); w.i64(p.converged ? 1 : 0); w.i64(p.steps); w.f64(p.wall_s);
  // porosity control (appended: older blobs end here)
  const PorosityControlReport& c = p.control;
  w.i64(c.active ? 1 : 0); w.i64(c.reached ? 1 : 0); w.f64(c.target); w.f64(c.porosity);
  w.f64(c.parameter); w.f64(c.friction); w.f64(c.generation_porosity);
  w.i64(static_cast<std::int64_t>(c.trials.size()));
  for (const PorosityTrial& t : c.trials) {
    w.f64(t.parameter); w.f64(t.friction); w.f64(t.generation_porosity); w.f64(t.porosity);
    w.i64(t.steps); w.i64(t.converged ? 1 : 0);
  }
  w.str(c.message);
  // the coarse cell's trials (appended only when there are, or a consolidated control follows:
  // a packing without them keeps its bytes)
  const ConsolidatedPorosityReport& cr = p.consolidated_control;
  if (!c.coarse_trials.empty() || cr.active) {
    w.i64(static_cast<std::int64_t>(c.coarse_trials.size()));
    for (const PorosityTrial& t : c.coarse_trials) {
      w.f64(t.parameter); w.f64(t.friction); w.f64(t.generation_porosity); w.f64(t.porosity);
      w.i64(t.steps); w.i64(t.converged ? 1 : 0);
    }
  }
  if (cr.active) {  // the consolidated control (appended)
    w.i64(cr.reached ? 1 : 0); w.f64(cr.target); w.f64(cr.tolerance); w.f64(cr.depth_m); w.f64(cr.porosity);
    w.i64(static_cast<std::int64_t>(cr.trials.size()));
    for (const ConsolidatedPorosityTrial& t : cr.trials) {
      w.f64(t.packing_target); w.f64(t.packed_porosity); w.i64(t.packing_reached ? 1 : 0);
      w.f64(t.consolidated_porosity); w.i64(t.consolidated ? 1 : 0); w.i64(t.steps);
    }
    w.str(cr.message);
  }
  return w.b;
}

CellPacking packing_from_blob(const std::string& blob) {
  if (blob.compare(0, 11, "DBCELLPACK1") != 0)
    throw UserError("not a cell packing file (bad magic)", exit_code::kIo);
  BlobReader r{blob, 11};
  CellPacking p;
  const std::int64_t n = r.i64();
  if (n < 0 || static_cast<std::size_t>(n) > blob.size() / 32)
    throw UserError("cell packing file corrupt (count)", exit_code::kIo);
  p.x.resize(3, n);
  p.r.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    p.x(0, i) = r.f64(); p.x(1, i) = r.f64(); p.x(2, i) = r.f64(); p.r[i] = r.f64();
  }
  for (int k = 0; k < 3; ++k) { p.box.lo[k] = r.f64(); p.box.hi[k] = r.f64(); }
  p.porosity = r.f64(); p.stress_Pa = r.f64(); p.converged = r.i64() != 0; p.steps = r.i64();
  p.wall_s = r.f64();
  if (r.pos < r.b.size()) {
    PorosityControlReport& c = p.control;
    c.active = r.i64() != 0; c.reached = r.i64() != 0; c.target = r.f64(); c.porosity = r.f64();
    c.parameter = r.f64(); c.friction = r.f64(); c.generation_porosity = r.f64();
    const std::int64_t nt = r.i64();
    if (nt < 0 || nt > 1000) throw UserError("cell packing file corrupt (trials)", exit_code::kIo);
    for (std::int64_t k = 0; k < nt; ++k) {
      PorosityTrial t;
      t.parameter = r.f64(); t.friction = r.f64(); t.generation_porosity = r.f64(); t.porosity = r.f64();
      t.steps = r.i64(); t.converged = r.i64() != 0;
      c.trials.push_back(t);
    }
    c.message = r.str();
    if (r.pos < r.b.size()) {
      const std::int64_t nc = r.i64();
      if (nc < 0 || nc > 1000) throw UserError("cell packing file corrupt (coarse trials)", exit_code::kIo);
      for (std::int64_t k = 0; k < nc; ++k) {
        PorosityTrial t;
        t.parameter = r.f64(); t.friction = r.f64(); t.generation_porosity = r.f64(); t.porosity = r.f64();
        t.steps = r.i64(); t.converged = r.i64() != 0; t.coarse = true;
        c.coarse_trials.push_back(t);
      }
    }
    if (r.pos < r.b.size()) {
      ConsolidatedPorosityReport& cr = p.consolidated_control;
      cr.active = true;
      cr.reached = r.i64() != 0; cr.target = r.f64(); cr.tolerance = r.f64(); cr.depth_m = r.f64();
      cr.porosity = r.f64();
      const std::int64_t nt2 = r.i64();
      if (nt2 < 1 || nt2 > 1000) throw UserError("cell packing file corrupt (consolidated trials)", exit_code::kIo);
      for (std::int64_t k = 0; k < nt2; ++k) {
        ConsolidatedPorosityTrial t;
        t.packing_target = r.f64(); t.packed_porosity = r.f64(); t.packing_reached = r.i64() != 0;
        t.consolidated_porosity = r.f64(); t.consolidated = r.i64() != 0; t.steps = r.i64();
        cr.trials.push_back(t);
      }
      cr.message = r.str();
    }
  }
  r.finish();
  return p;
}

double PileSegmentCell::velocity_for_inertial_number(const PileCellSpec& s, double inertial_number) {
  // I = γ̇ d / sqrt(p/ρ_s) with γ̇ = v / D (docs/gravel_py.md §5)
  const double d = 0.5 * (s.gravel.d_min + s.gravel.d_max) * s.grain_multiplier;
  return inertial_number * s.pile_diameter_m * std::sqrt(s.mean_stress_Pa() / s.gravel.density) / d;
}

double PileSegmentCell::velocity_for_inertial_number(double inertial_number) const {
  return velocity_for_inertial_number(spec_, inertial_number);
}

double PileSegmentCell::y_m() const {
  return spec_.push_sign * (engine_->pile().centre[0] - x0_);
}

std::pair<double, double> PileSegmentCell::window_m() const {
  const PlaneWall& top = engine_->planes()[static_cast<std::size_t>(top_)];
  const PlaneWall& bot = engine_->planes()[static_cast<std::size_t>(bottom_)];
  const double h = top.point[2] - bot.point[2];
  return {spec_.wall_zone_m, h - spec_.wall_zone_m};
}

double PileSegmentCell::p_raw_N_m() const {
  if (spec_.wall_zone_m > 0) {
    const auto [lo, hi] = window_m();
    return p_raw_window_N_m(lo, hi);
  }
  const PlaneWall& top = engine_->planes()[static_cast<std::size_t>(top_)];
  const PlaneWall& bot = engine_->planes()[static_cast<std::size_t>(bottom_)];
  const double h = top.point[2] - bot.point[2];
  const double mult = spec_.half_symmetry ? 2.0 : 1.0;
  return -mult * spec_.push_sign * engine_->pile().force[0] / h;
}

double PileSegmentCell::p_N_m() const { return p_raw_N_m() - p0_; }

double PileSegmentCell::p_raw_window_N_m(double z_lo, double z_hi) const {
  const double zb = engine_->planes()[static_cast<std::size_t>(bottom_)].point[2];
  const auto& wc = engine_->pile().contacts;
  const Eigen::Matrix3Xd& x = engine_->particles().x;
  double fx = 0.0;
  for (std::size_t k = 0; k < wc.particle.size(); ++k) {
    const double z = x(2, wc.particle[k]) - zb;
    if (z >= z_lo && z < z_hi) fx += wc.force[3 * k];
  }
  const double mult = spec_.half_symmetry ? 2.0 : 1.0;
  return -mult * spec_.push_sign * fx / (z_hi - z_lo);
}

std::vector<CellZSlab> PileSegmentCell::z_profile(int bins) const {
  DB_CHECK(bins > 0, "z_profile bins " << bins);
  const Engine& e = *engine_;
  const Box b = e.domain();
  const double h = b.hi[2] - b.lo[2], dz = h / bins;
  const double R = 0.5 * spec_.pile_diameter_m;
  const double area = (b.hi[0] - b.lo[0]) * (b.hi[1] - b.lo[1]) -
                      (spec_.half_symmetry ? 0.5 : 1.0) * std::numbers::pi * R * R;
  std::vector<CellZSlab> out(static_cast<std::size_t>(bins));
  std::vector<double> solid(out.size(), 0.0);
  std::vector<Eigen::Vector3d> sv(out.size(), Eigen::Vector3d::Zero());
  const std::vector<double> ps = e.particle_stress();
  const ParticleStore& p = e.particles();
  // volume of the sphere (centre c, radius r) between the levels a < b, exact
  auto slice = [](double c, double r, double a, double bz) {
    const double lo = std::max(a - c, -r), hi = std::min(bz - c, r);
    if (hi <= lo) return 0.0;
    return std::numbers::pi * (r * r * (hi - lo) - (hi * hi * hi - lo * lo * lo) / 3.0);
  };
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const double r = p.r[i], zc = p.x(2, i) - b.lo[2];
    const int k0 = std::max(0, static_cast<int>(std::floor((zc - r) / dz)));
    const int k1 = std::min(bins - 1, static_cast<int>(std::floor((zc + r) / dz)));
    for (int k = k0; k <= k1; ++k) {
      const double v = slice(zc, r, k * dz, (k + 1) * dz);
      solid[static_cast<std::size_t>(k)] += v;
      for (int a = 0; a < 3; ++a)
        sv[static_cast<std::size_t>(k)][a] += v * ps[9 * static_cast<std::size_t>(i) + 4 * static_cast<std::size_t>(a)];
    }
  }
  const auto& wc = e.pile().contacts;
  for (int k = 0; k < bins; ++k) {
    CellZSlab& s = out[static_cast<std::size_t>(k)];
    s.z_lo_m = k * dz;
    s.z_hi_m = (k + 1) * dz;
    const double vol = area * dz;
    s.porosity = 1.0 - solid[static_cast<std::size_t>(k)] / vol;
    s.sigma_xx_Pa = sv[static_cast<std::size_t>(k)][0] / vol;
    s.sigma_yy_Pa = sv[static_cast<std::size_t>(k)][1] / vol;
    s.sigma_zz_Pa = sv[static_cast<std::size_t>(k)][2] / vol;
  }
  for (std::size_t c = 0; c < wc.particle.size(); ++c) {
    const double zc = p.x(2, wc.particle[c]) - b.lo[2];
    const int k = std::clamp(static_cast<int>(std::floor(zc / dz)), 0, bins - 1);
    CellZSlab& s = out[static_cast<std::size_t>(k)];
    const double f2 = wc.force[3 * c] * wc.force[3 * c] + wc.force[3 * c + 1] * wc.force[3 * c + 1];
    if (f2 > 0) ++s.pile_contacts;
    s.p_raw_N_m += wc.force[3 * c];  // F_x of the slab, to p below
  }
  const double mult = spec_.half_symmetry ? 2.0 : 1.0;
  for (CellZSlab& s : out) s.p_raw_N_m *= -mult * spec_.push_sign / dz;
  return out;
}

PushReport PileSegmentCell::push_to(double y_target, const PushControl& ctrl) {
  Engine& e = *engine_;
  PushReport rep;
  const double v = ctrl.velocity_m_s > 0 ? ctrl.velocity_m_s
                                         : velocity_for_inertial_number(ctrl.inertial_number_max);
  rep.velocity_m_s = v;
  const double dy = y_target - y_m();
  const std::int64_t n =
      dy == 0.0 ? 0 : static_cast<std::int64_t>(std::ceil(std::fabs(dy) / (v * e.dt())));
  double psum = 0.0;
  if (n > 0) {
    const double vs = dy / (static_cast<double>(n) * e.dt());  // exact arrival speed
    e.pile().velocity = {spec_.push_sign * vs, 0.0, 0.0};
    // advance() in pieces of at most 200 steps with p summed after each step (the same bits as
    // one advance or a step() loop), the stop hook polled between them
    const std::int64_t s0 = e.counters().steps;
    for (std::int64_t d = 0; d < n && rep.step.ok(); d += 200) {
      poll_preparation_stop("push", e.counters().steps);
      rep.step = e.advance(std::min<std::int64_t>(200, n - d), [&](const Engine&) { psum += p_N_m(); });
    }
    rep.steps = e.counters().steps - s0;
    e.pile().velocity.setZero();
    rep.p_mean_N_m = psum / static_cast<double>(std::max<std::int64_t>(rep.steps, 1));
  } else {
    rep.p_mean_N_m = p_N_m();
  }
  Monitors m = e.monitors();
  rep.inertial_number = m.inertial_number;
  if (rep.step.ok() && ctrl.relax) {
    std::int64_t k = 0;
    while (k < ctrl.relax_max_steps) {
      poll_preparation_stop("push (relaxation)", e.counters().steps);
      rep.step = e.advance(100);
      k += 100;
      rep.steps += 100;
      if (!rep.step.ok()) break;
      m = e.monitors();
      if (m.unbalanced_force_ratio < ctrl.relax_ufr) {
        rep.relaxed = true;
        break;
      }
    }
  }
  rep.ufr = m.unbalanced_force_ratio;
  rep.y_m = y_m();
  rep.p_N_m = p_N_m();
  return rep;
}

CellMonitors PileSegmentCell::monitors() const {
  const Engine& e = *engine_;
  CellMonitors c;
  const auto& P = e.planes();
  auto st = [&](int i) { return P[static_cast<std::size_t>(i)].normal_stress(); };
  c.depth_m = spec_.depth_m;
  c.sigma_v_target_Pa = P[static_cast<std::size_t>(top_)].target_stress;
  c.sigma_top_Pa = st(top_);
  c.sigma_bottom_Pa = st(bottom_);
  c.sigma_front_Pa = st(front_);
  c.sigma_back_Pa = st(back_);
  c.sigma_side_Pa = spec_.half_symmetry ? st(right_) : 0.5 * (st(left_) + st(right_));
  const double lat = (c.sigma_front_Pa + c.sigma_back_Pa + 2.0 * c.sigma_side_Pa) / 4.0;
  const double vert = 0.5 * (c.sigma_top_Pa + c.sigma_bottom_Pa);
  c.k0_measured = vert > 0 ? lat / vert : 0.0;
  c.mean_stress_Pa = (vert + 2.0 * lat) / 3.0;
  const Box b = e.domain();
  c.height_m = b.hi[2] - b.lo[2];
  const double R = 0.5 * spec_.pile_diameter_m;
  const double vpile = (spec_.half_symmetry ? 0.5 : 1.0) * std::numbers::pi * R * R * c.height_m;
  if (spec_.wall_zone_m > 0) {  // the measuring window
    const auto [lo, hi] = window_m();
    Box w = b;
    w.lo[2] = b.lo[2] + lo;
    w.hi[2] = b.lo[2] + hi;
    const double vw = (spec_.half_symmetry ? 0.5 : 1.0) * std::numbers::pi * R * R * (hi - lo);
    c.porosity = 1.0 - (1.0 - e.porosity(w)) * w.volume() / (w.volume() - vw);
  } else {
    const double solid = (1.0 - e.porosity(b)) * b.volume();
    c.porosity = 1.0 - solid / (b.volume() - vpile);
  }
  c.kn_N_m = e.contact().kn;
  c.dt_s = e.dt();
  const Monitors m = e.monitors(b.volume() - vpile);
  c.ufr = m.unbalanced_force_ratio;
  c.inertial_number = m.inertial_number;
  c.coordination = m.coordination;
  c.particles = static_cast<int>(e.particles().size());
  c.contacts = m.contacts;
  c.pile_contacts = e.pile().n_contacts;
  c.pile_force_x_N = e.pile().force[0];
  c.pile_force_y_N = e.pile().force[1];
  // Discreteness noise of p: F_x = Σ f_i cos θ_i over the pile contacts; for independent
  // directions var(F_x) = Σ |f_i|² / 2 → σ_p = sqrt(Σ|f_i|²/2) / h (× 2 with half symmetry).
  // (with wall_zone_m: the window's contacts, per metre of the window)
  const auto& wc = e.pile().contacts;
  const auto [wlo, whi] = window_m();
  const bool all = !(spec_.wall_zone_m > 0);
  double s2 = 0.0;
  for (std::size_t k = 0; k < wc.particle.size(); ++k) {
    const double z = e.particles().x(2, wc.particle[k]) - b.lo[2];
    if (!all && !(z >= wlo && z < whi)) continue;
    const double fx = wc.force[3 * k], fy = wc.force[3 * k + 1];
    s2 += fx * fx + fy * fy;
  }
  c.p_noise_N_m = (spec_.half_symmetry ? 2.0 : 1.0) * std::sqrt(0.5 * s2) / (all ? c.height_m : whi - wlo);
  return c;
}

std::string PileSegmentCell::checkpoint() const {
  BlobWriter w;
  w.b.append(kMagic, sizeof(kMagic));
  w.f64(x0_);
  w.i64(consolidation_.converged ? 1 : 0);
  w.i64(consolidation_.steps);
  w.f64(consolidation_.stress_error);
  w.f64(consolidation_.ufr);
  w.f64(p0_);
  w.f64(p0_noise_);
  w.str(engine_->checkpoint());
  return w.b;
}

void PileSegmentCell::restore(const std::string& blob) {
  if (blob.size() < sizeof(kMagic) || blob.compare(0, sizeof(kMagic), kMagic, sizeof(kMagic)) != 0)
    throw UserError("not a pile-segment cell checkpoint (bad magic)", exit_code::kIo);
  BlobReader r{blob, sizeof(kMagic)};
  x0_ = r.f64();
  consolidation_.converged = r.i64() != 0;
  consolidation_.steps = r.i64();
  consolidation_.stress_error = r.f64();
  consolidation_.ufr = r.f64();
  p0_ = r.f64();
  p0_noise_ = r.f64();
  const std::string engine = r.str();
  r.finish();
  engine_->restore(engine);
}

}  // namespace dembeam::dem
