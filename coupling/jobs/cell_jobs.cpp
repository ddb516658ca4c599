// Cell job drivers (coupling/jobs/cell_jobs.hpp).
#include "coupling/jobs/cell_jobs.hpp"
#include "coupling/schema/limits.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/interrupt.hpp"
#include "core/log.hpp"
#include "core/plot_script.hpp"
#include "core/progress.hpp"
#include "core/run_frame.hpp"
#include "core/blob.hpp"
#include "core/cache_store.hpp"
#include "coupling/cells/cell_cache.hpp"
#include "coupling/cells/dem_cell.hpp"
#include "coupling/cells/fitted_reference.hpp"
#include "coupling/cells/size_correction.hpp"
#include "coupling/jobs/cell_job_blobs.hpp"
#include "dem/cells/cell_common.hpp"
#include "dem/cells/py_curve_fit.hpp"
#include "dem/vtk_output.hpp"

namespace dembeam::coupling {
namespace fs = std::filesystem;

/// The porosity control of a packing for summary.json; logs its one-line message.
Json porosity_control_json(const dem::PorosityControlReport& c) {
  Json j = Json::object();
  j["active"] = c.active;
  if (!c.active) {
    j["message"] = "legacy procedure (packing_friction >= 0): porosity set by the servo";
    return j;
  }
  j["reached"] = c.reached;
  j["target"] = c.target;
  j["porosity"] = c.porosity;
  j["compaction_parameter"] = c.parameter;
  j["compaction_friction"] = c.friction;
  j["growth_porosity"] = c.generation_porosity;
  j["message"] = c.message;
  auto trials = [](const std::vector<dem::PorosityTrial>& ts) {
    Json tr = Json::array();
    for (const dem::PorosityTrial& t : ts) {
      Json x = Json::object();
      x["parameter"] = t.parameter;
      x["friction"] = t.friction;
      x["growth_porosity"] = t.generation_porosity;
      x["porosity"] = t.porosity;
      x["steps"] = static_cast<long>(t.steps);
      x["converged"] = t.converged;
      tr.push_back(x);
    }
    return tr;
  };
  j["trials"] = trials(c.trials);
  if (!c.coarse_trials.empty()) j["coarse_trials"] = trials(c.coarse_trials);
  return j;
}

void log_porosity_control(const dem::PorosityControlReport& c) {
  if (!c.active) return;
  if (c.reached) DB_INFO("porosity control: " << c.message);
  else DB_WARN("porosity control: " << c.message);
}

Json consolidated_porosity_json(const dem::ConsolidatedPorosityReport& c) {
  Json j = Json::object();
  j["active"] = c.active;
  if (!c.active) {
    j["message"] = "porosity_target_state = packed: the porosity target is the packing's";
    return j;
  }
  j["reached"] = c.reached;
  j["target"] = c.target;
  j["tolerance"] = c.tolerance;
  j["depth_m"] = c.depth_m;
  j["porosity"] = c.porosity;
  j["message"] = c.message;
  Json tr = Json::array();
  for (const dem::ConsolidatedPorosityTrial& t : c.trials) {
    Json x = Json::object();
    x["packing_target"] = t.packing_target;
    x["packed_porosity"] = t.packed_porosity;
    x["packing_reached"] = t.packing_reached;
    x["consolidated_porosity"] = t.consolidated_porosity;
    x["consolidated"] = t.consolidated;
    x["steps"] = static_cast<long>(t.steps);
    tr.push_back(x);
  }
  j["trials"] = tr;
  return j;
}

void log_consolidated_porosity(const dem::ConsolidatedPorosityReport& c) {
  if (!c.active) return;
  for (std::size_t k = 0; k < c.trials.size(); ++k) {
    const dem::ConsolidatedPorosityTrial& t = c.trials[k];
    DB_INFO("consolidated porosity control: packing " << k + 1 << " of " << c.trials.size() << ": target "
                                                      << t.packing_target << ", packed " << t.packed_porosity
                                                      << (t.packing_reached ? "" : " (packing target NOT reached)")
                                                      << ", consolidated at " << c.depth_m << " m "
                                                      << t.consolidated_porosity);
  }
  if (c.reached) DB_INFO("consolidated porosity control: " << c.message);
  else DB_WARN("consolidated porosity control: " << c.message);
}

namespace {

bool has(const fs::path& dir, const std::string& name) {
  std::error_code ec;
  return fs::exists(dir / name, ec);
}

/// The number after "key": in a JSON text written by core/table_writer (NaN if absent).
double json_number(const std::string& text, const std::string& key) {
  const std::string k = "\"" + key + "\"";
  const std::size_t at = text.find(k);
  if (at == std::string::npos) return std::nan("");
  const std::size_t colon = text.find(':', at + k.size());
  return colon == std::string::npos ? std::nan("") : std::strtod(text.c_str() + colon + 1, nullptr);
}

std::string label_kPa(double p) {
  char b[32];
  std::snprintf(b, sizeof b, "%gkPa", p / 1e3);
  return b;
}
std::string label_m(double h) {
  char b[32];
  std::snprintf(b, sizeof b, "depth_%gm", h);
  return b;
}

std::string triaxial_rows_csv(const dem::TriaxialResult& r) {
  CsvTable t({"axial_strain", "volumetric_strain", "deviator_Pa", "sigma1_Pa", "sigma3_Pa", "porosity",
              "ufr", "inertial_number"});
  for (const auto& w : r.rows)
    t.add_row({w.axial_strain, w.volumetric_strain, w.deviator_Pa, w.sigma1_Pa, w.sigma3_Pa, w.porosity,
               w.ufr, w.inertial_number});
  return t.str();
}

int triaxial_body(const CellCaseSpec& spec, const OutputDir& out, const RunOptions& options, Json& summary) {
  const bool quiet = options.quiet;
  const fs::path dir = out.path();
  const dem::TriaxialSpec& t = spec.triaxial;
  // Every saved object is framed (core/blob) with the hash of the resolved cell case.
  const std::uint64_t hash = blob::case_hash({resolved_cell_case_toml(spec)});
  // packing version 2: the porosity search compacts at dem::kPackingDtFactor (a version-1
  // packing was compacted at the spec's dt_factor and is refused on resume)
  const blob::Expect pk_frame{blob::Kind::kPacking, 2, hash}, res_frame{blob::Kind::kTriaxialResult, 1, hash};
  dem::TriaxialPacking pk;
  if (options.resume && has(dir, "packing.bin")) {
    pk = triaxial_packing_from_blob(blob::read_file(dir / "packing.bin", pk_frame));
    DB_INFO("packing read back: " << pk.r.size() << " grains");
  } else {
    DB_INFO("packing: radius expansion in a " << t.size_m << " m cube, porosity target " << t.porosity);
    pk = dem::make_triaxial_packing(t, spec.seed);
    out.write("packing.bin", blob::seal(pk_frame, triaxial_packing_to_blob(pk)));
    DB_INFO("packing: " << pk.r.size() << " grains, " << pk.steps << " steps, " << pk.wall_s << " s");
  }
  log_porosity_control(pk.control);
  summary["particles"] = static_cast<long>(pk.r.size());
  summary["packing_wall_s"] = pk.wall_s;
  summary["packing_porosity"] = pk.porosity;
  summary["porosity_control"] = porosity_control_json(pk.control);
  Progress prog("triaxial test", static_cast<long>(t.confining_Pa.size()), quiet);
  CsvTable sum({"confining_Pa", "kn_N_m", "friction", "porosity_consolidated", "consolidated",
                "initial_modulus_Pa", "modulus_window_strain", "peak_deviator_Pa", "peak_axial_strain",
                "peak_friction_angle_deg", "strain_rate_1_s", "particles", "steps", "wall_s"});
  Json tests = Json::array();
  int rc = exit_code::kOk;
  std::vector<double> ps, ks;
  for (std::size_t i = 0; i < t.confining_Pa.size(); ++i) {
    const std::string tag = label_kPa(t.confining_Pa[i]);
    dem::TriaxialResult r;
    if (options.resume && has(dir, "test_" + tag + ".bin")) {
      r = triaxial_result_from_blob(blob::read_file(dir / ("test_" + tag + ".bin"), res_frame));
    } else {
      const double fr = t.friction >= 0 ? t.friction : t.gravel.friction;
      r = dem::run_triaxial(t, pk, i, t.kn_at(i), fr, [&](double x, const std::string& s) {
        prog.update(static_cast<long>(i), tag + " " + s + " (" + std::to_string(int(100 * x)) + " %)");
      });
      if (!r.step.ok()) {
        DB_WARN("test at " << tag << " stopped: " << r.step.cause);
        rc = exit_code::kNumericalFault;
      }
      out.write("test_" + tag + ".bin", blob::seal(res_frame, triaxial_result_to_blob(r)));
    }
    out.write("triaxial_" + tag + ".csv", triaxial_rows_csv(r));
    sum.add_row({r.confining_Pa, r.kn_N_m, r.friction, r.porosity_consolidated, double(r.consolidated),
                 r.initial_modulus_Pa, t.modulus_strain, r.peak_deviator_Pa, r.peak_axial_strain,
                 r.peak_friction_angle_deg, r.strain_rate_1_s, double(r.particles), double(r.steps), r.wall_s});
    Json j = Json::object();
    j["confining_Pa"] = r.confining_Pa;
    j["kn_N_m"] = r.kn_N_m;
    j["friction"] = r.friction;
    j["porosity_consolidated"] = r.porosity_consolidated;
    j["consolidated"] = r.consolidated;
    j["initial_modulus_Pa"] = r.initial_modulus_Pa;
    j["secant_modulus_50_Pa"] = dem::secant_modulus_50(r);
    j["modulus_window"] = "least-squares slope of q(eps_a) for 0 <= eps_a <= " + format_double(t.modulus_strain);
    j["peak_deviator_Pa"] = r.peak_deviator_Pa;
    j["peak_axial_strain"] = r.peak_axial_strain;
    j["peak_friction_angle_deg"] = r.peak_friction_angle_deg;
    j["strain_rate_1_s"] = r.strain_rate_1_s;
    j["wall_s"] = r.wall_s;
    tests.push_back(j);
    ps.push_back(r.confining_Pa);
    ks.push_back(r.kn_N_m);
    DB_INFO(tag << ": porosity " << r.porosity_consolidated << ", E_i " << r.initial_modulus_Pa << " Pa, q_peak "
                << r.peak_deviator_Pa << " Pa at eps_a " << r.peak_axial_strain << ", " << r.wall_s << " s");
    prog.update(static_cast<long>(i + 1), tag + " done");
    if (interrupt_requested()) {
      rc = exit_code::kInterrupted;
      break;
    }
  }
  prog.finish();
  out.write("summary.csv", sum.str());
  summary["tests"] = tests;
  if (ps.size() >= 2) {
    double k0 = 0;
    summary["eq2_exponent_a_of_inputs"] = dem::fit_eq2_exponent(ps, ks, &k0);
  }
  if (spec.calibration.enabled && rc == exit_code::kOk) {
    std::vector<dem::CalibrationTarget> tg;
    for (std::size_t i = 0; i < t.confining_Pa.size(); ++i)
      tg.push_back({t.confining_Pa[i], spec.calibration.target_modulus_Pa[i],
                    spec.calibration.target_peak_deviator_Pa.empty() ? 0.0 : spec.calibration.target_peak_deviator_Pa[i]});
    Progress cp("calibration", 1000, quiet);
    dem::CalibrationResult cal = dem::calibrate_triaxial(
        t, pk, tg, spec.calibration.control,
        [&](double x, const std::string& s) { cp.update(static_cast<long>(1000 * x), s); });
    cp.finish();
    const bool e50 = spec.calibration.control.modulus == dem::ModulusMeasure::kSecant50;
    CsvTable ct({"confining_Pa", "iteration", "kn_N_m", "friction", "rolling_friction",
                 e50 ? "secant_modulus_50_Pa" : "initial_modulus_Pa", "peak_deviator_Pa", "peak_friction_angle_deg",
                 "target_modulus_Pa", "target_peak_deviator_Pa"});
    Json cj = Json::array();
    for (const auto& pt : cal.points) {
      for (std::size_t k = 0; k < pt.history.size(); ++k)
        ct.add_row({pt.target.confining_Pa, double(k + 1), pt.history[k][0], pt.history[k][1], pt.history[k][2],
                    pt.history[k][3], pt.history[k][4], pt.history[k][5], pt.target.initial_modulus_Pa,
                    pt.target.peak_deviator_Pa});
      Json j = Json::object();
      j["confining_Pa"] = pt.target.confining_Pa;
      j["kn_N_m"] = pt.kn_N_m;
      j["friction"] = pt.friction;
      j["rolling_friction"] = pt.rolling_friction;
      j["modulus_residual"] = pt.modulus_residual;
      j["peak_residual"] = pt.peak_residual;
      j["peak_friction_angle_deg"] = pt.last.peak_friction_angle_deg;
      j["peak_axial_strain"] = pt.last.peak_axial_strain;
      j["porosity_consolidated"] = pt.last.porosity_consolidated;
      j["adjusted"] = to_string(spec.calibration.control.adjust);
      j["modulus"] = e50 ? "secant_50" : "initial";
      j["modulus_Pa"] = dem::modulus_of(pt.last, spec.calibration.control.modulus);
      j["target_modulus_Pa"] = pt.target.initial_modulus_Pa;
      j["target_peak_deviator_Pa"] = pt.target.peak_deviator_Pa;
      j["peak_deviator_Pa"] = pt.last.peak_deviator_Pa;
      j["outcome"] = to_string(pt.outcome);
      if (pt.outcome == dem::CalibrationOutcome::kAboveReach || pt.outcome == dem::CalibrationOutcome::kBelowReach) {
        j["reach_peak_friction_angle_deg"] = pt.reach_phi_deg;
        DB_WARN("calibration at " << pt.target.confining_Pa << " Pa: the target peak is "
                                  << (pt.outcome == dem::CalibrationOutcome::kAboveReach ? "above" : "below")
                                  << " the reach of the contact model (phi_peak " << pt.reach_phi_deg
                                  << " deg at the bound f = " << pt.friction << ", mu_r = " << pt.rolling_friction << ")");
      }
      j["converged"] = pt.converged;
      j["iterations"] = pt.iterations;
      cj.push_back(j);
    }
    out.write("calibration.csv", ct.str());
    summary["calibration"] = cj;
    summary["calibrated_eq2_exponent_a"] = cal.exponent_a;
    summary["calibrated_k_at_100kPa_N_m"] = cal.k0_N_m;
    DB_INFO("calibration: fitted Eq 2 exponent a = " << cal.exponent_a);
  }
  if (options.plots && rc == exit_code::kOk) run_plot_script("plot_cells.py", dir);
  return rc;
}

// ---- py-cell ----------------------------------------------------------------------------------

std::string curve_csv(const std::vector<CurveRow>& rows) {
  CsvTable t({"y_m", "p_N_m", "p_mean_N_m", "inertial_number", "ufr", "sigma_top_Pa", "steps", "wall_s"});
  for (const CurveRow& r : rows) t.add_row({r.y, r.p, r.p_mean, r.inertial, r.ufr, r.sigma_top, r.steps, r.wall_s});
  return t.str();
}

int py_cell_body(const CellCaseSpec& spec, const OutputDir& out, const RunOptions& options, Json& summary) {
  const bool quiet = options.quiet;
  const fs::path dir = out.path();
  const auto& P = spec.push;
  const std::uint64_t hash = blob::case_hash({resolved_cell_case_toml(spec)});
  // version 2: the DEM engine states inside are core/blob payloads (dem::kEngineStateVersion 10);
  // 3: with the grains' stiffness factors (dem::kEngineStateVersion 11)
  const blob::Expect pk_frame{blob::Kind::kPacking, 1, hash}, st_frame{blob::Kind::kPyCellCurve, 3, hash};
  // The cell cache (coupling/cells/cell_cache.hpp): the packing, each depth's consolidated
  // cell and its pushed curve are taken from it when it holds them and added when made; the
  // outputs are those of a run without it, bit for bit.
  const auto cache = std::make_shared<const CellCache>(
      options.cache_dir.empty() ? nullptr : std::make_shared<const cache::Store>(options.cache_dir));
  std::shared_ptr<const dem::CellPacking> pkp;
  if (has(dir, "packing.bin")) {
    pkp = std::make_shared<const dem::CellPacking>(
        dem::packing_from_blob(blob::read_file(dir / "packing.bin", pk_frame)));
    DB_INFO("packing read back: " << pkp->r.size() << " grains, porosity " << pkp->porosity);
  } else {
    DB_INFO("packing: radius expansion, porosity target " << spec.cell.porosity << ", isotropic "
                                                         << spec.cell.packing_stress_Pa << " Pa");
    // a packing for the consolidated target is made for the (one) depth
    const dem::PileCellSpec pc = spec.cell.at_depth(spec.depths_m.front());
    pkp = cached_packing(*cache, pc, spec.seed);
    out.write("packing.bin", blob::seal(pk_frame, dem::packing_to_blob(*pkp)));
    DB_INFO("packing: " << pkp->r.size() << " grains, porosity " << pkp->porosity << ", " << pkp->steps
                        << " steps, " << pkp->wall_s << " s, converged " << pkp->converged);
  }
  const dem::CellPacking& pk = *pkp;
  Json pj = Json::object();
  pj["particles"] = static_cast<long>(pk.r.size());
  pj["porosity"] = pk.porosity;
  pj["stress_Pa"] = pk.stress_Pa;
  pj["converged"] = pk.converged;
  pj["steps"] = static_cast<long>(pk.steps);
  pj["wall_s"] = pk.wall_s;
  pj["porosity_control"] = porosity_control_json(pk.control);
  log_porosity_control(pk.control);
  pj["consolidated_porosity_control"] = consolidated_porosity_json(pk.consolidated_control);
  log_consolidated_porosity(pk.consolidated_control);
  summary["packing"] = pj;
  // the porosity target met (the packing's, or the consolidated cell's): false is said, never hidden
  summary["porosity_target_reached"] = packing_target_reached(pk);
  const int n_samples = static_cast<int>(std::llround(std::ceil(P.y_max_m / P.sample_every_m - 1e-9)));
  // [gravel] size_correction (A21): the cell is pushed as it is and its curve mapped at the
  // output, p -> b p, y -> y b / a (coupling/cells/size_correction.hpp). K, p_u and the Eq 5a fit
  // are measured on the cell's own curve (its windows) and mapped, K -> a K, p_u -> b p_u: the
  // same numbers as measuring the mapped curve over the mapped windows (exact for Eq 5a).
  // The checkpoint keeps the cell's rows.
  const SizeCorrection sc = size_correction(spec.size_correction, spec.cell.gravel, spec.cell.grain_multiplier);
  {
    Json j = Json::object();
    j["law"] = to_string(sc.law);
    j["K_factor_a"] = sc.a;
    j["p_u_factor_b"] = sc.b;
    j["definition"] = sc.law == SizeCorrectionLaw::kEq3
                          ? "seed Eq 3 (dense branch) at the mean sieve size d and at grain_multiplier x d: a = beta(d) / "
                            "beta(s d), b = mu(d) / mu(s d); every p (p0 too), p_u, K and E0 below and in curve.csv is "
                            "mapped p -> b p, y -> y b / a (K -> a K, p_u -> b p_u); K and p_u are measured on the cell's "
                            "curve over its windows (0 < y <= k_window_m, the band ending at y_max_m), which are x b / a "
                            "on the mapped curve"
                          : "none: the cell's curve as measured";
    summary["size_correction"] = j;
  }
  Progress prog("p-y sample", static_cast<long>(n_samples * spec.depths_m.size()), quiet);
  CsvTable sum({"depth_m", "sigma_v_Pa", "mean_stress_Pa", "kn_N_m", "dt_s", "particles", "porosity",
                "k0_measured", "velocity_m_s", "inertial_bound", "inertial_max_measured", "K_slope_N_m2",
                "K_window_m", "p_u_N_m", "p_u_band_m", "E0_tanh_N_m2", "E0_tanh_se_N_m2", "p_u_tanh_N_m",
                "p_u_tanh_se_N_m", "tanh_rms_N_m", "fitted_porosity", "fitted_E0_N_m2", "fitted_p_u_N_m",
                "fitted_p_at_y_max_N_m", "p0_N_m", "p0_noise_sigma_N_m", "consolidated",
                "consolidation_steps", "push_steps", "wall_s", "samples", "samples_requested",
                "curve_complete", "inertial_flagged_samples"});
  Json depths = Json::array();
  int rc = exit_code::kOk;
  std::string stop_reason_all;
  for (std::size_t di = 0; di < spec.depths_m.size() && rc == exit_code::kOk; ++di) {
    dem::PileCellSpec cs = spec.cell.at_depth(spec.depths_m[di]);
    const std::string dname = label_m(cs.depth_m);
    if (di > 0 && interrupt_requested()) {
      stop_reason_all = interrupt_reason() + ": before " + dname + "; --resume " + dir.string() + " continues there";
      DB_WARN(stop_reason_all);
      rc = exit_code::kInterrupted;
      break;
    }
    fs::create_directories(dir / dname / "vtk");
    OutputDir dout(dir / dname);
    std::vector<CurveRow> rows;
    int inertial_flagged = 0;  // samples above the quasi-static bound (this run's samples)
    double wall0 = 0;
    const auto t0 = std::chrono::steady_clock::now();
    // The depth's cell: restored from its checkpoint on --resume, else through the cache
    // (served points need no DEM cell; `real()` makes it when a snapshot or a checkpoint needs it).
    std::unique_ptr<dem::PileSegmentCell> cell;
    std::optional<CachedCell> cached;
    auto real = [&]() -> dem::PileSegmentCell& { return cell ? *cell : cached->cell(); };
    dem::CellMonitors m0;
    dem::CellMonitors mi;
    bool consolidated = false;
    std::int64_t consolidation_steps = 0;
    double p0 = 0.0, p0_noise = 0.0;
    // Porosity and K0 of the consolidated state (before the push): read back on --resume, so
    // that a resumed run reports the same numbers as an uninterrupted one.
    double porosity0 = 0.0, k0_0 = 0.0;
    bool done_before = false;
    if (options.resume && has(dir, dname + "/checkpoint.bin")) {
      std::string cell_blob;
      const fs::path ck = dir / dname / "checkpoint.bin";
      try {
        py_cell_state_from_blob(blob::read_file(ck, st_frame), &cell_blob, &rows, &wall0);
        cell = std::make_unique<dem::PileSegmentCell>(dem::PileSegmentCell::from_checkpoint(cs, cell_blob));
        check_py_cell_rows(rows, *cell, P.sample_every_m, P.y_max_m, n_samples);
      } catch (const UserError& e) {
        // name the file, keep it, and say so in the summary (never a result presented as complete)
        const std::string msg = "cannot resume from " + ck.string() + ": " + e.what() +
                                " (the file is left as it is; remove it to redo " + dname +
                                " from its consolidated start)";
        summary["status_reason"] = msg;
        summary["exit_code"] = exit_code::kIo;
        out.write("summary.json", summary.dump());
        throw UserError(msg, exit_code::kIo);
      }
      done_before = static_cast<int>(rows.size()) >= n_samples;
      DB_INFO(dname << ": resumed at sample " << rows.size() << " of " << n_samples);
      if (has(dir, dname + "/initial.json")) {
        const std::string ij = read_file(dir / dname / "initial.json");
        p0 = json_number(ij, "p0_N_m");
        p0_noise = json_number(ij, "p0_noise_sigma_N_m");
        porosity0 = json_number(ij, "porosity");
        k0_0 = json_number(ij, "k0_measured");
      }
    } else {
      try {
        cached.emplace(cache, cs, spec.seed, P.control, py_cell_family(P.sample_every_m),
                       [pkp](double) { return pkp; });
        cached->start();  // consolidated (or served): polls the stop hook
      } catch (const UserError& e) {
        if (e.exit_code() != exit_code::kInterrupted || di == 0) throw;
        // the earlier depths are complete: their rows stay in summary.csv
        stop_reason_all = interrupt_reason() + ": " + e.what() + " of " + dname + "; --resume " + dir.string() +
                          " continues there";
        DB_WARN(stop_reason_all);
        rc = exit_code::kInterrupted;
        break;
      }
      const CellStart& s0 = cached->start();
      m0 = s0.monitors;
      mi = m0;
      p0 = s0.p0_N_m;
      p0_noise = s0.p0_noise_N_m;
      porosity0 = m0.porosity;
      k0_0 = m0.k0_measured;
      consolidated = s0.consolidated;
      consolidation_steps = s0.consolidation_steps;
      Json ij = Json::object();
      ij["sigma_v_target_Pa"] = m0.sigma_v_target_Pa;
      ij["sigma_top_Pa"] = m0.sigma_top_Pa;
      ij["k0_measured"] = m0.k0_measured;
      ij["porosity"] = m0.porosity;
      ij["p0_N_m"] = p0;  // residual at y = 0, removed from every p below
      ij["p0_noise_sigma_N_m"] = p0_noise;
      ij["pile_servo"] = cs.pile_servo;
      ij["pile_rest_x_m"] = s0.pile_rest_x_m;
      ij["pile_force_error"] = s0.pile_force_error;
      ij["consolidated"] = consolidated;
      ij["consolidation_steps"] = static_cast<long>(consolidation_steps);
      dout.write("initial.json", ij.dump());
      if (spec.output.vtk)  // a snapshot needs the DEM cell: at y = 0 a restored copy when served
        cached->with_start_cell([&](const dem::PileSegmentCell& c) {
          dout.write("vtk/particles_0000.vtu", dem::vtu_particles(c.engine()));
          dout.write("vtk/contacts_0000.vtu", dem::vtu_contacts(c.engine()));
        });
      DB_INFO(dname << ": consolidated (" << consolidated << ") sigma_top " << m0.sigma_top_Pa << " Pa, K0 "
                    << m0.k0_measured << ", porosity " << m0.porosity << ", kn " << m0.kn_N_m << " N/m, dt "
                    << m0.dt_s << " s, p0 " << p0 << " N/m (noise sigma " << p0_noise << "; removed from p)"
                    << (cached->start_source() == "made" ? "" : " [cell cache: " + cached->start_source() + "]"));
    }
    if (cell) {
      mi = cell->monitors();
      consolidated = cell->consolidation().converged;
      consolidation_steps = cell->consolidation().steps;
    }
    const double v = P.control.velocity_m_s > 0
                         ? P.control.velocity_m_s
                         : dem::PileSegmentCell::velocity_for_inertial_number(cs, P.control.inertial_number_max);
    std::int64_t push_steps = rows.empty() ? 0 : static_cast<std::int64_t>(rows.back().steps);
    // The hybrid's quasi-static rule (coupling/dem_cell check_push): a sample whose push ends
    // with an engine-measured inertial number above inertial_flag_factor x inertial_number_max
    // is flagged, and so is the curve.
    DemCellOptions qs;
    qs.push = P.control;
    std::string stop_reason;
    int saved = static_cast<int>(rows.size());  // samples in the depth's checkpoint
    bool push_cut = false;
    for (int k = static_cast<int>(rows.size()) + 1; k <= n_samples; ++k) {
      const double y = std::min(P.y_max_m, k * P.sample_every_m);
      dem::PushReport r;
      double sigma_top = 0;
      try {
        if (cell) {
          r = cell->push_to(y, P.control);  // polls the stop hook every 200 steps
          sigma_top = cell->engine().planes()[1].normal_stress();
        } else {  // served from the cached curve, or pushed
          dem::StepReport fault;
          const CellPoint pt = cached->advance(y, &fault);
          r = pt.report();
          if (!fault.ok()) r.step = fault;
          sigma_top = pt.after.sigma_top_Pa;
        }
      } catch (const UserError& e) {
        if (e.exit_code() != exit_code::kInterrupted) throw;
        push_cut = true;  // the cell is mid-push: nothing of it goes to the cache
        stop_reason = interrupt_reason() + ": " + e.what() + " of sample " + std::to_string(k) + " of " + dname +
                      " (--resume " + dir.string() + " continues from sample " + std::to_string(saved + 1) + ")";
        DB_WARN(stop_reason);
        rc = exit_code::kInterrupted;
        break;
      }
      if (!r.ok()) {
        stop_reason = dname + ": push stopped at y = " + format_double(r.y_m) + " m: " + r.step.cause;
        DB_WARN(stop_reason);
        rc = exit_code::kNumericalFault;
        break;
      }
      if (const QuasiStaticCheck q = check_push(r, qs); q.status == Status::kRecoverable) {
        if (inertial_flagged++ == 0) DB_WARN(dname << ": sample " << k << " " << q.message);
      }
      push_steps += r.steps;
      const double wall = wall0 + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rows.push_back({r.y_m, r.p_N_m, r.p_mean_N_m, r.inertial_number, r.ufr, sigma_top, double(push_steps), wall});
      const bool last = k == n_samples;
      if (spec.output.vtk && (last || (spec.output.vtk_every > 0 && k % spec.output.vtk_every == 0))) {
        char nm[64];
        std::snprintf(nm, sizeof nm, "%04d", k);
        dout.write(std::string("vtk/particles_") + nm + ".vtu", dem::vtu_particles(real().engine()));
        dout.write(std::string("vtk/contacts_") + nm + ".vtu", dem::vtu_contacts(real().engine()));
      }
      // A served point has no DEM cell behind it: the checkpoint is written where the cell
      // exists or is the cached end state (cheap to restore); a run that stops among served
      // points redoes them from the cache on --resume.
      const bool can_save = cell || cached->materialized() || cached->points().size() == cached->cached_points();
      if (can_save && (last || interrupt_requested() || (P.checkpoint_every > 0 && k % P.checkpoint_every == 0))) {
        dout.write("checkpoint.bin", blob::seal(st_frame, py_cell_state_to_blob(real().checkpoint(), rows, wall)));
        saved = k;
      }
      prog.update(static_cast<long>(di * n_samples + k),
                  dname + " y " + format_double(std::round(r.y_m * 1e4) / 1e4) + " m, p " +
                      std::to_string(static_cast<long>(r.p_mean_N_m)) + " N/m, I " + std::to_string(r.inertial_number));
      if (interrupt_requested() && k < n_samples) {
        stop_reason = interrupt_reason() + ": after sample " + std::to_string(k) + " of " + std::to_string(n_samples) +
                      " of " + dname + (saved == k ? "; checkpoint written" : "") + "; continue with --resume " +
                      dir.string();
        DB_WARN(stop_reason);
        rc = exit_code::kInterrupted;
        break;
      }
    }
    (void)done_before;
    if (cached && !push_cut) cached->publish();  // the curve pushed so far, for later runs
    // A truncated curve (interrupted, or a push that failed) gives no K, p_u or fit: its rows
    // are written, its summary values are empty and it is marked incomplete.
    const bool curve_complete = static_cast<int>(rows.size()) >= n_samples;
    if (inertial_flagged > 0)
      DB_WARN(dname << ": " << inertial_flagged << " sample(s) pushed above " << qs.inertial_flag_factor
                    << " x inertial_number_max = " << qs.inertial_flag_factor * P.control.inertial_number_max
                    << " (engine-measured inertial number): the curve is not quasi-static there");
    if (sc.identity()) {
      dout.write("curve.csv", curve_csv(rows));
    } else {
      std::vector<CurveRow> mapped = rows;
      for (CurveRow& r : mapped) r.y = sc.true_y(r.y), r.p = sc.true_p(r.p), r.p_mean = sc.true_p(r.p_mean);
      dout.write("curve.csv", curve_csv(mapped));
    }
    std::vector<double> ys, pm;
    double imax = 0;
    for (const CurveRow& r : rows) {
      ys.push_back(r.y);
      pm.push_back(r.p_mean);
      imax = std::max(imax, r.inertial);
    }
    const double nan0 = std::numeric_limits<double>::quiet_NaN();
    const double K = curve_complete ? sc.a * dem::initial_slope(ys, pm, P.k_window_m) : nan0;
    const double pu = curve_complete ? sc.true_p(dem::ultimate_resistance(ys, pm, P.y_max_m, P.pu_band_m)) : nan0;
    dem::TanhFit tf = curve_complete ? dem::fit_tanh_curve(ys, pm) : dem::TanhFit{};
    if (!sc.identity()) {
      tf.E0_N_m2 *= sc.a, tf.E0_se *= sc.a;
      tf.pu_N_m = sc.true_p(tf.pu_N_m), tf.pu_se = sc.true_p(tf.pu_se), tf.rms_N_m = sc.true_p(tf.rms_N_m);
      p0 = sc.true_p(p0), p0_noise = sc.true_p(p0_noise);
    }
    // the fitted equations at this cell's consolidated porosity (like with like), and at the
    // packing's porosity: the band the comparison would move in with the porosity reading
    const auto fit_c = fitted_curve_of_cell(cs, porosity0);
    const auto fit_p = fitted_curve_of_cell(cs, pk.porosity);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (fit_c && fit_p) {
      CsvTable ft({"y_m", "p_fitted_consolidated_N_m", "p_fitted_packing_N_m"});
      for (int k = 0; k <= 100; ++k) {
        const double y = P.y_max_m * k / 100.0;
        ft.add_row({y, beam::py::backbone(*fit_c, y).p, beam::py::backbone(*fit_p, y).p});
      }
      dout.write("fitted.csv", ft.str());
    }
    const double wall = rows.empty() ? 0.0 : rows.back().wall_s;
    sum.add_row({cs.depth_m, cs.vertical_stress_Pa(), cs.mean_stress_Pa(), mi.kn_N_m, mi.dt_s, double(mi.particles),
                 porosity0, k0_0, v, P.control.inertial_number_max, imax, K, P.k_window_m, pu, P.pu_band_m,
                 tf.converged ? tf.E0_N_m2 : nan, tf.converged ? tf.E0_se : nan,
                 tf.converged ? tf.pu_N_m : nan, tf.converged ? tf.pu_se : nan, tf.converged ? tf.rms_N_m : nan,
                 porosity0, fit_c ? fit_c->E0_N_m2 : nan, fit_c ? fit_c->p_u_N_m : nan,
                 fit_c ? beam::py::backbone(*fit_c, P.y_max_m).p : nan,
                 p0, p0_noise,
                 double(consolidated), double(consolidation_steps), double(push_steps), wall,
                 double(rows.size()), double(n_samples), double(curve_complete), double(inertial_flagged)});
    Json dj = Json::object();
    dj["depth_m"] = cs.depth_m;
    dj["sigma_v_Pa"] = cs.vertical_stress_Pa();
    dj["mean_stress_Pa"] = cs.mean_stress_Pa();
    dj["kn_N_m"] = mi.kn_N_m;
    dj["velocity_m_s"] = v;
    dj["inertial_bound"] = P.control.inertial_number_max;
    dj["inertial_max_measured"] = imax;
    dj["curve_complete"] = curve_complete;
    dj["samples_requested"] = n_samples;
    dj["inertial_bound_exceeded"] = inertial_flagged > 0;
    dj["inertial_flagged_samples"] = inertial_flagged;
    dj["inertial_flag_rule"] = "a sample's push ends with an engine-measured inertial number above " +
                               format_double(qs.inertial_flag_factor) + " x inertial_number_max";
    dj["K_slope_N_m2"] = curve_complete ? Json(K) : Json();
    dj["K_window"] = "least squares through the origin of p_mean for 0 < y <= " + format_double(P.k_window_m) + " m";
    dj["p_u_N_m"] = curve_complete ? Json(pu) : Json();
    dj["p0_N_m"] = p0;
    dj["p0_noise_sigma_N_m"] = p0_noise;
    if (tf.converged) {
      Json t = Json::object();
      t["E0_N_m2"] = tf.E0_N_m2, t["E0_se_N_m2"] = tf.E0_se;
      t["p_u_N_m"] = tf.pu_N_m, t["p_u_se_N_m"] = tf.pu_se;
      t["rms_N_m"] = tf.rms_N_m, t["samples"] = tf.samples;
      t["definition"] = "seed Eq 5a p = p_u tanh(E0 y / p_u) fitted to the whole curve (p_mean, p0 removed)";
      dj["eq5a_fit"] = t;
    }
    if (fit_c && fit_p) {
      Json t = Json::object();
      t["porosity_consolidated"] = porosity0, t["porosity_packing"] = pk.porosity;
      t["E0_N_m2"] = fit_c->E0_N_m2, t["p_u_N_m"] = fit_c->p_u_N_m;
      t["E0_packing_N_m2"] = fit_p->E0_N_m2, t["p_u_packing_N_m"] = fit_p->p_u_N_m;
      t["definition"] = "the seed's fitted Eq 5a-8 for this gravel, depth, stress and diameter at the cell's consolidated porosity (packing porosity: the band)";
      dj["fitted"] = t;
    }
    dj["p_u_definition"] = "mean p_mean for y_max - " + format_double(P.pu_band_m) + " <= y <= y_max (seed: p at 0.1 m)";
    dj["samples"] = static_cast<long>(rows.size());
    dj["wall_s"] = wall;
    depths.push_back(dj);
    if (!stop_reason.empty()) stop_reason_all = stop_reason;
    DB_INFO(dname << ": K " << K << " N/m2 (0 < y <= " << P.k_window_m << " m), p_u " << pu << " N/m, I max "
                  << imax << " (bound " << P.control.inertial_number_max << "), " << wall << " s");
  }
  prog.finish();
  out.write("summary.csv", sum.str());
  summary["depths"] = depths;
  summary["cell_cache"] = cell_cache_summary(*cache, options.cache_dir);
  if (!stop_reason_all.empty()) summary["status_reason"] = stop_reason_all;
  if (options.plots && rc == exit_code::kOk) run_plot_script("plot_cells.py", dir);
  return rc;
}

/// Runs a cell command with its preparation phases interruptible: SIGINT / SIGTERM stop a
/// packing or a consolidation within a few hundred steps (dem::set_preparation_stop_hook),
/// instead of after it (a paper-fidelity packing takes minutes), and each trial of the porosity
/// search is logged as it ends. On a stop summary.json says why (never "complete"), the saved
/// packing (if any) is kept for --resume, and the exit code is 6.
int run_interruptible(const CellCaseSpec& spec, const OutputDir& out, const RunOptions& options,
                      const char* kind, Json* summary_in,
                      int (*body)(const CellCaseSpec&, const OutputDir&, const RunOptions&, Json&)) {
  Json local = Json::object();
  Json& summary = summary_in ? *summary_in : local;
  summary["case"] = spec.name;
  summary["kind"] = kind;
  summary["status"] = "incomplete";
  // stresses beyond the gravel's range and thin segments (coupling/schema/limits.hpp): warned, never silent
  Json warnings = Json::array();
  if (spec.kind == CellCaseKind::kPyCell)
    for (const std::string& w : cell_warnings(spec.cell, spec.depths_m)) {
      DB_WARN(w);
      warnings.push_back(w);
    }
  summary["warnings"] = warnings;
  out.write("summary.json", summary.dump());
  const fs::path dir = out.path();
  struct HookGuard {
    HookGuard() {
      dem::set_preparation_stop_hook(&interrupt_requested);
      dem::set_porosity_trial_observer([](const dem::PorosityTrial& t, int k) {
        DB_INFO("porosity trial " << k + 1 << (t.coarse ? " (coarse cell)" : "") << ": x " << t.parameter << ", compaction friction " << t.friction
                                  << ", growth porosity " << t.generation_porosity << " -> porosity "
                                  << t.porosity << " (" << t.steps << " steps, converged " << t.converged << ")");
      });
    }
    ~HookGuard() {
      dem::set_preparation_stop_hook(nullptr);
      dem::set_porosity_trial_observer(nullptr);
    }
  } guard;
  try {
    return body(spec, out, options, summary);
  } catch (const UserError& e) {
    if (e.exit_code() != exit_code::kInterrupted) throw;
    const std::string reason =
        interrupt_reason() + ": " + e.what() +
        (has(dir, "packing.bin") ? "; --resume " + dir.string() + " continues from the saved packing"
                              : "; the packing was not finished (run the case again)");
    summary["status_reason"] = reason;
    summary["exit_code"] = exit_code::kInterrupted;
    out.write("summary.json", summary.dump());
    DB_WARN(reason);
    return exit_code::kInterrupted;
  }
}

}  // namespace

int run_triaxial_job(const CellCaseSpec& spec, const OutputDir& out, const RunOptions& options, Json* summary) {
  return run_interruptible(spec, out, options, "triaxial", summary, &triaxial_body);
}

int run_py_cell_job(const CellCaseSpec& spec, const OutputDir& out, const RunOptions& options, Json* summary) {
  return run_interruptible(spec, out, options, "py_cell", summary, &py_cell_body);
}

}  // namespace dembeam::coupling
