#include "dem/cells/packing.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "core/check.hpp"
#include "dem/cells/cell_common.hpp"

namespace dembeam::dem {
namespace {

/// Uniform in [0, 1) from 53 random bits (portable, unlike std::uniform_real_distribution).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

std::string porosity_target_missed(bool consolidated, double target, double kept, const std::string& rule) {
  std::ostringstream m;
  m.precision(4);
  m << "porosity target " << target << " of " << (consolidated ? "the consolidated cell" : "the packing")
    << " (porosity_target_state = \"" << (consolidated ? "consolidated" : "packed") << "\") NOT reached: " << kept
    << " is kept, the closest; " << rule;
  return m.str();
}

std::vector<double> sample_diameters(const Gradation& g, double solid_volume_m3,
                                     std::uint64_t seed) {
  DB_CHECK(g.d_min_m > 0 && g.d_max_m >= g.d_min_m && g.multiplier > 0, "bad gradation");
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  const double a = g.d_min_m * g.multiplier, b = g.d_max_m * g.multiplier;
  std::vector<double> d;
  double vol = 0.0;
  while (vol < solid_volume_m3) {
    const double u = uniform01(rng);
    double di;
    if (a == b) {
      di = a;
    } else if (g.distribution == SizeDistribution::kUniformByNumber) {
      di = a + u * (b - a);
    } else {
      // uniform by volume: mass density flat in d -> number density ∝ d^-3; inverse CDF
      const double ia = 1.0 / (a * a), ib = 1.0 / (b * b);
      di = 1.0 / std::sqrt(ia - u * (ia - ib));
    }
    d.push_back(di);
    vol += std::numbers::pi / 6.0 * di * di * di;
  }
  return d;
}

StepReport set_stable_dt(Engine& engine, double factor) {
  return engine.set_dt(factor * engine.stable_dt());
}

std::string dt_factor_rule(double factor) {
  return factor > 0 && factor <= 1 ? std::string() : std::string("must be in (0, 1]");
}

double soil_volume(const Box& region, const Exclusion& ex) {
  double vol = region.volume();
  if (ex.active) {
    const double h = region.hi[2] - region.lo[2];
    double frac = 1.0;
    if (ex.y <= region.lo[1] + 1e-12 || ex.y >= region.hi[1] - 1e-12) frac = 0.5;
    vol -= frac * std::numbers::pi * ex.radius * ex.radius * h;
  }
  return vol;
}

StepReport pack_by_radius_expansion(Engine& engine, const Box& region, const Exclusion& ex,
                                    const Gradation& g, double porosity_target,
                                    const PackingControl& ctrl, std::uint64_t seed) {
  return grow_grains(engine, region, region, ex, g, porosity_target, ctrl, seed);
}

namespace {
/// Centre of the lateral scaling: the exclusion's axis, else the box's centre.
std::array<double, 2> lateral_axis(const Box& b, const Exclusion& ex) {
  return ex.active ? std::array<double, 2>{ex.x, ex.y}
                   : std::array<double, 2>{0.5 * (b.lo[0] + b.hi[0]), 0.5 * (b.lo[1] + b.hi[1])};
}

/// `region` with its x and y extents scaled by s about lateral_axis (its z unchanged).
Box scaled_laterally(const Box& region, const Exclusion& ex, double s) {
  const auto [ax, ay] = lateral_axis(region, ex);
  Box b = region;
  b.lo[0] = ax + s * (region.lo[0] - ax);
  b.hi[0] = ax + s * (region.hi[0] - ax);
  b.lo[1] = ay + s * (region.lo[1] - ay);
  b.hi[1] = ay + s * (region.hi[1] - ay);
  return b;
}
}  // namespace

Box enlarged_region(const Box& region, const Exclusion& ex, double target, double offset) {
  DB_CHECK(target > 0 && target + offset < 0.95 && target + offset > 0.05, "porosity " << target);
  const double v0 = soil_volume(region, ex);
  const double want = v0 * (1.0 - target) / (1.0 - target - offset);  // soil volume wanted
  auto scaled = [&](double s) {
    Box b = scaled_laterally(region, ex, s);
    b.hi[2] = region.lo[2] + s * (region.hi[2] - region.lo[2]);
    return b;
  };
  double lo = 0.5, hi = 2.0;  // the soil volume grows monotonically with s
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (lo + hi);
    (soil_volume(scaled(m), ex) < want ? lo : hi) = m;
  }
  return scaled(hi);
}

namespace {

/// Area of the rectangle [x0, x1] × [y0, y1] outside the disc (cx, cy, rho); midpoint
/// quadrature in x over the disc's chords (exact chords in y).
double area_outside_disc(double x0, double x1, double y0, double y1, double cx, double cy, double rho) {
  double a = (x1 - x0) * (y1 - y0);
  if (rho <= 0) return a;
  const double lo = std::max(x0, cx - rho), hi = std::min(x1, cx + rho);
  if (hi <= lo) return a;
  const int n = 20000;
  const double dx = (hi - lo) / n;
  double cut = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = lo + (i + 0.5) * dx - cx;
    const double h = std::sqrt(std::max(0.0, rho * rho - x * x));
    cut += std::max(0.0, std::min(y1, cy + h) - std::max(y0, cy - h));
  }
  return a - cut * dx;
}
}  // namespace

