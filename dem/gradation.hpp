// Grain sizes from an arbitrary sieve curve (mass passing vs sieve diameter), with a size
// multiplier (seed §3.2.2: 1–7× gravel 126), deterministic from a seed. The radius-expansion /
// servo packing of the cells (dem/cells/packing.hpp) places such grains; this sampler adds
// arbitrary gradations to its uniform ones.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/spec.hpp"

namespace dembeam::dem {

/// A sieve curve: increasing diameters [m] and the mass fraction passing each, from 0 at the
/// first to 1 at the last (piecewise linear in d between sieves: mass uniform in d).
struct SieveCurve {
  std::vector<double> diameter;  ///< sieve sizes [m], strictly increasing
  std::vector<double> passing;   ///< mass fraction passing [-], non-decreasing, 0 … 1
  double multiplier = 1.0;       ///< every diameter × this [-]
  /// A uniform-by-mass range [d_min, d_max] (two sieves, 0 and 1).
  static SieveCurve uniform(double d_min, double d_max);
  std::vector<Problem> validate(const std::string& prefix = "sieve") const;
};

/// Radii [m] drawn from the curve (by mass: the number density in each sieve interval is
/// ∝ d⁻³, sampled by inverse CDF) until their solid volume reaches `solid_volume` [m³];
/// mt19937_64 with 53-bit uniforms, so the same seed gives the same radii on any platform.
std::vector<double> sample_sieve_radii(const SieveCurve& curve, double solid_volume,
                                       std::uint64_t seed);

/// Mass fraction of `radii` with diameter <= d (for checks) [-].
double mass_passing(const std::vector<double>& radii, double d);

}  // namespace dembeam::dem
