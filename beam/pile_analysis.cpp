// Load stepping, cut-back and displacement control for the pile (beam/pile_analysis.hpp).
#include "beam/pile_analysis.hpp"

#include <Eigen/Dense>
#include <Eigen/SparseLU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/check.hpp"
#include "core/log.hpp"

namespace dembeam::beam {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Target load state of every step of the path.
std::vector<LoadState> step_targets(const LoadingSpec& ld) {
  const int n = ld.steps();
  std::vector<LoadState> out(n);
  auto at = [](const std::vector<double>& v, int i) { return i < static_cast<int>(v.size()) ? v[i] : 0.0; };
  double max_ctrl = 0.0;
  for (int i = 0; i < n; ++i)
    max_ctrl = std::max(max_ctrl, std::abs(ld.control == ControlKind::kForce ? at(ld.head_shear_N, i)
                                                                            : at(ld.head_deflection_m, i)));
  for (int i = 0; i < n; ++i) {
    LoadState& s = out[i];
    if (ld.control == ControlKind::kForce) {
      s.head_shear_N = at(ld.head_shear_N, i);
      s.head_moment_Nm = at(ld.head_moment_Nm, i);
      s.load_factor = max_ctrl > 0.0 ? s.head_shear_N / max_ctrl : 1.0;
    } else {
      s.head_deflection_m = at(ld.head_deflection_m, i);
      s.load_factor = max_ctrl > 0.0 ? s.head_deflection_m / max_ctrl : 1.0;
    }
  }
  return out;
}

LoadState interpolate(const LoadState& a, const LoadState& b, double s) {
  LoadState r;
  r.head_shear_N = a.head_shear_N + s * (b.head_shear_N - a.head_shear_N);
  r.head_moment_Nm = a.head_moment_Nm + s * (b.head_moment_Nm - a.head_moment_Nm);
  r.load_factor = a.load_factor + s * (b.load_factor - a.load_factor);
  r.head_deflection_m = a.head_deflection_m + s * (b.head_deflection_m - a.head_deflection_m);
  return r;
}

}  // namespace

HeadStiffness head_stiffness_at_zero_load(const PileAnalysisSpec& spec, const SpringFactory& factory) {
  HeadSpec free_head;
  PileModel model(spec.pile, free_head, ControlKind::kForce, {}, factory);
  SparseJacobian k = model.initial_tangent_free_head();
  Eigen::SparseLU<SparseJacobian> lu;
  lu.compute(k);
  HeadStiffness hs;
  if (lu.info() != Eigen::Success) return hs;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.dofs());
  f[PileModel::kHeadW] = 1.0;  // unit head shear
  const Eigen::VectorXd uh = lu.solve(f);
  f.setZero();
  f[PileModel::kHeadTheta] = -1.0;  // unit head moment (conjugate to -θ)
  const Eigen::VectorXd um = lu.solve(f);
  hs.flexibility << uh[0], um[0], uh[1], um[1];
  Eigen::Matrix2d f_phi;
  f_phi << uh[0], um[0], -uh[1], -um[1];
  if (!hs.flexibility.allFinite() || std::abs(f_phi.determinant()) <= 0.0) return hs;
  hs.stiffness = f_phi.inverse();
  hs.ok = hs.stiffness.allFinite();
  return hs;
}