Box narrowed_region(const Box& region, const Exclusion& ex, double fraction, double clearance) {
  DB_CHECK(fraction > 0 && fraction <= 1 && clearance >= 0, "coarse fraction " << fraction);
  const double v0 = soil_volume(region, ex);
  const auto [ax, ay] = lateral_axis(region, ex);
  auto scaled = [&](double s) { return scaled_laterally(region, ex, s); };
  double lo = 0.0, hi = 1.0;  // the soil volume grows monotonically with s
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (lo + hi);
    (soil_volume(scaled(m), ex) < fraction * v0 ? lo : hi) = m;
  }
  double s = hi;
  const double r0 = ex.active ? ex.radius : 0.0;
  for (double d : {region.hi[0] - ax, ax - region.lo[0], region.hi[1] - ay, ay - region.lo[1]})
    if (d > 1e-12) s = std::max(s, (r0 + clearance) / d);
  return scaled(std::min(s, 1.0));
}


double lateral_layer_fraction(const Box& box, const Exclusion& ex, double w) {
  const double v = soil_volume(box, ex);
  const double x0 = box.lo[0] + w, x1 = box.hi[0] - w, y0 = box.lo[1] + w, y1 = box.hi[1] - w;
  if (!(x1 > x0 && y1 > y0) || !(v > 0)) return 1.0;
  const double inner = area_outside_disc(x0, x1, y0, y1, ex.x, ex.y, ex.active ? ex.radius + w : 0.0) *
                       (box.hi[2] - box.lo[2]);
  return std::clamp(1.0 - inner / v, 0.0, 1.0);
}

double transferred_porosity(const CompactedGrains& c, const Exclusion& ex, const Box& coarse_region,
                            const Box& region, double w) {
  const Box& b = c.box;
  const double v = soil_volume(b, ex);
  const double fl = lateral_layer_fraction(b, ex, w);
  if (!(fl > 0 && fl < 1) || !(v > 0)) return c.porosity;
  // solid of the interior, the grains assigned by their centres
  const double x0 = b.lo[0] + w, x1 = b.hi[0] - w, y0 = b.lo[1] + w, y1 = b.hi[1] - w;
  const double rho = ex.radius + w;
  double solid_in = 0.0;
  for (Eigen::Index i = 0; i < c.r.size(); ++i) {
    const double px = c.x(0, i), py = c.x(1, i);
    if (px < x0 || px > x1 || py < y0 || py > y1) continue;
    if (ex.active && std::hypot(px - ex.x, py - ex.y) < rho) continue;
    solid_in += 4.0 / 3.0 * std::numbers::pi * c.r[i] * c.r[i] * c.r[i];
  }
  const double solid = (1.0 - c.porosity) * v;
  const double phi_in = solid_in / ((1.0 - fl) * v), phi_layer = (solid - solid_in) / (fl * v);
  // the cell's box: the region strained as the coarse cell was
  const auto ax = lateral_axis(coarse_region, ex);
  Box full = b;
  for (int k = 0; k < 2; ++k) {
    const double dlo = coarse_region.lo[k] - ax[k], dhi = coarse_region.hi[k] - ax[k];
    if (std::fabs(dlo) > 1e-12) full.lo[k] = ax[k] + (b.lo[k] - ax[k]) * (region.lo[k] - ax[k]) / dlo;
    if (std::fabs(dhi) > 1e-12) full.hi[k] = ax[k] + (b.hi[k] - ax[k]) * (region.hi[k] - ax[k]) / dhi;
  }
  return c.porosity - (phi_layer - phi_in) * (lateral_layer_fraction(full, ex, w) - fl);
}

