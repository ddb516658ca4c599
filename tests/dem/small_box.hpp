// The small random box packing of the DEM engine tests (test_engine, test_stiffness_factors).
#pragma once

#include <cmath>
#include <memory>
#include <random>

#include "dem/engine.hpp"

namespace dembeam::dem::test {

/// A small random packing (n grains, ~6–8 mm) in a box of walls of friction `wall_friction`,
/// with some initial overlaps so that it rattles; deterministic.
inline std::unique_ptr<Engine> small_box(const ContactSpec& c, EngineSpec e, int n, unsigned seed,
                                         double L = 0.06, double vscale = 1.0, double grow = 0.04,
                                         double wall_friction = 0.0) {
  auto eng = std::make_unique<Engine>(c, e);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int m = static_cast<int>(std::ceil(std::cbrt(n)));
  const double a = L / m;
  Eigen::Matrix3Xd x(3, n);
  Eigen::VectorXd r(n);
  for (int k = 0; k < n; ++k) {
    const int ix = k % m, iy = (k / m) % m, iz = k / (m * m);
    x.col(k) << (ix + 0.5) * a + 0.05 * a * (u(rng) - 0.5), (iy + 0.5) * a + 0.05 * a * (u(rng) - 0.5),
        (iz + 0.5) * a + 0.05 * a * (u(rng) - 0.5);
    r[k] = 0.5 * a * (1.0 + grow * u(rng));  // slight overlaps with the neighbours
  }
  eng->particles().add(x, r, c.density);
  for (int k = 0; k < n; ++k) eng->particles().v.col(k) << vscale * (u(rng) - 0.5), vscale * (u(rng) - 0.5), vscale * (u(rng) - 0.5);
  Box box;
  box.lo = {0, 0, 0};
  box.hi = {L, L, L};
  eng->add_box_walls(box, wall_friction);
  return eng;
}

}  // namespace dembeam::dem::test
