// Fidelity refinement (coupling/schemes/fidelity_refinement.hpp) on stand-in cells: the
// head-deflection sensitivities against the beam's adjoint, the Richardson curve error on a
// known error law, and the refinement loop against the true answer and uniform refinement.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "core/check.hpp"
#include "coupling/schemes/fidelity_refinement.hpp"
#include "hybrid_fixtures.hpp"

using namespace dembeam;
using namespace dembeam::coupling;
using namespace dembeam::coupling::testing;

namespace {

/// p = k y: the tangent springs of the adjoint solve.
class TangentSpring final : public beam::SoilReaction {
 public:
  explicit TangentSpring(double k) : k_(k) {}
  Status trial(double y, beam::SoilResponse* out) override {
    *out = {k_ * y, k_};
    return Status::kOk;
  }
  void commit() override {}
  void revert() override {}
  std::string_view name() const override { return "tangent"; }
  double initial_stiffness() const override { return k_; }
  std::unique_ptr<beam::SoilReaction> fresh_copy() const override { return std::make_unique<TangentSpring>(k_); }

 private:
  double k_;
};

/// ∂y_head/∂ln p_c at the final load by the adjoint: R(u, θ) = 0 with the springs' forces
/// p_s = Σ_c θ_c P_{s,c}(y_s), so ∂y_head/∂θ_c = −λᵀ ∂R/∂θ_c with K_t λ = e_head (K_t symmetric:
/// the beam's stiffness plus each station's tangent w_s dp_s/dy). λ is the deflection of the pile
/// on the tangent springs under a unit head shear; ∂R/∂θ_c is w_s P_{s,c} at the stations, so
///     S_c = −Σ_s w_s λ_s P_{s,c}(y_s).
std::vector<double> adjoint_sensitivity(const beam::PileAnalysisSpec& spec, const std::shared_ptr<CurveSet>& set,
                                        const beam::PileAnalysisResult& run) {
  const int n = set->cells();
  std::map<double, double> tangent;  // station depth -> dp/dy at its converged deflection
  set->begin_dry();
  for (const auto& h : run.springs) {
    if (h.y_m.empty()) continue;
    CurvePoint cp;
    REQUIRE(set->evaluate(h.z_m, Normalisation{station_vertical_stress(spec.soil, h.z_m), h.diameter_m}, h.y_m.back(),
                          &cp) == Status::kOk);
    tangent[h.z_m] = cp.df;
  }
  beam::PileAnalysisSpec unit = spec;
  unit.loading.head_shear_N = {1.0}, unit.loading.head_moment_Nm = {0.0};
  const beam::PileAnalysisResult lam = beam::run_pile_analysis(unit, [&](double z, double) -> std::unique_ptr<beam::SoilReaction> {
    const auto it = tangent.find(z);
    if (it == tangent.end()) return nullptr;
    return std::make_unique<TangentSpring>(it->second);
  });
  REQUIRE(lam.complete);
  REQUIRE(lam.springs.size() == run.springs.size());
  std::vector<double> S(n, 0.0);
  for (int c = 0; c < n; ++c) {
    std::vector<double> only(n, 0.0);
    only[c] = 1.0;  // P_{s,c}: cell c's share of the station's reaction alone
    set->set_scales(only);
    for (std::size_t s = 0; s < run.springs.size(); ++s) {
      const auto& h = run.springs[s];
      if (h.y_m.empty()) continue;
      CurvePoint cp;
      REQUIRE(set->evaluate(h.z_m, Normalisation{station_vertical_stress(spec.soil, h.z_m), h.diameter_m}, h.y_m.back(),
                            &cp) == Status::kOk);
      S[c] -= run.mesh.stations[s].weight_m * lam.springs[s].y_m.back() * cp.f;
    }
  }
  set->set_scales({});
  set->end_dry();
  return S;
}

/// Stand-in cells on the soil's library backbone with p scaled by 1 + a_c (s_k − 1)^q at rung k
/// of `ladder`: a coarse-graining error that obeys the refinement's error law exactly.
RungCellFactory scaled_stand_ins(const beam::py::SoilProfile& soil, std::vector<double> a, std::vector<double> ladder,
                                 double q) {
  return [soil, a, ladder, q](int k, int c, double z, double D) -> std::unique_ptr<LateralCell> {
    const double f = 1.0 + a[c] * std::pow(ladder[k] - 1.0, q);
    const Backbone b = library_backbone(soil, z, D);
    return std::make_unique<StandInCell>([b, f](double y) { return f * b(y); }, StandInCell::Path::kElastic, z, D,
                                         station_vertical_stress(soil, z));
  };
}

std::shared_ptr<CurveSet> set_at(const RungCellFactory& f, const std::vector<int>& rung, const std::vector<double>& z) {
  std::vector<std::unique_ptr<LateralCell>> cells;
  for (std::size_t c = 0; c < z.size(); ++c) cells.push_back(f(rung[c], static_cast<int>(c), z[c], 0.25));
  return std::make_shared<CurveSet>(std::move(cells));
}

const std::vector<double> kDepths{0.75, 1.5, 2.5, 4.0};

}  // namespace

