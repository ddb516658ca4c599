#include "dem/full3d/soil_body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/check.hpp"
#include "core/cpu_clock.hpp"
#include "core/exit_codes.hpp"
#include "dem/cells/cell_common.hpp"
#include "dem/cells/pile_segment_cell.hpp"

namespace dembeam::dem {

namespace {
constexpr double kGravity = 9.81;  // [m/s²]
constexpr double kFillMargin = 3.0;  // the fill settles to H + this × d_max (header) [-]
}  // namespace

Box SoilBodySpec::box() const {
  const double D = pile_diameter_m;
  Box b;
  b.lo = {-behind_D * D, 0.0, 0.0};
  b.hi = {front_D * D, side_D * D, height_m()};
  return b;
}

double SoilBodySpec::unit_weight() const { return gravel.density * kGravity * (1.0 - porosity); }

double SoilBodySpec::reference_stress_Pa() const {
  if (stiffness_stress_Pa > 0) return stiffness_stress_Pa;
  return (1.0 + 2.0 * k0) / 3.0 * unit_weight() * 0.5 * embedded_m;
}

std::vector<Problem> SoilBodySpec::validate(const std::string& prefix) const {
  std::vector<Problem> out = gravel.validate(prefix + ".gravel");
  const std::string k = prefix + ".";
  const auto req = [&](bool ok, const std::string& key, double v, const std::string& rule) {
    if (ok && std::isfinite(v)) return;
    std::ostringstream os;
    os << v;
    out.push_back(Problem::of(k + key, os.str(), rule));
  };
  req(grain_multiplier > 0, "grain_multiplier", grain_multiplier, "must be > 0");
  req(porosity > 0.2 && porosity < 0.7, "porosity", porosity, "must be in (0.2, 0.7)");
  req(pile_diameter_m > 0, "pile_diameter_m", pile_diameter_m, "must be > 0 [m]");
  req(embedded_m > 0, "embedded_m", embedded_m, "must be > 0 [m]");
  req(stick_up_m >= 0, "stick_up_m", stick_up_m, "must be >= 0 [m]");
  req(segments >= 1, "segments", segments, "must be >= 1");
  const double dmax = gravel.d_max * grain_multiplier;
  // the pile must not touch the far walls and a grain must fit between them and the pile
  const double gap = 0.5 + dmax / pile_diameter_m;
  req(front_D > gap, "front_D", front_D, "must exceed 1/2 + d_max/D (the pile and a grain)");
  req(behind_D > gap, "behind_D", behind_D, "must exceed 1/2 + d_max/D (the pile and a grain)");
  req(side_D > gap, "side_D", side_D, "must exceed 1/2 + d_max/D (the pile and a grain)");
  req(below_toe_D * pile_diameter_m >= dmax, "below_toe_D", below_toe_D,
      "must leave at least one grain (d_max) below the toe");
  req(k0 > 0 && k0 <= 2, "k0", k0, "must be in (0, 2]");
  req(local_damping >= 0 && local_damping < 1, "local_damping", local_damping, "must be in [0, 1)");
  const std::string dt_rule = dt_factor_rule(dt_factor);
  req(dt_rule.empty(), "dt_factor", dt_factor, dt_rule);
  req(settle_ufr > 0, "settle_ufr", settle_ufr, "must be > 0");
  req(settle_max_steps > 0, "settle_max_steps", static_cast<double>(settle_max_steps), "must be > 0");
  req(threads >= 0, "threads", threads, "must be >= 0");
  if (!std::isnan(porosity_parameter))
    req(porosity_parameter >= -1 && porosity_parameter <= 1, "porosity_parameter", porosity_parameter,
        "must be in [-1, 1] (the porosity control's x)");
  req(packing.control.coarse_fraction == 0, "packing_coarse_fraction", packing.control.coarse_fraction,
      "must be 0: the full 3-D body has no coarse-seeded search (a pile-segment or triaxial cell's)");
  req(packing.relax_stress_ratio == 0, "packing_relax_stress_ratio", packing.relax_stress_ratio,
      "must be 0: the full 3-D body relaxes its growth by the unbalanced-force ratio only (a pile-segment or triaxial cell's option)");
  req(packing_stress_Pa >= 0, "packing_stress_Pa", packing_stress_Pa, "must be >= 0 (0 = gamma H / 2) [Pa]");
  req(stiffness_stress_Pa >= 0, "stiffness_stress_Pa", stiffness_stress_Pa,
      "must be >= 0 (0 = the rule's (1 + 2 K0)/3 gamma L/2) [Pa]");
  return out;
}

SoilBody::SoilBody(SoilBody&&) noexcept = default;
SoilBody& SoilBody::operator=(SoilBody&&) noexcept = default;
SoilBody::~SoilBody() = default;

SoilBody SoilBody::build(const SoilBodySpec& spec, std::uint64_t seed) {
  const std::vector<Problem> pr = spec.validate();
  if (!pr.empty()) throw UserError("invalid soil body:\n" + format_problems(pr), exit_code::kBadInput);
  const CpuWallMark t0;
  if (spec.packing.friction >= 0) return build_once(spec, seed, false, 0.0, nullptr);
  const PorosityControl& pc = spec.packing.control;
  SoilBody best;
  bool have = false;
  double best_err = 0.0;
  std::int64_t steps = 0;
  std::vector<PreparationCost> costs;
  // one trial: one preparation in the box of height H (with the fill, the first preparation
  // only: the fill and the levelling follow for the kept trial alone, from its settled ground);
  // the body strictly closest to the target is kept (the search's own rule, so the report
  // names the body kept)
  SoilBodySpec trial_spec = spec;
  trial_spec.level_ground = false;
  auto trial = [&](double x) {
    PorosityTrial t;
    const CpuWallMark tt;
    SoilBody b = build_once(trial_spec, seed, true, x, &t);
    steps += b.report_.steps;
    PreparationCost c;
    c.wall_s = tt.wall_s(), c.cpu_s = tt.cpu_s(), c.steps = b.report_.steps, c.grains = b.report_.grains;
    if (!b.report_.step.ok()) c.failure = b.report_.step.cause;
    else if (!b.report_.settled) c.failure = "not settled";
    costs.push_back(c);
    const double err = std::fabs(t.porosity - spec.porosity);
    if (b.report_.step.ok() && (!have || err < best_err)) {
      best = std::move(b);
      best_err = err;
      have = true;
    } else if (!have && !b.report_.step.ok()) {
      best = std::move(b);  // a failed trial: its report says why (a later success replaces it)
    }
    return t;
  };
  PorosityControlReport rep;
  if (std::isfinite(spec.porosity_parameter)) {
    PorosityTrial t = trial(spec.porosity_parameter);
    t.parameter = spec.porosity_parameter;
    rep.active = true;
    rep.target = spec.porosity;
    rep.porosity = t.porosity;
    rep.parameter = t.parameter;
    rep.friction = t.friction;
    rep.generation_porosity = t.generation_porosity;
    rep.trials.push_back(t);
    rep.reached = std::fabs(t.porosity - spec.porosity) <= pc.tolerance;
    std::ostringstream os;
    os.precision(4);
    os << "porosity " << t.porosity << " (target " << spec.porosity << ") at the given parameter x = "
       << t.parameter << " (compaction friction " << t.friction << ", growth porosity " << t.generation_porosity
       << "; not searched)";
    rep.message = os.str();
  } else {
    rep = search_compaction(spec.porosity, pc, trial);
  }
  if (spec.level_ground && have) {
    // the kept trial filled and levelled: the same preparation as one trial at its x with the
    // fill (build_once's first preparation is this trial's, bit for bit)
    if (best.report_.step.ok() && best.report_.settled) {
      const SoilBody first = std::move(best);
      PorosityTrial t;
      best = build_once(spec, seed, true, rep.parameter, &t, &first);
      steps += best.report_.steps - first.report_.steps;
    } else {
      best.spec_ = spec;  // not settled: its report says why
    }
  }
  best.report_.control = rep;
  best.report_.steps = steps;
  best.report_.trial_costs = costs;
  best.report_.wall_s = t0.wall_s();
  best.report_.cpu_s = t0.cpu_s();
  return best;
}

SoilBody SoilBody::build_once(const SoilBodySpec& spec, std::uint64_t seed, bool control, double x,
                              PorosityTrial* trial, const SoilBody* first_done) {
  const CpuWallMark t0;
  SoilBody b;
  b.spec_ = spec;
  const double D = spec.pile_diameter_m, H = spec.height_m();
  const double dmin = spec.gravel.d_min * spec.grain_multiplier, dmax = spec.gravel.d_max * spec.grain_multiplier;
  const double p_ref = spec.reference_stress_Pa();
  const PorosityControl& pc = spec.packing.control;
  PorosityTrial own;
  if (!trial) trial = &own;  // the first preparation of a levelled body reports through its caller
  // the fill's height from a first preparation without it (header, "Ground"): the settled
  // ground of a body scales with the height it is prepared in
  double H_f = H;
  std::int64_t steps = 0;
  if (spec.level_ground && first_done) {
    // the first preparation already made (the kept trial of the search): its settled ground
    DB_CHECK(first_done->report_.step.ok() && first_done->report_.settled, "first preparation not settled");
    steps += first_done->report_.steps;
    b.report_.fill_first_ground_z_m = first_done->report_.ground_z_m;
    b.report_.first = first_done->report_.first;
    H_f = H * (H + kFillMargin * dmax) / first_done->report_.ground_z_m;
  } else if (spec.level_ground) {
    SoilBodySpec first = spec;
    first.level_ground = false;
    SoilBody b0 = build_once(first, seed, control, x, nullptr);
    steps += b0.report_.steps;
    if (!b0.report_.step.ok() || !b0.report_.settled) {  // its report says why
      b0.spec_ = spec;
      *trial = PorosityTrial{};
      trial->parameter = x;
      trial->generation_porosity = control ? pc.generation_porosity_at(x, spec.porosity) : spec.porosity;
      trial->friction = pc.friction_at(x, spec.gravel.friction);
      trial->porosity = std::numeric_limits<double>::quiet_NaN();
      trial->steps = steps;
      return b0;
    }
    b.report_.fill_first_ground_z_m = b0.report_.ground_z_m;
    b.report_.first = b0.report_.first;
    H_f = H * (H + kFillMargin * dmax) / b0.report_.ground_z_m;
  }
  const CpuWallMark t_prep;  // this preparation (the fill's, or the only one)
  const bool fill = H_f > H;
  // walls: all fixed and frictionless (see the header); the grains are prepared in the box of
  // the fill's height (H without the fill); with the control the top wall starts at the height
  // of the growth porosity n_g (the grains of the target porosity of the box in a box of
  // porosity n_g: the soil volume is ∝ the height, the pile's exclusion being a vertical
  // cylinder through the whole box)
  const Box box = spec.box();
  Box fbox = box;
  fbox.hi[2] = H_f;
  Box gbox = fbox;
  const double ng = control ? pc.generation_porosity_at(x, spec.porosity) : spec.porosity;
  if (control) gbox.hi[2] = fbox.lo[2] + (fbox.hi[2] - fbox.lo[2]) * (1.0 - spec.porosity) / (1.0 - ng);
  // the pile: segments over the embedded length, then the stick-up
  SegmentedPileSpec ps;
  ps.radius = 0.5 * D;
  ps.friction = spec.gravel.friction;
  ps.closed_toe = true;  // a closed-ended pile: grains under the toe stay under it
  ps.z_edges = equal_segments(H - spec.embedded_m, H, spec.segments);
  if (spec.stick_up_m > 0) ps.z_edges.push_back(H + spec.stick_up_m);
  // an engine with the body's walls (top wall at z_top) and a pile of `pile`
  auto make_engine = [&](double z_top, const SegmentedPileSpec& pile) {
    b.engine_ = make_cell_engine(spec.gravel, p_ref, spec.grain_multiplier, spec.local_damping, 0.2 * dmin,
                                 spec.threads, /*spatial_sort=*/true, kGrownOverlapTolerance);
    Engine& e = *b.engine_;
    const Eigen::Vector3d ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
    auto plane = [&](const char* name, const Eigen::Vector3d& point, const Eigen::Vector3d& n) {
      PlaneWall w;
      w.name = name;
      w.point = point;
      w.normal = n;
      return e.add_plane(w);
    };
    plane("base", box.lo, ez);
    b.top_ = plane("top", Eigen::Vector3d(box.hi[0], box.hi[1], z_top), -ez);
    plane("front", box.hi, -ex);
    plane("back", box.lo, ex);
    b.mirror_ = plane("mirror", box.lo, ey);
    plane("side", box.hi, -ey);
    b.pile_ = SegmentedPile::attach(e, pile);
  };
  // stiffness_per_grain: each grain's factor from Eq 2 at its depth below the pile's ground H
  auto assign_stiffness = [&]() {
    if (!spec.stiffness_per_grain) return;
    Engine& e = *b.engine_;
    const ParticleStore& p = e.particles();
    const double k_ref = spec.gravel.stiffness_at(p_ref, spec.grain_multiplier);
    const double c_p = (1.0 + 2.0 * spec.k0) / 3.0 * spec.unit_weight();
    Eigen::VectorXd c(p.size());
    for (Eigen::Index i = 0; i < p.size(); ++i)
      c[i] = spec.gravel.stiffness_at(c_p * std::max(H - p.x(2, i), dmax), spec.grain_multiplier) / k_ref;
    e.set_stiffness_factors(c);
    b.report_.stiffness_factor_min = c.size() > 0 ? c.minCoeff() : 1.0;
    b.report_.stiffness_factor_max = c.size() > 0 ? c.maxCoeff() : 1.0;
  };
  // settled: the unbalanced-force ratio AND the global vertical residual |Σ F_z| / W below
  // settle_ufr at two checks in a row (just after gravity is switched on the ratio is already
  // small, the contact forces of the grown packing dwarfing the weights, while the body has
  // not yet taken its weight)
  auto settle = [&](StepReport r) {
    Engine& e = *b.engine_;
    e.planes()[static_cast<std::size_t>(b.top_)].point[2] = H + 1e3 * D;  // a free surface
    e.force_rebuild();
    e.set_gravity({0.0, 0.0, -kGravity});
    assign_stiffness();
    if (r.ok()) r = set_stable_dt(e, spec.dt_factor);
    const ParticleStore& p = e.particles();
    const double W = p.m.sum() * kGravity;
    std::int64_t n = 0;
    int passed = 0;
    b.report_.settled = false;
    while (r.ok() && n < spec.settle_max_steps) {
      poll_preparation_stop("soil body (settling)", e.counters().steps);
      r = e.advance(200);
      n += 200;
      b.report_.ufr = e.monitors().unbalanced_force_ratio;
      b.report_.vertical_residual = std::fabs(p.f.row(2).sum()) / W;
      passed = b.report_.ufr < spec.settle_ufr && b.report_.vertical_residual < spec.settle_ufr ? passed + 1 : 0;
      if (passed >= 2) {
        b.report_.settled = true;
        break;
      }
    }
    return r;
  };
  // preparation: the pile's top segment raised through the fill (no grain enters it from above)
  SegmentedPileSpec prep = ps;
  if (fill) prep.z_edges.back() = std::max(prep.z_edges.back(), gbox.hi[2] + dmax);
  make_engine(gbox.hi[2], prep);
  Engine& e = *b.engine_;
  b.report_.kn_N_m = e.contact().kn;
  // grains: the cells' radius expansion in the box, around the pile, under the top wall
  Gradation g;
  g.d_min_m = spec.gravel.d_min;
  g.d_max_m = spec.gravel.d_max;
  g.distribution = spec.distribution;
  g.multiplier = spec.grain_multiplier;
  Exclusion exc;
  exc.active = true;
  exc.radius = 0.5 * D;
  PackingControl grow = spec.packing;
  if (grow.friction < 0) grow.friction = spec.gravel.friction;  // the control grows with the gravel's f
  StepReport r = grow_grains(e, fbox, gbox, exc, g, spec.porosity, grow, seed);
  b.report_.grains = static_cast<int>(e.particles().size());
  PreparationCost prep_cost;
  prep_cost.grains = b.report_.grains;
  prep_cost.grow_steps = e.counters().steps;
  {
    trial->parameter = x;
    trial->generation_porosity = ng;
    trial->friction = pc.friction_at(x, spec.gravel.friction);
    trial->converged = true;
  }
  if (r.ok() && control) {
    // the top wall's servo at σ_c, with the compaction friction, then with the gravel's f
    e.zero_velocities();
    const ContactSpec law = e.contact();
    ContactSpec comp = law;
    comp.friction = trial->friction;
    e.set_contact(comp);
    r = set_stable_dt(e, spec.dt_factor);
    PlaneWall& top = e.planes()[static_cast<std::size_t>(b.top_)];
    top.area = (box.hi[0] - box.lo[0]) * (box.hi[1] - box.lo[1]) - 0.5 * std::numbers::pi * 0.25 * D * D;
    top.motion = WallMotion::kServo;
    top.target_stress = spec.compaction_stress_Pa();
    top.servo_max_velocity = 1e-3 * g.d_mean_m() / e.dt();  // ≤ 1e-3 d_mean a step, as the cells
    ConsolidationControl cc;
    cc.criterion = ConsolidationCriterion::kEnergy;
    cc.max_steps = spec.settle_max_steps;
    for (int pass = 0; pass < 2 && r.ok(); ++pass) {
      if (pass == 1) {
        e.set_contact(law);
        r = set_stable_dt(e, spec.dt_factor);
        if (!r.ok()) break;
      }
      const ConsolidationReport c = consolidate(e, cc, nullptr, nullptr);
      r = c.step;
      trial->converged = trial->converged && c.converged;
    }
    top.motion = WallMotion::kFixed;
    top.velocity.setZero();
  }
  prep_cost.compact_steps = e.counters().steps - prep_cost.grow_steps;
  b.report_.step = r;
  if (r.ok()) r = settle(r);
  steps += b.engine_->counters().steps;
  prep_cost.steps = b.engine_->counters().steps;
  prep_cost.settle_steps = prep_cost.steps - prep_cost.grow_steps - prep_cost.compact_steps;
  prep_cost.wall_s = t_prep.wall_s(), prep_cost.cpu_s = t_prep.cpu_s();
  (fill ? b.report_.fill : b.report_.first) = prep_cost;
  const CpuWallMark t_level;
  if (r.ok() && fill) {
    // levelling: the fill's ground must lie above H + d_max (grains to remove everywhere), every
    // grain whose centre lies above H is removed, the rest settle again in the body's engine
    b.report_.fill_grains = b.report_.grains;
    b.report_.fill_ground_z_m = b.measure_ground(nullptr, nullptr);
    if (!b.report_.settled) {
      // not settled: reported as such below (the fill is not levelled)
    } else if (!(b.report_.fill_ground_z_m >= H + dmax)) {
      std::ostringstream os;
      os << "the fill settled to a ground at " << b.report_.fill_ground_z_m << " m, below the pile's ground "
         << H << " m + d_max " << dmax << " m (a fill sized from a first preparation settling to "
         << b.report_.fill_first_ground_z_m << " m)";
      r.status = Status::kFatal;
      r.cause = os.str();
    } else {
      const ParticleStore& p = b.engine_->particles();
      std::vector<Eigen::Index> keep;
      for (Eigen::Index i = 0; i < p.size(); ++i)
        if (p.x(2, i) <= H) keep.push_back(i);
      Eigen::Matrix3Xd pos(3, static_cast<Eigen::Index>(keep.size()));
      Eigen::VectorXd rad(static_cast<Eigen::Index>(keep.size()));
      for (std::size_t k = 0; k < keep.size(); ++k) {
        pos.col(static_cast<Eigen::Index>(k)) = p.x.col(keep[k]);
        rad[static_cast<Eigen::Index>(k)] = p.r[keep[k]];
      }
      const double density = b.engine_->contact().density;
      b.engine_.reset();  // the fill's engine goes before the body's is made
      make_engine(H + 1e3 * D, ps);
      b.engine_->particles().add(pos, rad, density);
      b.report_.grains = static_cast<int>(b.engine_->particles().size());
      r = set_stable_dt(*b.engine_, spec.dt_factor);
      if (r.ok()) r = b.engine_->initialize();
      if (r.ok()) r = settle(r);
      steps += b.engine_->counters().steps;
      b.report_.level.steps = b.report_.level.settle_steps = b.engine_->counters().steps;
      b.report_.level.grains = b.report_.grains;
      b.report_.level.wall_s = t_level.wall_s(), b.report_.level.cpu_s = t_level.cpu_s();
    }
  }
  b.report_.step = r;
  b.report_.steps = steps;
  b.report_.body_steps = b.engine_->counters().steps;
  if (b.report_.step.ok()) {
    const Engine& eb = *b.engine_;
    b.report_.ground_z_m = b.measure_ground(&b.report_.ground_standard_error_m, &b.report_.ground_columns);
    // porosity of the interior (2 d_max below the measured ground)
    const Box in = b.interior_box();
    b.report_.porosity = in.hi[2] > in.lo[2] ? eb.porosity(in) : std::numeric_limits<double>::quiet_NaN();
    // the same interior per depth band of one diameter (the last band the remainder, merged
    // into the one above when under half a diameter)
    const double zg = b.report_.ground_z_m;
    for (double top = in.hi[2]; top > in.lo[2] + 1e-9;) {
      double bot = top - D;
      if (bot - in.lo[2] < 0.5 * D) bot = in.lo[2];
      Box sl = in;
      sl.hi[2] = top, sl.lo[2] = bot;
      b.report_.porosity_by_depth.push_back({zg - top, zg - bot, eb.porosity(sl)});
      top = bot;
    }
    // the cells' definition: the whole box (its wall layers included, the pile excluded), up
    // to 2 d_max below the ground (the free surface's ragged layer excluded)
    const double Ap = 0.5 * std::numbers::pi * 0.25 * D * D;  // half pile
    const double z_toe = H - spec.embedded_m;
    Box wb = box;
    wb.hi[2] = b.report_.ground_z_m - 2.0 * dmax;
    if (wb.hi[2] > z_toe) {
      const double v = wb.volume(), vp = Ap * (wb.hi[2] - z_toe);
      b.report_.porosity_with_walls = 1.0 - (1.0 - eb.porosity(wb)) * v / (v - vp);
    }
  }
  {
    trial->porosity = b.report_.step.ok() ? b.report_.porosity : std::numeric_limits<double>::quiet_NaN();
    trial->steps = b.report_.steps;
    trial->converged = trial->converged && b.report_.settled && b.report_.step.ok();
  }
  b.report_.wall_s = t0.wall_s();
  b.report_.cpu_s = t0.cpu_s();
  return b;
}

double SoilBody::measure_ground(double* se, int* columns) const {
  // the interior in plan (in front of the pile, 2 d_max clear of it and of the walls), cut into
  // columns of side ≥ 2 d_max; per column the mass-equivalent level above z_a = ground − 2 d_max
  // at the porosity of the 4 d_max below z_a; three passes from the guess (z_a moves the slab)
  const Engine& e = *engine_;
  const double dmax = spec_.gravel.d_max * spec_.grain_multiplier, m = 2.0 * dmax;
  const Box box = spec_.box();
  const double x0 = 0.5 * spec_.pile_diameter_m + m, x1 = box.hi[0] - m, y0 = box.lo[1] + m, y1 = box.hi[1] - m;
  const int nx = std::max(1, static_cast<int>(std::floor((x1 - x0) / m)));
  const int ny = std::max(1, static_cast<int>(std::floor((y1 - y0) / m)));
  const ParticleStore& p = e.particles();
  // first guess: the mean over the columns of their highest grain top (above the ground by
  // up to a grain, so z_a lies in the bulk)
  std::vector<double> top(static_cast<std::size_t>(nx * ny), -std::numeric_limits<double>::infinity());
  double z_high = box.lo[2];
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const double t = p.x(2, i) + p.r[i];
    z_high = std::max(z_high, t);
    const int ix = static_cast<int>(std::floor((p.x(0, i) - x0) / (x1 - x0) * nx));
    const int iy = static_cast<int>(std::floor((p.x(1, i) - y0) / (y1 - y0) * ny));
    if (ix < 0 || ix >= nx || iy < 0 || iy >= ny) continue;
    double& c = top[static_cast<std::size_t>(ix * ny + iy)];
    c = std::max(c, t);
  }
  z_high += dmax;
  double z = 0.0, sd = 0.0;
  for (double t : top) z += std::isfinite(t) ? t : box.lo[2];
  z /= nx * ny;
  for (int pass = 0; pass < 3; ++pass) {
    const double za = z - m, zlo = std::max(box.lo[2] + m, za - 2.0 * m);
    double sum = 0.0, sum2 = 0.0;
    for (int ix = 0; ix < nx; ++ix)
      for (int iy = 0; iy < ny; ++iy) {
        Box up, slab;
        up.lo = {x0 + (x1 - x0) * ix / nx, y0 + (y1 - y0) * iy / ny, za};
        up.hi = {x0 + (x1 - x0) * (ix + 1) / nx, y0 + (y1 - y0) * (iy + 1) / ny, z_high};
        slab.lo = {up.lo[0], up.lo[1], zlo};
        slab.hi = {up.hi[0], up.hi[1], za};
        const double A = (up.hi[0] - up.lo[0]) * (up.hi[1] - up.lo[1]);
        const double solid = (1.0 - e.porosity(up)) * up.volume();
        const double zc = za + solid / ((1.0 - e.porosity(slab)) * A);
        sum += zc, sum2 += zc * zc;
      }
    const int nc = nx * ny;
    z = sum / nc;
    sd = nc > 1 ? std::sqrt(std::max(0.0, (sum2 - nc * z * z) / (nc - 1))) : 0.0;
  }
  if (se) *se = sd / std::sqrt(static_cast<double>(nx * ny));
  if (columns) *columns = nx * ny;
  return z;
}