PileAnalysisResult run_pile_analysis(const PileAnalysisSpec& spec, const SpringFactory& factory,
                                     const AnalysisOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  PileAnalysisResult res;
  const LoadingSpec& ld = spec.loading;
  PileModel model(spec.pile, spec.head, ld.control, ld.distributed, factory);
  res.mesh = model.mesh();
  StaticSolver solver(model, options.backend);
  const int n = model.dofs();
  const PileMesh& mesh = model.mesh();

  // Scales: deflections by the largest diameter, slopes by diameter / element length; forces by
  // the current load (F_ref), moments by F_ref times the element length.
  double d_max = 0.0, ei_max = 0.0;
  for (const BeamElement& el : mesh.elements)
    d_max = std::max(d_max, el.diameter_m), ei_max = std::max(ei_max, el.bending_stiffness_Nm2);
  const double h = mesh.mean_element_length();
  const double l_total = mesh.z_m.back() - mesh.z_m.front();
  const double l_emb = mesh.z_m.back();
  Eigen::VectorXd u_scale(n), f_scale(n);
  for (int i = 0; i < n; i += 2) u_scale[i] = 1.0 / d_max, u_scale[i + 1] = h / d_max;
  // Force that bends a cantilever of the pile's length by 1e-6 D: the floor of F_ref.
  const double f_floor = 3.0 * ei_max * d_max * 1e-6 / (l_total * l_total * l_total);
  double q_total = 0.0;
  for (const DistributedLoad& d : ld.distributed)
    q_total += std::abs(d.q_N_m) * std::abs(d.to_z_m - d.from_z_m);
  double k_hh = 0.0;  // head translational stiffness at zero load (displacement-control scale)
  if (ld.control == ControlKind::kDisplacement) {
    const HeadStiffness hs = head_stiffness_at_zero_load(spec, factory);
    k_hh = hs.ok && hs.flexibility(0, 0) > 0.0 ? 1.0 / hs.flexibility(0, 0) : 3.0 * ei_max / std::pow(l_total, 3);
  }

  if (options.record_springs) {
    res.springs.resize(model.stations());
    for (int s = 0; s < model.stations(); ++s) {
      SpringHistory& sh = res.springs[s];
      sh.z_m = mesh.stations[s].z_m;
      sh.diameter_m = mesh.stations[s].diameter_m;
      sh.model = std::string(model.spring(s).name());
      sh.reference_displacement_m = model.spring(s).reference_displacement();
      sh.ultimate_resistance_N_m = model.spring(s).ultimate_resistance();
      sh.prototype = model.spring(s).fresh_copy();
      const std::size_t expected = static_cast<std::size_t>(std::max(ld.steps(), 1));  // sub-steps may add more
      sh.step.reserve(expected), sh.y_m.reserve(expected), sh.p_N_m.reserve(expected);
    }
  }

  const double y_limit = std::isnan(spec.solver.max_deflection_m) ? 2.0 * d_max : spec.solver.max_deflection_m;
  NewtonOptions nopt;
  nopt.residual_tolerance = spec.solver.residual_tolerance;
  nopt.step_tolerance = spec.solver.step_tolerance;
  nopt.max_iterations = spec.solver.max_iterations;
  nopt.line_search = spec.solver.line_search;

  const std::vector<LoadState> targets = step_targets(ld);
  const int n_steps = static_cast<int>(targets.size());
  res.steps.reserve(n_steps);
  res.reports.reserve(n_steps);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n), u_try, prev_u_increment = Eigen::VectorXd::Zero(n);
  double prev_ctrl_increment = 0.0;
  bool have_prev = false;
  const auto control_value = [&ld](const LoadState& s) {
    return ld.control == ControlKind::kForce ? s.head_shear_N : s.head_deflection_m;
  };
  LoadState converged_load;  // the path starts unloaded
  double last_shear = 0.0, last_deflection = 0.0;
  res.complete = true;

  for (int i = 0; i < n_steps && res.complete; ++i) {
    if (options.stop_requested && options.stop_requested()) {
      res.complete = false;
      res.interrupted = true;
      std::ostringstream os;
      os << "stopped before load step " << i + 1 << " of " << n_steps << " (" << i
         << " converged; last converged: head shear " << last_shear << " N, head deflection " << last_deflection
         << " m)";
      res.message = os.str();
      break;
    }
    const auto ts = std::chrono::steady_clock::now();
    SolveReport rep;
    rep.step = i + 1;
    rep.target = ld.control == ControlKind::kForce ? targets[i].head_shear_N : targets[i].head_deflection_m;
    const LoadState from = converged_load;
    double done = 0.0, increment = 1.0;
    while (done < 1.0) {
      const double s_try = std::min(1.0, done + increment);
      const LoadState trial_load = interpolate(from, targets[i], s_try);
      model.set_load(trial_load);
      double f_ref = std::max({std::abs(trial_load.head_shear_N), std::abs(trial_load.head_moment_Nm) / l_emb,
                               std::abs(trial_load.load_factor) * q_total, std::abs(last_shear),
                               k_hh * std::abs(trial_load.head_deflection_m), f_floor});
      for (int k = 0; k < n; k += 2) f_scale[k] = 1.0 / f_ref, f_scale[k + 1] = 1.0 / (f_ref * h);
      // Secant predictor: continue the last converged increment, scaled to this increment of
      // the control variable (only along the same direction; a reversal starts from u).
      const double ctrl_now = control_value(trial_load) - control_value(converged_load);
      u_try = u;
      if (have_prev && prev_ctrl_increment != 0.0) {
        const double ratio = ctrl_now / prev_ctrl_increment;
        if (ratio > 0.0 && ratio <= 4.0) u_try += ratio * prev_u_increment;
      }
      const NewtonReport nr = solver.solve(u_try, u_scale, f_scale, nopt);
      ++rep.attempts;
      if (rep.attempts == 1) rep.residual_initial = nr.residual_initial;
      rep.iterations += nr.iterations;
      rep.residual_evals += nr.residual_evals;
      rep.jacobian_evals += nr.jacobian_evals;
      rep.backtracks += nr.backtracks;
      rep.factorizations += nr.factorizations;
      rep.residual_final = nr.residual_final;
      rep.solver_flag = nr.flag_name;
      bool accepted = nr.converged;
      std::string reject_reason;
      if (accepted) {
        double y_max = 0.0;
        for (int k = 0; k < n; k += 2) y_max = std::max(y_max, std::abs(u_try[k]));
        if (y_max > y_limit) {
          accepted = false;
          std::ostringstream os;
          os << "largest deflection " << y_max << " m exceeds solver.max_deflection_m = " << y_limit << " m";
          reject_reason = os.str();
        }
      }
      if (accepted) {
        // The system's last trial is at u_try (StaticSolver contract): record, then accept it.
        prev_u_increment = u_try - u;
        prev_ctrl_increment = ctrl_now;
        have_prev = true;
        u = u_try;
        if (options.record_springs)
          for (int s = 0; s < model.stations(); ++s) {
            res.springs[s].step.push_back(i + 1);
            res.springs[s].y_m.push_back(model.station_y()[s]);
            res.springs[s].p_N_m.push_back(model.station_p()[s]);
          }
        double shear = 0.0, moment = 0.0;
        model.head_actions(u, &shear, &moment);
        if (s_try >= 1.0) {  // end of the load step: its result, from the same trial state
          StepResult sr;
          sr.step = i + 1;
          sr.load = trial_load;
          sr.head_deflection_m = u[0];
          sr.head_rotation_rad = u[1];
          sr.head_shear_N = shear;
          sr.head_moment_Nm = moment;
          if (options.record_profiles) model.profile(u, &sr.profile);
          res.steps.push_back(std::move(sr));
        }
        model.commit();
        last_shear = shear;
        last_deflection = u[0];
        converged_load = trial_load;
        done = s_try;
        ++rep.substeps;
        increment = std::min(2.0 * increment, 1.0);  // grow back after a cut
        continue;
      }
      model.revert();
      if (!reject_reason.empty()) rep.solver_flag = "DEFLECTION_LIMIT";
      if (nr.status == Status::kFatal) {
        rep.status = Status::kFatal;
        rep.message = "spring reported a fatal fault: " + nr.message;
        break;
      }
      if (rep.cutbacks >= spec.solver.max_cutbacks) {
        rep.status = Status::kRecoverable;
        rep.message = reject_reason.empty() ? nr.message : reject_reason;
        break;
      }
      ++rep.cutbacks;
      increment *= 0.5;
    }
    rep.fraction_reached = done;
    rep.converged = done >= 1.0;
    if (rep.converged) {
      rep.status = Status::kOk;
    } else {
      res.complete = false;
      res.failed_step = i + 1;
      std::ostringstream os;
      os << "load step " << i + 1 << " of " << n_steps << " (target "
         << (ld.control == ControlKind::kForce ? "head shear " : "head deflection ") << rep.target
         << (ld.control == ControlKind::kForce ? " N" : " m") << ") did not converge after "
         << rep.cutbacks << " cut-backs (" << rep.solver_flag << ", scaled residual "
         << rep.residual_final << "); reached " << done * 100.0 << " % of the step; last converged: head shear "
         << last_shear << " N, head deflection " << last_deflection << " m"
         << (rep.message.empty() ? "" : "; " + rep.message);
      res.message = os.str();
      rep.message = res.message;
      DB_INFO(res.message);  // returned as data; the caller decides how loud to be
    }
    rep.wall_s = seconds_since(ts);
    res.total_iterations += rep.iterations;
    res.reports.push_back(rep);
    if (options.on_step) options.on_step(rep, n_steps);
  }
  res.wall_s = seconds_since(t0);
  return res;
}

