#include "dem/cells/packing.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <cmath>
#include <numbers>
#include <random>

#include "core/check.hpp"

namespace dembeam::dem {
namespace {

/// Uniform in [0, 1) from 53 random bits (portable, unlike std::uniform_real_distribution).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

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

StepReport pack_by_radius_expansion(Engine& engine, const Box& region, const Exclusion& ex,
                                    const Gradation& g, double porosity_target,
                                    const PackingControl& ctrl, std::uint64_t seed) {
  DB_CHECK(engine.particles().size() == 0, "packing into a non-empty engine");
  DB_CHECK(porosity_target > 0 && porosity_target < 1, "porosity " << porosity_target);
  double vol = region.volume();
  if (ex.active) {  // the part of the pile cylinder inside the region (full or half)
    const double h = region.hi[2] - region.lo[2];
    double frac = 1.0;
    if (ex.y <= region.lo[1] + 1e-12 || ex.y >= region.hi[1] - 1e-12) frac = 0.5;
    vol -= frac * std::numbers::pi * ex.radius * ex.radius * h;
  }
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
    const auto ix = static_cast<std::int64_t>(std::floor((x[0] - region.lo[0]) / cs));
    const auto iy = static_cast<std::int64_t>(std::floor((x[1] - region.lo[1]) / cs));
    const auto iz = static_cast<std::int64_t>(std::floor((x[2] - region.lo[2]) / cs));
    return std::array<std::int64_t, 3>{ix, iy, iz};
  };
  auto place_all = [&](const std::vector<double>& dd, int max_tries) {
    std::map<std::array<std::int64_t, 3>, std::vector<Eigen::Index>> grid;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double r = 0.5 * dd[static_cast<std::size_t>(i)];
      const double rs = ctrl.initial_scale * r;
      rad[i] = rs;
      bool placed = false;
      for (int tries = 0; tries < max_tries && !placed; ++tries) {
        Eigen::Vector3d x;
        for (int k = 0; k < 3; ++k) {
          const double lo = region.lo[k] + r, hi = region.hi[k] - r;
          x[k] = hi > lo ? lo + uniform01(rng) * (hi - lo) : 0.5 * (region.lo[k] + region.hi[k]);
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
  StepReport r = set_stable_dt(engine, 0.95);
  if (!r.ok()) return r;
  r = engine.initialize();
  if (!r.ok()) return r;
  const double factor = std::pow(1.0 / ctrl.initial_scale, 1.0 / ctrl.stages);
  for (int s = 0; s < ctrl.stages; ++s) {
    r = engine.advance(ctrl.steps_per_stage);
    if (!r.ok()) return r;
    engine.zero_velocities();  // PFC-style: remove the energy of the overlaps just created
    engine.scale_radii(s + 1 == ctrl.stages ? 1.0 / (ctrl.initial_scale * std::pow(factor, s))
                                            : factor);
    r = set_stable_dt(engine, 0.95);
    if (!r.ok()) return r;
  }
  engine.set_contact(law);
  r = set_stable_dt(engine, 0.95);
  if (!r.ok()) return r;
  for (int s = 0; s < ctrl.relax_steps; s += 100) {
    r = engine.advance(100);
    if (!r.ok()) return r;
    if (engine.monitors().unbalanced_force_ratio < ctrl.relax_ufr) break;
  }
  return r;
}

}  // namespace dembeam::dem
