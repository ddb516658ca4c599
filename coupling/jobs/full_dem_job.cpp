// Full 3-D DEM pile run driver (coupling/jobs/full_dem_job.hpp).
#include "coupling/jobs/full_dem_job.hpp"
#include "coupling/schema/limits.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "core/cpu_clock.hpp"
#include "core/exit_codes.hpp"
#include "core/interrupt.hpp"
#include "core/log.hpp"
#include "core/plot_script.hpp"
#include "core/progress.hpp"
#include "beam/load_path.hpp"
#include "coupling/jobs/cell_jobs.hpp"
#include "coupling/jobs/pile_tables.hpp"
#include "dem/cells/cell_common.hpp"
#include "dem/vtk_output.hpp"

namespace dembeam::coupling {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr const char* kCheckpointTag = "dembeam-full-dem-1";

/// The grain surface of the body now (see heave.csv in the header).
std::vector<double> surface_now(const FullDemPileExecutor& exec, std::vector<double>* x) {
  const dem::SoilBodySpec& s = exec.body().spec();
  return exec.body().surface_profile(s.gravel.d_max * s.grain_multiplier, s.pile_diameter_m, x);
}

}  // namespace

std::string full_dem_checkpoint_pack(const std::vector<std::vector<double>>& surfaces, const std::string& scheme_b) {
  dem::BlobWriter w;
  w.str(kCheckpointTag);
  w.i64(static_cast<std::int64_t>(surfaces.size()));
  for (const auto& s : surfaces) {
    w.i64(static_cast<std::int64_t>(s.size()));
    for (double v : s) w.f64(v);
  }
  w.str(scheme_b);
  return w.b;
}

std::string full_dem_checkpoint_unpack(const std::string& blob, std::size_t bins,
                                      std::vector<std::vector<double>>* surfaces) {
  dem::BlobReader rd{blob};
  if (rd.str() != kCheckpointTag) throw UserError("not a full 3-D DEM pile checkpoint", exit_code::kIo);
  const std::int64_t n = rd.i64();
  if (n < 0 || n > 1000000) throw UserError("full 3-D DEM pile checkpoint: corrupt", exit_code::kIo);
  surfaces->clear();
  for (std::int64_t k = 0; k < n; ++k) {
    const std::int64_t m = rd.i64();
    if (m != static_cast<std::int64_t>(bins))
      throw UserError("full 3-D DEM pile checkpoint: surface of another body", exit_code::kBadInput);
    std::vector<double> s(static_cast<std::size_t>(m));
    for (double& v : s) v = rd.f64();
    surfaces->push_back(std::move(s));
  }
  std::string scheme_b = rd.str();
  rd.finish();
  return scheme_b;
}

namespace {

/// grains and contacts of the body now, as vtk/body_{particles,contacts}_<step>.vtu, and the
/// series file of the steps 0..last.
void write_vtk(const OutputDir& out, const FullDemPileExecutor& exec, int step) {
  std::filesystem::create_directories(out.path() / "vtk");
  const std::string k = std::to_string(step);
  out.write("vtk/body_particles_" + k + ".vtu", dem::vtu_particles(exec.body().engine()));
  out.write("vtk/body_contacts_" + k + ".vtu", dem::vtu_contacts(exec.body().engine()));
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (int i = 0; i <= step; ++i)
    os << "<DataSet timestep=\"" << i << "\" part=\"0\" file=\"body_particles_" << i << ".vtu\"/>\n"
       << "<DataSet timestep=\"" << i << "\" part=\"1\" file=\"body_contacts_" << i << ".vtu\"/>\n";
  os << "</Collection>\n</VTKFile>\n";
  out.write("vtk/body.pvd", os.str());
}

}  // namespace

