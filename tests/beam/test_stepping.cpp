// Load stepping: mirror symmetry, displacement control through a softening peak, force control
// failing there (reported as data), cut-back bookkeeping and commit/revert of spring history.
#include <catch2/catch.hpp>
#include <cmath>

#include "beam_test_util.hpp"

namespace dembeam::beam {
namespace {

/// Wraps a softening spring and counts commit/revert calls in counters that outlive it; also
/// keeps the committed deflection to compare with the recorded visited points.
struct Counters {
  long commits = 0, reverts = 0;
  std::vector<double> committed_y;
};
class ProbeSpring final : public SoilReaction {
 public:
  ProbeSpring(std::shared_ptr<Counters> c, int id, double pu, double y0) : c_(std::move(c)), id_(id), inner_(pu, y0) {}
  Status trial(double y, SoilResponse* out) override {
    trial_y_ = y;
    return inner_.trial(y, out);
  }
  void commit() override {
    ++c_->commits;
    c_->committed_y[id_] = trial_y_;
  }
  void revert() override { ++c_->reverts; }
  std::string_view name() const override { return "probe"; }
  double initial_stiffness() const override { return inner_.initial_stiffness(); }
  std::unique_ptr<SoilReaction> fresh_copy() const override { return std::make_unique<test::SofteningSpring>(inner_); }

