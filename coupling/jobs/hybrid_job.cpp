// Hybrid run driver (coupling/jobs/hybrid_job.hpp).
#include "coupling/jobs/hybrid_job.hpp"
#include "coupling/schema/limits.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>


#include "beam/pile_analysis.hpp"
#include "beam/pile_mesh.hpp"
#include "beam/py/factory.hpp"
#include "beam/py/py_curve.hpp"
#include "coupling/cells/nested_parallel.hpp"
#include "core/blob.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/interrupt.hpp"
#include "core/log.hpp"
#include "core/plot_script.hpp"
#include "core/run_frame.hpp"
#include "coupling/cells/cell_cache.hpp"
#include "coupling/cells/fitted_reference.hpp"
#include "coupling/cells/mpi_ranks.hpp"
#include "coupling/jobs/pile_tables.hpp"
#ifdef DEMBEAM_HAVE_MPI
#include "coupling/cells/mpi_cell_executor.hpp"
#include "coupling/schemes/mpi_curve_host.hpp"
#endif

namespace dembeam::coupling {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Fitted p at depth z, diameter D and deflection y (virgin backbone) [N/m].
double fitted_p(const beam::py::SoilProfile& soil, double z, double D, double y) {
  if (beam::py::find_layer(soil, z) < 0) return 0.0;
  return beam::py::backbone(beam::py::make_curve(soil, z, D), y).p;
}

double k0_estimate(const beam::py::SoilProfile& soil, double z, double D) {
  auto s = beam::py::make_spring(soil, z, D);
  double k = s ? s->initial_stiffness() : 0.0;
  if (!(k > 0.0)) {  // no fitted resistance here (Eq 6 offset): the stiffness at 1 m
    auto s1 = beam::py::make_spring(soil, std::max(1.0, z), D);
    k = s1 ? s1->initial_stiffness() : 0.0;
  }
  return k > 0.0 ? k : 1e5;
}

/// Scheme A's extra pile-run tables: py_curves.csv (every station's interpolated cell curve,
/// sampled as a pile run samples its springs) and head_stiffness.csv (zero load), both read
/// from the cached curves in dry mode (no cell moves: beyond a cell's last point the curve is
/// its linear extension).
void scheme_a_tables(const beam::PileAnalysisSpec& as, CurveSet& set, const SchemeAResult& ra, const OutputDir& out,
                     Json& S) {
  set.begin_dry();
  out.write("py_curves.csv", py_curves_csv(ra.analysis));
  std::shared_ptr<CurveSet> alias(&set, [](CurveSet*) {});
  const beam::HeadStiffness hs = beam::head_stiffness_at_zero_load(as, [&](double z, double D) -> std::unique_ptr<beam::SoilReaction> {
    if (beam::py::find_layer(as.soil, z) < 0) return nullptr;
    return std::make_unique<CachedCurveSpring>(alias, z, Normalisation{station_vertical_stress(as.soil, z), D});
  });
  set.end_dry();
  CsvTable t({"K_yy_N_m", "K_yphi_N_rad", "K_phiy_N", "K_phiphi_Nm_rad", "f_yH_m_N", "f_yM_1_N", "f_thetaH_1_N",
              "f_thetaM_1_Nm"});
  t.add_row({hs.stiffness(0, 0), hs.stiffness(0, 1), hs.stiffness(1, 0), hs.stiffness(1, 1), hs.flexibility(0, 0),
             hs.flexibility(0, 1), hs.flexibility(1, 0), hs.flexibility(1, 1)});
  out.write("head_stiffness.csv", t.str());
  S["head_stiffness_zero_load"]["ok"] = hs.ok;
  S["head_stiffness_zero_load"]["K_yy_N_m"] = hs.stiffness(0, 0);
}

/// The refinement's passes into fidelity.csv (one row per pass and cell) and the summary.
void fidelity_summary(const FidelityResult& r, const FidelitySpec& f, const OutputDir& out, Json& S) {
  CsvTable t({"pass", "cell", "z_m", "rung", "grain_multiplier", "sensitivity_m", "curve_error", "contribution_m",
              "estimate_m", "y_head_m", "refined", "cells_made", "cell_moves", "cells_work_s", "cpu_s"});
  const std::vector<double>& z = r.cells->depths();
  for (std::size_t p = 0; p < r.passes.size(); ++p) {
    const FidelityPass& q = r.passes[p];
    for (std::size_t c = 0; c < q.rung.size(); ++c) {
      const bool refined = std::find(q.refined.begin(), q.refined.end(), static_cast<int>(c)) != q.refined.end();
      t.add_row({double(p), double(c), z[c], double(q.rung[c]), f.multipliers[static_cast<std::size_t>(q.rung[c])],
                 q.sensitivity_m[c], q.curve_error[c], q.contribution_m[c], q.estimate_m, q.head_deflection_m,
                 refined ? 1.0 : 0.0, double(q.cells_made), double(q.cell_moves), q.cells_work_s, q.cpu_s});
    }
  }
  out.write("fidelity.csv", t.str());
  Json& F = S["fidelity"];
  F["mode"] = to_string(f.mode);
  F["multipliers"] = Json(f.multipliers);
  F["tolerance"] = f.tolerance;
  F["order"] = f.order;
  F["converged"] = r.converged;
  F["complete"] = r.complete;
  F["message"] = r.message;
  F["passes"] = static_cast<int>(r.passes.size());
  std::vector<double> s_end, rungs;
  for (int k : r.rung) s_end.push_back(f.multipliers[static_cast<std::size_t>(k)]), rungs.push_back(k);
  F["grain_multiplier"] = Json(s_end);
  if (!r.passes.empty()) {
    F["estimate_m"] = r.passes.back().estimate_m;
    F["head_deflection_m"] = r.passes.back().head_deflection_m;
  }
  int cells_made = 0;
  for (const auto& l : r.ladder) cells_made += static_cast<int>(l.size());
  F["cells_made"] = cells_made;
  F["cell_moves"] = r.cell_moves;
  F["cells_work_s"] = r.cells_work_s;
}

/// What the cells of a run are, the same on every MPI rank: how to build one, where.
struct CellPlan {
  CellFactory factory;
  std::vector<double> depths;  ///< empty: adaptive placement (the cells are chosen during the run)
  std::shared_ptr<const CellCache> cell_cache;  ///< DEM cells only
  PackingSource packing;                        ///< DEM cells only
  /// Fidelity refinement: cell c at rung k of the ladder (the cell case at grain multiplier s_k,
  /// its segment height × s_k / s when scaled); empty otherwise.
  RungCellFactory rungs;
};

CellPlan plan_cells(const HybridSpec& spec) {
  const beam::PileAnalysisSpec& as = spec.analysis;
  const beam::py::SoilProfile soil = as.soil;
  const double D = as.pile.sections.front().diameter_m;
  CellPlan plan;
  if (spec.cell_kind == HybridSpec::CellKind::kDem) {
    if (std::abs(spec.dem_cell.pile_diameter_m - D) > 1e-9 * D)
      throw UserError("hybrid: the DEM cell's pile_diameter_m (" + std::to_string(spec.dem_cell.pile_diameter_m) +
                          ") must equal the pile's diameter (" + std::to_string(D) + ")", exit_code::kBadInput);
    // Packings, consolidated cells and (Scheme A) pushed curves come from the cell cache when
    // it holds them (coupling/cell_cache.hpp); the packing is made only when a cell needs it.
    plan.cell_cache = std::make_shared<const CellCache>(
        spec.cache_dir.empty() ? nullptr : std::make_shared<const cache::Store>(spec.cache_dir));
    if (!spec.cache_dir.empty()) DB_INFO("cell cache: " << spec.cache_dir);
    plan.packing = lazy_packing(plan.cell_cache, spec.dem_cell, spec.dem_seed);
    const auto k0 = [soil](double z, double d) { return k0_estimate(soil, z, d); };
    if (spec.scheme == HybridSpec::Scheme::kMonotonic)
      plan.factory = cached_dem_cell_factory(plan.cell_cache, spec.dem_cell, spec.dem_seed, plan.packing,
                                             spec.dem_options, spec.grid, k0, spec.size_correction);
    else
      plan.factory = consolidated_dem_cell_factory(plan.cell_cache, spec.dem_cell, spec.dem_seed, plan.packing,
                                                   spec.dem_options, k0, spec.size_correction);
    if (spec.fidelity.mode != FidelitySpec::Mode::kFixed) {
      if (mpi_ranks::size() > 1)
        throw UserError("hybrid: fidelity refinement runs in one process (it refines one cell at a time): run it "
                        "without mpirun", exit_code::kBadInput);
      std::vector<CellFactory> by_rung;
      for (double s : spec.fidelity.multipliers) {
        const dem::PileCellSpec c = fidelity_rung_cell(spec, s);
        by_rung.push_back(cached_dem_cell_factory(plan.cell_cache, c, spec.dem_seed,
                                                  lazy_packing(plan.cell_cache, c, spec.dem_seed), spec.dem_options,
                                                  spec.grid, k0, size_correction(spec.size_correction.law, c.gravel, s)));
      }
      plan.rungs = [by_rung](int k, int c, double z, double d) { return by_rung.at(static_cast<std::size_t>(k))(c, z, d); };
    }
  } else {
    plan.factory = stand_in_factory(soil, spec.stand_in_path);
  }
  std::vector<double>& depths = plan.depths;
  depths = spec.cell_depths_m;
  if (spec.placement == HybridSpec::Placement::kEveryStation) {
    depths.clear();
    const beam::PileMesh mesh = beam::build_pile_mesh(as.pile);
    for (const auto& st : mesh.stations)
      if (st.z_m > 0.0 && (depths.empty() || st.z_m > depths.back())) depths.push_back(st.z_m);
  }
  if (spec.placement == HybridSpec::Placement::kAdaptive && spec.scheme != HybridSpec::Scheme::kMonotonic)
    throw UserError("hybrid: adaptive placement needs scheme = \"monotonic\" (Scheme A)", exit_code::kBadInput);
  if (spec.placement == HybridSpec::Placement::kAdaptive) {
    if (mpi_ranks::size() > 1)
      throw UserError("hybrid: adaptive placement runs in one process (it places one cell at a time): run it "
                      "without mpirun", exit_code::kBadInput);
    depths.clear();
    return plan;
  }
  if (spec.surface_block.active()) {
    // the block's bins on top (cells 0 .. bins − 1), the slice cells below (the loader keeps
    // them below the block's used depths)
    if (spec.cell_kind != HybridSpec::CellKind::kDem || spec.scheme != HybridSpec::Scheme::kMonotonic ||
        spec.placement != HybridSpec::Placement::kExplicit)
      throw UserError("hybrid: a surface block needs DEM cells, Scheme A and explicit placement", exit_code::kBadInput);
    if (mpi_ranks::size() > 1)
      throw UserError("hybrid: a surface block runs in one process (its bins share one body): run it without mpirun",
                      exit_code::kBadInput);
    std::vector<double> all = spec.surface_block.bin_depths_m();
    all.insert(all.end(), depths.begin(), depths.end());
    depths = all;
    const auto k0 = [soil](double z, double d) { return k0_estimate(soil, z, d); };
    plan.factory = surface_block_factory(spec.surface_block, plan.factory, k0);
  }
  for (std::size_t c = 1; c < depths.size(); ++c)
    if (depths[c] <= depths[c - 1])
      throw UserError("hybrid: cell depths must increase strictly", exit_code::kBadInput);
  if (depths.empty()) throw UserError("hybrid: no cells placed", exit_code::kBadInput);
  return plan;
}

/// The cells' new points into the cell cache (also of an incomplete run: every point is final).
void publish_points(const std::vector<std::shared_ptr<CellCurveCache>>& caches) {
  for (const auto& cc : caches)
    if (cc)
      if (auto* cd = dynamic_cast<CachedDemCell*>(&uncorrected(cc->cell()))) cd->cached().publish();
}

/// The cells whose packing missed its porosity target (CellCache::missed_targets) since the
/// first `*warned`: each warned once in the log and added to the summary's warnings and to
/// dem_packing.porosity_target_missed; dem_packing.porosity_target_reached says whether any did.
void report_missed_targets(const CellCache& cache, Json& S, std::size_t* warned) {
  const std::vector<CellCache::MissedTarget> missed = cache.missed_targets();
  Json all = Json::array();
  for (std::size_t i = 0; i < missed.size(); ++i) {
    const CellCache::MissedTarget& m = missed[i];
    Json j = Json::object();
    j["depth_m"] = m.depth_m;
    j["grain_multiplier"] = m.grain_multiplier;
    j["message"] = m.message;
    all.push_back(j);
    if (i < *warned) continue;
    const std::string w = "the DEM cell at " + format_double(m.depth_m) + " m (grains x" +
                          format_double(m.grain_multiplier) + "): " + m.message;
    DB_WARN(w);
    S["warnings"].push_back(w);
  }
  S["dem_packing"]["porosity_target_missed"] = all;
  *warned = missed.size();
  S["dem_packing"]["porosity_target_reached"] = missed.empty();
}

}  // namespace

