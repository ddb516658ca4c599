// The coarse-seeded porosity search (dem/cells/packing.hpp, PorosityControl::coarse_fraction):
// the search from a start (one trial at an exact start; the continuation after a miss reports
// only porosities its trials reached), the crossing of coarse trials, the coarse cell's
// geometry, the wall-layer transfer on layered grain lattices, and a cell packed with it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dem/cells/packing.hpp"
#include "dem/cells/pile_segment_cell.hpp"

using namespace dembeam::dem;

namespace {

/// n(x) = 0.40 + 0.04 x (x < 0: denser), as the synthetic test of the search.
PorosityTrial linear_trial(double x) {
  PorosityTrial t;
  t.porosity = 0.40 + 0.04 * x;
  return t;
}

bool is_a_trial(const PorosityControlReport& r) {
  return std::any_of(r.trials.begin(), r.trials.end(), [&](const PorosityTrial& t) {
    return t.porosity == r.porosity && t.parameter == r.parameter;
  });
}

/// Grains on a lattice of spacing h filling `box` (centres at the cell centres), none with
/// its centre inside the exclusion; radius r_layer within w of a lateral wall or of the
/// exclusion's surface, r_in elsewhere. Returns the porosity of the soil volume (solid = the
/// grains' volumes) and fills x, r.
double layered_lattice(const Box& box, const Exclusion& ex, double h, double w, double r_layer, double r_in,
                       Eigen::Matrix3Xd& x, Eigen::VectorXd& r) {
  std::vector<Eigen::Vector3d> c;
  std::vector<double> rr;
  const int nx = static_cast<int>(std::lround((box.hi[0] - box.lo[0]) / h));
  const int ny = static_cast<int>(std::lround((box.hi[1] - box.lo[1]) / h));
  const int nz = static_cast<int>(std::lround((box.hi[2] - box.lo[2]) / h));
  double solid = 0.0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const Eigen::Vector3d p(box.lo[0] + (i + 0.5) * h, box.lo[1] + (j + 0.5) * h, box.lo[2] + (k + 0.5) * h);
        const double d = ex.active ? std::hypot(p[0] - ex.x, p[1] - ex.y) : 1e300;
        if (ex.active && d < ex.radius) continue;
        const bool layer = p[0] - box.lo[0] < w || box.hi[0] - p[0] < w || p[1] - box.lo[1] < w ||
                           box.hi[1] - p[1] < w || d < ex.radius + w;
        c.push_back(p);
        rr.push_back(layer ? r_layer : r_in);
        solid += 4.0 / 3.0 * std::numbers::pi * std::pow(rr.back(), 3);
      }
  x.resize(3, static_cast<Eigen::Index>(c.size()));
  r.resize(static_cast<Eigen::Index>(c.size()));
  for (std::size_t i = 0; i < c.size(); ++i) x.col(static_cast<Eigen::Index>(i)) = c[i], r[static_cast<Eigen::Index>(i)] = rr[i];
  return 1.0 - solid / soil_volume(box, ex);
}

}  // namespace

TEST_CASE("porosity control: from a start on the crossing the search needs one trial", "[cells][packing]") {
  PorosityControl c;
  for (double target : {0.37, 0.39, 0.415, 0.435}) {
    const double xs = (target - 0.40) / 0.04;
    const PorosityControlReport r = search_compaction(target, c, linear_trial, SearchStart{xs, 0.04});
    INFO(r.message);
    CHECK(r.reached);
    CHECK(r.trials.size() == 1);
    CHECK(r.trials[0].parameter == xs);
  }
}

TEST_CASE("porosity control: a start that misses continues the search from it, reporting a trial",
          "[cells][packing]") {
  PorosityControl c;
  // starts off the crossing by 0.1-0.6 in x, with slopes from a quarter to twice the true 0.04
  for (double target : {0.37, 0.39, 0.415, 0.435})
    for (double dx : {-0.6, -0.1, 0.1, 0.6})
      for (double slope : {0.01, 0.04, 0.08}) {
        const double xs = std::clamp((target - 0.40) / 0.04 + dx, -1.0, 1.0);
        const PorosityControlReport r = search_compaction(target, c, linear_trial, SearchStart{xs, slope});
        INFO(r.message << " (start " << xs << ", slope " << slope << ")");
        CHECK(r.reached);
        CHECK(std::fabs(r.porosity - target) <= c.tolerance);
        CHECK(r.trials[0].parameter == xs);
        CHECK(static_cast<int>(r.trials.size()) <= c.max_trials);
        CHECK(is_a_trial(r));  // never a porosity no trial reached
      }
  // a start at the bound with the target beyond it: one trial, out of reach, said so
  const PorosityControlReport d = search_compaction(0.30, c, linear_trial, SearchStart{-1.0, 0.04});
  INFO(d.message);
  CHECK_FALSE(d.reached);
  CHECK(d.trials.size() == 1);
  CHECK(d.message.find("below the densest") != std::string::npos);
  // the trial budget holds: a search that cannot bracket stops at max_trials
  c.max_trials = 3;
  auto flat = [](double x) {  // n barely moves: the secant steps hit the bound
    PorosityTrial t;
    t.porosity = 0.45 + 1e-4 * x;
    return t;
  };
  const PorosityControlReport f = search_compaction(0.40, c, flat, SearchStart{0.0, 0.03});
  INFO(f.message);
  CHECK_FALSE(f.reached);
  CHECK(static_cast<int>(f.trials.size()) <= c.max_trials);
  CHECK(is_a_trial(f));
}