TEST_CASE("head sensitivities by central differences equal the beam's adjoint", "[hybrid][fidelity]") {
  // Linear springs (p = k(z) y, the beam linear too): y_head(θ) = fᵀ(K0 + θ A)⁻¹f / H with
  // 0 ≤ A ≤ K (cell c's springs are part of K), so |d³y/dθ³| ≤ 6 |y_head| and the central
  // difference is off by at most ε²|y_head|; the solves add their residual tolerance (1e-10,
  // relative to the head) / ε. Nonlinear springs (fitted gravel 126): the same bound with the
  // truncation taken from the difference of two steps, |S(2ε) − S(ε)| / 3 (the ε² law).
  for (const bool linear : {true, false}) {
    INFO((linear ? "linear springs" : "fitted gravel springs"));
    const auto spec = seed_pile(30, 4, 8e3, linear ? linear_soil(4e6, 15e3) : gravel_126());
    auto set = std::make_shared<CurveSet>(make_cells(spec.soil, kDepths, StandInCell::Path::kElastic));
    const SchemeAResult r = run_scheme_a(spec, set);
    REQUIRE(r.analysis.complete);
    const double y = std::abs(r.analysis.steps.back().head_deflection_m);
    const double eps = 1e-3;
    const HeadSensitivity fd = head_sensitivity(spec, set, eps);
    const HeadSensitivity fd2 = head_sensitivity(spec, set, 2 * eps);
    REQUIRE(fd.ok);
    REQUIRE(fd2.ok);
    const std::vector<double> adj = adjoint_sensitivity(spec, set, r.analysis);
    double sum = 0.0;
    for (std::size_t c = 0; c < kDepths.size(); ++c) {
      INFO("cell at " << kDepths[c] << " m: FD " << fd.final_m[c] << " m, adjoint " << adj[c] << " m");
      const double trunc = linear ? eps * eps * y : std::abs(fd2.final_m[c] - fd.final_m[c]) / 3.0 + eps * eps * y;
      CHECK(std::abs(fd.final_m[c] - adj[c]) <= trunc + 1e-10 * y / eps);
      CHECK(adj[c] < 0.0);  // stiffer soil anywhere: a smaller head deflection
      sum += adj[c];
    }
    // linear springs: the cells near the head matter most (in gravel 126 the top has little
    // resistance and the deepest cell carries 4-5 m alone: not so there)
    if (linear) CHECK(std::abs(adj[0]) > 10 * std::abs(adj[3]));
    // linear: ln-scaling the whole soil moves y by less than y itself (y ∝ k^-m, m < 1)
    if (linear) CHECK(std::abs(sum) < y);
    // linear: proportional loading, so each step's sensitivity is the final one × H_k / H
    if (linear)
      for (std::size_t c = 0; c < kDepths.size(); ++c)
        for (int k = 0; k < 4; ++k)
          CHECK(std::abs(fd.step[c][k] - fd.final_m[c] * (k + 1) / 4.0) <= 2 * (eps * eps * y + 1e-10 * y / eps));
  }
}

