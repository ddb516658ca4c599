// Measurement (not a test): where the DEM steps and the CPU seconds of a py-cell case's first
// depth go, phase by phase, with every check of the stop criteria.
//   cell_phases CASE [HISTORY.csv] [--push] [--packing FILE]
// CASE is a `kind = "py_cell"` case file. The packing (growth, relaxation, porosity trials), the
// consolidation at the first depth and (--push) the push to `y_max_m` in steps of
// `sample_every_m` run as `dembeam py-cell` runs them (no cache; K and p_u as it fits them). HISTORY.csv (optional) gets one
// row per check: stage (packing, consolidation), phase (relaxation, consolidation), the phase's
// steps, the stress error, the unbalanced-force ratio, the pile's force error, kinetic / elastic
// energy, elastic energy, the grains' mean stress (relaxation), and the process CPU seconds at the check. On stdout: the steps and
// the CPU seconds (user + system, all threads) of each stage. --packing FILE: the packing is read
// from FILE (packing_to_blob) when it exists, else made and written there, so that variants of
// the consolidation can start from the same grains.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/cpu_clock.hpp"
#include "core/check.hpp"
#include "coupling/schema/cell_case_loader.hpp"
#include "dem/cells/pile_segment_cell.hpp"
#include "dem/cells/py_curve_fit.hpp"

using namespace dembeam;

namespace {
double cpu_s() { return dembeam::process_cpu_s(); }
std::FILE* g_history = nullptr;
const char* g_stage = "packing";
std::int64_t g_relax_steps = 0, g_relax_runs = 0;
void observe(const dem::PhaseCheck& c) {
  if (std::string(c.phase) == "relaxation") {
    g_relax_steps += 100;
    if (c.steps == 100) ++g_relax_runs;
  }
  if (g_history != nullptr)
    std::fprintf(g_history, "%s,%s,%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.3f\n", g_stage, c.phase,
                 static_cast<long long>(c.steps), c.stress_error, c.ufr, c.pile_force_error, c.kinetic_energy_ratio,
                 c.elastic_energy, c.mean_stress, cpu_s());
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: cell_phases CASE [HISTORY.csv] [--push] [--packing FILE]\n");
    return 2;
  }
  bool push = false;
  std::string history, packing_file;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--push") push = true;
    else if (a == "--packing" && i + 1 < argc) packing_file = argv[++i];
    else history = a;
  }
  try {
    const coupling::CellCaseLoad load = coupling::load_cell_case_file(argv[1]);
    if (!load.spec) {
      std::fprintf(stderr, "case does not load: %s\n", argv[1]);
      return 2;
    }
    const coupling::CellCaseSpec& spec = *load.spec;
    dem::PileCellSpec cs = spec.cell;
    cs.depth_m = spec.depths_m.front();
    if (!history.empty()) {
      g_history = std::fopen(history.c_str(), "w");
      if (g_history == nullptr) throw UserError("cannot write " + history, 2);
      std::fprintf(g_history, "stage,phase,steps,stress_error,ufr,pile_force_error,kinetic_energy_ratio,elastic_energy_J,mean_stress_Pa,cpu_s\n");
    }
    dem::set_phase_check_observer(&observe);
    double c0 = cpu_s();
    dem::CellPacking pk;
    if (!packing_file.empty() && std::filesystem::exists(packing_file)) {
      std::ifstream in(packing_file, std::ios::binary);
      pk = dem::packing_from_blob(std::string(std::istreambuf_iterator<char>(in), {}));
      std::printf("packing read from %s\n", packing_file.c_str());
    } else {
      pk = dem::PileSegmentCell::make_packing(cs, spec.seed);
      if (!packing_file.empty()) {
        std::ofstream out(packing_file, std::ios::binary);
        out << dem::packing_to_blob(pk);
      }
    }
    const double c_pack = cpu_s() - c0;
    std::printf("grains %lld, threads %d\n", static_cast<long long>(pk.r.size()), cs.threads);
    std::printf("packing: %lld steps (of which relaxation %lld in %lld growths), %.1f CPU-s, porosity %.5f, %zu full-size + %zu coarse trials\n",
                static_cast<long long>(pk.steps), static_cast<long long>(g_relax_steps),
                static_cast<long long>(g_relax_runs), c_pack, pk.porosity, pk.control.trials.size(),
                pk.control.coarse_trials.size());
    for (const dem::PorosityTrial& t : pk.control.coarse_trials)
      std::printf("  coarse trial x %.4g: %lld steps, porosity %.5f\n", t.parameter, static_cast<long long>(t.steps), t.porosity);
    for (const dem::PorosityTrial& t : pk.control.trials)
      std::printf("  trial x %.4g: %lld steps, porosity %.5f\n", t.parameter, static_cast<long long>(t.steps), t.porosity);
    g_stage = "consolidation";
    c0 = cpu_s();
    dem::PileSegmentCell cell = dem::PileSegmentCell::from_packing(cs, pk);
    const double c_cons = cpu_s() - c0;
    const dem::ConsolidationReport& cr = cell.consolidation();
    const dem::CellMonitors m0 = cell.monitors();
    std::printf("consolidation: %lld steps, %.1f CPU-s, converged %d, stress error %.4g, ufr %.4g, pile %.4g, KE ratio %.4g; "
                "sigma_top %.1f Pa, K0 %.4f, porosity %.5f, p0 %.1f N/m (noise %.1f)\n",
                static_cast<long long>(cr.steps), c_cons, cr.converged ? 1 : 0, cr.stress_error, cr.ufr,
                cr.pile_force_error, cr.kinetic_energy_ratio, m0.sigma_top_Pa, m0.k0_measured, m0.porosity,
                cell.p0_N_m(), cell.p0_noise_N_m());
    if (push) {
      g_stage = "push";
      c0 = cpu_s();
      std::int64_t steps = 0;
      const double dy = spec.push.sample_every_m;
      const int n = static_cast<int>(std::ceil(spec.push.y_max_m / dy - 1e-9));
      std::vector<double> ys, pm;
      for (int k = 1; k <= n; ++k) {  // the samples of `dembeam py-cell`
        const dem::PushReport r = cell.push_to(std::min(spec.push.y_max_m, k * dy), spec.push.control);
        if (!r.ok()) throw UserError("push: " + r.step.cause, 1);
        steps += r.steps;
        ys.push_back(r.y_m);
        pm.push_back(r.p_mean_N_m);
      }
      std::printf("push: %lld steps, %.1f CPU-s; K %.1f kN/m2, p_u %.3f kN/m\n", static_cast<long long>(steps),
                  cpu_s() - c0, 1e-3 * dem::initial_slope(ys, pm, spec.push.k_window_m),
                  1e-3 * dem::ultimate_resistance(ys, pm, spec.push.y_max_m, spec.push.pu_band_m));
    }
    if (g_history != nullptr) std::fclose(g_history);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cell_phases: %s\n", e.what());
    return 1;
  }
  return 0;
}
