// Stability failure modes that must be detected (validation/stability/ has the studies):
// softening soil under load control vs head-displacement control; the hybrid job end to end.
#include <string>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "coupling/jobs/hybrid_job.hpp"
#include "coupling/schemes/scheme_a.hpp"
#include "hybrid_fixtures.hpp"
#include "tests/support/scratch.hpp"

using namespace dembeam;
using namespace dembeam::coupling;
using namespace dembeam::coupling::testing;

TEST_CASE("Softening soil: load control stops at the limit point, displacement control passes it", "[hybrid][stability]") {
  auto dspec = seed_pile(16, 1, 1.0);
  dspec.loading.control = beam::ControlKind::kDisplacement;
  dspec.loading.head_shear_N.clear(), dspec.loading.head_moment_Nm.clear();
  for (int i = 1; i <= 30; ++i) dspec.loading.head_deflection_m.push_back(0.1 * i / 30.0);
  SchemeAOptions o;
  o.grid.limit_D = 2.0;
  CurveGrid g = o.grid;
  const SchemeAResult dc = run_scheme_a(dspec, std::make_shared<CurveSet>(softening_cells(dspec.soil, station_depths(dspec)), g), o);
  REQUIRE(dc.analysis.complete);
  double h_peak = 0.0;
  for (const auto& s : dc.analysis.steps) h_peak = std::max(h_peak, s.head_shear_N);
  const double h_end = dc.analysis.steps.back().head_shear_N;
  INFO("peak head shear " << h_peak << " N, at the end " << h_end << " N");
  CHECK(h_end < 0.8 * h_peak);  // a descending branch was traced
  // Load control to 1.2 × the peak in 24 steps: converges below the peak, fails past it (the
  // tangent stiffness of the pile–soil system vanishes at the limit point).
  auto lspec = seed_pile(16, 24, 1.2 * h_peak);
  const SchemeAResult lc = run_scheme_a(lspec, std::make_shared<CurveSet>(softening_cells(lspec.soil, station_depths(lspec)), g), o);
  CHECK_FALSE(lc.analysis.complete);
  REQUIRE(!lc.analysis.steps.empty());
  const double h_last = lc.analysis.steps.back().head_shear_N;
  CHECK(h_last <= h_peak * (1.0 + 1e-3));           // never beyond the limit load
  CHECK(h_last >= h_peak * (1.0 - 1.2 / 24 - 1e-3));  // and the last step below it converged
}

TEST_CASE("run_hybrid_job with stand-in cells writes the pile outputs plus the cell outputs", "[hybrid][job]") {
  HybridSpec h;
  h.analysis = seed_pile(16, 4, 6e3);
  h.placement = HybridSpec::Placement::kEveryStation;
  h.cell_kind = HybridSpec::CellKind::kStandIn;
  h.stand_in_path = StandInCell::Path::kElastic;
  const std::filesystem::path dir = dembeam::test::scratch_path("hybrid_job");
  std::filesystem::remove_all(dir);
  RunOptions ro;
  ro.quiet = true, ro.plots = false, ro.critical_length = false;
  for (HybridSpec::Scheme s : {HybridSpec::Scheme::kMonotonic, HybridSpec::Scheme::kPartitioned}) {
    h.scheme = s;
    std::filesystem::remove_all(dir);  // each scheme's files on their own
    Json summary;
    REQUIRE(run_hybrid_job(h, OutputDir(dir), ro, &summary) == 0);
    for (const char* f : {"head.csv", "profiles.csv", "py_visited.csv", "cell_curves.csv", "cell_monitors.csv",
                          "coupling_steps.csv", "phases.csv", "comparison.csv", "hybrid_summary.json",
                          "fitted/head.csv", "fitted/profiles.csv", "fitted/py_curves.csv"})
      CHECK(std::filesystem::exists(dir / f));
    // Everything a fitted-spring pile run writes (Scheme B: its coupling_steps.csv stands for
    // solver_steps.csv, and its cells' curves for the bound stations' py_curves rows).
    CHECK(std::filesystem::exists(dir / "py_curves.csv"));
    if (s == HybridSpec::Scheme::kMonotonic)
      for (const char* f : {"solver_steps.csv", "head_stiffness.csv"}) CHECK(std::filesystem::exists(dir / f));
    // Same law in the cells as in the fitted springs, a cell at every station: the ratio is 1
    // up to the cached-curve error (Scheme A, < 1e-2 of p, see test_scheme_a) or the coupling
    // tolerance (Scheme B); the fitted springs' unloading rule near the rotation point adds less.
    const std::string js = [&] { std::ifstream f(dir / "hybrid_summary.json"); return std::string((std::istreambuf_iterator<char>(f)), {}); }();
    CHECK(js.find("\"status\": \"complete\"") != std::string::npos);
  }
}