TEST_CASE("the Richardson curve error is exact for an error law of the assumed order", "[hybrid][fidelity]") {
  // p_k = p_true (1 + a (s_k − 1)^q) at every y: PCHIP of scaled points is the scaled PCHIP, so
  // the relative difference of two rungs is (f_{k−1} − f_k)/f_k everywhere, and R times it is
  // 1 − 1/f_k = the relative error of rung k, to round-off, at either order.
  const auto spec = seed_pile(30, 4, 8e3);
  const std::vector<double> ladder{4.0, 3.0, 2.5, 2.0};
  for (const double q : {1.0, 2.0}) {
    const std::vector<double> a{0.05, -0.03, 0.08, 0.02};
    const RungCellFactory f = scaled_stand_ins(spec.soil, a, ladder, q);
    for (int k = 1; k < 4; ++k) {
      auto fine = set_at(f, std::vector<int>(4, k), kDepths);
      auto coarse = set_at(f, std::vector<int>(4, k - 1), kDepths);
      SchemeAOptions o;
      o.analysis.record_springs = true;
      const SchemeAResult r = run_scheme_a(spec, fine, o);
      REQUIRE(r.analysis.complete);
      std::vector<double> target(4);
      for (int c = 0; c < 4; ++c) target[c] = fine->cache(c).requested_y();
      REQUIRE(coarse->extend_all(target, 1) == Status::kOk);
      for (int c = 0; c < 4; ++c) {
        const double fk = 1.0 + a[c] * std::pow(ladder[k] - 1.0, q);
        const double d = richardson_factor(ladder[k - 1], ladder[k], q) *
                         weighted_relative_difference(r.analysis, fine->depths(), c, coarse->cache(c).normalised(),
                                                      fine->cache(c).normalised());
        INFO("q " << q << ", rung " << k << ", cell " << c);
        CHECK(d == Approx(1.0 - 1.0 / fk).epsilon(1e-10).margin(1e-14));
      }
    }
  }
  CHECK(richardson_factor(4.0, 3.0, 1.0) == Approx(2.0));
  CHECK(richardson_factor(2.0, 1.0, 1.0) == 0.0);
}

