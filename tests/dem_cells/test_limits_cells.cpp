// The up-front estimates of coupling/schema/limits.hpp against a real small cell: the grain
// count of the draw, the pairs of its neighbour list, its time step.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "coupling/schema/limits.hpp"
#include "dem/cells/pile_segment_cell.hpp"
#include "dem/cells/packing.hpp"

using namespace dembeam;
using namespace dembeam::dem;

TEST_CASE("up-front estimates: a small cell's grains, list pairs and dt", "[cells][limits]") {
  PileCellSpec s = PileSegmentCell::small_spec("126");
  s.depth_m = 2.0;
  const CellPacking pk = PileSegmentCell::make_packing(s, 7);
  PileSegmentCell cell = PileSegmentCell::from_packing(s, pk);
  const Engine& e = cell.engine();
  const Box b = s.box();
  const double r = 0.5 * s.pile_diameter_m;
  const double soil = b.volume() - std::numbers::pi * r * r * s.height_m;
  const double n_est =
      coupling::expected_grains(s.gravel.d_min, s.gravel.d_max, s.distribution, s.grain_multiplier,
                                (1.0 - s.porosity) * soil);
  // the count of a renewal process: σ ≈ √N · CV of the grain volume (CV of the drawn grains)
  double sv = 0, sv2 = 0;
  for (Eigen::Index i = 0; i < pk.r.size(); ++i) {
    const double v = pk.r[i] * pk.r[i] * pk.r[i];
    sv += v, sv2 += v * v;
  }
  const double n = static_cast<double>(pk.r.size());
  const double cv = std::sqrt(sv2 / n - (sv / n) * (sv / n)) / (sv / n);
  const double pairs = static_cast<double>(e.counters().listed_pairs);
  INFO("grains " << n << ", estimated " << n_est << ", volume CV " << cv << ", pairs a grain " << pairs / n
                 << ", dt " << e.dt() << " estimated " << coupling::estimated_cell_dt(s));
  CHECK(std::fabs(n - n_est) <= 5.0 * std::sqrt(n_est) * cv);
  CHECK(pairs <= coupling::kPairsPerGrain * n);
  CHECK(pairs > 0.25 * coupling::kPairsPerGrain * n);  // the bound is not vacuous
  // the estimate's grain is the smallest sieve size: the cell's dt is at least it, and within
  // the mass ratio of its smallest drawn grain
  const double dt_est = coupling::estimated_cell_dt(s);
  CHECK(e.dt() >= dt_est * (1.0 - 1e-12));
  const double d_drawn = 2.0 * pk.r.minCoeff() / s.grain_multiplier;
  CHECK(e.dt() <= dt_est * std::pow(d_drawn / s.gravel.d_min, 1.5) * (1.0 + 1e-9));
}

TEST_CASE("up-front estimates: the expected grain count is the draw's mean", "[cells][limits]") {
  // sample_diameters draws until the solid volume is reached: over seeds the count averages the
  // estimate within 5 standard errors (σ ≈ √N · CV per draw)
  for (SizeDistribution dist : {SizeDistribution::kUniformByVolume, SizeDistribution::kUniformByNumber}) {
    Gradation g{5e-3, 32e-3, dist, 1.0};
    const double vol = 0.02;  // ~1e4 grains of soil 532
    const double n_est = coupling::expected_grains(g.d_min_m, g.d_max_m, dist, 1.0, vol);
    double sum = 0, cv = 0;
    const int seeds = 8;
    for (int k = 0; k < seeds; ++k) {
      const std::vector<double> d = sample_diameters(g, vol, 100 + k);
      double sv = 0, sv2 = 0;
      for (double x : d) sv += x * x * x, sv2 += x * x * x * x * x * x;
      const double nn = static_cast<double>(d.size());
      cv = std::sqrt(sv2 / nn - (sv / nn) * (sv / nn)) / (sv / nn);
      sum += nn;
    }
    const double mean = sum / seeds;
    INFO("distribution " << static_cast<int>(dist) << ": mean count " << mean << ", estimated " << n_est);
    CHECK(std::fabs(mean - n_est) <= 5.0 * std::sqrt(n_est) * cv / std::sqrt(seeds) + 1.0);
  }
}