Box SoilBody::interior_box() const {
  // away from every wall and from the ground by 2 d_max; in front of the pile by 2 d_max
  const double dmax = spec_.gravel.d_max * spec_.grain_multiplier, m = 2.0 * dmax;
  const Box box = spec_.box();
  Box in;
  in.lo = {0.5 * spec_.pile_diameter_m + m, box.lo[1] + m, box.lo[2] + m};
  in.hi = {box.hi[0] - m, box.hi[1] - m, report_.ground_z_m - m};
  return in;
}

std::vector<StressSlab> SoilBody::vertical_stress(double dz, double z_top, double column,
                                                  double clear) const {
  DB_CHECK(dz > 0 && column > 0, "slab " << dz << ", column " << column);
  const Engine& e = *engine_;
  const ParticleStore& p = e.particles();
  const std::vector<double> sig = e.particle_stress();
  const Box box = spec_.box();
  const int nx = static_cast<int>(std::floor((box.hi[0] - box.lo[0]) / column));
  const int ny = static_cast<int>(std::floor((box.hi[1] - box.lo[1]) / column));
  const int nz = static_cast<int>(std::floor((z_top - box.lo[2]) / dz));
  std::vector<StressSlab> out;
  if (nx < 1 || ny < 1 || nz < 1) return out;
  // columns fully in the body, all corners at least `clear` from the axis
  std::vector<int> col_of(static_cast<std::size_t>(nx * ny), -1);
  int nc = 0;
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy < ny; ++iy) {
      const double x0 = box.lo[0] + ix * column, y0 = box.lo[1] + iy * column;
      // nearest point of the column to the axis
      const double cx = std::clamp(0.0, x0, x0 + column), cy = std::clamp(0.0, y0, y0 + column);
      if (std::hypot(cx, cy) < clear) continue;
      col_of[static_cast<std::size_t>(ix * ny + iy)] = nc++;
    }
  std::vector<double> sum(static_cast<std::size_t>(nc * nz), 0.0);
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const int ix = static_cast<int>(std::floor((p.x(0, i) - box.lo[0]) / column));
    const int iy = static_cast<int>(std::floor((p.x(1, i) - box.lo[1]) / column));
    const int iz = static_cast<int>(std::floor((p.x(2, i) - box.lo[2]) / dz));
    if (ix < 0 || ix >= nx || iy < 0 || iy >= ny || iz < 0 || iz >= nz) continue;
    const int c = col_of[static_cast<std::size_t>(ix * ny + iy)];
    if (c < 0) continue;
    const double vp = 4.0 / 3.0 * std::numbers::pi * std::pow(p.r[i], 3);
    sum[static_cast<std::size_t>(iz * nc + c)] += vp * sig[9 * static_cast<std::size_t>(i) + 8];
  }
  const double vcell = column * column * dz;
  for (int iz = 0; iz < nz; ++iz) {
    StressSlab s;
    s.z_lo = box.lo[2] + iz * dz;
    s.z_hi = s.z_lo + dz;
    s.columns = nc;
    double m = 0, m2 = 0;
    for (int c = 0; c < nc; ++c) {
      const double v = sum[static_cast<std::size_t>(iz * nc + c)] / vcell;
      m += v;
      m2 += v * v;
    }
    m /= nc;
    const double var = nc > 1 ? std::max(0.0, (m2 - nc * m * m) / (nc - 1)) : 0.0;
    s.sigma_zz_Pa = m;
    s.standard_error_Pa = std::sqrt(var / nc);
    out.push_back(s);
  }
  return out;
}