TEST_CASE("adaptive fidelity meets the tolerance against the true answer at less cost than uniform refinement",
          "[hybrid][fidelity]") {
  // Linear springs, every cell 6 % stiffer per unit of (s − 1): the error law the loop assumes
  // (order 1), so each δ_c is exact and the estimate misses the true change only by the second
  // order of the beam's response: ½ |d²y/dθ²| Δθ² with |d²y/dθ²| ≤ 3 |y| for linear springs,
  // plus |ln(1 − δ) + δ| ≤ δ² per cell: at most 2 (Σ|δ|)² |y|.
  const auto spec = seed_pile(30, 4, 8e3, linear_soil(4e6, 15e3));
  FidelitySpec fs;
  fs.multipliers = {4.0, 3.0, 2.5, 2.0, 1.5};
  fs.tolerance = 0.03;
  const std::vector<double> a(4, 0.06);
  const RungCellFactory f = scaled_stand_ins(spec.soil, a, fs.multipliers, 1.0);
  // the true answer: every cell at s = 1 (f = 1)
  auto truth = set_at(scaled_stand_ins(spec.soil, std::vector<double>(4, 0.0), fs.multipliers, 1.0), {0, 0, 0, 0},
                      kDepths);
  const SchemeAResult t = run_scheme_a(spec, truth);
  REQUIRE(t.analysis.complete);
  const double y_true = t.analysis.steps.back().head_deflection_m;
  const auto cost = [&](const FidelityResult& r) {  // DEM work of a cell ∝ s^-3 (grains ∝ s^-2 at height ∝ s, steps ∝ s^-1)
    double w = 0.0;
    for (const auto& rungs : r.ladder)
      for (std::size_t k = 0; k < rungs.size(); ++k) w += std::pow(fs.multipliers[k], -3.0);
    return w;
  };
  std::map<FidelitySpec::Mode, FidelityResult> res;
  for (const auto mode : {FidelitySpec::Mode::kAdaptive, FidelitySpec::Mode::kUniform}) {
    fs.mode = mode;
    const FidelityResult r = refine_fidelity(spec, kDepths, 0.25, f, fs);
    INFO(to_string(mode) << ": " << r.message);
    REQUIRE(r.complete);
    REQUIRE(r.converged);
    const FidelityPass& last = r.passes.back();
    CHECK(last.estimate_m <= fs.tolerance * std::abs(last.head_deflection_m));
    double sum_d = 0.0, corr = 0.0;
    for (std::size_t c = 0; c < kDepths.size(); ++c) {
      const int k = r.rung[c];
      CHECK(last.curve_error[c] == Approx(1.0 - 1.0 / (1.0 + a[c] * (fs.multipliers[k] - 1.0))).epsilon(1e-9));
      sum_d += std::abs(last.curve_error[c]), corr += last.contribution_m[c];
    }
    const double actual = y_true - last.head_deflection_m;
    INFO("estimate " << last.estimate_m << " m, signed " << corr << " m, actual " << actual << " m");
    CHECK(std::abs(corr - actual) <= 2.0 * sum_d * sum_d * std::abs(y_true));
    CHECK(std::abs(actual) <= fs.tolerance * std::abs(last.head_deflection_m) + 2.0 * sum_d * sum_d * std::abs(y_true));
    // every pass's estimate is the sum of its contributions
    for (const FidelityPass& p : r.passes) {
      double e = 0.0;
      for (double x : p.contribution_m) e += std::abs(x);
      CHECK(p.estimate_m == Approx(e).epsilon(1e-14));
    }
    res.emplace(mode, r);
  }
  const FidelityResult& ad = res.at(FidelitySpec::Mode::kAdaptive);
  const FidelityResult& un = res.at(FidelitySpec::Mode::kUniform);
  // adaptive refines the shallow cells, leaves the deepest one coarse, and costs less
  CHECK(ad.rung[3] < ad.rung[0]);
  CHECK(ad.rung[3] == 1);
  CHECK(cost(ad) < cost(un));
  // one cell per pass, the one with the largest contribution among those with a finer rung
  for (std::size_t i = 0; i + 1 < ad.passes.size(); ++i) {
    const FidelityPass& p = ad.passes[i];
    REQUIRE(p.refined.size() == 1);
    for (std::size_t c = 0; c < kDepths.size(); ++c)
      if (p.rung[c] + 1 < static_cast<int>(fs.multipliers.size()))
        CHECK(std::abs(p.contribution_m[c]) <= std::abs(p.contribution_m[p.refined[0]]));
  }
  // the same loop again: the same rungs and bits
  fs.mode = FidelitySpec::Mode::kAdaptive;
  const FidelityResult again = refine_fidelity(spec, kDepths, 0.25, f, fs);
  CHECK(again.rung == ad.rung);
  CHECK(again.passes.back().head_deflection_m == ad.passes.back().head_deflection_m);
}

TEST_CASE("fidelity refinement stops when the finest rung alone is above the tolerance", "[hybrid][fidelity]") {
  const auto spec = seed_pile(30, 4, 8e3, linear_soil(4e6, 15e3));
  FidelitySpec fs;
  fs.mode = FidelitySpec::Mode::kAdaptive;
  fs.multipliers = {4.0, 3.0};
  fs.tolerance = 0.001;
  const FidelityResult r = refine_fidelity(spec, kDepths, 0.25, scaled_stand_ins(spec.soil, std::vector<double>(4, 0.2),
                                                                                 fs.multipliers, 1.0), fs);
  CHECK(r.complete);
  CHECK_FALSE(r.converged);
  CHECK(r.passes.size() == 1);
  CHECK(r.message.find("finest rung") != std::string::npos);
}
