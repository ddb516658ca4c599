// Pile run driver (coupling/jobs/pile_job.hpp).
#include "coupling/jobs/pile_job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>
#include <unistd.h>

#include "beam/pile_analysis.hpp"
#include "beam/py/factory.hpp"
#include "core/exit_codes.hpp"
#include "core/interrupt.hpp"
#include "core/log.hpp"
#include "core/plot_script.hpp"
#include "core/progress.hpp"
#include "coupling/jobs/pile_tables.hpp"

#ifndef DEMBEAM_SOURCE_DIR
#define DEMBEAM_SOURCE_DIR ""
#endif

namespace dembeam::coupling {

namespace fs = std::filesystem;
using beam::ControlKind;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int run_pile_job(const beam::PileAnalysisSpec& spec, const OutputDir& out, const RunOptions& options,
                 Json* summary, beam::PileAnalysisResult* result) {
  const auto t_start = std::chrono::steady_clock::now();
  const beam::SpringFactory factory = [&spec](double depth_m, double diameter_m) {
    return beam::py::make_spring(spec.soil, depth_m, diameter_m);
  };
  const int n_steps = spec.loading.steps();
  const bool force = spec.loading.control == ControlKind::kForce;

  // 1. The analysis, with a progress line over load steps.
  Progress progress("load step", std::max(n_steps, 1), options.quiet);
  beam::AnalysisOptions ao;
  ao.on_step = [&](const beam::SolveReport& rep, int total) {
    std::ostringstream d;
    d << (force ? "H = " : "y = ") << rep.target << (force ? " N" : " m") << ", " << rep.iterations << " it"
      << (rep.cutbacks ? ", " + std::to_string(rep.cutbacks) + " cut-backs" : std::string())
      << (rep.converged ? "" : " NOT CONVERGED");
    progress.update(rep.step, d.str());
    DB_INFO("load step " << rep.step << "/" << total << ": " << d.str() << ", residual " << rep.residual_final);
  };
  // SIGINT / SIGTERM: stop before the next load step, write the converged steps, exit 6.
  ao.stop_requested = [] { return interrupt_requested(); };
  const beam::PileAnalysisResult res = beam::run_pile_analysis(spec, factory, ao);
  if (result != nullptr) *result = res;
  // A signal after the last load step: the load path is complete, the critical-length study
  // and the plots are skipped, and the run says so (exit 6, never a silent "complete").
  const bool stop_before_study = res.complete && interrupt_requested();
  bool late_stop = stop_before_study;
  bool interrupted = res.interrupted || late_stop;
  // Progress::finish prints "N/N done": only for a complete run (the warning below explains a stop).
  if (res.complete) progress.finish("all steps converged");
  const double t_analysis = seconds_since(t_start);

  // 2. Head stiffness at zero load.
  auto t0 = std::chrono::steady_clock::now();
  const beam::HeadStiffness hs = beam::head_stiffness_at_zero_load(spec, factory);
  const double t_stiffness = seconds_since(t0);

  // 3. Critical length for the largest converged head load.
  t0 = std::chrono::steady_clock::now();
  std::vector<beam::CriticalLengthPoint> crit;
  double crit_shear = 0.0, crit_moment = 0.0, critical_length = std::numeric_limits<double>::quiet_NaN();
  if (options.critical_length && !res.steps.empty() && !interrupted) {
    for (const beam::StepResult& s : res.steps)
      if (std::abs(s.head_shear_N) > std::abs(crit_shear)) {
        crit_shear = s.head_shear_N;
        crit_moment = force ? s.load.head_moment_Nm : 0.0;
      }
    const double l_emb = spec.pile.embedded_length();
    std::vector<double> lengths;
    for (int k = 0; k <= 30; ++k) lengths.push_back(l_emb * (0.1 + 0.05 * k));  // 0.1 .. 1.6 L
    crit = beam::critical_length_study(spec, factory, crit_shear, crit_moment, lengths);
    // Critical length: the shortest length from which every longer pile deflects within 5 % of
    // the longest one.
    if (!crit.empty() && crit.back().converged) {
      const double y_long = crit.back().head_deflection_m;
      for (int k = static_cast<int>(crit.size()) - 1; k >= 0; --k) {
        if (!crit[k].converged || std::abs(crit[k].head_deflection_m - y_long) > 0.05 * std::abs(y_long)) break;
        critical_length = crit[k].embedded_length_m;
      }
    }
  }
  const double t_critical = seconds_since(t0);
  if (res.complete && !late_stop && interrupt_requested()) late_stop = interrupted = true;  // during the study

  // 4. CSV outputs.
  t0 = std::chrono::steady_clock::now();
  out.write("profiles.csv", profiles_csv(res, !interrupted));
  out.write("head.csv", head_csv(res));
  out.write("py_curves.csv", py_curves_csv(res));
  out.write("py_visited.csv", py_visited_csv(res, !interrupted));
  out.write("solver_steps.csv", solver_csv(res, spec.loading.control));
  {
    CsvTable t({"K_yy_N_m", "K_yphi_N_rad", "K_phiy_N", "K_phiphi_Nm_rad", "f_yH_m_N", "f_yM_1_N", "f_thetaH_1_N",
                "f_thetaM_1_Nm"});
    t.add_row({hs.stiffness(0, 0), hs.stiffness(0, 1), hs.stiffness(1, 0), hs.stiffness(1, 1), hs.flexibility(0, 0),
               hs.flexibility(0, 1), hs.flexibility(1, 0), hs.flexibility(1, 1)});
    out.write("head_stiffness.csv", t.str());
  }
  {
    CsvTable t({"embedded_length_m", "elements", "converged", "head_shear_N", "head_moment_Nm", "y_head_m",
                "theta_head_rad", "y_over_y_longest"});
    const double y_long = crit.empty() ? 0.0 : crit.back().head_deflection_m;
    for (const auto& c : crit)
      t.add_row({c.embedded_length_m, double(c.elements), c.converged ? 1.0 : 0.0, crit_shear, crit_moment,
                 c.head_deflection_m, c.head_rotation_rad, c.head_deflection_m / y_long});
    out.write("critical_length.csv", t.str());
  }
  const double t_outputs = seconds_since(t0);

  // 5. Summary.
  const bool fatal = res.status == beam::PathStatus::kFatal;
  const int rc = late_stop       ? exit_code::kInterrupted
                 : res.complete  ? exit_code::kOk
                 : interrupted   ? exit_code::kInterrupted
                 : fatal         ? exit_code::kNumericalFault
                                 : exit_code::kNotConverged;
  const std::string reason = late_stop ? interrupt_reason() + " after the last load step: every load step converged; " +
                                             (options.critical_length && stop_before_study ? "the critical-length study and " : "") +
                                             "the plots were not run"
                             : res.complete    ? std::string("all load steps converged")
                             : interrupted ? interrupt_reason() + ": " + res.message
                                           : res.message;
  const std::vector<std::string> warnings = solver_warnings(res);
  for (const std::string& w : warnings) DB_WARN(w);
  if (summary) {
    Json& s = *summary;
    s["status"] = rc == exit_code::kOk ? "complete" : "incomplete";
    s["status_reason"] = reason;
    Json wj = Json::array();
    for (const std::string& w : warnings) wj.push_back(w);
    s["warnings"] = wj;
    s["analysis"] = "pile";
    s["control"] = force ? "force" : "displacement";
    s["steps_requested"] = n_steps;
    s["steps_converged"] = static_cast<int>(res.steps.size());
    s["failed_step"] = res.failed_step;
    double y_max = 0.0;
    MomentPeak m_max;
    for (const beam::StepResult& st : res.steps) {
      if (std::abs(st.head_deflection_m) > std::abs(y_max)) y_max = st.head_deflection_m;
      const MomentPeak m = max_moment(st.profile);
      if (std::abs(m.value) > std::abs(m_max.value)) m_max = m;
    }
    s["max_head_deflection_m"] = y_max;
    s["max_moment_Nm"] = m_max.value;
    s["max_moment_depth_m"] = m_max.depth;
    if (!res.steps.empty()) {
      s["last_converged_head_shear_N"] = res.steps.back().head_shear_N;
      s["last_converged_head_deflection_m"] = res.steps.back().head_deflection_m;
    }
    s["newton_iterations"] = res.total_iterations;
    long cutbacks = 0;
    for (const auto& r : res.reports) cutbacks += r.cutbacks;
    s["cutbacks"] = cutbacks;
    Json mesh = Json::object();
    mesh["elements"] = static_cast<int>(res.mesh.elements.size());
    mesh["nodes"] = res.mesh.nodes();
    mesh["spring_stations"] = static_cast<int>(res.mesh.stations.size());
    s["mesh"] = mesh;
    Json k = Json::object();
    k["ok"] = hs.ok;
    k["K_yy_N_m"] = hs.stiffness(0, 0);
    k["K_yphi_N_rad"] = hs.stiffness(0, 1);
    k["K_phiphi_Nm_rad"] = hs.stiffness(1, 1);
    s["head_stiffness_zero_load"] = k;
    if (options.critical_length) {
      Json c = Json::object();
      c["head_shear_N"] = crit_shear;
      c["head_moment_Nm"] = crit_moment;
      c["critical_embedded_length_m"] = std::isfinite(critical_length) ? Json(critical_length) : Json();
      c["rule"] = "shortest embedded length from which all longer piles deflect within 5 % of the 1.6 L pile";
      s["critical_length"] = c;
    }
    Json tm = Json::object();
    tm["analysis_s"] = t_analysis;
    tm["head_stiffness_s"] = t_stiffness;
    tm["critical_length_s"] = t_critical;
    tm["outputs_s"] = t_outputs;
    s["timings"] = tm;
  }

  // 6. Plots (best effort: a missing python3/matplotlib never fails the run).
  if (options.plots && !interrupted) {
    t0 = std::chrono::steady_clock::now();
    const bool drawn = run_plot_script(
        "plot_pile.py", out.path(),
        options.case_name.empty() ? std::string() : "--title " + shell_quote(options.case_name));
    if (summary) {
      (*summary)["plots"] = drawn;
      (*summary)["timings"]["plots_s"] = seconds_since(t0);
    }
  }
  if (rc != exit_code::kOk) DB_WARN(reason);
  return rc;
}

}  // namespace dembeam::coupling
