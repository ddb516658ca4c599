// Nonlinear pile in API RP 2A sand (springs from beam/py): a 0.61 m steel pipe, 21 m embedded,
// φ = 39°, γ' = 10 kN/m^3 below the water table, head shear to 1 MN. Mesh-refinement study in
// the test output, with physical bounds that hold at every mesh.
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>

#include "beam/pile_analysis.hpp"
#include "beam/api_sand_pipe.hpp"
#include "beam/py/factory.hpp"

namespace dembeam::beam {
namespace {

// the reference pipe, 20 steps of 50 kN to 1 MN
PileAnalysisSpec api_pile(int elements) { return api_sand_pipe(elements, 20, 5.0e4); }

TEST_CASE("API sand pile: mesh refinement and physical bounds", "[beam][api_sand]") {
  std::vector<int> ns{15, 30, 60, 120, 240};
  std::vector<double> y, m_max;
  std::ostringstream table;
  for (int n : ns) {
    const PileAnalysisSpec s = api_pile(n);
    const SpringFactory factory = [&s](double z, double d) { return py::make_spring(s.soil, z, d); };
    const PileAnalysisResult r = run_pile_analysis(s, factory);
    INFO(r.message);
    REQUIRE(r.complete);
    const StepResult& last = r.steps.back();
    // Moment at z = 4.2 m, a node of every mesh (the meshes are nested), near the maximum; the
    // nodal maximum itself would mix in the O(h^2) error of sampling a smooth peak at nodes.
    double mm = 0.0;
    for (std::size_t i = 0; i < last.profile.z_m.size(); ++i)
      if (std::abs(last.profile.z_m[i] - 4.2) < 1e-9) mm = last.profile.M_Nm[i];
    REQUIRE(mm > 0.0);
    y.push_back(last.head_deflection_m);
    m_max.push_back(mm);
    table << "\n  n = " << n << ": y_head = " << last.head_deflection_m << " m, θ_head = " << last.head_rotation_rad
          << " rad, M(4.2 m) = " << mm << " N m, Newton iterations " << r.total_iterations;

    // Bounds that hold for any mesh: |p| never exceeds the backbone's ultimate resistance, and
    // the softening springs make the pile more flexible than with their initial stiffness.
    for (const SpringHistory& h : r.springs)
      for (double p : h.p_N_m) CHECK(std::abs(p) <= h.ultimate_resistance_N_m * (1 + 1e-12));
    const HeadStiffness hs = head_stiffness_at_zero_load(s, factory);
    REQUIRE(hs.ok);
    CHECK(last.head_deflection_m >= hs.flexibility(0, 0) * last.head_shear_N);
    // Global equilibrium through the same quadrature.
    double force = 0.0;
    for (std::size_t i = 0; i < r.springs.size(); ++i) force += r.springs[i].p_N_m.back() * r.mesh.stations[i].weight_m;
    CHECK(force == Approx(last.head_shear_N).epsilon(1e-9));
  }
  std::vector<double> dy;
  for (std::size_t i = 1; i < y.size(); ++i) dy.push_back(std::abs(y[i] - y[i - 1]));
  std::ostringstream orders;
  for (std::size_t i = 1; i < dy.size(); ++i)
    if (dy[i] > 0) orders << " " << std::log2(dy[i - 1] / dy[i]);
  WARN("API sand pile, H = 1 MN, mesh refinement:" << table.str() << "\n  observed orders (y, from successive differences):"
                                                   << orders.str());
  // Converging: successive changes shrink, and the last refinement changes y and M by < 1e-4.
  for (std::size_t i = 1; i < dy.size(); ++i) CHECK(dy[i] < dy[i - 1]);
  CHECK(dy.back() <= 1e-4 * std::abs(y.back()));
  CHECK(std::abs(m_max.back() - m_max[m_max.size() - 2]) <= 1e-4 * m_max.back());
}

}  // namespace
}  // namespace dembeam::beam