int run_full_dem_job(const FullDemJobSpec& spec, const OutputDir& out, const RunOptions& options, Json* summary) {
  const auto t_all = Clock::now();
  const double cpu_all = process_cpu_s();
  Json local;
  Json& S = summary ? *summary : local;
  const FullDemPileSpec& run = spec.run;
  std::vector<std::pair<std::string, double>> phases, cpu_phases;
  S["analysis"] = "full_dem_pile";
  {  // stresses beyond the gravel's range (coupling/schema/limits.hpp): warned, never silent
    Json wj = Json::array();
    for (const std::string& w : body_stress_warnings(run.body)) {
      DB_WARN(w);
      wj.push_back(w);
    }
    S["warnings"] = wj;
  }

  // 1. The body: packing and settling (SIGINT polled every few hundred steps), at-rest forces,
  // stiffness probe.
  auto t = Clock::now();
  double cpu = process_cpu_s();
  FullDemPileResult res;
  std::unique_ptr<FullDemPileExecutor> exec;
  DB_INFO("full 3-D DEM pile: preparing the soil body (packing, settling)");
  dem::set_preparation_stop_hook(&interrupt_requested);
  // every trial of the porosity control in the log, with the process's CPU time so far (a long
  // preparation's progress)
  dem::set_porosity_trial_observer([](const dem::PorosityTrial& tr, int k) {
    DB_INFO("porosity trial " << k + 1 << ": x " << tr.parameter << ", compaction friction " << tr.friction
                              << ", growth porosity " << tr.generation_porosity << " -> porosity " << tr.porosity
                              << " (" << tr.steps << " steps; process CPU " << process_cpu_s() << " s)");
  });
  struct ObserverGuard {
    ~ObserverGuard() { dem::set_porosity_trial_observer(nullptr); }
  } observer_guard;
  try {
    exec = prepare_full_dem_pile(run, run.body.threads, &res);
  } catch (const UserError& e) {
    dem::set_preparation_stop_hook(nullptr);
    if (e.exit_code() != exit_code::kInterrupted) throw;
    const std::string why = interrupt_reason() + ": " + e.what() + " (before the coupled run; --resume starts again)";
    S["status_reason"] = why;
    DB_WARN(why);
    return exit_code::kInterrupted;
  }
  dem::set_preparation_stop_hook(nullptr);
  phases.push_back({"body_preparation", seconds_since(t)});
  cpu_phases.push_back({"body_preparation", process_cpu_s() - cpu});
  const dem::SoilBodyReport& br = res.body;
  Json B = Json::object();
  B["grains"] = br.grains;
  B["settled"] = br.settled;
  B["porosity_target"] = run.body.porosity;
  B["porosity_interior"] = br.porosity;
  B["porosity_with_walls"] = br.porosity_with_walls;
  for (const auto& d : br.porosity_by_depth) {
    DB_INFO("soil body: interior porosity " << d.porosity << " at depth " << d.depth_top_m << "-" << d.depth_bottom_m
                                            << " m");
    Json e = Json::object();
    e["depth_top_m"] = d.depth_top_m, e["depth_bottom_m"] = d.depth_bottom_m, e["porosity"] = d.porosity;
    B["porosity_by_depth"].push_back(e);
  }
  B["porosity_control"] = porosity_control_json(br.control);
  log_porosity_control(br.control);
  // the settled ground against the pile's ground level (the body's top H, depth 0)
  B["ground_level_m"] = run.body.height_m();
  B["ground_z_m"] = br.ground_z_m;
  B["ground_standard_error_m"] = br.ground_standard_error_m;
  B["level_ground"] = run.body.level_ground;
  if (run.body.level_ground) {
    B["fill_first_ground_z_m"] = br.fill_first_ground_z_m;
    B["fill_ground_z_m"] = br.fill_ground_z_m;
    B["fill_grains"] = br.fill_grains;
  }
  B["unbalanced_force_ratio"] = br.ufr;
  B["vertical_residual"] = br.vertical_residual;
  B["steps"] = static_cast<double>(br.steps);
  B["contact_stiffness_N_m"] = br.kn_N_m;
  B["stiffness_rule"] = run.body.stiffness_per_grain ? "depth" : "mid_embedment";
  B["stiffness_factor_min"] = br.stiffness_factor_min;
  B["stiffness_factor_max"] = br.stiffness_factor_max;
  B["reference_stress_Pa"] = run.body.reference_stress_Pa();
  B["wall_s"] = br.wall_s;
  B["cpu_s"] = br.cpu_s;
  {  // where the preparation's time goes (the kept body's preparations; every trial's total)
    auto cost_json = [](const dem::PreparationCost& c) {
      Json j = Json::object();
      j["wall_s"] = c.wall_s, j["cpu_s"] = c.cpu_s, j["steps"] = static_cast<double>(c.steps);
      j["grow_steps"] = static_cast<double>(c.grow_steps), j["compact_steps"] = static_cast<double>(c.compact_steps);
      j["settle_steps"] = static_cast<double>(c.settle_steps), j["grains"] = c.grains;
      if (!c.failure.empty()) j["failure"] = c.failure;
      return j;
    };
    Json C = Json::object();
    C["first_preparation"] = cost_json(br.first);
    if (run.body.level_ground) {
      C["fill_preparation"] = cost_json(br.fill);
      C["levelled_settling"] = cost_json(br.level);
    }
    Json tr = Json::array();
    for (std::size_t k = 0; k < br.trial_costs.size(); ++k) {
      const dem::PreparationCost& c = br.trial_costs[k];
      tr.push_back(cost_json(c));
      if (!c.failure.empty()) DB_WARN("porosity trial " << k + 1 << " failed: " << c.failure);
    }
    C["trials"] = tr;
    B["cost"] = C;
  }
  const double D = run.body.pile_diameter_m;
  B["extents_D"]["front"] = run.body.front_D, B["extents_D"]["behind"] = run.body.behind_D;
  B["extents_D"]["side"] = run.body.side_D, B["extents_D"]["below_toe"] = run.body.below_toe_D;
  // the reference's minimum extents (validation/full3d_vs_hybrid/README.md)
  B["extents_below_reference_minimums"] = run.body.front_D < 8.0 || run.body.behind_D < 4.0 ||
                                          run.body.side_D < 4.0 || run.body.below_toe_D < 2.0;
  S["body"] = B;
  if (!exec) {
    S["status_reason"] = res.coupling.message;
    DB_WARN(res.coupling.message);
    return br.step.ok() ? exit_code::kNotConverged : exit_code::kNumericalFault;
  }
  DB_INFO("soil body: " << br.grains << " grains, interior porosity " << br.porosity << " (target "
                        << run.body.porosity << "), settled in " << br.steps << " steps, " << exec->cells()
                        << " segments; preparation CPU " << br.cpu_s << " s (first " << br.first.cpu_s << ", fill "
                        << br.fill.cpu_s << ", levelled settling " << br.level.cpu_s << "), wall " << br.wall_s
                        << " s");
  Json probe = Json::array();
  for (const CellInfo& ci : exec->info()) probe.push_back(ci.k0_N_m2);
  S["segment_probe_stiffness_N_m2"] = probe;

  // 2. The coupled load path; after every converged load step: the surface, the snapshot, the
  // progress line and the checkpoint.
  std::vector<double> x_bins;
  std::vector<std::vector<double>> surfaces{surface_now(*exec, &x_bins)};  // [0]: at rest
  if (spec.vtk) write_vtk(out, *exec, 0);
  const int n_steps = static_cast<int>(beam::step_targets(run.analysis.loading).size());
  Progress progress("load step", std::max(n_steps, 1), options.quiet);
  const blob::Expect frame{blob::Kind::kFullDemCheckpoint, kFullDemCheckpointFormat, spec.case_hash};
  SchemeBCheckpoint ck;
  ck.stop = [] { return interrupt_requested(); };
  ck.save = [&](const std::string& b) {
    surfaces.push_back(surface_now(*exec, nullptr));
    const int step = static_cast<int>(surfaces.size()) - 1;
    if (spec.vtk) write_vtk(out, *exec, step);
    if (!spec.checkpoint_file.empty()) blob::write_file(spec.checkpoint_file, frame, full_dem_checkpoint_pack(surfaces, b));
    progress.update(step, "converged");
    DB_INFO("load step " << step << " converged (process CPU " << process_cpu_s() << " s)");
  };
  if (spec.resume && !spec.checkpoint_file.empty() && std::filesystem::exists(spec.checkpoint_file)) {
    ck.resume = full_dem_checkpoint_unpack(blob::read_file(spec.checkpoint_file, frame), x_bins.size(), &surfaces);
    ck.source = spec.checkpoint_file;
    S["resumed_from"] = spec.checkpoint_file;
    DB_INFO("resuming the coupling from " << spec.checkpoint_file);
  }
  t = Clock::now();
  cpu = process_cpu_s();
  const long moves0 = exec->moves();
  const std::int64_t push0 = exec->move_steps(), relax0 = exec->relax_steps();
  {  // the at-rest relaxation and the stiffness probe (in body_preparation)
    Json A = Json::object();
    A["moves"] = static_cast<double>(moves0);
    A["push_steps"] = static_cast<double>(push0), A["relax_steps"] = static_cast<double>(relax0);
    S["at_rest_and_probe"] = A;
  }
  res.coupling = run_scheme_b(run.analysis, *exec, nullptr, run.coupling, &ck);
  collect_segments(*exec, &res);
  const SchemeBResult& rb = res.coupling;
  if (rb.complete) progress.finish("all steps converged");
  phases.push_back({"coupled_run", seconds_since(t)});
  cpu_phases.push_back({"coupled_run", process_cpu_s() - cpu});
  {  // the coupled run's DEM work: evaluations (moves of the body) and their steps
    Json R = Json::object();
    R["evaluations"] = static_cast<double>(exec->moves() - moves0);
    R["refused"] = static_cast<double>(exec->refused());
    R["push_steps"] = static_cast<double>(exec->move_steps() - push0);
    R["relax_steps"] = static_cast<double>(exec->relax_steps() - relax0);
    S["coupled_run_dem"] = R;
  }
  phases.push_back({"coupled_run_dem", rb.wall_cells_s});
  phases.push_back({"coupled_run_beam", rb.wall_beam_s});

  // 3. Outputs.
  t = Clock::now();
  beam::PileAnalysisResult pile;
  static_cast<beam::LoadPathResult&>(pile) = rb;
  out.write("head.csv", head_csv(pile));
  out.write("profiles.csv", profiles_csv(pile));
  CsvTable pc({"segment", "z_m", "height_m", "step", "y_m", "p_N_m"});
  for (std::size_t k = 0; k < res.segment_p_N_m.size(); ++k)
    for (std::size_t i = 0; i < res.segment_p_N_m[k].size(); ++i)
      pc.add_row({double(k), res.segment_depth_m[k], res.segment_height_m[k], double(rb.cell_point_step[i]),
                  rb.cell_y[k][i], res.segment_p_N_m[k][i]});
  out.write("p_curves.csv", pc.str());
  CsvTable hv({"step", "x_m", "surface_z_m", "heave_m"});
  for (std::size_t s = 0; s < surfaces.size(); ++s)
    for (std::size_t i = 0; i < x_bins.size(); ++i)
      hv.add_row({double(s), x_bins[i], surfaces[s][i], surfaces[s][i] - surfaces[0][i]});
  out.write("heave.csv", hv.str());
  CsvTable st({"step", "converged", "iterations", "substeps", "cutbacks", "displacement_residual", "force_residual",
               "beam_iterations", "iqn_columns", "iqn_dropped", "wall_dem_s", "wall_beam_s", "wall_s"});
  Json its = Json::array();
  for (const CouplingStepReport& r : rb.reports) {
    st.add_row({double(r.step), r.converged ? 1.0 : 0.0, double(r.iterations), double(r.substeps), double(r.cutbacks),
                r.displacement_residual, r.force_residual, double(r.beam_iterations), double(r.columns_used),
                double(r.columns_dropped), r.wall_cells_s, r.wall_beam_s, r.wall_s});
    its.push_back(r.iterations);
  }
  out.write("coupling_steps.csv", st.str());
  phases.push_back({"outputs", seconds_since(t)});
  phases.push_back({"total", seconds_since(t_all)});
  cpu_phases.push_back({"total", process_cpu_s() - cpu_all});

  S["segments"] = exec->cells();
  S["segment_depths_m"] = Json(res.segment_depth_m);
  S["steps_converged"] = static_cast<int>(rb.steps.size());
  S["coupling_iterations"] = rb.total_iterations;
  S["iterations_per_step"] = its;
  if (!rb.steps.empty()) {
    const beam::StepResult& last = rb.steps.back();
    const MomentPeak m = max_moment(last.profile);
    S["head_deflection_m"] = last.head_deflection_m;
    S["head_shear_N"] = last.head_shear_N;
    S["max_moment_Nm"] = std::abs(m.value);
    S["max_moment_depth_m"] = m.depth;
    double heave_max = 0.0;
    for (std::size_t i = 0; i < x_bins.size(); ++i)
      if (x_bins[i] > 0.5 * D && std::isfinite(surfaces.back()[i] - surfaces[0][i]))
        heave_max = std::max(heave_max, surfaces.back()[i] - surfaces[0][i]);
    S["max_heave_in_front_m"] = heave_max;
  }
  {  // the grain tops at rest in front of the pile (x ≥ D), against the pile's ground level
    double sum = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < x_bins.size(); ++i)
      if (x_bins[i] >= D && std::isfinite(surfaces[0][i])) sum += surfaces[0][i], ++n;
    if (n > 0) S["body"]["grain_tops_in_front_z_m"] = sum / n;
  }
  for (const auto& [name, w] : phases) S["wall_s"][name] = w;
  for (const auto& [name, c] : cpu_phases) S["cpu_s"][name] = c;
  if (!rb.message.empty()) S["message"] = rb.message;
  const std::string reason = rb.interrupted ? interrupt_reason() + ": " + rb.message : rb.message;
  if (!rb.complete) S["status_reason"] = reason;
  if (rb.interrupted) {
    DB_WARN(reason);
    return exit_code::kInterrupted;
  }
  if (options.plots) {
    const std::string title = options.case_name.empty() ? std::string() : "--title " + shell_quote(options.case_name);
    S["plots"] = run_plot_script("plot_pile.py", out.path(), title);
  }
  if (rb.status == beam::PathStatus::kFatal) return exit_code::kNumericalFault;
  return rb.complete ? exit_code::kOk : exit_code::kNotConverged;
}

}  // namespace dembeam::coupling