SearchStart crossing(const std::vector<PorosityTrial>& trials, double target) {
  std::vector<const PorosityTrial*> t;
  for (const PorosityTrial& p : trials) t.push_back(&p);
  std::stable_sort(t.begin(), t.end(), [](const PorosityTrial* a, const PorosityTrial* b) {
    return a->parameter < b->parameter;
  });
  auto err = [&](const PorosityTrial* p) { return std::fabs(p->porosity - target); };
  // the bracketing neighbours (in x) nearest to the target
  const PorosityTrial *a = nullptr, *b = nullptr;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const PorosityTrial *p = t[i - 1], *q = t[i];
    if (!((p->porosity - target) * (q->porosity - target) <= 0) || !(q->parameter > p->parameter)) continue;
    if (a == nullptr || err(p) + err(q) < err(a) + err(b)) a = p, b = q;
  }
  if (a == nullptr) {  // no bracket: the two closest to the target (distinct x)
    std::vector<const PorosityTrial*> c = t;
    std::stable_sort(c.begin(), c.end(), [&](const PorosityTrial* p, const PorosityTrial* q) { return err(p) < err(q); });
    if (c.empty()) return {};
    a = c[0];
    for (std::size_t i = 1; i < c.size() && b == nullptr; ++i)
      if (c[i]->parameter != a->parameter) b = c[i];
    if (b == nullptr) return {a->parameter, 0.0};
  }
  const double slope = (b->porosity - a->porosity) / (b->parameter - a->parameter);
  const PorosityTrial* best = err(a) <= err(b) ? a : b;
  if (!(slope > 0) || !std::isfinite(slope)) return {best->parameter, 0.0};
  return {std::clamp(best->parameter + (target - best->porosity) / slope, -1.0, 1.0), slope};
}

namespace {
PorosityTrialObserver g_trial_observer = nullptr;
}  // namespace

void set_porosity_trial_observer(PorosityTrialObserver observer) { g_trial_observer = observer; }

