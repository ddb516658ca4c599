// Scheme B (implicit partitioned coupling) with stand-in cells: equality with the fitted
// springs and with the monolithic Newton on the same cells, exact revert, hysteresis,
// constant-data robustness of Aitken / IQN-ILS, and relaxation where plain iteration fails.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/check.hpp"
#include "coupling/schemes/dem_soil_reaction.hpp"
#include "coupling/schemes/interface_acceleration.hpp"
#include "coupling/schemes/scheme_b.hpp"
#include "hybrid_fixtures.hpp"

using namespace dembeam;
using namespace dembeam::coupling;
using namespace dembeam::coupling::testing;

namespace {
SchemeBResult run_b(const beam::PileAnalysisSpec& spec, StandInCell::Path path, Acceleration a,
                    double k_factor = 1.0, int max_it = 100, int threads = 0) {
  LocalCellExecutor ex(make_cells(spec.soil, station_depths(spec), path), threads);
  SchemeBSpec o;
  o.acceleration.method = a;
  o.interface_stiffness_factor = k_factor;
  o.max_iterations = max_it;
  o.max_cutbacks = max_it < 100 ? 0 : 4;
  return run_scheme_b(spec, ex, nullptr, o);
}

/// Load path 0 → +H → −H → +H in `n` steps per leg.
beam::PileAnalysisSpec cycle_spec(int elements, double H, int n) {
  auto s = seed_pile(elements, 1, H);
  s.loading.head_shear_N.clear(), s.loading.head_moment_Nm.clear();
  auto add = [&](double a, double b) {
    for (int i = 1; i <= n; ++i) s.loading.head_shear_N.push_back(a + (b - a) * i / n), s.loading.head_moment_Nm.push_back(0);
  };
  add(0, H), add(H, -H), add(-H, H);
  return s;
}

/// ∮ H dy over the closing loop (steps n..3n: from +H back to +H) [J].
double loop_energy(const SchemeBResult& r, int n) {
  double e = 0.0;
  for (int i = n; i < 3 * n; ++i) {
    const auto& a = r.steps[i - 1];
    const auto& b = r.steps[i];
    e += 0.5 * (a.head_shear_N + b.head_shear_N) * (b.head_deflection_m - a.head_deflection_m);
  }
  return e;
}
}  // namespace

TEST_CASE("Scheme B with stand-in cells at every station gives the fitted-spring answer", "[hybrid][scheme_b]") {
  const auto spec = seed_pile(20, 5, 8e3);
  const auto ref = elastic_run(spec);
  REQUIRE(ref.complete);
  for (Acceleration a : {Acceleration::kAitken, Acceleration::kIqnIls}) {
    const SchemeBResult b = run_b(spec, StandInCell::Path::kElastic, a);
    REQUIRE(b.complete);
    // Coupling tolerance 1e-9 on the interface offsets, beam Newton 1e-10: the head deflection
    // agrees to ~1e-8 relative; 1e-7 leaves a margin for the conditioning of the pile.
    for (std::size_t i = 0; i < ref.steps.size(); ++i)
      CHECK(std::abs(b.steps[i].head_deflection_m - ref.steps[i].head_deflection_m) <=
            1e-7 * std::abs(ref.steps.back().head_deflection_m));
    for (const auto& rep : b.reports) {
      CHECK(rep.converged);
      CHECK(rep.iterations >= 1);
    }
  }
}