int serve_hybrid_cells(const HybridSpec& spec) {
  DB_CHECK(mpi_ranks::rank() != 0, "serve_hybrid_cells: the ranks other than 0");
#ifdef DEMBEAM_HAVE_MPI
  const CellPlan plan = plan_cells(spec);
  const double D = spec.analysis.pile.sections.front().diameter_m;
  if (spec.scheme == HybridSpec::Scheme::kMonotonic) {
    MpiCurveHost host(MPI_COMM_WORLD, plan.factory, plan.depths, D, spec.grid, spec.threads);
    host.serve();
    publish_points(host.caches());  // this rank's cells, as rank 0 publishes its own
  } else {
    MpiCellExecutor ex(MPI_COMM_WORLD, plan.factory, plan.depths, D, spec.threads);
    ex.serve();
  }
#else
  (void)spec;
#endif
  return exit_code::kOk;
}

dem::PileCellSpec fidelity_rung_cell(const HybridSpec& spec, double s) {
  dem::PileCellSpec c = spec.dem_cell;
  c.grain_multiplier = s;
  if (spec.fidelity.scale_height) {  // equal height in grains, measured on the same window in grains
    c.height_m = spec.dem_cell.height_m * s / spec.dem_cell.grain_multiplier;
    c.wall_zone_m = spec.dem_cell.wall_zone_m * s / spec.dem_cell.grain_multiplier;
  }
  return c;
}

