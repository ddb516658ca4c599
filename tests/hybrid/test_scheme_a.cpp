// Scheme A (monotonic, cached cell curves) and DemSoilReaction with stand-in cells.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "coupling/schemes/dem_soil_reaction.hpp"
#include "core/check.hpp"
#include "coupling/schemes/scheme_a.hpp"
#include "hybrid_fixtures.hpp"

using namespace dembeam;
using namespace dembeam::coupling;
using namespace dembeam::coupling::testing;

namespace {
/// Wraps a cell and records every target it was moved to.
class RecordingCell final : public ForwardingCell {
 public:
  RecordingCell(std::unique_ptr<LateralCell> c, std::vector<double>* log) : ForwardingCell(std::move(c)), log_(log) {}
  CellResponse move_to(double y) override { log_->push_back(y); return ForwardingCell::move_to(y); }

 private:
  std::vector<double>* log_;
};

double head(const beam::PileAnalysisResult& r) { return r.steps.back().head_deflection_m; }

/// Wraps a cell; every move takes `ms` of wall time and the number of moves running at the same
/// time is tracked (the largest in *peak).
class SlowCell final : public LateralCell {
 public:
  SlowCell(std::unique_ptr<LateralCell> c, int ms, std::atomic<int>* running, std::atomic<int>* peak)
      : c_(std::move(c)), ms_(ms), running_(running), peak_(peak) {}
  CellResponse move_to(double y) override {
    const int now = ++*running_;
    int p = peak_->load();
    while (now > p && !peak_->compare_exchange_weak(p, now)) {}
    std::this_thread::sleep_for(std::chrono::milliseconds(ms_));
    const CellResponse r = c_->move_to(y);
    --*running_;
    return r;
  }
  double y_m() const override { return c_->y_m(); }
  double p_N_m() const override { return c_->p_N_m(); }
  std::string checkpoint() const override { return c_->checkpoint(); }
  void restore(const std::string& b) override { c_->restore(b); }
  double depth_m() const override { return c_->depth_m(); }
  double diameter_m() const override { return c_->diameter_m(); }
  double vertical_stress_Pa() const override { return c_->vertical_stress_Pa(); }
  double initial_stiffness_estimate() const override { return c_->initial_stiffness_estimate(); }
  std::string name() const override { return c_->name(); }

 private:
  std::unique_ptr<LateralCell> c_;
  int ms_;
  std::atomic<int>*running_, *peak_;
};
}  // namespace

TEST_CASE("Scheme A with linear stand-in cells at every station equals the linear springs", "[hybrid][scheme_a]") {
  // PCHIP is exact on linear data, and a cell at every station makes the depth interpolation
  // the identity: the only difference left is the Newton tolerance (1e-10 scaled residual).
  const auto spec = seed_pile(30, 4, 8e3, linear_soil(4e6, 15e3));
  const auto ref = fitted_run(spec);
  REQUIRE(ref.complete);
  auto set = std::make_shared<CurveSet>(make_cells(spec.soil, station_depths(spec), StandInCell::Path::kElastic));
  const SchemeAResult a = run_scheme_a(spec, set);
  REQUIRE(a.analysis.complete);
  CHECK(std::abs(head(a.analysis) - head(ref)) <= 1e-8 * std::abs(head(ref)));
}

TEST_CASE("Scheme A with fitted-equation stand-in cells gives the fitted-spring answer", "[hybrid][scheme_a]") {
  const auto spec = seed_pile(30, 10, 8e3);
  const auto ref = elastic_run(spec);
  REQUIRE(ref.complete);
  auto set = std::make_shared<CurveSet>(make_cells(spec.soil, station_depths(spec), StandInCell::Path::kElastic));
  const SchemeAResult a = run_scheme_a(spec, set);
  REQUIRE(a.analysis.complete);
  // Derived tolerance: the largest error of the cached PCHIP curves against the exact backbone
  // (sampled between points), relative to each cell's largest resistance, bounds the relative
  // change of the springs, hence of the head deflection (to first order); the solver adds ~1e-10.
  double delta = 0.0;
  for (int c = 0; c < set->cells(); ++c) {
    const auto& cc = set->cache(c);
    const auto& cell = dynamic_cast<const StandInCell&>(cc.cell());
    const Normalisation n = cc.norm();
    const double p_max = cell.backbone(cc.known_y());
    if (p_max <= 0.0) continue;  // no resistance above Eq 6's offset depth
    for (std::size_t i = 1; i < cc.y_points().size(); ++i) {
      const double y = 0.5 * (cc.y_points()[i - 1] + cc.y_points()[i]);
      delta = std::max(delta, std::abs(n.p(cc.normalised().eval(n.y_hat(y)).f) - cell.backbone(y)) / p_max);
    }
  }
  INFO("curve error " << delta);
  CHECK(delta < 1e-2);  // the grid resolves the curves (sanity)
  CHECK(std::abs(head(a.analysis) - head(ref)) <= (2.0 * delta + 1e-8) * std::abs(head(ref)));
}