TEST_CASE("Scheme B equals the monolithic Newton on the same path-dependent cells", "[hybrid][scheme_b]") {
  const auto spec = cycle_spec(12, 6e3, 3);
  const SchemeBResult b = run_b(spec, StandInCell::Path::kMasing, Acceleration::kIqnIls);
  REQUIRE(b.complete);
  const CellFactory cf = stand_in_factory(spec.soil, StandInCell::Path::kMasing);
  const auto mono = beam::run_pile_analysis(spec, [&](double z, double D) -> std::unique_ptr<beam::SoilReaction> {
    return std::make_unique<DemSoilReaction>(std::shared_ptr<LateralCell>(cf(0, z, D)));
  });
  REQUIRE(mono.complete);
  for (const auto& r : mono.reports) REQUIRE(r.cutbacks == 0);  // same discrete path
  const double scale = std::abs(mono.steps[2].head_deflection_m);
  for (std::size_t i = 0; i < mono.steps.size(); ++i)
    CHECK(std::abs(b.steps[i].head_deflection_m - mono.steps[i].head_deflection_m) <= 1e-7 * scale);
}

TEST_CASE("A load-unload-reload cycle traces a hysteresis loop with positive dissipation", "[hybrid][scheme_b]") {
  const int n = 4;
  const auto spec = cycle_spec(12, 6e3, n);
  const SchemeBResult masing = run_b(spec, StandInCell::Path::kMasing, Acceleration::kIqnIls);
  const SchemeBResult elastic = run_b(spec, StandInCell::Path::kElastic, Acceleration::kIqnIls);
  REQUIRE(masing.complete);
  REQUIRE(elastic.complete);
  // Scale: the work of the head load over the loop's path, ∮ |H dy|.
  double path_work = 0.0;
  for (int i = n; i < 3 * n; ++i)
    path_work += 0.5 * std::abs((masing.steps[i - 1].head_shear_N + masing.steps[i].head_shear_N) *
                                (masing.steps[i].head_deflection_m - masing.steps[i - 1].head_deflection_m));
  const double e_masing = loop_energy(masing, n), e_elastic = loop_energy(elastic, n);
  INFO("dissipated " << e_masing << " J, elastic " << e_elastic << " J, path work " << path_work << " J");
  CHECK(e_masing > 0.02 * path_work);
  // The elastic cells store and return the energy: the loop closes up to the trapezoid rule.
  CHECK(std::abs(e_elastic) < 0.2 * e_masing);
  // Residual deflection at zero load after unloading from +H (step 3n/2... the −H leg's middle).
  CHECK(std::abs(masing.steps[n + n / 2 - 1].head_shear_N) < 1e-9 * 6e3);
  CHECK(masing.steps[n + n / 2 - 1].head_deflection_m > 0.0);  // permanent set towards +y
  CHECK(std::abs(elastic.steps[n + n / 2 - 1].head_deflection_m) < 1e-7 * std::abs(elastic.steps[n - 1].head_deflection_m));
}

TEST_CASE("Scheme B cells return exactly to the step checkpoint on revert", "[hybrid][scheme_b]") {
  const auto soil = gravel_126();
  LocalCellExecutor ex(make_cells(soil, {1.0, 2.0, 3.0}, StandInCell::Path::kMasing));
  std::vector<double> p1, p2, p3;
  REQUIRE(ex.evaluate({0.01, 0.02, 0.005}, &p1, nullptr) == Status::kOk);
  ex.begin_step();
  const std::string start0 = ex.step_start(0);
  REQUIRE(ex.evaluate({0.004, 0.03, -0.01}, &p2, nullptr) == Status::kOk);
  REQUIRE(ex.evaluate({0.006, 0.01, 0.0}, &p3, nullptr) == Status::kOk);
  REQUIRE(ex.evaluate({0.004, 0.03, -0.01}, &p1, nullptr) == Status::kOk);
  CHECK(p1 == p2);  // bit-identical: every evaluation starts from the step checkpoint
  ex.restore_step();
  CHECK(ex.checkpoint(0) == start0);
  for (int c = 0; c < 3; ++c) CHECK(ex.checkpoint(c) == ex.step_start(c));
}

