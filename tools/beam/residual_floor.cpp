// The scaled-residual floor of the pile solver against mesh refinement: a 3 m steel-tube pile
// (D 0.25 m, EI 1.142e7 N m^2, free head) in API sand (φ 38°, γ' 10 kN/m^3) pushed to a head
// shear of 10 kN in 10 force steps, solved for each element count with residual_tolerance
// 1e-6 and with 1e-30 (below any floor: the solve ends at the floor it can reach).
//
// Usage: build/tools/beam/beam_residual_floor [elements ...]   (default 1000 1500 2000 4000)
// Prints one line per element count: the largest scaled residual of the converged steps, the
// largest computed round-off floor, the steps accepted at the floor, and the head deflection
// of the last step.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "beam/pile_analysis.hpp"
#include "beam/py/factory.hpp"

using namespace dembeam;
using namespace dembeam::beam;

namespace {

PileAnalysisSpec spec(int elements, double tolerance) {
  PileAnalysisSpec s;
  SectionSpec sec;
  sec.length_m = 3.0;
  sec.diameter_m = 0.25;
  sec.bending_stiffness_Nm2 = 1.142e7;
  s.pile.sections = {sec};
  s.pile.elements = elements;
  s.loading.control = ControlKind::kForce;
  for (int i = 1; i <= 10; ++i) s.loading.head_shear_N.push_back(1e3 * i), s.loading.head_moment_Nm.push_back(0.0);
  s.solver.residual_tolerance = tolerance;
  return s;
}

struct Row {
  bool complete = false;
  double residual = 0, floor = 0, y_head = 0;
  int at_floor = 0, steps = 0;
};

Row run(int elements, double tolerance, const SpringFactory& factory) {
  const PileAnalysisResult r = run_pile_analysis(spec(elements, tolerance), factory, AnalysisOptions{});
  Row row;
  row.complete = r.complete;
  for (const SolveReport& s : r.reports) {
    if (!s.converged) continue;
    ++row.steps;
    row.residual = std::max(row.residual, s.residual_final);
    row.floor = std::max(row.floor, s.roundoff_floor);
    row.at_floor += s.at_floor ? 1 : 0;
  }
  if (!r.steps.empty()) row.y_head = r.steps.back().head_deflection_m;
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> elements;
  for (int i = 1; i < argc; ++i) elements.push_back(std::atoi(argv[i]));
  if (elements.empty()) elements = {1000, 1500, 2000, 4000};
  py::SoilProfile soil;
  py::SoilLayer layer;
  layer.top_m = 0.0;
  layer.bottom_m = 3.0;
  py::ApiSandPy sand;
  sand.friction_angle_deg = 38.0;
  sand.unit_weight_N_m3 = 10e3;
  layer.model = sand;
  soil.layers = {layer};
  const SpringFactory factory = [&soil](double z, double d) { return py::make_spring(soil, z, d); };
  std::printf("%9s | %-44s | %-44s\n", "elements", "residual_tolerance 1e-6", "residual_tolerance 1e-30");
  std::printf("%9s | %8s %12s %12s %8s | %8s %12s %12s %8s | %s\n", "", "complete", "max_resid", "max_floor",
              "at_floor", "complete", "max_resid", "max_floor", "at_floor", "head deflection [m] at 1e-6, 1e-30");
  for (int n : elements) {
    const Row a = run(n, 1e-6, factory), b = run(n, 1e-30, factory);
    std::printf("%9d | %8s %12.3e %12.3e %5d/%-2d | %8s %12.3e %12.3e %5d/%-2d | %.15e %.15e\n", n,
                a.complete ? "yes" : "no", a.residual, a.floor, a.at_floor, a.steps, b.complete ? "yes" : "no",
                b.residual, b.floor, b.at_floor, b.steps, a.y_head, b.y_head);
    std::fflush(stdout);
  }
  return 0;
}
