#include "dem/cells/triaxial_cell.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/table_writer.hpp"
#include "dem/cells/pile_segment_cell.hpp"

namespace dembeam::dem {
namespace {

double d_mean(const TriaxialSpec& s) {
  return 0.5 * (s.gravel.d_min + s.gravel.d_max) * s.grain_multiplier;
}

/// Loaded areas of the six box walls from the current box.
void box_areas(Engine& e, void*) {
  const Box b = e.domain();
  const Eigen::Vector3d x = b.hi - b.lo;
  for (PlaneWall& w : e.planes()) {
    const int a = std::fabs(w.normal[0]) > 0.5 ? 0 : (std::fabs(w.normal[1]) > 0.5 ? 1 : 2);
    w.area = x[(a + 1) % 3] * x[(a + 2) % 3];
  }
}

}  // namespace

double TriaxialSpec::kn_at(std::size_t i) const {
  if (i < kn_N_m.size()) return kn_N_m[i];
  return gravel.stiffness_at(confining_Pa[i], grain_multiplier);
}

std::vector<Problem> TriaxialSpec::validate(const std::string& prefix) const {
  std::vector<Problem> out = gravel.validate(prefix + ".gravel");
  const std::string k = prefix + ".";
  // a rule on a derived bound is judged only when the bound is a number (a NaN input has its
  // own problem)
  require_rule(out, grain_multiplier > 0, k + "grain_multiplier", grain_multiplier, "must be > 0");
  require_rule(out, porosity > 0.2 && porosity < 0.7, k + "porosity", porosity, "must be in (0.2, 0.7)");
  const double dmax = gravel.d_max * grain_multiplier;
  require_rule(out, size_m > 0, k + "size_m", size_m, "must be > 0");
  require_rule(out, !std::isfinite(dmax) || !(size_m > 0) || size_m >= 4.0 * dmax, k + "size_m", size_m,
               "must be >= 4 largest grain diameters (" + format_double(4.0 * dmax) + " m)");
  if (confining_Pa.empty())
    out.push_back(Problem::of(k + "confining_Pa", "[]", "needs at least one confining stress"));
  for (std::size_t i = 0; i < confining_Pa.size(); ++i) {
    require_rule(out, confining_Pa[i] > 0, k + "confining_Pa", confining_Pa[i], "must be > 0");
    require_rule(out, i == 0 || confining_Pa[i] > confining_Pa[i - 1], k + "confining_Pa", confining_Pa[i],
                 "confining stresses must be strictly increasing");
  }
  if (!kn_N_m.empty() && kn_N_m.size() != confining_Pa.size())
    out.push_back(Problem::of(k + "kn_N_m", std::to_string(kn_N_m.size()) + " values",
                              "must have one value per confining stress (" + std::to_string(confining_Pa.size()) + ")"));
  for (double v : kn_N_m) require_rule(out, v > 0, k + "kn_N_m", v, "must be > 0");
  require_rule(out, friction == -1.0 || (friction >= 0 && friction <= 2.0), k + "friction", friction,
               "must be -1 (the gravel's f) or in [0, 2]");
  require_rule(out, inertial_number > 0 && inertial_number < 0.1, k + "inertial_number", inertial_number,
               "must be in (0, 0.1)");
  require_rule(out, max_axial_strain > 0 && max_axial_strain < 0.5, k + "max_axial_strain",
               max_axial_strain, "must be in (0, 0.5)");
  require_rule(out, modulus_strain > 0, k + "modulus_strain", modulus_strain, "must be > 0");
  require_rule(out, !std::isfinite(max_axial_strain) || !(modulus_strain > 0) || modulus_strain < max_axial_strain,
               k + "modulus_strain", modulus_strain,
               "must be < max_axial_strain (" + format_double(max_axial_strain) + ")");
  require_rule(out, samples >= 10, k + "samples", samples, "must be >= 10");
  require_rule(out, local_damping >= 0 && local_damping < 1, k + "local_damping", local_damping,
               "must be in [0, 1)");
  const std::string dt_rule = dt_factor_rule(dt_factor);
  require_rule(out, dt_rule.empty(), k + "dt_factor", dt_factor, dt_rule);
  return out;
}

TriaxialPacking make_triaxial_packing(const TriaxialSpec& spec, std::uint64_t seed) {
  const auto pr = spec.validate();
  if (!pr.empty())
    throw UserError("invalid triaxial cell:\n" + format_problems(pr), exit_code::kBadInput);
  const auto t0 = std::chrono::steady_clock::now();
  const double dmin = spec.gravel.d_min * spec.grain_multiplier;
  Box b;
  b.lo = {0, 0, 0};
  b.hi = {spec.size_m, spec.size_m, spec.size_m};
  Gradation g{spec.gravel.d_min, spec.gravel.d_max, spec.distribution, spec.grain_multiplier};
  const bool automatic = spec.packing.friction < 0;
  const PorosityControl& pc = spec.packing.control;
  PackingControl grow_ctrl = spec.packing;
  if (automatic) grow_ctrl.friction = spec.gravel.friction;
  TriaxialPacking p;
  // grows the grains of `reg` (the cube, or the coarse cell's) in `box`
  auto grow = [&](const Box& reg, const Box& box) {
    auto e = make_cell_engine(spec.gravel, spec.confining_Pa.front(), spec.grain_multiplier, spec.local_damping,
                              0.2 * dmin, spec.threads, true);
    e->add_box_walls(box, 0.0);
    StepReport r = grow_grains(*e, reg, box, Exclusion{}, g, spec.porosity, grow_ctrl, seed, spec.confining_Pa.front());
    if (!r.ok()) throw UserError("triaxial packing failed: " + r.cause, exit_code::kNumericalFault);
    e->zero_velocities();
    p.steps += e->counters().steps;
    return e;
  };
  if (!automatic) {
    auto e = grow(b, b);
    p.x = e->particles().x;
    p.r = e->particles().r;
    p.box = e->domain();
    p.porosity = e->porosity(p.box);
  } else {
    // trials (search_porosity): compaction at the first σ3 with friction f, then the test
    // friction restored
    const double s3 = spec.confining_Pa.front();
    const double f_test = spec.friction >= 0 ? spec.friction : spec.gravel.friction;
    const auto grown = [&](const Box& reg, const Box& box) {
      auto ge = grow(reg, box);
      return GrownGrains{ge->particles().x, ge->particles().r};
    };
    const auto compact = [&](const Box& box, const GrownGrains& grains, double f,
                             const KeepTrial& keep) {
      GravelSpec gs = spec.gravel;
      gs.friction = f;
      gs.table_p = {s3};
      gs.table_k = {spec.kn_at(0)};
      auto te = make_cell_engine(gs, s3, 1.0, spec.local_damping, 0.2 * dmin, spec.threads, true,
                                 kGrownOverlapTolerance);
      te->add_box_walls(box, 0.0);
      te->particles().add(grains.x, grains.r, gs.density);
      StepReport sr = set_stable_dt(*te, kPackingDtFactor);
      if (sr.ok()) sr = te->initialize();
      if (!sr.ok()) throw UserError("triaxial packing trial: " + sr.cause, exit_code::kNumericalFault);
      const double vmax = 1e-3 * d_mean(spec) / te->dt();
      for (PlaneWall& w : te->planes()) {
        w.motion = WallMotion::kServo;
        w.target_stress = s3;
        w.servo_max_velocity = vmax;
      }
      PorosityTrial t;
      ConsolidationReport c1 = consolidate(*te, spec.consolidation, &box_areas, nullptr);
      if (!c1.step.ok()) throw UserError("triaxial packing trial: " + c1.step.cause, exit_code::kNumericalFault);
      ContactSpec law = te->contact();
      law.friction = f_test;
      te->set_contact(law);
      ConsolidationReport c2 = consolidate(*te, spec.consolidation, &box_areas, nullptr);
      if (!c2.step.ok()) throw UserError("triaxial packing trial: " + c2.step.cause, exit_code::kNumericalFault);
      t.converged = c1.converged && c2.converged;
      t.steps = te->counters().steps;
      t.porosity = te->porosity(te->domain());
      p.steps += t.steps;
      if (keep({t.porosity, te->particles().x, te->particles().r, te->domain()})) {
        te->zero_velocities();
        p.x = te->particles().x;
        p.r = te->particles().r;
        p.box = te->domain();
        p.porosity = t.porosity;
      }
      return t;
    };
    p.control = search_porosity(b, Exclusion{}, spec.porosity, f_test, pc, g.multiplier * g.d_max_m, grown, compact);
  }
  p.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

TriaxialResult run_triaxial(const TriaxialSpec& spec, const TriaxialPacking& packing,
                            std::size_t i, double kn_N_m, double friction,
                            const TriaxialProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  TriaxialResult res;
  const double s3 = spec.confining_Pa.at(i);
  res.confining_Pa = s3;
  res.kn_N_m = kn_N_m;
  res.friction = friction;
  GravelSpec g = spec.gravel;
  g.friction = friction;
  g.table_p = {s3};
  g.table_k = {kn_N_m};
  const double dmin = spec.gravel.d_min * spec.grain_multiplier;
  auto e = make_cell_engine(g, s3, 1.0, spec.local_damping, 0.2 * dmin, spec.threads, true);
  e->add_box_walls(packing.box, 0.0);
  e->particles().add(packing.x, packing.r, g.density);
  res.particles = static_cast<int>(packing.r.size());
  res.step = set_stable_dt(*e, spec.dt_factor);
  if (res.step.ok()) res.step = e->initialize();
  if (!res.step.ok()) return res;
  const double vmax = 1e-3 * d_mean(spec) / e->dt();
  for (PlaneWall& w : e->planes()) {
    w.motion = WallMotion::kServo;
    w.target_stress = s3;
    w.servo_max_velocity = vmax;
  }
  if (progress) progress(0.0, "consolidating to " + std::to_string(static_cast<int>(s3 / 1e3)) + " kPa");
  ConsolidationReport c = consolidate(*e, spec.consolidation, &box_areas, nullptr);
  res.consolidated = c.converged;
  res.step = c.step;
  if (!res.step.ok()) return res;
  res.porosity_consolidated = e->porosity(e->domain());
  // compression: top and bottom walls kinematic at ±ε̇ H0/2 (seed Fig. 1, strain controlled)
  const Box b0 = e->domain();
  const double H0 = b0.hi[2] - b0.lo[2];
  const double V0 = b0.volume();
  const double rate = spec.inertial_number * std::sqrt(s3 / g.density) / d_mean(spec);
  res.strain_rate_1_s = rate;
  const int zlo = plane_index(*e, "zlo"), zhi = plane_index(*e, "zhi");
  for (int k : {zlo, zhi}) {
    PlaneWall& w = e->planes()[static_cast<std::size_t>(k)];
    w.motion = WallMotion::kKinematic;
    w.velocity = w.normal * (0.5 * rate * H0);
  }
  const double t_end = spec.max_axial_strain / rate;
  const auto total = static_cast<std::int64_t>(std::ceil(t_end / e->dt()));
  const std::int64_t chunk = std::max<std::int64_t>(1, total / spec.samples);
  auto record = [&]() {
    box_areas(*e, nullptr);
    const Box b = e->domain();
    TriaxialRow row;
    row.axial_strain = (H0 - (b.hi[2] - b.lo[2])) / H0;
    row.volumetric_strain = (V0 - b.volume()) / V0;
    const auto& P = e->planes();
    double lat = 0.0;
    int nl = 0;
    for (const PlaneWall& w : P)
      if (w.motion == WallMotion::kServo) { lat += w.normal_stress(); ++nl; }
    row.sigma3_Pa = lat / std::max(nl, 1);
    row.sigma1_Pa = 0.5 * (P[static_cast<std::size_t>(zlo)].normal_stress() +
                           P[static_cast<std::size_t>(zhi)].normal_stress());
    row.deviator_Pa = row.sigma1_Pa - row.sigma3_Pa;
    row.porosity = e->porosity(b);
    const Monitors m = e->monitors();
    row.ufr = m.unbalanced_force_ratio;
    row.inertial_number = m.inertial_number;
    res.rows.push_back(row);
  };
  record();
  for (std::int64_t s = 0; s < total; s += chunk) {
    box_areas(*e, nullptr);
    // in pieces of at most 200 steps (advance(n) is n single steps bit for bit), the stop hook
    // polled between them
    for (std::int64_t d = 0, n = std::min(chunk, total - s); d < n && res.step.ok(); d += 200) {
      poll_preparation_stop("triaxial shearing", e->counters().steps);
      res.step = e->advance(std::min<std::int64_t>(200, n - d));
    }
    if (!res.step.ok()) break;
    record();
    if (progress) progress(static_cast<double>(s + chunk) / total, "ε_a " + std::to_string(res.rows.back().axial_strain));
  }
  // initial modulus: least-squares slope through the rows with ε_a ≤ modulus_strain
  // (the origin row included; q(0) ≈ 0 after isotropic consolidation)
  double sxx = 0, sxy = 0, sx = 0, sy = 0;
  int n = 0;
  for (const TriaxialRow& r : res.rows) {
    if (r.axial_strain > spec.modulus_strain) break;
    sx += r.axial_strain; sy += r.deviator_Pa;
    sxx += r.axial_strain * r.axial_strain; sxy += r.axial_strain * r.deviator_Pa;
    ++n;
  }
  if (n >= 2) res.initial_modulus_Pa = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  for (const TriaxialRow& r : res.rows) {
    if (r.deviator_Pa > res.peak_deviator_Pa) {
      res.peak_deviator_Pa = r.deviator_Pa;
      res.peak_axial_strain = r.axial_strain;
      res.peak_friction_angle_deg =
          std::asin(r.deviator_Pa / (r.sigma1_Pa + r.sigma3_Pa)) * 180.0 / std::numbers::pi;
    }
  }
  res.steps = e->counters().steps;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

double fit_eq2_exponent(const std::vector<double>& p_Pa, const std::vector<double>& k_N_m,
                        double* k0_at_100kPa) {
  DB_CHECK(p_Pa.size() == k_N_m.size() && p_Pa.size() >= 2, "need >= 2 (p, k) pairs");
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(p_Pa.size());
  for (std::size_t i = 0; i < p_Pa.size(); ++i) {
    const double x = std::log(p_Pa[i] / 100e3), y = std::log(k_N_m[i]);
    sx += x; sy += y; sxx += x * x; sxy += x * y;
  }
  const double a = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  if (k0_at_100kPa) *k0_at_100kPa = std::exp((sy - a * sx) / n);
  return a;
}

double peak_deviator_of_angle(double confining_Pa, double phi_deg) {
  const double s = std::sin(phi_deg * std::numbers::pi / 180.0);
  return 2.0 * confining_Pa * s / (1.0 - s);
}

double secant_modulus_50(const TriaxialResult& r) {
  if (!(r.peak_deviator_Pa > 0) || r.rows.empty()) return 0.0;
  const double half = 0.5 * r.peak_deviator_Pa;
  for (std::size_t k = 1; k < r.rows.size(); ++k) {
    const TriaxialRow& a = r.rows[k - 1];
    const TriaxialRow& b = r.rows[k];
    if (b.deviator_Pa >= half) {
      const double t = b.deviator_Pa > a.deviator_Pa ? (half - a.deviator_Pa) / (b.deviator_Pa - a.deviator_Pa) : 1.0;
      const double e = a.axial_strain + std::clamp(t, 0.0, 1.0) * (b.axial_strain - a.axial_strain);
      return e > 0 ? half / e : 0.0;
    }
  }
  return 0.0;
}

double modulus_of(const TriaxialResult& r, ModulusMeasure m) {
  return m == ModulusMeasure::kSecant50 ? secant_modulus_50(r) : r.initial_modulus_Pa;
}

CalibrationResult calibrate_triaxial(const TriaxialSpec& spec, const TriaxialPacking& packing,
                                     const std::vector<CalibrationTarget>& targets,
                                     const CalibrationControl& ctrl,
                                     const TriaxialProgress& progress) {
  CalibrationResult out;
  std::vector<double> ps, ks;
  const StrengthParameter mode = ctrl.adjust;
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const CalibrationTarget& tg = targets[t];
    std::size_t i = 0;
    while (i < spec.confining_Pa.size() && spec.confining_Pa[i] != tg.confining_Pa) ++i;
    DB_CHECK(i < spec.confining_Pa.size(), "target σ3 " << tg.confining_Pa << " not in the spec");
    CalibrationPoint cp;
    cp.target = tg;
    double kn = ctrl.kn_start_N_m > 0 ? ctrl.kn_start_N_m : spec.gravel.stiffness_at(tg.confining_Pa, spec.grain_multiplier);
    const double f0 = ctrl.friction_start >= 0 ? ctrl.friction_start : spec.gravel.friction;
    double mr0 = ctrl.rolling_start >= 0 ? ctrl.rolling_start : spec.gravel.rolling_friction;
    if (mode != StrengthParameter::kFriction && !(mr0 > 0)) mr0 = 0.1;
    // the strength path: x ↦ (f, μ_r), with its start, floor and bound
    auto path = [&](double x, double& f, double& mr) {
      switch (mode) {
        case StrengthParameter::kFriction: f = x; mr = mr0; break;
        case StrengthParameter::kRollingFriction: f = f0; mr = x; break;
        case StrengthParameter::kFrictionAndRolling: f = f0 * x; mr = mr0 * x; break;
      }
    };
    double x0 = 1.0, x_max = 1.0, x_floor = 0.0;
    switch (mode) {
      case StrengthParameter::kFriction: x0 = f0; x_max = ctrl.friction_max; x_floor = 0.01 * f0; break;
      case StrengthParameter::kRollingFriction: x0 = mr0; x_max = ctrl.rolling_max; x_floor = 0.0; break;
      case StrengthParameter::kFrictionAndRolling:
        x0 = 1.0;
        x_max = std::min(f0 > 0 ? ctrl.friction_max / f0 : 1.0, ctrl.rolling_max / mr0);
        x_floor = 0.01;
        break;
    }
    double x = std::clamp(x0, x_floor, x_max);
    const double grow = mode == StrengthParameter::kRollingFriction ? 2.0 : 1.5;  // q ~ x^(1/grow)
    double x_lo = -1, q_lo = 0, x_hi = -1, q_hi = 0;  // the bracket: q < target at x_lo, ≥ at x_hi
    double x_prev = -1, q_prev = 0;
    const double qt = tg.peak_deviator_Pa;
    TriaxialSpec ts = spec;
    for (int it = 0; it < ctrl.max_iterations; ++it) {
      TriaxialProgress sub;
      if (progress)
        sub = [&](double frac, const std::string& s) {
          progress((t + (it + frac) / ctrl.max_iterations) / targets.size(),
                   "σ3 " + std::to_string(static_cast<int>(tg.confining_Pa / 1e3)) + " kPa, iteration " +
                       std::to_string(it + 1) + ": " + s);
        };
      double f = 0, mr = 0;
      path(x, f, mr);
      ts.gravel.rolling_friction = mr;
      TriaxialResult r = run_triaxial(ts, packing, i, kn, f, sub);
      const double E = modulus_of(r, ctrl.modulus);
      cp.iterations = it + 1;
      cp.kn_N_m = kn;
      cp.friction = f;
      cp.rolling_friction = mr;
      cp.history.push_back({kn, f, mr, E, r.peak_deviator_Pa, r.peak_friction_angle_deg});
      const bool r_ok = r.step.ok() && E > 0;
      cp.last = std::move(r);
      if (!r_ok) {
        cp.outcome = CalibrationOutcome::kFailed;
        break;
      }
      const double q = cp.last.peak_deviator_Pa;
      const double eE = E / tg.initial_modulus_Pa - 1.0;
      const double eq = qt > 0 ? q / qt - 1.0 : 0.0;
      cp.modulus_residual = eE, cp.peak_residual = eq;
      const bool e_ok = std::fabs(eE) < ctrl.tolerance, q_ok = std::fabs(eq) < ctrl.tolerance;
      if (e_ok && q_ok) {
        cp.converged = true;
        cp.outcome = CalibrationOutcome::kConverged;
        cp.reach_phi_deg = 0;
        break;
      }
      // kn: the small-strain modulus of a fixed fabric is proportional to kn. Over the finite
      // window E grows more slowly (d ln E / d ln kn ≈ 0.3 on the loose 400-grain sample of
      // the unit test), so the step undershoots and the error shrinks geometrically
      const double kn_next = kn * tg.initial_modulus_Pa / E;
      double x_next = x;
      cp.outcome = CalibrationOutcome::kNotConverged;
      cp.reach_phi_deg = 0;
      if (qt > 0 && !q_ok) {
        if (q < qt) {
          if (x_lo < 0 || x > x_lo) { x_lo = x; q_lo = q; }
        } else if (x_hi < 0 || x < x_hi) {
          x_hi = x; q_hi = q;
        }
        const bool at_max = x >= x_max * (1 - 1e-12), at_floor = x <= x_floor * (1 + 1e-12);
        if (q < qt && at_max) {  // the strongest grains allowed are too weak
          cp.outcome = CalibrationOutcome::kAboveReach;
          cp.reach_phi_deg = cp.last.peak_friction_angle_deg;
        } else if (q > qt && at_floor) {  // the weakest are too strong
          cp.outcome = CalibrationOutcome::kBelowReach;
          cp.reach_phi_deg = cp.last.peak_friction_angle_deg;
        } else if (x_lo >= 0 && x_hi >= 0) {  // bracketed: regula falsi, bisection outside
          x_next = x_lo + (qt - q_lo) * (x_hi - x_lo) / (q_hi - q_lo);
          if (!(x_next > x_lo && x_next < x_hi)) x_next = 0.5 * (x_lo + x_hi);
          cp.peak_slope = (q_hi - q_lo) / (x_hi - x_lo);
        } else {
          double raw;
          if (x_prev >= 0 && q != q_prev && x != x_prev) {
            cp.peak_slope = (q - q_prev) / (x - x_prev);
            raw = x + (qt - q) / cp.peak_slope;  // secant
          } else {
            raw = x > 0 ? x * std::pow(qt / q, grow) : x_max;  // first step: q ~ x^(1/grow)
          }
          // one side only: go no further than a factor 2, but test a bound the secant points past
          if (raw >= x_max) x_next = x_max;
          else if (raw <= x_floor) x_next = x_floor;
          else x_next = std::clamp(raw, 0.5 * x, 2.0 * x);
          x_next = std::clamp(x_next, x_floor, x_max);
        }
        x_prev = x;
        q_prev = q;
      }
      const bool stuck = cp.outcome == CalibrationOutcome::kAboveReach ||
                         cp.outcome == CalibrationOutcome::kBelowReach;
      if (stuck && e_ok) break;  // out of reach and the modulus met: nothing left to move
      kn = kn_next;
      x = x_next;
    }
    ps.push_back(tg.confining_Pa);
    ks.push_back(cp.kn_N_m);
    out.points.push_back(std::move(cp));
  }
  if (ps.size() >= 2) out.exponent_a = fit_eq2_exponent(ps, ks, &out.k0_N_m);
  return out;
}

}  // namespace dembeam::dem