PorosityControlReport search_compaction(double target, const PorosityControl& c,
                                        const std::function<PorosityTrial(double x)>& trial, SearchStart start) {
  DB_CHECK(c.generation_offset >= 0 && c.prestress_offset >= 0 && c.max_trials >= 2,
           "bad porosity control");
  DB_CHECK(start.x >= -1 && start.x <= 1, "search start x " << start.x);
  PorosityControlReport rep;
  rep.active = true;
  rep.target = target;
  ClosestTrial closest(target);  // the same rule as the caller's
  auto run = [&](double x) {
    PorosityTrial t = trial(x);
    t.parameter = x;
    if (closest.improves(t.porosity)) {
      rep.porosity = t.porosity;
      rep.parameter = x;
      rep.friction = t.friction;
      rep.generation_porosity = t.generation_porosity;
    }
    rep.trials.push_back(t);
    if (g_trial_observer != nullptr) g_trial_observer(t, static_cast<int>(rep.trials.size()) - 1);
    return t.porosity;
  };
  auto done = [&] { return closest.best_error() <= c.tolerance; };
  std::ostringstream msg;
  msg.precision(4);
  const double x0 = start.x;
  const double n0 = run(x0);
  double xa = 0, na = 0, xb = 0, nb = 0;  // bracket: n(xa) <= target <= n(xb), xa < xb
  bool bracket = false;
  if (!done()) {
    const bool denser = n0 > target;
    const double bound = denser ? -1.0 : 1.0;
    double xp = x0, np = n0;
    auto probe = [&](double x) {
      const double n = run(x);
      if (denser ? n <= target : n >= target) {
        if (denser) { xa = x; na = n; xb = xp; nb = np; }
        else { xa = xp; na = np; xb = x; nb = n; }
        bracket = true;
      }
      xp = x; np = n;
    };
    if (start.slope > 0) {
      // secant steps (the expected slope, then the last two trials' when positive), the
      // bound after two that do not bracket
      double xq = x0, nq = n0;  // the trial before xp
      for (int k = 0; !bracket && !done() && xp != bound && static_cast<int>(rep.trials.size()) < c.max_trials;
           ++k) {
        const double s = k == 0 ? start.slope : (np - nq) / (xp - xq);
        double x = k < 2 && s > 0 && std::isfinite(s) ? std::clamp(xp - (np - target) / s, -1.0, 1.0) : bound;
        if (!(denser ? x < xp : x > xp)) x = bound;
        xq = xp; nq = np;
        probe(x);
      }
    } else {
      // towards the bound in two moves (half way, then the bound): a near target is bracketed
      // without the costliest trial (frictionless compaction converges slowest)
      for (double x : {x0 + 0.5 * (bound - x0), bound}) {
        if (bracket || done() || x == xp) continue;
        probe(x);
      }
    }
    if (!bracket && !done() && xp == bound) {
      const PorosityTrial& t = rep.trials.back();
      msg << "the target is " << (denser ? "below the densest" : "above the loosest")
          << " this procedure reaches (" << np << " with compaction friction " << t.friction
          << ", growth porosity " << t.generation_porosity << ")";
    }
  }
  // Illinois regula falsi on n(x) − target (n need not be exactly monotone: a non-bracketing
  // result just replaces the nearer end)
  int side = 0;
  while (bracket && !done() && static_cast<int>(rep.trials.size()) < c.max_trials) {
    double x = xa + (target - na) * (xb - xa) / (nb - na);
    if (!(x > xa && x < xb)) x = 0.5 * (xa + xb);
    const double n = run(x);
    if (n < target) {
      xa = x; na = n;
      if (side == -1) nb = target + 0.5 * (nb - target);
      side = -1;
    } else {
      xb = x; nb = n;
      if (side == +1) na = target + 0.5 * (na - target);
      side = +1;
    }
  }
  rep.reached = done();
  std::ostringstream head;
  head.precision(4);
  if (rep.reached) {
    head << "porosity " << rep.porosity << " (target " << target << " ± " << c.tolerance
         << ") with compaction friction " << rep.friction << ", growth porosity " << rep.generation_porosity
         << " after " << rep.trials.size() << " trials";
  } else {
    std::ostringstream rule;
    rule.precision(4);
    if (msg.str().empty())
      rule << "no trial within ± " << c.tolerance << " after " << rep.trials.size() << " trials";
    else
      rule << msg.str();
    rule << " (the packing kept: compaction friction " << rep.friction << ", growth porosity "
         << rep.generation_porosity << ")";
    head << porosity_target_missed(false, target, rep.porosity, rule.str());
  }
  rep.message = head.str();
  return rep;
}

