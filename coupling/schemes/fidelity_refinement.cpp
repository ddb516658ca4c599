#include "coupling/schemes/fidelity_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>

#include "coupling/cells/nested_parallel.hpp"
#include "core/check.hpp"
#include "core/table_writer.hpp"

namespace dembeam::coupling {

std::string to_string(FidelitySpec::Mode mode) {
  switch (mode) {
    case FidelitySpec::Mode::kAdaptive: return "adaptive";
    case FidelitySpec::Mode::kUniform: return "uniform";
    case FidelitySpec::Mode::kFixed: break;
  }
  return "fixed";
}

HeadSensitivity head_sensitivity(const beam::PileAnalysisSpec& spec, std::shared_ptr<CurveSet> set, double epsilon,
                                 const beam::AnalysisOptions& options) {
  DB_CHECK(epsilon > 0.0 && epsilon < 0.5, "sensitivity step out of (0, 0.5): " << epsilon);
  HeadSensitivity out;
  out.ok = true;
  const int n = set->cells(), steps = spec.loading.steps();
  out.step.assign(n, std::vector<double>(steps, 0.0));
  out.final_m.assign(n, 0.0);
  beam::AnalysisOptions o;
  o.backend = options.backend;
  o.record_profiles = false, o.record_springs = false;
  const beam::SpringFactory springs = curve_spring_factory(spec, set);
  set->begin_dry();  // the cached curves as they are: no cell moves
  for (int c = 0; c < n && out.ok; ++c) {
    std::vector<std::vector<double>> y(2);
    for (int side = 0; side < 2; ++side) {
      std::vector<double> scale(n, 1.0);
      scale[c] = side == 0 ? 1.0 + epsilon : 1.0 - epsilon;
      set->set_scales(scale);
      const beam::PileAnalysisResult r = beam::run_pile_analysis(spec, springs, o);
      if (!r.complete || static_cast<int>(r.steps.size()) != steps) {
        out.ok = false;
        break;
      }
      for (const auto& st : r.steps) y[side].push_back(st.head_deflection_m);
    }
    if (!out.ok) break;
    for (int k = 0; k < steps; ++k) out.step[c][k] = (y[0][k] - y[1][k]) / (2.0 * epsilon);
    out.final_m[c] = out.step[c].back();
  }
  set->set_scales({});
  set->end_dry();
  return out;
}

double richardson_factor(double s_coarse, double s_fine, double order) {
  DB_CHECK(s_coarse > s_fine && s_fine >= 1.0 && order > 0.0, "Richardson factor of s " << s_coarse << " > " << s_fine
                                                                                       << " >= 1, order " << order);
  const double f = std::pow(s_fine - 1.0, order);
  return f / (std::pow(s_coarse - 1.0, order) - f);
}

double weighted_relative_difference(const beam::PileAnalysisResult& run, const std::vector<double>& depths, int c,
                                    const MonotoneCurve& coarse, const MonotoneCurve& fine) {
  double num = 0.0, den = 0.0;
  for (std::size_t s = 0; s < run.springs.size() && s < run.mesh.stations.size(); ++s) {
    const beam::SpringHistory& h = run.springs[s];
    if (h.y_m.empty() || !(h.diameter_m > 0.0)) continue;
    const DepthWeight dw = depth_weight(depths, h.z_m);
    const double t = dw.a == dw.b ? (dw.a == c ? 1.0 : 0.0) : dw.a == c ? 1.0 - dw.t : dw.b == c ? dw.t : 0.0;
    const double g = run.mesh.stations[s].weight_m * t * std::abs(h.p_N_m.back() * h.y_m.back());
    if (!(g > 0.0)) continue;
    const double yh = std::abs(h.y_m.back()) / h.diameter_m;
    const double pf = fine.eval(yh).f, pc = coarse.eval(yh).f;
    if (!(pf > 0.0)) continue;
    num += g * (pc - pf) / pf, den += g;
  }
  return den > 0.0 ? num / den : 0.0;
}

namespace {

/// New caches of the cells `which` at their rung `rung[c]`, made concurrently (a DEM cell's
/// consolidation is the expensive part), appended to the ladder.
void add_rungs(const std::vector<int>& which, const std::vector<int>& rung, const std::vector<double>& depths,
               double D, const RungCellFactory& cells, const SchemeAOptions& scheme,
               std::vector<std::vector<std::shared_ptr<CellCurveCache>>>& ladder) {
  std::vector<std::unique_ptr<LateralCell>> made(which.size());
  for_each_nested(static_cast<int>(which.size()), scheme.threads, [&](int i, int) {
    const int c = which[static_cast<std::size_t>(i)];
    made[static_cast<std::size_t>(i)] = cells(rung[c], c, depths[c], D);
  });
  for (std::size_t i = 0; i < which.size(); ++i) {
    const int c = which[i];
    DB_CHECK(made[i] != nullptr, "no cell at rung " << rung[c] << " of cell " << c);
    DB_CHECK(static_cast<int>(ladder[c].size()) == rung[c], "rungs are added one at a time");
    ladder[c].push_back(std::make_shared<CellCurveCache>(std::move(made[i]), scheme.grid));
  }
}

}  // namespace

FidelityResult refine_fidelity(const beam::PileAnalysisSpec& spec, const std::vector<double>& depths, double D,
                               const RungCellFactory& cells, const FidelitySpec& fid, const SchemeAOptions& scheme) {
  const std::vector<double>& s = fid.multipliers;
  DB_CHECK(s.size() >= 2, "a fidelity ladder needs two rungs at least");
  for (std::size_t k = 0; k < s.size(); ++k)
    DB_CHECK(s[k] >= 1.0 && (k == 0 || s[k] < s[k - 1]), "fidelity ladder not decreasing towards 1");
  DB_CHECK(!depths.empty(), "no cells");
  const int n = static_cast<int>(depths.size()), last = static_cast<int>(s.size()) - 1;
  const std::clock_t cpu0 = std::clock();
  FidelityResult out;
  out.ladder.resize(n);
  std::vector<int> all(n);
  for (int c = 0; c < n; ++c) all[c] = c;
  out.rung.assign(n, 0);
  add_rungs(all, out.rung, depths, D, cells, scheme, out.ladder);
  out.rung.assign(n, 1);
  add_rungs(all, out.rung, depths, D, cells, scheme, out.ladder);
  SchemeAOptions so = scheme;
  so.analysis.record_springs = true;
  so.on_extend = nullptr, so.resume = nullptr;
  for (;;) {
    std::vector<std::shared_ptr<CellCurveCache>> in_use(n), coarser(n);
    for (int c = 0; c < n; ++c) in_use[c] = out.ladder[c][out.rung[c]], coarser[c] = out.ladder[c][out.rung[c] - 1];
    auto set = std::make_shared<CurveSet>(in_use);
    out.cells = set;
    const SchemeAResult r = run_scheme_a(spec, set, so);
    if (!r.analysis.complete || r.analysis.steps.empty()) {
      out.complete = false;
      out.message = "a Scheme A run did not converge: " + r.analysis.message;
      break;
    }
    // The coarser rungs over the range asked of the finer ones (their curves compared there).
    std::vector<double> target(n);
    for (int c = 0; c < n; ++c) target[c] = in_use[c]->requested_y();
    CurveSet(coarser).extend_all(target, scheme.threads);  // a cell at its limit: compared on its extension
    const HeadSensitivity sens = head_sensitivity(spec, set, fid.epsilon, scheme.analysis);
    if (!sens.ok) {
      out.complete = false;
      out.message = "a perturbed beam solve of the sensitivities did not converge";
      break;
    }
    FidelityPass p;
    p.rung = out.rung;
    p.head_deflection_m = r.analysis.steps.back().head_deflection_m;
    p.sensitivity_m = sens.final_m;
    for (int c = 0; c < n; ++c) {
      const int k = out.rung[c];
      const double d = richardson_factor(s[k - 1], s[k], fid.order) *
                       weighted_relative_difference(r.analysis, set->depths(), c, coarser[c]->normalised(),
                                                    in_use[c]->normalised());
      p.curve_error.push_back(d);
      p.contribution_m.push_back(-sens.final_m[c] * d);
      p.estimate_m += std::abs(sens.final_m[c] * d);
    }
    for (const auto& rungs : out.ladder)
      for (const auto& cc : rungs) ++p.cells_made, p.cell_moves += cc->moves(), p.cells_work_s += cc->cell_wall_s();
    p.cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    out.passes.push_back(p);
    FidelityPass& pass = out.passes.back();
    if (pass.estimate_m <= fid.tolerance * std::abs(pass.head_deflection_m)) {
      out.converged = true;
      out.message = "estimated head-deflection error " + format_double(pass.estimate_m) + " m within " +
                    format_double(fid.tolerance) + " of |y_head| " + format_double(std::abs(pass.head_deflection_m)) +
                    " m";
      break;
    }
    double at_finest = 0.0;  // what refining cannot reduce
    for (int c = 0; c < n; ++c)
      if (out.rung[c] == last) at_finest += std::abs(pass.contribution_m[c]);
    if (at_finest > fid.tolerance * std::abs(pass.head_deflection_m)) {
      out.message = "the cells at the finest rung (grain multiplier " + format_double(s.back()) + ") alone contribute " +
                    format_double(at_finest) + " m, above the tolerance: a finer ladder is needed";
      break;
    }
    std::vector<int> refine;
    if (fid.mode == FidelitySpec::Mode::kUniform) {
      for (int c = 0; c < n; ++c)
        if (out.rung[c] < last) refine.push_back(c);
    } else {
      int best = -1;
      for (int c = 0; c < n; ++c)
        if (out.rung[c] < last && (best < 0 || std::abs(pass.contribution_m[c]) > std::abs(pass.contribution_m[best])))
          best = c;
      if (best >= 0) refine.push_back(best);
    }
    if (refine.empty()) {
      out.message = "the estimate " + format_double(pass.estimate_m) + " m is above the tolerance but every cell is at "
                    "the finest rung (grain multiplier " + format_double(s.back()) + ")";
      break;
    }
    pass.refined = refine;
    for (int c : refine) ++out.rung[c];
    add_rungs(refine, out.rung, depths, D, cells, scheme, out.ladder);
  }
  for (const auto& rungs : out.ladder)
    for (const auto& cc : rungs) out.cell_moves += cc->moves(), out.cells_work_s += cc->cell_wall_s();
  return out;
}

}  // namespace dembeam::coupling