TEST_CASE("Aitken and IQN-ILS survive zero increments and duplicate secant columns", "[hybrid][scheme_b]") {
  SECTION("the accelerator on constant data") {
    for (Acceleration a : {Acceleration::kAitken, Acceleration::kIqnIls}) {
      AccelerationSpec s;
      s.method = a;
      InterfaceAccelerator acc(s);
      acc.begin_step();
      const Eigen::VectorXd x = Eigen::VectorXd::Constant(4, 0.1), hx = Eigen::VectorXd::Constant(4, 0.2);
      Eigen::VectorXd x1 = acc.next(x, hx), x2 = acc.next(x, hx), x3 = acc.next(x, hx);
      CHECK(x1.allFinite());
      CHECK(x2.allFinite());
      CHECK(x3.allFinite());
      if (a == Acceleration::kIqnIls) CHECK(acc.columns_dropped() >= 1);
      // Zero residual: the iterate is a fixed point and stays.
      InterfaceAccelerator acc0(s);
      acc0.begin_step();
      CHECK(acc0.next(x, x) == x);
      CHECK(acc0.next(x, x) == x);
    }
  }
  SECTION("zero load steps and repeated loads in the coupled run") {
    auto spec = seed_pile(12, 1, 5e3);
    spec.loading.head_shear_N = {0.0, 0.0, 5e3, 5e3, 5e3, 2e3, 2e3};
    spec.loading.head_moment_Nm.assign(7, 0.0);
    for (Acceleration a : {Acceleration::kAitken, Acceleration::kIqnIls}) {
      const SchemeBResult b = run_b(spec, StandInCell::Path::kMasing, a);
      REQUIRE(b.complete);
      CHECK(b.reports[0].iterations == 1);  // zero state, zero load: converged at once
      CHECK(b.reports[1].iterations == 1);
      CHECK(b.reports[3].iterations == 1);  // no increment: r = 0 at the first iteration
      CHECK(b.reports[4].iterations == 1);
      CHECK(b.reports[6].iterations == 1);
      CHECK(std::abs(b.steps[4].head_deflection_m - b.steps[2].head_deflection_m) <= 1e-9 * std::abs(b.steps[2].head_deflection_m));
      CHECK(b.steps[0].head_deflection_m == 0.0);
    }
  }
}

TEST_CASE("Without relaxation a soft interface diverges where Aitken and IQN-ILS converge", "[hybrid][scheme_b][stability]") {
  const auto spec = seed_pile(12, 2, 6e3);
  // Interface stiffness 30 % of the cells' initial tangent: the plain fixed point amplifies the
  // interface error by ≈ (k_cell − k_I)/(k_I + k_beam) > 1.
  const SchemeBResult plain = run_b(spec, StandInCell::Path::kElastic, Acceleration::kNone, 0.3, 40);
  CHECK_FALSE(plain.complete);
  REQUIRE(!plain.reports.empty());
  const auto& h = plain.reports[0].residual_history;
  REQUIRE(h.size() >= 3);
  // The plain iteration locks into a period-2 oscillation (the cells' saturation bounds it):
  // no contraction over the last 10 iterations.
  for (std::size_t k = h.size() - 10; k < h.size(); ++k) CHECK(h[k] > 0.5);
  for (Acceleration a : {Acceleration::kAitken, Acceleration::kIqnIls}) {
    const SchemeBResult b = run_b(spec, StandInCell::Path::kElastic, a, 0.3, 100);
    CHECK(b.complete);
    for (const auto& r : b.reports) CHECK(r.cutbacks == 0);
  }
}

