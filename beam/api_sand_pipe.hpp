#pragma once
// The API RP 2A sand reference pile of the beam's test and benchmark: a 0.61 m steel pipe
// (wall 25.4 mm, E = 200 GPa), 21 m embedded in sand of φ = 39° and γ' = 10 kN/m³ below a water
// table at the ground, loaded by head shear in equal steps.
#include "beam/pile_spec.hpp"
#include "beam/py/api_sand.hpp"

namespace dembeam::beam {

/// The pipe on `elements` beam elements, head shear step_N, 2 step_N, ..., steps × step_N.
inline PileAnalysisSpec api_sand_pipe(int elements, int steps, double step_N) {
  PileAnalysisSpec s;
  SectionSpec sec;
  sec.length_m = 21.0;
  sec.diameter_m = 0.61;
  sec.youngs_modulus_Pa = 2.0e11;
  sec.wall_thickness_m = 0.0254;
  s.pile.sections = {sec};
  s.pile.elements = elements;
  py::ApiSandPy api;
  api.friction_angle_deg = 39.0;
  api.unit_weight_N_m3 = 10.0e3;
  py::SoilLayer layer;
  layer.top_m = 0.0;
  layer.bottom_m = 21.0;
  layer.model = api;
  s.soil.layers = {layer};
  s.soil.water_table_depth_m = 0.0;
  for (int k = 1; k <= steps; ++k) s.loading.head_shear_N.push_back(step_N * k);
  return s;
}

}  // namespace dembeam::beam
