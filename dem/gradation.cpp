#include "dem/gradation.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include "core/check.hpp"
#include "core/exit_codes.hpp"

namespace dembeam::dem {

SieveCurve SieveCurve::uniform(double d_min, double d_max) {
  SieveCurve c;
  c.diameter = {d_min, d_max};
  c.passing = {0.0, 1.0};
  return c;
}

std::vector<Problem> SieveCurve::validate(const std::string& prefix) const {
  std::vector<Problem> out;
  if (diameter.size() < 2 || diameter.size() != passing.size())
    out.push_back(Problem::of(prefix + ".diameter", std::to_string(diameter.size()),
                              "needs >= 2 sieves and as many passing fractions"));
  for (std::size_t k = 0; k < diameter.size(); ++k) {
    if (!(diameter[k] > 0) || (k > 0 && !(diameter[k] > diameter[k - 1])))
      out.push_back(Problem::of(prefix + ".diameter[" + std::to_string(k) + "]", std::to_string(diameter[k]),
                                "must be > 0 and strictly increasing"));
    if (k < passing.size() && (passing[k] < 0 || passing[k] > 1 || (k > 0 && passing[k] < passing[k - 1])))
      out.push_back(Problem::of(prefix + ".passing[" + std::to_string(k) + "]", std::to_string(passing[k]),
                                "must be in [0, 1] and non-decreasing"));
  }
  if (!passing.empty() && (passing.front() != 0.0 || passing.back() != 1.0))
    out.push_back(Problem::of(prefix + ".passing", "", "must start at 0 and end at 1"));
  if (!(multiplier > 0)) out.push_back(Problem::of(prefix + ".multiplier", std::to_string(multiplier), "must be > 0"));
  return out;
}

std::vector<double> sample_sieve_radii(const SieveCurve& c, double solid_volume, std::uint64_t seed) {
  const std::vector<Problem> pr = c.validate();
  if (!pr.empty()) throw UserError("invalid sieve curve:\n" + format_problems(pr), exit_code::kBadInput);
  // number weight of interval k: mass fraction w_k spread uniformly in d over [a, b] gives a
  // number density ∝ (w_k/(b−a)) d⁻³, whose integral is (w_k/(b−a)) (a⁻² − b⁻²)/2
  const std::size_t m = c.diameter.size() - 1;
  std::vector<double> cum(m + 1, 0.0);
  for (std::size_t k = 0; k < m; ++k) {
    const double a = c.diameter[k], b = c.diameter[k + 1], w = c.passing[k + 1] - c.passing[k];
    cum[k + 1] = cum[k] + w / (b - a) * 0.5 * (1.0 / (a * a) - 1.0 / (b * b));
  }
  std::mt19937_64 rng(seed);
  auto u01 = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<double> radii;
  double vol = 0.0;
  const double s = c.multiplier;
  while (vol < solid_volume) {
    const double t = u01() * cum[m];
    std::size_t k = 0;
    while (k + 1 < m && cum[k + 1] <= t) ++k;
    if (cum[k + 1] == cum[k]) continue;  // empty interval (flat curve)
    const double a = c.diameter[k], b = c.diameter[k + 1];
    // inverse CDF of d⁻³ on [a, b]: d = (a⁻² − v (a⁻² − b⁻²))^(−1/2)
    const double v = u01();
    const double d = 1.0 / std::sqrt(1.0 / (a * a) - v * (1.0 / (a * a) - 1.0 / (b * b)));
    const double r = 0.5 * d * s;
    radii.push_back(r);
    vol += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  return radii;
}

double mass_passing(const std::vector<double>& radii, double d) {
  double below = 0.0, all = 0.0;
  for (double r : radii) {
    const double v = r * r * r;
    all += v;
    if (2.0 * r <= d) below += v;
  }
  return all > 0 ? below / all : 0.0;
}

}  // namespace dembeam::dem