TEST_CASE("Scheme B resumed from a checkpoint ends bit-identical to the uninterrupted run", "[hybrid][scheme_b][resume]") {
  // Masing cells at three depths and the fitted (path-dependent) springs between them, on a
  // load–unload–reload path: the resume must rebuild the between-springs' history exactly.
  const int n = 3;
  const auto spec = cycle_spec(16, 6e3, n);
  const std::vector<double> depths{0.5, 1.5, 3.0};
  const beam::py::SoilProfile soil = spec.soil;
  const beam::SpringFactory between = [soil](double z, double D) { return beam::py::make_spring(soil, z, D); };
  SchemeBSpec o;
  o.acceleration.method = Acceleration::kIqnIls;
  o.acceleration.reuse_steps = 1;  // columns carried across steps: the accelerator state matters
  std::vector<std::string> blobs;
  SchemeBCheckpoint save;
  save.save = [&](const std::string& b) { blobs.push_back(b); };
  LocalCellExecutor ex(make_cells(soil, depths, StandInCell::Path::kMasing), 1);
  const SchemeBResult full = run_scheme_b(spec, ex, between, o, &save);
  REQUIRE(full.complete);
  REQUIRE(blobs.size() == full.steps.size());
  for (std::size_t k : {std::size_t(0), std::size_t(n), std::size_t(2 * n + 1)}) {
    INFO("resumed after step " << k + 1);
    SchemeBCheckpoint res;
    res.resume = blobs[k];
    LocalCellExecutor fresh(make_cells(soil, depths, StandInCell::Path::kMasing), 2);
    const SchemeBResult r = run_scheme_b(spec, fresh, between, o, &res);
    REQUIRE(r.complete);
    REQUIRE(r.steps.size() == full.steps.size());
    for (std::size_t i = 0; i < full.steps.size(); ++i) {
      CHECK(r.steps[i].head_deflection_m == full.steps[i].head_deflection_m);
      CHECK(r.steps[i].profile.M_Nm == full.steps[i].profile.M_Nm);
      CHECK(r.reports[i].iterations == full.reports[i].iterations);
    }
    CHECK(r.cell_p == full.cell_p);
    CHECK(r.cell_y == full.cell_y);
    for (std::size_t s = 0; s < full.springs.size(); ++s) {
      CHECK(r.springs[s].y_m == full.springs[s].y_m);
      CHECK(r.springs[s].p_N_m == full.springs[s].p_N_m);
    }
    for (int c = 0; c < 3; ++c) CHECK(fresh.checkpoint(c) == ex.checkpoint(c));
  }
  // A checkpoint of another case is refused.
  SchemeBCheckpoint bad;
  bad.resume = blobs[0];
  LocalCellExecutor two(make_cells(soil, {0.5, 1.5}, StandInCell::Path::kMasing), 1);
  CHECK_THROWS_AS(run_scheme_b(spec, two, between, o, &bad), UserError);
}

TEST_CASE("IQN-ILS: an update out of proportion to the residual falls back to relaxation under max_update_ratio",
          "[hybrid][scheme_b]") {
  // 1-D: x0 = 0, H = 1 (r0 = 1) -> relaxation x1 = omega0 = 0.5; H(x1) = 1.5 - d (r1 = 1 - d):
  // the secant Δr = -d, ΔH = 0.5 - d fits an almost neutral operator and extrapolates to
  // x2 = H1 + (1 - d)/d (0.5 - d) ≈ 0.5/d, far beyond |r1|
  const double d = 0.01;
  Eigen::VectorXd x0(1), h0(1), x1(1), h1(1);
  x0 << 0.0;
  h0 << 1.0;
  h1 << 1.5 - d;
  const double unbounded = (1.5 - d) + (1.0 - d) / d * (0.5 - d);
  for (double ratio : {0.0, 5.0, 100.0}) {
    AccelerationSpec s;
    s.method = Acceleration::kIqnIls;
    s.max_update_ratio = ratio;
    InterfaceAccelerator acc(s);
    acc.begin_step();
    x1 = acc.next(x0, h0);
    REQUIRE(x1[0] == 0.5);  // no secant yet: relaxation
    const Eigen::VectorXd x2 = acc.next(x1, h1);
    const double r1 = 1.0 - d;
    INFO("ratio " << ratio << ": x2 " << x2[0]);
    if (ratio == 5.0) {  // |x2 - x1| ≈ 49 > 5 |r1|: replaced by x1 + omega0 r1
      CHECK(x2[0] == x1[0] + s.omega0 * r1);
      CHECK(acc.updates_limited() == 1);
    } else {  // unbounded, or a bound above the step (|x2 - x1| / |r1| ≈ 49.5 < 100)
      CHECK(std::fabs(x2[0] - unbounded) <= 1e-12 * unbounded);
      CHECK(acc.updates_limited() == 0);
    }
    acc.begin_step();
    CHECK(acc.updates_limited() == 0);  // a per-step count
  }
}