PileAnalysisSpec with_embedded_length(const PileAnalysisSpec& spec, double embedded_length_m) {
  DB_CHECK(embedded_length_m > 0.0, "embedded length " << embedded_length_m);
  PileAnalysisSpec out = spec;
  PileSpec& p = out.pile;
  const double old_total = spec.pile.total_length();
  const double new_total = p.stick_up_m + embedded_length_m;
  // Drop/shorten sections from the toe up, or lengthen the last one.
  std::vector<SectionSpec> secs;
  double z = 0.0;
  for (const SectionSpec& s : spec.pile.sections) {
    if (z >= new_total) break;
    SectionSpec c = s;
    c.length_m = std::min(s.length_m, new_total - z);
    secs.push_back(c);
    z += c.length_m;
  }
  if (z < new_total) secs.back().length_m += new_total - z;
  p.sections = secs;
  p.elements = std::max(8, static_cast<int>(std::lround(spec.pile.elements * new_total / old_total)));
  return out;
}

std::vector<CriticalLengthPoint> critical_length_study(const PileAnalysisSpec& spec,
                                                       const SpringFactory& factory,
                                                       double shear_N, double moment_Nm,
                                                       const std::vector<double>& lengths,
                                                       int substeps) {
  std::vector<CriticalLengthPoint> out;
  for (double le : lengths) {
    PileAnalysisSpec s = with_embedded_length(spec, le);
    s.loading = LoadingSpec{};
    s.loading.control = ControlKind::kForce;
    for (int k = 1; k <= substeps; ++k) {
      s.loading.head_shear_N.push_back(shear_N * k / substeps);
      s.loading.head_moment_Nm.push_back(moment_Nm * k / substeps);
    }
    AnalysisOptions o;
    o.record_profiles = false;
    o.record_springs = false;
    const PileAnalysisResult r = run_pile_analysis(s, factory, o);
    CriticalLengthPoint pt;
    pt.embedded_length_m = le;
    pt.elements = s.pile.elements;
    pt.converged = r.complete && !r.steps.empty();
    pt.head_deflection_m = pt.converged ? r.steps.back().head_deflection_m : kNaN;
    pt.head_rotation_rad = pt.converged ? r.steps.back().head_rotation_rad : kNaN;
    out.push_back(pt);
  }
  return out;
}

}  // namespace dembeam::beam