TEST_CASE("porosity control: the crossing of coarse trials is their secant at the target", "[cells][packing]") {
  std::vector<PorosityTrial> t;
  for (double x : {0.0, -0.5, -0.25}) {
    t.push_back(linear_trial(x));
    t.back().parameter = x;
  }
  // bracketed (0.39 between -0.5 and -0.25): the exact x of the linear n(x) and its slope
  SearchStart s = crossing(t, 0.39);
  CHECK(s.x == Approx(-0.25).margin(1e-12));
  CHECK(s.slope == Approx(0.04).epsilon(1e-12));
  // not bracketed: extrapolated from the two closest, clamped to the range
  s = crossing(t, 0.41);
  CHECK(s.x == Approx(0.25).margin(1e-12));
  s = crossing(t, 0.30);
  CHECK(s.x == -1.0);
  // a falling n(x) gives no slope: the closest trial's x
  for (PorosityTrial& p : t) p.porosity = 0.40 - 0.04 * p.parameter;
  s = crossing(t, 0.43);
  CHECK(s.slope == 0.0);
  CHECK(s.x == -0.5);
}

TEST_CASE("porosity control: the coarse cell keeps the height and the pile, meets its volume or its clearance",
          "[cells][packing]") {
  const PileCellSpec spec;  // the seed's cell
  const Box region = spec.box();
  Exclusion ex;
  ex.active = true;
  ex.radius = 0.5 * spec.pile_diameter_m;
  const double v0 = soil_volume(region, ex);
  const Box b = narrowed_region(region, ex, 0.15, 0.01);
  CHECK(soil_volume(b, ex) == Approx(0.15 * v0).epsilon(1e-9));
  CHECK(b.lo[2] == region.lo[2]);
  CHECK(b.hi[2] == region.hi[2]);
  // one factor about the pile axis
  const double s = b.hi[0] / region.hi[0];
  CHECK(b.lo[0] / region.lo[0] == Approx(s).epsilon(1e-12));
  CHECK(b.hi[1] / region.hi[1] == Approx(s).epsilon(1e-12));
  // a clearance the volume would break: the nearest wall (behind) at the pile surface + it
  const Box c = narrowed_region(region, ex, 0.15, 0.2);
  CHECK(-c.lo[0] == Approx(ex.radius + 0.2).epsilon(1e-12));
  CHECK(soil_volume(c, ex) > 0.15 * v0);
  // never beyond the region
  const Box d = narrowed_region(region, ex, 0.15, 10.0);
  CHECK(d.lo[0] == region.lo[0]);
  CHECK(d.hi[1] == region.hi[1]);
}

TEST_CASE("porosity control: the wall-layer transfer gives the porosity of a larger layered lattice",
          "[cells][packing]") {
  // Two lattices with the same layer and interior densities (grains of two sizes): the
  // porosity carried over from the small one is the large one's. Without a pile the layer
  // boundaries fall between lattice planes, so the two agree to rounding.
  const double h = 0.01, w = 0.03, rl = 0.0042, ri = 0.0048;
  Box full;
  full.lo = {-0.40, -0.30, 0.0};
  full.hi = {0.40, 0.30, 0.08};
  Box coarse = full;
  coarse.lo[0] = -0.20, coarse.hi[0] = 0.20, coarse.lo[1] = -0.15, coarse.hi[1] = 0.15;
  Eigen::Matrix3Xd xf, xc;
  Eigen::VectorXd rf, rc;
  const Exclusion none;
  const double nf = layered_lattice(full, none, h, w, rl, ri, xf, rf);
  const double nc = layered_lattice(coarse, none, h, w, rl, ri, xc, rc);
  REQUIRE(nc - nf > 0.01);  // the small lattice has the larger layer share: the transfer matters
  const double nt = transferred_porosity({nc, xc, rc, coarse}, none, coarse, full, w);
  CHECK(nt == Approx(nf).margin(1e-12));
  // with a pile: the lattice cells cut by the pile's surface and by its layer's are assigned
  // by their centres, an error of at most a band of one spacing h around both circles, in each
  // lattice: |Δn| ≤ 2 × 2π (2R + w) h H / V_coarse
  Exclusion ex;
  ex.active = true;
  ex.radius = 0.05;
  const double nf2 = layered_lattice(full, ex, h, w, rl, ri, xf, rf);
  const double nc2 = layered_lattice(coarse, ex, h, w, rl, ri, xc, rc);
  const double nt2 = transferred_porosity({nc2, xc, rc, coarse}, ex, coarse, full, w);
  const double band = 2.0 * 2.0 * std::numbers::pi * (2.0 * ex.radius + w) * h * (full.hi[2] - full.lo[2]) /
                      soil_volume(coarse, ex);
  INFO("full " << nf2 << ", coarse " << nc2 << ", transferred " << nt2 << ", band " << band);
  CHECK(std::fabs(nt2 - nf2) <= band);
  CHECK(std::fabs(nt2 - nf2) < 0.25 * std::fabs(nc2 - nf2));
  // the coarse cell equal to the cell: nothing to carry over
  CHECK(transferred_porosity({nf2, xf, rf, full}, ex, full, full, w) == Approx(nf2).margin(1e-12));
}

