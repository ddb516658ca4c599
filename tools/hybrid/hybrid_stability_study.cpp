// Data of validation/stability/ (plots by validation/stability/plot_stability.py):
//   softening.csv    control, step, head_shear_N, y_head_m, converged   (load vs head-displacement control)
//   partitioned.csv  method, iteration, displacement_residual           (no relaxation vs Aitken / IQN-ILS)
//   dem_dt.csv       dt_over_critical, accepted, kinetic_energy_J        (time-step guard of the cell engine)
//   dem_speed.csv    speed_factor, velocity_m_s, inertial_number, p_N_m, flagged (push rate vs quasi-static)
//   hybrid_stability_study OUTDIR [--no-dem]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/output_dir.hpp"
#include "core/table_writer.hpp"
#include "coupling/cells/dem_cell.hpp"
#include "coupling/schemes/scheme_a.hpp"
#include "coupling/schemes/scheme_b.hpp"
#include "hybrid_fixtures.hpp"

using namespace dembeam;
using namespace dembeam::coupling;

namespace {

std::shared_ptr<CurveSet> softening_cells(const beam::PileAnalysisSpec& spec) {
  CurveGrid g;
  g.limit_D = 2.0;
  return std::make_shared<CurveSet>(testing::softening_cells(spec.soil, testing::station_depths(spec)), g);
}

}  // namespace

/// Softening study: returns the CSV rows (also used by the fast test through the same code).
CsvTable softening_study() {
  CsvTable t({"control", "step", "head_shear_N", "y_head_m", "converged"});
  auto spec = testing::seed_pile(16, 30, 30e3);
  SchemeAOptions o;
  o.grid.limit_D = 2.0;
  o.analysis.record_springs = false;
  const SchemeAResult lc = run_scheme_a(spec, softening_cells(spec), o);
  for (const auto& s : lc.analysis.steps) t.add_text_row({"load", std::to_string(s.step), format_double(s.head_shear_N), format_double(s.head_deflection_m), "1"});
  if (!lc.analysis.complete)
    t.add_text_row({"load", std::to_string(lc.analysis.failed_step), format_double(spec.loading.head_shear_N[lc.analysis.failed_step - 1]), "nan", "0"});
  auto dspec = spec;
  dspec.loading.control = beam::ControlKind::kDisplacement;
  dspec.loading.head_shear_N.clear(), dspec.loading.head_moment_Nm.clear();
  for (int i = 1; i <= 30; ++i) dspec.loading.head_deflection_m.push_back(0.1 * i / 30.0);
  const SchemeAResult dc = run_scheme_a(dspec, softening_cells(dspec), o);
  for (const auto& s : dc.analysis.steps) t.add_text_row({"displacement", std::to_string(s.step), format_double(s.head_shear_N), format_double(s.head_deflection_m), "1"});
  return t;
}

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const bool dem = !(argc > 2 && std::string(argv[2]) == "--no-dem");
  OutputDir out(argv[1]);
  out.write("softening.csv", softening_study().str());

  // Partitioned coupling at a soft interface (30 % of the cells' tangent).
  {
    CsvTable t({"method", "iteration", "displacement_residual"});
    const auto spec = testing::seed_pile(12, 1, 3e3);
    for (Acceleration a : {Acceleration::kNone, Acceleration::kConstant, Acceleration::kAitken, Acceleration::kIqnIls}) {
      LocalCellExecutor ex(testing::make_cells(spec.soil, testing::station_depths(spec), StandInCell::Path::kElastic));
      SchemeBSpec o;
      o.acceleration.method = a;
      o.acceleration.omega0 = 0.5;
      o.interface_stiffness_factor = 0.3;
      o.max_iterations = 60, o.max_cutbacks = 0;
      const SchemeBResult r = run_scheme_b(spec, ex, nullptr, o);
      const auto& h = r.reports.at(0).residual_history;
      for (std::size_t k = 0; k < h.size(); ++k) t.add_text_row({to_string(a), std::to_string(k + 1), format_double(h[k])});
      std::printf("%s: %s after %zu iterations\n", to_string(a).c_str(), r.complete ? "converged" : "NOT converged", h.size());
    }
    out.write("partitioned.csv", t.str());
  }
  if (!dem) return 0;

  const dem::CellPacking pk = dem::PileSegmentCell::make_packing(dem::PileSegmentCell::small_spec("126"), 3);
  // Time-step guard: accepted below the safety limit (energy stays bounded), refused above.
  {
    CsvTable t({"dt_over_critical", "accepted", "kinetic_energy_J", "dt_safety", "cause"});
    dem::PileCellSpec s = dem::PileSegmentCell::small_spec("126");
    dem::PileSegmentCell cell = dem::PileSegmentCell::from_packing(s, pk);
    const double dtc = cell.engine().critical_dt();
    for (double f : {0.1, 0.3, 0.5, 0.7, 0.9, 1.0, 1.2, 1.5, 2.0, 3.0}) {
      dem::Engine e = cell.engine();
      const dem::StepReport r = e.set_dt(f * dtc);
      double ke = std::nan("");
      if (r.ok()) {
        // The same physical time for every accepted dt (1000 steps at 0.5 dt_crit).
        const dem::StepReport a = e.advance(static_cast<std::int64_t>(std::lround(500.0 / f)));
        ke = a.ok() ? e.monitors().kinetic_energy : std::nan("");
      }
      t.add_text_row({format_double(f), r.ok() ? "1" : "0", format_double(ke), format_double(cell.engine().spec().dt_safety), r.cause});
      std::printf("dt %.2f dt_crit: %s %s\n", f, r.ok() ? "accepted" : "refused", r.cause.c_str());
    }
    out.write("dem_dt.csv", t.str());
  }
  // Push speed: inertial number and p at y = 3 mm against the pile speed.
  {
    CsvTable t({"speed_factor", "velocity_m_s", "inertial_number", "p_N_m", "flagged"});
    dem::PileCellSpec s = dem::PileSegmentCell::small_spec("126");
    for (double f : {0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0}) {
      DemCellOptions o;
      o.push.relax = false;
      dem::PileSegmentCell c0 = dem::PileSegmentCell::from_packing(s, pk);
      o.push.velocity_m_s = f * c0.velocity_for_inertial_number(o.push.inertial_number_max);
      DemCell c(std::move(c0), o, 1e5);
      const CellResponse r = c.move_to(0.003);
      t.add_row({f, o.push.velocity_m_s, c.last_push().inertial_number, r.p_N_m, r.ok() ? 0.0 : 1.0});
      std::printf("speed x%g: I %.3g p %.4g %s\n", f, c.last_push().inertial_number, r.p_N_m, r.message.c_str());
    }
    out.write("dem_speed.csv", t.str());
  }
  return 0;
}
