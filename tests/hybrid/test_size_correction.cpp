// The grain-size correction of a coarse-grained cell (coupling/cells/size_correction.hpp,
// docs/gravel_py.md A21): the map p -> b p, y -> y b / a takes every Eq 5a curve to the Eq 5a
// curve with K a and p_u b; its factors are Eq 3's; s = 1 is the identity bit for bit; a
// size-corrected live cell (Scheme B) and a size-corrected cell's cached curve (Scheme A) are
// the same map of the cell.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "core/check.hpp"
#include "coupling/cells/size_correction.hpp"
#include "coupling/cells/stand_in_cell.hpp"
#include "coupling/schemes/scheme_a.hpp"
#include "dem/cells/py_curve_fit.hpp"

using namespace dembeam;
using namespace dembeam::coupling;

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();
bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }
}  // namespace

TEST_CASE("size correction: the factors are Eq 3's at d and s d", "[hybrid][size_correction]") {
  const dem::GravelSpec g126 = dem::named_gravel("126"), g532 = dem::named_gravel("532");
  // 126: homogeneous, d = (12.5 + 16) / 2 = 14.25 mm; 532: inhomogeneous, d = 18.5 mm
  const SizeCorrection c = size_correction(SizeCorrectionLaw::kEq3, g126, 2.0);
  const double a = (0.00526 * 14.25 + 0.925) / (0.00526 * 28.5 + 0.925);
  const double b = (0.00935 * 14.25 + 0.867) / (0.00935 * 28.5 + 0.867);
  CHECK(std::abs(c.a - a) <= 4 * kEps * a);
  CHECK(std::abs(c.b - b) <= 4 * kEps * b);
  CHECK(c.a == Approx(0.930269).epsilon(1e-5));  // K of grains x2 is 7.5 % high (docs/gravel_py.md §5)
  CHECK(c.b == Approx(0.882452).epsilon(1e-5));  // p_u 13 %
  const SizeCorrection d = size_correction(SizeCorrectionLaw::kEq3, g532, 2.0);
  const double a5 = (0.00405 * 18.5 + 0.925) / (0.00405 * 37.0 + 0.925);
  const double b5 = (0.0072 * 18.5 + 0.867) / (0.0072 * 37.0 + 0.867);
  CHECK(std::abs(d.a - a5) <= 4 * kEps * a5);
  CHECK(std::abs(d.b - b5) <= 4 * kEps * b5);
  // no correction: the identity whatever s
  CHECK(size_correction(SizeCorrectionLaw::kNone, g126, 3.0).identity());
  dem::GravelSpec custom = g126;
  custom.name = "custom";
  CHECK_THROWS_AS(size_correction(SizeCorrectionLaw::kEq3, custom, 2.0), UserError);
  CHECK(to_string(SizeCorrectionLaw::kEq3) == "eq3");
  CHECK(to_string(SizeCorrectionLaw::kNone) == "none");
}

TEST_CASE("size correction: s = 1 is the identity bit for bit", "[hybrid][size_correction]") {
  for (const char* name : {"126", "532"}) {
    const SizeCorrection c = size_correction(SizeCorrectionLaw::kEq3, dem::named_gravel(name), 1.0);
    CHECK(c.identity());
    CHECK(same_bits(c.a, 1.0));
    CHECK(same_bits(c.b, 1.0));
    for (double y : {0.0, 1e-300, 3.7e-4, 0.0123456789, 0.1, -0.05}) {
      CHECK(same_bits(c.true_y(y), y));
      CHECK(same_bits(c.cell_y(y), y));
      CHECK(same_bits(c.true_p(y * 1e6), y * 1e6));
    }
    // an identity map leaves the cell unwrapped: the same object, the same answers
    auto cell = std::make_unique<StandInCell>(tanh_backbone(2e6, 3e4), StandInCell::Path::kMasing, 1.5, 0.25, 2e4);
    LateralCell* raw = cell.get();
    std::unique_ptr<LateralCell> w = size_corrected(std::move(cell), c);
    CHECK(w.get() == raw);
    CHECK(&uncorrected(*w) == raw);
  }
}