std::vector<double> SoilBody::surface_profile(double bin, double strip, std::vector<double>* x_centre) const {
  DB_CHECK(bin > 0 && strip > 0, "bin " << bin << ", strip " << strip);
  const Box box = spec_.box();
  const int nx = std::max(1, static_cast<int>(std::floor((box.hi[0] - box.lo[0]) / bin)));
  const int ny = std::max(1, static_cast<int>(std::floor(std::min(strip, box.hi[1] - box.lo[1]) / bin)));
  std::vector<double> top(static_cast<std::size_t>(nx * ny), -std::numeric_limits<double>::infinity());
  const ParticleStore& p = engine_->particles();
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const int ix = static_cast<int>(std::floor((p.x(0, i) - box.lo[0]) / bin));
    const int iy = static_cast<int>(std::floor((p.x(1, i) - box.lo[1]) / bin));
    if (ix < 0 || ix >= nx || iy < 0 || iy >= ny) continue;
    double& t = top[static_cast<std::size_t>(ix * ny + iy)];
    t = std::max(t, p.x(2, i) + p.r[i]);
  }
  std::vector<double> out;
  if (x_centre) x_centre->clear();
  for (int ix = 0; ix < nx; ++ix) {
    double sum = 0.0;
    int n = 0;
    for (int iy = 0; iy < ny; ++iy) {
      const double t = top[static_cast<std::size_t>(ix * ny + iy)];
      if (std::isfinite(t)) sum += t, ++n;
    }
    out.push_back(n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN());
    if (x_centre) x_centre->push_back(box.lo[0] + (ix + 0.5) * bin);
  }
  return out;
}

}  // namespace dembeam::dem