TEST_CASE("Scheme A never re-runs a cell below its cached range", "[hybrid][scheme_a]") {
  const auto spec = seed_pile(20, 8, 8e3);
  const std::vector<double> depths{0.5, 1.5, 3.0};
  std::vector<std::vector<double>> logs(depths.size());
  std::vector<std::unique_ptr<LateralCell>> cells;
  auto raw = make_cells(spec.soil, depths, StandInCell::Path::kElastic);
  for (std::size_t c = 0; c < raw.size(); ++c) cells.push_back(std::make_unique<RecordingCell>(std::move(raw[c]), &logs[c]));
  auto set = std::make_shared<CurveSet>(std::move(cells));
  const SchemeAResult a = run_scheme_a(spec, set);
  REQUIRE(a.analysis.complete);
  long moves = 0;
  for (std::size_t c = 0; c < logs.size(); ++c) {
    REQUIRE(!logs[c].empty());
    for (std::size_t i = 1; i < logs[c].size(); ++i) CHECK(logs[c][i] > logs[c][i - 1]);
    CHECK(set->cache(static_cast<int>(c)).moves() == static_cast<long>(logs[c].size()));
    moves += static_cast<long>(logs[c].size());
    // The cache covers the largest deflection asked of the cell.
    CHECK(set->cache(static_cast<int>(c)).known_y() >= set->cache(static_cast<int>(c)).requested_y());
  }
  CHECK(set->total_moves() == moves);
  // The same load path again on the same cells: everything is cached, no cell moves.
  const SchemeAResult again = run_scheme_a(spec, set);
  REQUIRE(again.analysis.complete);
  CHECK(again.cell_moves == 0);
  CHECK(head(again.analysis) == head(a.analysis));
}

TEST_CASE("Scheme A results do not depend on prefetching or threads", "[hybrid][scheme_a]") {
  const auto spec = seed_pile(20, 6, 8e3);
  const std::vector<double> depths{0.4, 1.0, 2.0, 3.5};
  auto run = [&](bool prefetch, int threads) {
    auto set = std::make_shared<CurveSet>(make_cells(spec.soil, depths, StandInCell::Path::kElastic));
    SchemeAOptions o;
    o.prefetch = prefetch, o.threads = threads;
    return head(run_scheme_a(spec, set, o).analysis);
  };
  const double lazy = run(false, 1);
  CHECK(run(true, 1) == lazy);
  CHECK(run(true, 2) == lazy);
  CHECK(run(true, 3) == lazy);
}

TEST_CASE("Scheme A prefetch extends the cells concurrently, ahead of each load step", "[hybrid][scheme_a]") {
  const auto spec = seed_pile(20, 5, 8e3);
  const std::vector<double> depths{0.4, 1.0, 2.0, 3.5};
  auto make = [&](std::atomic<int>* running, std::atomic<int>* peak) {
    std::vector<std::unique_ptr<LateralCell>> cells;
    for (auto& c : make_cells(spec.soil, depths, StandInCell::Path::kElastic))
      cells.push_back(std::make_unique<SlowCell>(std::move(c), 2, running, peak));
    return std::make_shared<CurveSet>(std::move(cells));
  };
  std::atomic<int> running{0}, peak{0};
  auto lazy_set = make(&running, &peak);
  peak = 0;
  SchemeAOptions lazy_o;
  lazy_o.prefetch = false;
  const SchemeAResult lazy = run_scheme_a(spec, lazy_set, lazy_o);
  REQUIRE(lazy.analysis.complete);
  CHECK(peak.load() == 1);  // lazily, inside the beam's residual: one cell at a time
  CHECK(lazy.lazy_moves == lazy.cell_moves);

  auto set = make(&running, &peak);
  peak = 0;
  SchemeAOptions o;
  o.threads = 2;
  const SchemeAResult a = run_scheme_a(spec, set, o);
  REQUIRE(a.analysis.complete);
  INFO("moves " << a.cell_moves << ", lazy " << a.lazy_moves << ", prefetches " << a.prefetches << ", dry solves "
                << a.dry_solves);
  CHECK(peak.load() == 2);          // two cells moving at the same time on 2 threads
  CHECK(a.lazy_moves == 0);         // the real solve found every point it needed cached
  CHECK(a.prefetches >= spec.loading.steps());
  CHECK(head(a.analysis) == head(lazy.analysis));  // same grid points: same answer, bit for bit
  long per_step = 0;
  for (long m : a.step_moves) per_step += m;
  CHECK(per_step == a.cell_moves);
  // No extra DEM work for the look-ahead: a cell is extended at most to the grid point the lazy
  // run reached, plus one grid step where the dry solve's extrapolated trial went further.
  for (int c = 0; c < set->cells(); ++c) {
    INFO("cell " << c);
    CHECK(set->cache(c).y_points().size() <= lazy_set->cache(c).y_points().size() + 1);
    CHECK(set->cache(c).known_y() >= set->cache(c).requested_y());
  }
}