TEST_CASE("size correction: an Eq 5a curve maps to K a and p_u b exactly", "[hybrid][size_correction]") {
  const SizeCorrection c = size_correction(SizeCorrectionLaw::kEq3, dem::named_gravel("126"), 2.0);
  REQUIRE(!c.identity());
  const double E0 = 1.35e6, pu = 2.5e4;  // the s = 1 cell of validation/coarse_graining, roughly
  std::vector<double> y, p, Y, P;
  for (int k = 1; k <= 50; ++k) {
    y.push_back(0.002 * k);
    p.push_back(pu * std::tanh(E0 * y.back() / pu));
    Y.push_back(c.true_y(y.back()));
    P.push_back(c.true_p(p.back()));
  }
  // every mapped point lies on p = (b p_u) tanh(a E0 y / (b p_u)) to rounding
  for (std::size_t i = 0; i < Y.size(); ++i) {
    const double want = c.b * pu * std::tanh(c.a * E0 * Y[i] / (c.b * pu));
    CHECK(std::abs(P[i] - want) <= 16 * kEps * want);
  }
  // and so do the curve's measures: the initial slope over the mapped window is a K, p_u over
  // the mapped band is b p_u, the Eq 5a fit of the mapped curve is (a E0, b p_u)
  const double K = dem::initial_slope(y, p, 0.006);
  CHECK(dem::initial_slope(Y, P, c.true_y(0.006)) == Approx(c.a * K).epsilon(1e-13));
  const double u = dem::ultimate_resistance(y, p, 0.1, 0.006);
  CHECK(dem::ultimate_resistance(Y, P, c.true_y(0.1), c.true_y(0.006)) == Approx(c.b * u).epsilon(1e-13));
  const dem::TanhFit f = dem::fit_tanh_curve(Y, P);
  REQUIRE(f.converged);
  CHECK(f.E0_N_m2 == Approx(c.a * E0).epsilon(1e-8));
  CHECK(f.pu_N_m == Approx(c.b * pu).epsilon(1e-8));
  // the hyperbola p = y / (1 / K + y / p_u) is the same family: K a, p_u b
  for (double yy : {1e-4, 0.003, 0.04, 0.1}) {
    const double ph = yy / (1.0 / E0 + yy / pu);
    const double Yh = c.true_y(yy), want = Yh / (1.0 / (c.a * E0) + Yh / (c.b * pu));
    CHECK(std::abs(c.true_p(ph) - want) <= 16 * kEps * want);
  }
}

TEST_CASE("size correction: a live cell (Scheme B) and its cached curve (Scheme A) are one map of the cell",
          "[hybrid][size_correction]") {
  const SizeCorrection c = size_correction(SizeCorrectionLaw::kEq3, dem::named_gravel("126"), 3.0);
  REQUIRE(!c.identity());
  const double E0 = 1.4e6, pu = 3.1e4, D = 0.25;
  auto make = [&](StandInCell::Path path) {
    return std::make_unique<StandInCell>(tanh_backbone(E0, pu), path, 1.5, D, 2.2e4);
  };
  // Scheme B: a path with unloading and reloading on the path-dependent (Masing) cell; the
  // corrected cell at Y is the cell at Y a / b, its reaction times b
  std::unique_ptr<LateralCell> live = size_corrected(make(StandInCell::Path::kMasing), c);
  StandInCell ref(tanh_backbone(E0, pu), StandInCell::Path::kMasing, 1.5, D, 2.2e4);
  CHECK(live->initial_stiffness_estimate() == Approx(c.a * ref.initial_stiffness_estimate()).epsilon(1e-15));
  CHECK(live->name() == ref.name() + "_size_corrected");
  for (double Y : {0.002, 0.01, 0.004, -0.006, 0.012, 0.03}) {
    const CellResponse r = live->move_to(Y);
    const CellResponse q = ref.move_to(c.cell_y(Y));
    REQUIRE(r.ok());
    CHECK(same_bits(r.p_N_m, c.b * q.p_N_m));
    CHECK(same_bits(r.y_m, c.true_y(q.y_m)));
    CHECK(same_bits(live->p_N_m(), r.p_N_m));
  }
  // the checkpoint is the cell's own: restoring it continues the same path
  const std::string ck = live->checkpoint();
  const double p_here = live->p_N_m();
  REQUIRE(live->move_to(0.05).ok());
  live->restore(ck);
  CHECK(same_bits(live->p_N_m(), p_here));
  // Scheme A: the cached curve of a corrected cell lies on the Eq 5a curve (a E0, b p_u)
  CellCurveCache cache(size_corrected(make(StandInCell::Path::kElastic), c), CurveGrid{});
  REQUIRE(cache.extend_to(0.3 * D) == Status::kOk);
  REQUIRE(cache.y_points().size() > 10);
  for (std::size_t i = 1; i < cache.y_points().size(); ++i) {
    const double Y = cache.y_points()[i];
    const double want = c.b * pu * std::tanh(c.a * E0 * Y / (c.b * pu));
    CHECK(std::abs(cache.p_points()[i] - want) <= 64 * kEps * want);
  }
}