PorosityControlReport search_porosity(const Box& region, const Exclusion& ex, double target, double f_cell,
                                      const PorosityControl& ctrl, double d_max_m, const GrowTrialGrains& grow,
                                      const CompactTrial& compact, const SearchStart* start_at) {
  DB_CHECK(ctrl.coarse_fraction >= 0 && ctrl.coarse_fraction < 1, "coarse fraction " << ctrl.coarse_fraction);
  struct Cell {
    Box region;
    GrownGrains gas;  // the shared gas of x <= 0
  };
  // one trial of `cell` at x
  auto trials_of = [&](Cell& cell, bool coarse, const KeepTrial& keep) {
    return [&, coarse](double x) {
      const double ng = ctrl.generation_porosity_at(x, target);
      const Box box = enlarged_region(cell.region, ex, target, ng - target);
      GrownGrains fresh;
      if (x > 0 || cell.gas.r.size() == 0) {
        fresh = grow(cell.region, box);
        if (x <= 0) cell.gas = std::move(fresh);
      }
      const double f = ctrl.friction_at(x, f_cell);
      PorosityTrial t = compact(box, x > 0 ? fresh : cell.gas, f, keep);
      t.friction = f;
      t.generation_porosity = ng;
      t.coarse = coarse;
      return t;
    };
  };
  ClosestTrial closest(target);
  const KeepTrial keep = [&closest](const CompactedGrains& c) { return closest.improves(c.porosity); };
  Cell full{region, {}};
  if (start_at != nullptr) return search_compaction(target, ctrl, trials_of(full, false, keep), *start_at);
  if (!(ctrl.coarse_fraction > 0)) return search_compaction(target, ctrl, trials_of(full, false, keep));
  // the coarse search (to half the tolerance: its trials are cheap, and the crossing is
  // interpolated between them) on the porosities carried over to the cell, then the
  // full-size search from its crossing
  PorosityControlReport coarse_rep;
  {
    Cell coarse{narrowed_region(region, ex, ctrl.coarse_fraction, kCoarseClearance * d_max_m), {}};
    PorosityControl cc = ctrl;
    cc.tolerance = 0.5 * ctrl.tolerance;
    double transferred = 0.0;
    const KeepTrial carry = [&](const CompactedGrains& c) {
      transferred = transferred_porosity(c, ex, coarse.region, region, kWallLayer * d_max_m);
      return false;
    };
    const auto coarse_trial = trials_of(coarse, true, carry);
    coarse_rep = search_compaction(
        target, cc,
        [&](double x) {
          PorosityTrial t = coarse_trial(x);
          t.measured_porosity = t.porosity;
          t.porosity = transferred;
          return t;
        },
        SearchStart{0.0, kCoarseFirstSlope});
  }
  const SearchStart start = crossing(coarse_rep.trials, target);
  PorosityControlReport rep = search_compaction(target, ctrl, trials_of(full, false, keep), start);
  rep.coarse_trials = std::move(coarse_rep.trials);
  std::ostringstream os;
  os.precision(4);
  os << "; the first trial at x = " << start.x << " from " << rep.coarse_trials.size() << " coarse trials";
  rep.message += os.str();
  return rep;
}