TEST_CASE("DemSoilReaction: chord tangent, commit/revert on checkpoints, direct Newton use", "[hybrid][dsr]") {
  auto cell = std::make_shared<StandInCell>(tanh_backbone(1e6, 1e4), StandInCell::Path::kMasing, 1.0, 0.25, 1e4);
  DemSoilReaction r(cell);
  beam::SoilResponse out;
  REQUIRE(r.trial(0.004, &out) == Status::kOk);
  const double p1 = cell->backbone(0.004);
  CHECK(out.p == p1);
  CHECK(out.dp_dy == Approx(p1 / 0.004).epsilon(1e-14));
  r.revert();
  REQUIRE(r.trial(0.002, &out) == Status::kOk);  // from the committed virgin state again
  CHECK(out.p == cell->backbone(0.002));
  r.commit();
  REQUIRE(r.trial(0.001, &out) == Status::kOk);  // unloading: Masing branch from 0.002
  CHECK(out.p == Approx(cell->backbone(0.002) + 2.0 * cell->backbone(-0.0005)).epsilon(1e-14));
  r.revert();
  CHECK(r.trial(0.002, &out) == Status::kOk);
  CHECK(out.p == cell->backbone(0.002));  // no trial was committed: back to the checkpoint

  // Direct use: a DemSoilReaction (one elastic stand-in cell each) at every station in the
  // beam's own Newton loop equals the same backbone as springs to solver tolerance.
  const auto spec = seed_pile(16, 5, 8e3);
  const auto ref = elastic_run(spec);
  const CellFactory cf = stand_in_factory(spec.soil, StandInCell::Path::kElastic);
  long runs = 0;
  // The analysis owns (and frees) its springs; the test keeps them alive through shared
  // ownership so it can read their counters afterwards.
  struct SharedSpring final : beam::SoilReaction {
    std::shared_ptr<beam::SoilReaction> s;
    explicit SharedSpring(std::shared_ptr<beam::SoilReaction> sp) : s(std::move(sp)) {}
    Status trial(double y, beam::SoilResponse* out) override { return s->trial(y, out); }
    void commit() override { s->commit(); }
    void revert() override { s->revert(); }
    std::string_view name() const override { return s->name(); }
    double reference_displacement() const override { return s->reference_displacement(); }
    double ultimate_resistance() const override { return s->ultimate_resistance(); }
    double initial_stiffness() const override { return s->initial_stiffness(); }
    std::unique_ptr<beam::SoilReaction> fresh_copy() const override { return s->fresh_copy(); }
  };
  std::vector<std::shared_ptr<DemSoilReaction>> springs;
  const auto res = beam::run_pile_analysis(spec, [&](double z, double D) -> std::unique_ptr<beam::SoilReaction> {
    auto s = std::make_shared<DemSoilReaction>(std::shared_ptr<LateralCell>(cf(0, z, D)));
    springs.push_back(s);
    return std::make_unique<SharedSpring>(s);
  });
  REQUIRE(res.complete);
  for (const auto& s : springs) runs += s->cell_runs();
  CHECK(runs > 0);
  CHECK(std::abs(head(res) - head(ref)) <= 1e-7 * std::abs(head(ref)));
}

TEST_CASE("Scheme A cell curves checkpoint and resume: no cell work is redone", "[hybrid][scheme_a]") {
  const auto spec = seed_pile(20, 6, 8e3);
  const std::vector<double> depths{0.7, 1.6, 3.0};
  auto set = std::make_shared<CurveSet>(make_cells(spec.soil, depths, StandInCell::Path::kMasing));
  const SchemeAResult a = run_scheme_a(spec, set);
  REQUIRE(a.analysis.complete);
  const std::string blob = set->save();
  auto fresh = std::make_shared<CurveSet>(make_cells(spec.soil, depths, StandInCell::Path::kMasing));
  fresh->load(blob);
  CHECK(fresh->total_moves() == set->total_moves());  // the curves' move counts come with them
  const SchemeAResult b = run_scheme_a(spec, fresh);
  REQUIRE(b.analysis.complete);
  CHECK(b.cell_moves == 0);  // nothing moved after the load
  CHECK(fresh->total_moves() == set->total_moves());
  CHECK(head(b.analysis) == head(a.analysis));
  auto other = std::make_shared<CurveSet>(make_cells(spec.soil, {0.8, 1.6, 3.0}, StandInCell::Path::kMasing));
  CHECK_THROWS_AS(other->load(blob), UserError);
}