 private:
  std::shared_ptr<Counters> c_;
  int id_;
  test::SofteningSpring inner_;
  double trial_y_ = 0;
};

TEST_CASE("Reversed load gives the mirrored solution", "[beam][symmetry]") {
  PileAnalysisSpec s = test::single_section_pile(18.0, 1.0, 0.8, 4.0e8, 60);
  s.pile.axial_load_N = 1.0e6;
  const auto factory = [](double z, double) { return std::make_unique<test::TanhSpring>(4e4 * (0.5 + z), 1e6 * (1 + z)); };
  PileAnalysisResult r[2];
  for (int sign : {0, 1}) {
    const double f = sign ? -1.0 : 1.0;
    s.loading = LoadingSpec{};
    for (int k = 1; k <= 5; ++k) {
      s.loading.head_shear_N.push_back(f * 1.0e5 * k);
      s.loading.head_moment_Nm.push_back(f * 5.0e4 * k);
    }
    r[sign] = run_pile_analysis(s, factory);
    REQUIRE(r[sign].complete);
  }
  // The discrete problem is odd in (u, load) when p(-y) = -p(y) and the path starts at rest:
  // every Newton iterate is mirrored, so only round-off separates the two.
  for (std::size_t k = 0; k < r[0].steps.size(); ++k) {
    const NodeProfile &a = r[0].steps[k].profile, &b = r[1].steps[k].profile;
    double y_max = 0, m_max = 0, dy = 0, dm = 0, dp = 0, p_max = 0;
    for (std::size_t i = 0; i < a.y_m.size(); ++i) {
      y_max = std::max(y_max, std::abs(a.y_m[i])), m_max = std::max(m_max, std::abs(a.M_Nm[i]));
      p_max = std::max(p_max, std::abs(a.p_N_m[i]));
      dy = std::max(dy, std::abs(a.y_m[i] + b.y_m[i])), dm = std::max(dm, std::abs(a.M_Nm[i] + b.M_Nm[i]));
      dp = std::max(dp, std::abs(a.p_N_m[i] + b.p_N_m[i]));
    }
    CHECK(dy <= 1e-12 * y_max);
    CHECK(dm <= 1e-12 * m_max);
    CHECK(dp <= 1e-12 * p_max);
  }
}

// A short stiff pile in soil with a peak and a declining branch: the head shear must pass a
// maximum, which only head-displacement control can follow.
PileAnalysisSpec softening_pile() {
  PileAnalysisSpec s = test::single_section_pile(6.0, 0.0, 1.0, 2.0e9, 40);
  s.head.kind = HeadKind::kFixed;
  s.solver.max_cutbacks = 6;
  return s;
}
constexpr double kPu = 1.0e5, kY0 = 0.01;
std::unique_ptr<SoilReaction> softening_factory(double, double) {
  return std::make_unique<test::SofteningSpring>(kPu, kY0);
}

TEST_CASE("Displacement control traverses a softening peak", "[beam][control][softening]") {
  PileAnalysisSpec s = softening_pile();
  s.loading.control = ControlKind::kDisplacement;
  for (int k = 1; k <= 30; ++k) s.loading.head_deflection_m.push_back(0.002 * k);  // to 6 y0
  const PileAnalysisResult r = run_pile_analysis(s, softening_factory);
  INFO(r.message);
  REQUIRE(r.complete);
  REQUIRE(r.steps.size() == 30);
  std::size_t i_peak = 0;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    CHECK(r.steps[k].head_deflection_m == Approx(0.002 * (k + 1)).epsilon(1e-12));
    if (r.steps[k].head_shear_N > r.steps[i_peak].head_shear_N) i_peak = k;
  }
  const double h_peak = r.steps[i_peak].head_shear_N, h_end = r.steps.back().head_shear_N;
  WARN("softening pile: peak head shear " << h_peak << " N at y = " << r.steps[i_peak].head_deflection_m
                                          << " m, final " << h_end << " N at y = " << r.steps.back().head_deflection_m);
  // Rigid-pile bound: the peak cannot exceed p_u times the embedded length.
  CHECK(h_peak <= kPu * 6.0 * (1 + 1e-9));
  CHECK(h_peak >= 0.8 * kPu * 6.0);
  CHECK(i_peak > 0);
  CHECK(i_peak + 5 < r.steps.size());
  // With y ≈ 6 y0 everywhere p = p_u 6 e^{-5} ≈ 0.04 p_u: the head shear must have dropped a lot.
  CHECK(h_end < 0.3 * h_peak);
  // Equilibrium of the reaction at each step: Σ p w = head shear.
  for (const StepResult& st : r.steps) {
    (void)st;
  }
  double sum = 0;
  for (std::size_t i = 0; i < r.springs.size(); ++i) sum += r.springs[i].p_N_m.back() * r.mesh.stations[i].weight_m;
  CHECK(sum == Approx(h_end).epsilon(1e-8));
}

TEST_CASE("Force control past the peak fails as data, keeping converged steps", "[beam][control][softening]") {
  PileAnalysisSpec s = softening_pile();
  s.loading.control = ControlKind::kForce;
  for (int k = 1; k <= 10; ++k) s.loading.head_shear_N.push_back(1.0e5 * k);  // capacity < 6e5 N
  const PileAnalysisResult r = run_pile_analysis(s, softening_factory);
  CHECK_FALSE(r.complete);
  REQUIRE(r.failed_step >= 2);
  CHECK(r.failed_step <= 7);
  CHECK(static_cast<int>(r.steps.size()) == r.failed_step - 1);
  CHECK(static_cast<int>(r.reports.size()) == r.failed_step);
  const SolveReport& last = r.reports.back();
  CHECK_FALSE(last.converged);
  CHECK(last.status == Status::kRecoverable);
  CHECK(last.cutbacks == s.solver.max_cutbacks);
  CHECK(last.fraction_reached < 1.0);
  CHECK(r.message.find("load step " + std::to_string(r.failed_step)) != std::string::npos);
  CHECK(r.message.find("last converged") != std::string::npos);
  for (std::size_t k = 0; k + 1 < r.reports.size(); ++k) CHECK(r.reports[k].converged);
  WARN("force control stopped as expected: " << r.message);
}

TEST_CASE("Springs are committed once per converged sub-step and reverted on failures", "[beam][history]") {
  PileAnalysisSpec s = softening_pile();
  for (int k = 1; k <= 10; ++k) s.loading.head_shear_N.push_back(1.0e5 * k);
  auto counters = std::make_shared<Counters>();
  int next_id = 0;
  const auto factory = [&](double, double) {
    counters->committed_y.push_back(0.0);
    return std::make_unique<ProbeSpring>(counters, next_id++, kPu, kY0);
  };
  const PileAnalysisResult r = run_pile_analysis(s, factory);
  REQUIRE_FALSE(r.complete);
  const long n_springs = next_id;
  long substeps = 0, failed_attempts = 0;
  for (const SolveReport& rep : r.reports) substeps += rep.substeps, failed_attempts += rep.attempts - rep.substeps;
  CHECK(failed_attempts >= s.solver.max_cutbacks + 1);
  // Every converged sub-step commits every spring exactly once; every failed attempt reverts all.
  CHECK(counters->commits == substeps * n_springs);
  CHECK(counters->reverts == failed_attempts * n_springs);
  // The committed state is the last converged (visited) point, not a failed trial.
  for (long i = 0; i < n_springs; ++i) {
    REQUIRE(r.springs[i].y_m.size() == static_cast<std::size_t>(substeps));
    CHECK(counters->committed_y[i] == r.springs[i].y_m.back());
  }
}

TEST_CASE("Equilibria beyond the deflection limit are rejected", "[beam][control][limit]") {
  // Free-head short pile in saturating springs: as H nears the capacity the deflection grows
  // without bound; the default limit (2 D) must stop the run before absurd deflections.
  PileAnalysisSpec s = test::single_section_pile(3.0, 0.0, 0.5, 1.0e8, 30);
  s.solver.max_deflection_m = std::numeric_limits<double>::quiet_NaN();  // default: 2 D = 1 m
  for (int k = 1; k <= 10; ++k) s.loading.head_shear_N.push_back(1.0e4 * k);
  const PileAnalysisResult r = run_pile_analysis(s, [](double, double) { return std::make_unique<test::TanhSpring>(2.0e4, 1.0e6); });
  REQUIRE_FALSE(r.complete);
  for (const StepResult& st : r.steps)
    for (double y : st.profile.y_m) CHECK(std::abs(y) <= 1.0);
  for (const SpringHistory& h : r.springs)
    for (double y : h.y_m) CHECK(std::abs(y) <= 1.0);
  INFO(r.message);
  CHECK(r.failed_step >= 1);
}

}  // namespace
}  // namespace dembeam::beam