TEST_CASE("Scheme B stopped between coupling iterations: the step is redone on resume, the run ends as the uninterrupted one",
          "[hybrid][scheme_b][resume][interrupt]") {
  // The stop hook is polled before every load step and before every coupling iteration; a stop
  // at the third poll after step k's checkpoint lands inside step k + 1, between its first and
  // second iteration (every step here takes more than one): the run says so, keeps the k
  // converged steps, and a resume from the last checkpoint ends bit-identical to the full run.
  const auto spec = cycle_spec(16, 6e3, 3);
  const std::vector<double> depths{0.5, 1.5, 3.0};
  const beam::py::SoilProfile soil = spec.soil;
  const beam::SpringFactory between = [soil](double z, double D) { return beam::py::make_spring(soil, z, D); };
  SchemeBSpec o;
  o.acceleration.method = Acceleration::kIqnIls;
  o.acceleration.reuse_steps = 1;
  long polls = 0;
  std::vector<long> polls_at_save;
  SchemeBCheckpoint count;
  count.save = [&](const std::string&) { polls_at_save.push_back(polls); };
  count.stop = [&] { ++polls; return false; };
  LocalCellExecutor ex(make_cells(soil, depths, StandInCell::Path::kMasing), 1);
  const SchemeBResult full = run_scheme_b(spec, ex, between, o, &count);
  REQUIRE(full.complete);
  REQUIRE(polls_at_save.size() == full.steps.size());
  for (std::size_t k : {std::size_t(1), std::size_t(6)}) {
    REQUIRE(full.reports[k + 1].iterations >= 2);
    INFO("stopped inside step " << k + 2);
    std::vector<std::string> blobs;
    long p = 0;
    SchemeBCheckpoint stop;
    stop.save = [&](const std::string& b) { blobs.push_back(b); };
    stop.stop = [&, k] { return ++p == polls_at_save[k] + 3; };
    LocalCellExecutor cut(make_cells(soil, depths, StandInCell::Path::kMasing), 1);
    const SchemeBResult r = run_scheme_b(spec, cut, between, o, &stop);
    CHECK(r.interrupted);
    CHECK_FALSE(r.complete);
    INFO(r.message);
    CHECK(r.message.find("stopped inside coupled load step " + std::to_string(k + 2)) != std::string::npos);
    CHECK(r.steps.size() == k + 1);
    REQUIRE(blobs.size() == k + 1);
    SchemeBCheckpoint res;
    res.resume = blobs.back();
    LocalCellExecutor fresh(make_cells(soil, depths, StandInCell::Path::kMasing), 1);
    const SchemeBResult again = run_scheme_b(spec, fresh, between, o, &res);
    REQUIRE(again.complete);
    REQUIRE(again.steps.size() == full.steps.size());
    for (std::size_t i = 0; i < full.steps.size(); ++i) {
      CHECK(again.steps[i].head_deflection_m == full.steps[i].head_deflection_m);
      CHECK(again.steps[i].profile.M_Nm == full.steps[i].profile.M_Nm);
      CHECK(again.reports[i].iterations == full.reports[i].iterations);
    }
    CHECK(again.cell_p == full.cell_p);
    CHECK(again.cell_y == full.cell_y);
    for (int c = 0; c < 3; ++c) CHECK(fresh.checkpoint(c) == ex.checkpoint(c));
  }
}