namespace {

/// The small cell with the coarse-seeded search and a short growth (the search's logic, not
/// the packing's quality, is under test): its extents are within the coarse cell's clearance
/// (5 d_max from the pile), so the coarse cell is the cell itself.
PileCellSpec quick_coarse_spec() {
  PileCellSpec s = PileSegmentCell::small_spec("126");
  s.packing.stages = 4;
  s.packing.steps_per_stage = 100;
  s.packing.relax_steps = 0;
  s.packing.control.coarse_fraction = 0.5;
  return s;
}

}  // namespace

TEST_CASE("coarse-seeded search: a first trial that misses is continued from, the same bits on 1 and 2 threads",
          "[cells][packing]") {
  // a tolerance no trial meets: the full-size search continues from its first trial to
  // max_trials, and keeps the closest full-size trial
  PileCellSpec s = quick_coarse_spec();
  s.packing.control.tolerance = 1e-6;
  s.packing.control.max_trials = 2;
  s.threads = 1;
  const CellPacking a = PileSegmentCell::make_packing(s, 5);
  const PorosityControlReport& c = a.control;
  INFO(c.message);
  REQUIRE(c.active);
  CHECK_FALSE(c.reached);
  CHECK(c.message.find("NOT reached") != std::string::npos);
  CHECK(c.coarse_trials.size() == 2);
  REQUIRE(c.trials.size() == 2);
  // the first full-size trial at the coarse trials' crossing, the second from it
  CHECK(c.trials[0].parameter == crossing(c.coarse_trials, s.porosity).x);
  CHECK(c.trials[1].parameter != c.trials[0].parameter);
  const double e0 = std::fabs(c.trials[0].porosity - s.porosity), e1 = std::fabs(c.trials[1].porosity - s.porosity);
  CHECK(std::fabs(c.porosity - s.porosity) == std::min(e0, e1));
  CHECK(a.porosity == c.porosity);  // the packing kept is the trial reported
  // the coarse cell is the cell here: nothing carried over
  for (const PorosityTrial& t : c.coarse_trials) {
    CHECK(t.coarse);
    CHECK(t.porosity == t.measured_porosity);
  }
  s.threads = 2;
  const CellPacking b = PileSegmentCell::make_packing(s, 5);
  CHECK(a.x == b.x);
  CHECK(a.r == b.r);
  CHECK(a.box.hi == b.box.hi);
  CHECK(a.steps == b.steps);
  CHECK(a.porosity == b.porosity);
  REQUIRE(b.control.coarse_trials.size() == c.coarse_trials.size());
  for (std::size_t k = 0; k < c.coarse_trials.size(); ++k)
    CHECK(b.control.coarse_trials[k].porosity == c.coarse_trials[k].porosity);
  // the packing file carries the coarse trials (their transferred porosity)
  const CellPacking r = packing_from_blob(packing_to_blob(a));
  REQUIRE(r.control.coarse_trials.size() == c.coarse_trials.size());
  CHECK(r.control.coarse_trials.back().porosity == c.coarse_trials.back().porosity);
  CHECK(r.control.coarse_trials.back().coarse);
  CHECK(r.control.trials.size() == c.trials.size());
  // without coarse trials the file is as before: it ends after the message
  CellPacking plain = a;
  plain.control.coarse_trials.clear();
  CHECK(packing_to_blob(plain).size() + 8 + 48 * c.coarse_trials.size() == packing_to_blob(a).size());
}

TEST_CASE("coarse-seeded search: the seed paper's cell at grains x2 meets its target in one full-size trial, "
          "three seeds",
          "[cells][packing][slow]") {
  // 2.3e4 grains, the coarse cell 2e4 (the clearance); about 25 CPU-s a seed
  PileCellSpec s;  // the seed's geometry, gravel 126
  s.grain_multiplier = 2.0;
  s.porosity = 0.41;
  s.consolidation.criterion = ConsolidationCriterion::kEquilibrium;
  s.packing.control.coarse_fraction = 0.1;
  const double tol = s.packing.control.tolerance;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const CellPacking p = PileSegmentCell::make_packing(s, seed);
    const PorosityControlReport& c = p.control;
    INFO("seed " << seed << ": " << c.message);
    CHECK(c.reached);
    CHECK(std::fabs(p.porosity - s.porosity) <= tol);
    CHECK(c.trials.size() == 1);
    CHECK(p.porosity == c.trials.back().porosity);
  }
}