StepReport grow_grains(Engine& engine, const Box& region, const Box& growth_box,
                       const Exclusion& ex, const Gradation& g, double porosity_target,
                       const PackingControl& ctrl, std::uint64_t seed, double compaction_stress_Pa) {
  DB_CHECK(engine.particles().size() == 0, "packing into a non-empty engine");
  DB_CHECK(!(ctrl.relax_stress_ratio > 0) || compaction_stress_Pa > 0,
           "relaxation stress ratio " << ctrl.relax_stress_ratio << " without a compaction stress");
  DB_CHECK(porosity_target > 0 && porosity_target < 1, "porosity " << porosity_target);
  const double vol = soil_volume(region, ex);
  std::vector<double> d = sample_diameters(g, (1.0 - porosity_target) * vol, seed);
  const Eigen::Index n = static_cast<Eigen::Index>(d.size());
  std::mt19937_64 rng(seed);
  Eigen::Matrix3Xd pos(3, n);
  Eigen::VectorXd rad(n);
  // Random sequential addition at the reduced radii (no overlaps; solid fraction ≈
  // (1 − n) s0³ ≈ 0.1, far below the RSA jamming limit), checked on a hash grid. Grains are
  // placed in the sampled order; if one cannot be placed (a grain nearly as tall as the cell,
  // wide gradations), the placement restarts with the largest grains first.
  double rmax = 0.0;
  for (double di : d) rmax = std::max(rmax, 0.5 * di * ctrl.initial_scale);
  const double cs = 2.0 * rmax;
  auto key = [&](const Eigen::Vector3d& x) {
    const auto ix = static_cast<std::int64_t>(std::floor((x[0] - growth_box.lo[0]) / cs));
    const auto iy = static_cast<std::int64_t>(std::floor((x[1] - growth_box.lo[1]) / cs));
    const auto iz = static_cast<std::int64_t>(std::floor((x[2] - growth_box.lo[2]) / cs));
    return std::array<std::int64_t, 3>{ix, iy, iz};
  };
  auto place_all = [&](const std::vector<double>& dd, int max_tries) {
    std::map<std::array<std::int64_t, 3>, std::vector<Eigen::Index>> grid;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (i % 256 == 0) poll_preparation_stop("packing (placing grains)", 0);
      const double r = 0.5 * dd[static_cast<std::size_t>(i)];
      const double rs = ctrl.initial_scale * r;
      rad[i] = rs;
      bool placed = false;
      for (int tries = 0; tries < max_tries && !placed; ++tries) {
        if (tries % 4096 == 4095) poll_preparation_stop("packing (placing grains)", 0);
        Eigen::Vector3d x;
        for (int k = 0; k < 3; ++k) {
          const double lo = growth_box.lo[k] + r, hi = growth_box.hi[k] - r;
          x[k] = hi > lo ? lo + uniform01(rng) * (hi - lo)
                         : 0.5 * (growth_box.lo[k] + growth_box.hi[k]);
        }
        if (ex.active && std::hypot(x[0] - ex.x, x[1] - ex.y) < ex.radius + r) continue;
        const auto c = key(x);
        bool overlap = false;
        for (std::int64_t a = -1; a <= 1 && !overlap; ++a)
          for (std::int64_t b = -1; b <= 1 && !overlap; ++b)
            for (std::int64_t e = -1; e <= 1 && !overlap; ++e) {
              auto it = grid.find({c[0] + a, c[1] + b, c[2] + e});
              if (it == grid.end()) continue;
              for (Eigen::Index j : it->second)
                if ((pos.col(j) - x).norm() < rad[j] + rs) { overlap = true; break; }
            }
        if (overlap) continue;
        pos.col(i) = x;
        grid[c].push_back(i);
        placed = true;
      }
      if (!placed) return false;
    }
    return true;
  };
  if (!place_all(d, 100000)) {
    std::sort(d.begin(), d.end(), std::greater<double>());
    DB_CHECK(place_all(d, 1000000), "cannot place " << n << " grains in the region");
  }
  engine.particles().add(pos, rad, engine.contact().density);
  // grow with the generation friction, then restore the law
  const ContactSpec law = engine.contact();
  ContactSpec grow = law;
  if (ctrl.friction >= 0) grow.friction = ctrl.friction;
  engine.set_contact(grow);
  StepReport r = set_stable_dt(engine, kPackingDtFactor);
  if (!r.ok()) return r;
  r = engine.initialize();
  if (!r.ok()) return r;
  const double factor = std::pow(1.0 / ctrl.initial_scale, 1.0 / ctrl.stages);
  for (int s = 0; s < ctrl.stages; ++s) {
    poll_preparation_stop("packing (grain growth)", engine.counters().steps);
    r = engine.advance(ctrl.steps_per_stage);
    if (!r.ok()) return r;
    engine.zero_velocities();  // PFC-style: remove the energy of the overlaps just created
    engine.scale_radii(s + 1 == ctrl.stages ? 1.0 / (ctrl.initial_scale * std::pow(factor, s))
                                            : factor);
    r = set_stable_dt(engine, kPackingDtFactor);
    if (!r.ok()) return r;
  }
  engine.set_contact(law);
  r = set_stable_dt(engine, kPackingDtFactor);
  if (!r.ok()) return r;
  for (int s = 0; s < ctrl.relax_steps; s += 100) {
    poll_preparation_stop("packing (relaxation)", engine.counters().steps);
    r = engine.advance(100);
    if (!r.ok()) return r;
    const Monitors m = engine.monitors();
    notify_phase_check({"relaxation", s + 100, 0.0, m.unbalanced_force_ratio, 0.0,
                        m.elastic_energy > 0 ? (m.kinetic_energy + m.rotational_energy) / m.elastic_energy
                                             : std::numeric_limits<double>::infinity(),
                        m.elastic_energy, m.mean_stress});
    if (m.unbalanced_force_ratio < ctrl.relax_ufr) break;
    if (ctrl.relax_stress_ratio > 0 && m.mean_stress < ctrl.relax_stress_ratio * compaction_stress_Pa) break;
  }
  return r;
}

}  // namespace dembeam::dem