int run_hybrid_job(const HybridSpec& spec, const OutputDir& out, const RunOptions& options, Json* summary) {
  const auto t_all = Clock::now();
  Json local;
  Json& S = summary ? *summary : local;
  std::vector<std::pair<std::string, double>> phases;
  const beam::PileAnalysisSpec& as = spec.analysis;
  const beam::py::SoilProfile soil = as.soil;
  const double D = as.pile.sections.front().diameter_m;
  // SIGINT / SIGTERM before the coupled run (during the fitted reference or the cell build):
  // nothing of the hybrid answer exists yet; say so and stop (exit 6).
  const auto stop_before_coupling = [&](const char* phase) {
    S["status"] = "incomplete";
    const std::string why = interrupt_reason() + " during the " + phase + " (before the coupled run)";
    S["status_reason"] = why;
    for (const auto& [name, w] : phases) S["wall_s"][name] = w;
    out.write("hybrid_summary.json", S.dump());
    DB_WARN(why);
    return exit_code::kInterrupted;
  };

  // 1. Cells.
  auto t = Clock::now();
  const CellPlan plan = plan_cells(spec);
  const bool by_fidelity = spec.fidelity.mode != FidelitySpec::Mode::kFixed;
  std::optional<FidelityResult> fid;  // the refinement's cells (by_fidelity)
  const CellFactory& factory = plan.factory;
  const std::vector<double>& depths = plan.depths;
  const std::shared_ptr<const CellCache>& cell_cache = plan.cell_cache;
  const PackingSource& packing = plan.packing;
  {  // stresses beyond the gravel's range and thin segments (coupling/schema/limits.hpp): warned, never silent
    Json wj = Json::array();
    if (spec.cell_kind == HybridSpec::CellKind::kDem)
      for (const std::string& w : cell_warnings(spec.dem_cell, depths)) {
        DB_WARN(w);
        wj.push_back(w);
      }
    S["warnings"] = wj;
  }
  double packing_porosity = std::numeric_limits<double>::quiet_NaN();
  std::size_t missed_warned = 0;  // cells whose missed porosity target is warned of (report_missed_targets)
  std::vector<std::unique_ptr<LateralCell>> cells;
  // Over MPI ranks (mpirun -np N, N > 1) every rank builds its own cells; rank 0 runs the rest.
#ifdef DEMBEAM_HAVE_MPI
  std::shared_ptr<MpiCurveHost> host;        // Scheme A
  std::unique_ptr<MpiCellExecutor> mpi_cells;  // Scheme B
#endif
  const LateralCell* first_cell = nullptr;   // cell 0 when it lives in this process
  if (mpi_ranks::size() > 1 && !depths.empty()) {
#ifdef DEMBEAM_HAVE_MPI
    if (spec.scheme == HybridSpec::Scheme::kMonotonic) {
      host = std::make_shared<MpiCurveHost>(MPI_COMM_WORLD, factory, depths, D, spec.grid, spec.threads);
      first_cell = &host->caches().front()->cell();  // cell 0 is rank 0's
    } else {
      mpi_cells = std::make_unique<MpiCellExecutor>(MPI_COMM_WORLD, factory, depths, D, spec.threads);
    }
#endif
  } else if (by_fidelity) {
    // The cells' fidelities are chosen here: every Scheme A run of the refinement (its curves are
    // the coupled run's below, which moves no cell that the last pass did not).
    SchemeAOptions fo;
    fo.grid = spec.grid, fo.threads = spec.threads, fo.prefetch = spec.prefetch;
    fo.analysis.stop_requested = [] { return interrupt_requested(); };
    const auto tf = Clock::now();
    fid = refine_fidelity(as, depths, D, plan.rungs, spec.fidelity, fo);
    phases.push_back({"fidelity_refinement", seconds_since(tf)});
    std::vector<std::shared_ptr<CellCurveCache>> all;
    for (const auto& rungs : fid->ladder) all.insert(all.end(), rungs.begin(), rungs.end());
    publish_points(all);  // every rung's points into the cell cache (a later run reuses them)
    first_cell = &fid->cells->cache(0).cell();
  } else if (!depths.empty()) {
    // The cells are independent (each its own engine from the shared, read-only packing): built
    // on `threads` threads across the cells, the same cells whatever the count. An exception of
    // a cell is carried out of the parallel loop and the first in depth order rethrown.
    cells.resize(depths.size());
    for_each_nested(static_cast<int>(depths.size()), spec.threads, [&](int c, int) {
      cells[static_cast<std::size_t>(c)] = factory(c, depths[static_cast<std::size_t>(c)], D);
    });
    first_cell = cells.front().get();
  }
  if (spec.cell_kind == HybridSpec::CellKind::kDem) {
    // the packing's numbers: from a cell's start (kept with its cached state) or the packing
    const CachedDemCell* c0 = first_cell ? dynamic_cast<const CachedDemCell*>(&uncorrected(*first_cell)) : nullptr;
    CellStart s0;
    if (c0) {
      s0 = const_cast<CachedDemCell*>(c0)->cached().start();
    } else {
      dem::PileCellSpec c = spec.dem_cell;
      if (!depths.empty()) c.depth_m = depths.front();
      const auto pk = packing(c.depth_m);
      s0.packing_grains = static_cast<std::int64_t>(pk->r.size()), s0.packing_porosity = pk->porosity;
      s0.packing_converged = pk->converged, s0.packing_wall_s = pk->wall_s;
      s0.packing_target_reached = packing_target_reached(*pk);
      s0.packing_control_message = packing_control_message(*pk);
      cell_cache->note_start(c, s0);
    }
    S["dem_packing"]["grains"] = static_cast<int>(s0.packing_grains);
    S["dem_packing"]["porosity"] = s0.packing_porosity;
    S["dem_packing"]["converged"] = s0.packing_converged;
    S["dem_packing"]["wall_s"] = s0.packing_wall_s;
    S["dem_packing"]["porosity_control"] = s0.packing_control_message;
    report_missed_targets(*cell_cache, S, &missed_warned);
    S["size_correction"]["law"] = to_string(spec.size_correction.law);
    S["size_correction"]["K_factor_a"] = spec.size_correction.a;
    S["size_correction"]["p_u_factor_b"] = spec.size_correction.b;
    packing_porosity = s0.packing_porosity;
  }
  if (spec.surface_block.active() && first_cell)
    if (const auto* bin = dynamic_cast<const SurfaceBlockBin*>(first_cell)) {
      const dem::SoilBodyReport& br = bin->block().report();
      Json& B = S["surface_block"];
      B["depth_m"] = spec.surface_block.depth_m;
      B["segments"] = spec.surface_block.body.segments;
      B["bins"] = bin->block().bins();
      B["used_to_depth_m"] = spec.surface_block.used_bottom_m();
      B["grains"] = br.grains;
      B["porosity_interior"] = br.porosity;
      B["porosity_with_walls"] = br.porosity_with_walls;
      B["kn_N_m"] = br.kn_N_m;
      // where the settled surface lies against the pile's ground level (the body's top H, depth 0
      // of the bins): the measured ground (mass-equivalent level) and the grain tops at rest
      const dem::SoilBody& body = bin->block().executor().body();
      const double H = body.spec().height_m(), dmax = body.spec().gravel.d_max * body.spec().grain_multiplier;
      B["body_height_m"] = H;
      B["ground_z_m"] = br.ground_z_m;
      B["ground_standard_error_m"] = br.ground_standard_error_m;
      B["fill_ground_z_m"] = br.fill_ground_z_m;
      B["fill_grains"] = br.fill_grains;
      std::vector<double> xc;
      const std::vector<double> top = body.surface_profile(dmax, body.spec().pile_diameter_m, &xc);
      double sum = 0.0;
      int n = 0;
      for (std::size_t i = 0; i < top.size(); ++i)
        if (xc[i] >= body.spec().pile_diameter_m && std::isfinite(top[i])) sum += top[i], ++n;
      if (n > 0) B["grain_tops_in_front_z_m"] = sum / n;
      B["preparation_steps"] = static_cast<std::int64_t>(br.steps);
      B["preparation_wall_s"] = br.wall_s;
    }
  phases.push_back({"cell_build", seconds_since(t)});
  if (interrupt_requested()) return stop_before_coupling("cell build");

  // 2. Fitted-equation reference, a complete pile run of its own in OUT/fitted: with DEM cells
  // at the porosity the cells have after their consolidation (their mean), not the nominal one,
  // so that hybrid and fitted answers compare like with like; the fitted head deflections at the
  // packing's porosity bound how much that reading moves them.
  t = Clock::now();
  beam::PileAnalysisSpec as_fit = as;
  if (spec.cell_kind == HybridSpec::CellKind::kDem) {
    std::vector<CellMonitors> built;  // the cells' monitors after their consolidation, in depth order
    for (const auto& c : cells)       // (the slice cells': a surface block's porosity is its own, reported apart)
      if (!dynamic_cast<const SurfaceBlockBin*>(c.get())) built.push_back(c->monitors());
    if (fid)  // the cells in use after the refinement
      for (int c = 0; c < fid->cells->cells(); ++c) built.push_back(fid->cells->monitors(c));
#ifdef DEMBEAM_HAVE_MPI
    if (host)
      for (int c = 0; c < static_cast<int>(depths.size()); ++c) built.push_back(host->monitors(c));
    if (mpi_cells) built = mpi_cells->monitors();
#endif
    double n_sum = 0.0;
    for (const CellMonitors& m : built) n_sum += m.porosity;
    const double n_cells = built.empty() ? packing_porosity : n_sum / static_cast<double>(built.size());
    as_fit.soil = with_gravel_porosity(soil, n_cells);
    S["fitted_porosity"] = n_cells;
    S["fitted_porosity_source"] = built.empty() ? "the packing (cells placed adaptively)"
                                                : "the mean consolidated porosity of the cells";
    if (const std::string note = fitted_stiffness_note(as_fit.soil); !note.empty()) {
      DB_WARN("fitted reference: " << note << "; its run in fitted/ stops at the first load step");
      S["fitted_warning"] = note;
    }
  }
  const beam::py::SoilProfile fit_soil = as_fit.soil;
  beam::PileAnalysisResult fitted;  // the run in OUT/fitted, also the comparison columns
  {
    RunOptions fo = options;
    fo.quiet = true;
    Json fs;
    run_pile_job(as_fit, OutputDir(out.path() / "fitted"), fo, &fs, &fitted);
    S["fitted"] = fs;
  }
  if (spec.cell_kind == HybridSpec::CellKind::kDem) {
    const beam::py::SoilProfile band_soil = with_gravel_porosity(soil, packing_porosity);
    const beam::PileAnalysisResult band = beam::run_pile_analysis(
        as_fit, [band_soil](double z, double d) { return beam::py::make_spring(band_soil, z, d); });
    Json b = Json::array();
    for (const auto& st : band.steps) b.push_back(st.head_deflection_m);
    S["fitted_at_packing_porosity"]["porosity"] = packing_porosity;
    S["fitted_at_packing_porosity"]["head_deflection_m"] = b;
  }
  phases.push_back({"fitted_reference", seconds_since(t)});
  if (interrupt_requested()) return stop_before_coupling("fitted reference");

  // 3. Coupled run.
  beam::PileAnalysisResult hybrid;
  CsvTable steps_t({"step", "converged", "iterations", "substeps", "cutbacks", "displacement_residual",
                    "force_residual", "beam_iterations", "iqn_columns", "iqn_dropped", "cell_moves",
                    "wall_cells_s", "wall_beam_s", "wall_s"});
  CsvTable curves_t({"cell", "z_m", "step", "y_m", "p_N_m", "p_fitted_N_m"});
  CsvTable mon_t({"cell", "z_m", "porosity", "coordination", "ufr", "inertial_number", "moves", "steps", "work_s",
                  "p0_N_m", "p0_noise_N_m"});
  std::vector<CellMonitors> mons;
  std::vector<double> cell_z;
  double wall_cells = 0.0;
  int iterations_total = 0;
  std::string message;
  bool fatal = false, interrupted = false;
  t = Clock::now();
  if (spec.scheme == HybridSpec::Scheme::kMonotonic) {
    std::shared_ptr<CurveSet> set;
    const blob::Expect curve_set_frame{blob::Kind::kCurveSet, kCurveSetFormat, spec.case_hash};
    SchemeAProgress resumed;  // the progress of the checkpoint resumed from
    SchemeAOptions ao;
    ao.grid = spec.grid, ao.threads = spec.threads, ao.prefetch = spec.prefetch;
    ao.analysis.stop_requested = [] { return interrupt_requested(); };  // between load steps and cell extensions
    if (spec.placement == HybridSpec::Placement::kAdaptive) {
      const auto tp = Clock::now();
      const AdaptiveResult ar = adaptive_placement(as, factory, spec.adaptive, ao);
      phases.push_back({"placement", seconds_since(tp)});
      set = ar.cells;
      S["adaptive"]["depths_m"] = Json(ar.depths_m);
      S["adaptive"]["head_deflection_m"] = Json(ar.head_deflection_m);
      S["adaptive"]["change"] = Json(ar.change);
      S["adaptive"]["stopped_by_tolerance"] = ar.stopped_by_tolerance;
      if (!set) throw UserError("hybrid: adaptive placement found no station worth a cell", exit_code::kBadInput);
    } else if (fid) {
      set = fid->cells;
      fidelity_summary(*fid, spec.fidelity, out, S);
      if (!fid->complete) DB_WARN("fidelity refinement: " << fid->message);
      else if (!fid->converged) DB_WARN("fidelity refinement: " << fid->message);
      else DB_INFO("fidelity refinement: " << fid->message);
    } else {
#ifdef DEMBEAM_HAVE_MPI
      if (host) set = std::make_shared<CurveSet>(host->caches(), host);
#endif
      if (!set) set = std::make_shared<CurveSet>(std::move(cells), spec.grid);
      if (spec.resume && !spec.checkpoint_file.empty() && std::filesystem::exists(spec.checkpoint_file)) {
        resumed = set->load(blob::read_file(spec.checkpoint_file, curve_set_frame), spec.checkpoint_file);
        ao.resume = &resumed;
        S["resumed_from"] = spec.checkpoint_file;
        DB_INFO("resumed the cells' curves and states from " << spec.checkpoint_file);
      }
    }
    if (!spec.checkpoint_file.empty() && spec.placement != HybridSpec::Placement::kAdaptive && !by_fidelity)
      ao.on_extend = [&](const SchemeAProgress& p) {
        blob::write_file(spec.checkpoint_file, curve_set_frame, set->save(p));
      };
    std::vector<beam::SolveReport> reps;
    ao.analysis.on_step = [&](const beam::SolveReport& r, int) { reps.push_back(r); };
    const SchemeAResult ra = run_scheme_a(as, set, ao);
    for (const beam::SolveReport& r : reps) {
      const std::size_t k = static_cast<std::size_t>(r.step - 1);
      const long mv = k < ra.step_moves.size() ? ra.step_moves[k] : 0;
      const double wp = k < ra.step_wall_prefetch_s.size() ? ra.step_wall_prefetch_s[k] : 0.0;
      steps_t.add_row({double(r.step), r.converged ? 1.0 : 0.0, double(r.iterations), double(r.substeps),
                       double(r.cutbacks), 0.0, r.residual_final, double(r.iterations), 0, 0, double(mv), wp,
                       r.wall_s, r.wall_s + wp});
    }
    hybrid = ra.analysis;
    scheme_a_tables(as, *set, ra, out, S);
    iterations_total = static_cast<int>(ra.analysis.total_iterations);
    message = ra.analysis.message;
    interrupted = ra.analysis.interrupted;
    fatal = ra.analysis.status == beam::PathStatus::kFatal;
    for (int c = 0; c < set->cells(); ++c) {
      const CellCurveCache& cc = set->cache(c);
      cell_z.push_back(cc.cell().depth_m());
      mons.push_back(set->monitors(c));
      for (std::size_t k = 0; k < cc.y_points().size(); ++k)
        curves_t.add_row({double(c), cc.cell().depth_m(), 0.0, cc.y_points()[k], cc.p_points()[k],
                          fitted_p(fit_soil, cc.cell().depth_m(), D, cc.y_points()[k])});
    }
    // the cells' new points into the cell cache (over MPI ranks: each rank its own cells; here
    // the other ranks' caches hold no DEM cell)
    std::vector<std::shared_ptr<CellCurveCache>> all;
    for (int c = 0; c < set->cells(); ++c) all.push_back(set->shared_cache(c));
    publish_points(all);
    if (!spec.checkpoint_file.empty() && spec.placement != HybridSpec::Placement::kAdaptive && !by_fidelity)
      blob::write_file(spec.checkpoint_file, curve_set_frame, set->save(ra.progress));
    S["scheme"] = "monotonic";
    S["cell_moves"] = ra.cell_moves;
    S["prefetches"] = ra.prefetches;
    S["lazy_cell_moves"] = ra.lazy_moves;
    S["dry_solves"] = ra.dry_solves;
    // Cells' wall time = the concurrent extensions (lazy extensions inside the real solve, if
    // any, count as beam time: lazy_cell_moves says how many). The sum over cells of their own
    // move time is larger than that wall time when cells ran at the same time.
    phases.push_back({"coupled_run_prefetch_extensions", ra.wall_prefetch_s});
    phases.push_back({"coupled_run_dry_solves", ra.wall_dry_s});
    phases.push_back({"cells_work_sum_over_cells", ra.wall_cells_s});
    wall_cells = ra.wall_prefetch_s;
  } else {
    std::unique_ptr<CellExecutor> local_cells;
    CellExecutor* exec = nullptr;
#ifdef DEMBEAM_HAVE_MPI
    exec = mpi_cells.get();
#endif
    if (!exec) exec = (local_cells = std::make_unique<LocalCellExecutor>(std::move(cells), spec.threads)).get();
    CellExecutor& ex = *exec;
    for (const CellInfo& ci : ex.info()) cell_z.push_back(ci.depth_m);
    SchemeBCheckpoint ck;
    ck.stop = [] { return interrupt_requested(); };  // between load steps, after the step's checkpoint
    if (!spec.checkpoint_file.empty()) {
      const std::string file = spec.checkpoint_file;
      const blob::Expect frame{blob::Kind::kSchemeBState, kSchemeBStateFormat, spec.case_hash};
      ck.save = [file, frame](const std::string& b) { blob::write_file(file, frame, b); };
      if (spec.resume && std::filesystem::exists(file)) {
        ck.resume = blob::read_file(file, frame);
        ck.source = file;
        S["resumed_from"] = file;
        DB_INFO("resuming the coupling from " << file);
      }
    }
    const SchemeBResult rb = run_scheme_b(as, ex, [soil](double z, double d) { return beam::py::make_spring(soil, z, d); },
                                          spec.partitioned, &ck);
    static_cast<beam::LoadPathResult&>(hybrid) = rb;
    {
      std::vector<bool> bound(rb.springs.size(), false);
      for (int st : rb.cell_station) bound[st] = true;
      // The bound stations' springs are the Robin interfaces; their curves are in cell_curves.csv.
      out.write("py_curves.csv", py_curves_csv(hybrid, [bound](std::size_t s) { return !bound[s]; }));
    }
    wall_cells = rb.wall_cells_s;
    iterations_total = rb.total_iterations;
    message = rb.message;
    interrupted = rb.interrupted;
    fatal = rb.status == beam::PathStatus::kFatal;
    for (const CouplingStepReport& r : rb.reports)
      steps_t.add_row({double(r.step), r.converged ? 1.0 : 0.0, double(r.iterations), double(r.substeps),
                       double(r.cutbacks), r.displacement_residual, r.force_residual, double(r.beam_iterations),
                       double(r.columns_used), double(r.columns_dropped), 0.0, r.wall_cells_s, r.wall_beam_s, r.wall_s});
    for (int c = 0; c < ex.cells(); ++c)
      for (std::size_t k = 0; k < rb.cell_y[c].size(); ++k)
        curves_t.add_row({double(c), cell_z[c], double(rb.cell_point_step[k]), rb.cell_y[c][k], rb.cell_p[c][k],
                          fitted_p(fit_soil, cell_z[c], D, rb.cell_y[c][k])});
    mons = rb.cell_monitors;  // counters of the whole run, a resumed one included
    S["scheme"] = "partitioned";
    S["acceleration"] = to_string(spec.partitioned.acceleration.method);
    Json its = Json::array();
    for (const CouplingStepReport& r : rb.reports) its.push_back(r.iterations);
    S["iterations_per_step"] = its;
  }
  // A signal after the last load step: the answer is complete, the plots are skipped and the
  // run says so (exit 6, never a silent "complete").
  const bool late_stop = hybrid.complete && interrupt_requested();
  if (late_stop) interrupted = true;
  const double wall_run = seconds_since(t);
  if (cell_cache) {
    const CellCache::Counters k = cell_cache->counters();
    S["cell_cache"] = cell_cache_summary(*cell_cache, spec.cache_dir);
    DB_INFO("cell cache: cells " << k.starts_served << " from the cache, " << k.starts_made << " consolidated; points "
                                 << k.points_served << " served, " << k.points_pushed << " pushed, "
                                 << k.points_replayed << " replayed; " << k.curves_written << " curves stored");
  }
  phases.push_back({"coupled_run", wall_run});
  phases.push_back({"coupled_run_cells", wall_cells});
  phases.push_back({"coupled_run_beam", wall_run - wall_cells});

  // 4. Outputs.
  t = Clock::now();
  for (std::size_t c = 0; c < mons.size(); ++c) {
    const CellMonitors& m = mons[c];
    mon_t.add_row({double(c), cell_z[c], m.porosity, m.coordination, m.unbalanced_force_ratio, m.inertial_number,
                   double(m.moves), double(m.steps), m.work_s, m.p0_N_m, m.p0_noise_N_m});
  }
  CsvTable cmp({"step", "head_shear_N", "y_head_hybrid_m", "y_head_fitted_m"});
  for (std::size_t i = 0; i < hybrid.steps.size() && i < fitted.steps.size(); ++i)
    cmp.add_row({double(hybrid.steps[i].step), hybrid.steps[i].head_shear_N, hybrid.steps[i].head_deflection_m,
                 fitted.steps[i].head_deflection_m});
  out.write("head.csv", head_csv(hybrid));
  if (spec.scheme == HybridSpec::Scheme::kMonotonic) out.write("solver_steps.csv", solver_csv(hybrid, as.loading.control));
  out.write("profiles.csv", profiles_csv(hybrid, !interrupted));
  out.write("py_visited.csv", py_visited_csv(hybrid, !interrupted));
  out.write("cell_curves.csv", curves_t.str());
  out.write("cell_monitors.csv", mon_t.str());
  out.write("coupling_steps.csv", steps_t.str());
  out.write("comparison.csv", cmp.str());
  phases.push_back({"outputs", seconds_since(t)});
  phases.push_back({"total", seconds_since(t_all)});
  CsvTable ph({"phase", "wall_s"});
  for (const auto& [name, w] : phases) ph.add_text_row({name, format_double(w)});
  out.write("phases.csv", ph.str());

  S["status"] = hybrid.complete && !late_stop ? "complete" : "incomplete";
  const std::string reason = late_stop ? interrupt_reason() +
                                             " after the last load step: every load step converged; the plots were not drawn"
                             : hybrid.complete ? std::string("all load steps converged")
                             : interrupted   ? interrupt_reason() + ": " + message
                                             : message;
  S["status_reason"] = reason;
  S["cells"] = static_cast<int>(cell_z.size());
  S["cell_depths_m"] = Json(cell_z);
  S["steps_converged"] = static_cast<int>(hybrid.steps.size());
  S["coupling_iterations"] = iterations_total;
  if (!hybrid.steps.empty() && !fitted.steps.empty()) {
    const std::size_t n = std::min(hybrid.steps.size(), fitted.steps.size()) - 1;
    S["head_deflection_hybrid_m"] = hybrid.steps[n].head_deflection_m;
    S["head_deflection_fitted_m"] = fitted.steps[n].head_deflection_m;
    S["head_deflection_ratio"] = hybrid.steps[n].head_deflection_m / fitted.steps[n].head_deflection_m;
  }
  for (const auto& [name, w] : phases) S["wall_s"][name] = w;
  if (!message.empty()) S["message"] = message;
  if (cell_cache) report_missed_targets(*cell_cache, S, &missed_warned);  // cells started during the run too
  out.write("hybrid_summary.json", S.dump());
  if (interrupted) {
    DB_WARN(reason);
    return exit_code::kInterrupted;
  }
  // Plots (best effort: a missing python3/matplotlib never fails the run).
  if (options.plots) {
    const std::string title = options.case_name.empty() ? std::string() : "--title " + shell_quote(options.case_name);
    bool drawn = run_plot_script("plot_pile.py", out.path(), title);
    drawn = run_plot_script("plot_hybrid.py", out.path(), title) && drawn;
    S["plots"] = drawn;
  }
  if (fatal) return exit_code::kNumericalFault;
  return hybrid.complete ? exit_code::kOk : exit_code::kNotConverged;
}

}  // namespace dembeam::coupling
