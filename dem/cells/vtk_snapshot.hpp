// ParaView snapshots of a DEM cell (legacy VTK PolyData, ASCII): the grains as points with
// radius/velocity/id (render with Glyph → Sphere, scale by radius), and the contact force
// network as lines joining the centres of touching grains with the normal force (seed Fig. 6:
// "each contact force is represented by a line segment that connects the centroids of two
// contact particles, and the width of the lines is proportional to the contact force").
#pragma once

#include <string>

#include "dem/engine.hpp"

namespace dembeam::dem {

/// Particles as VTK PolyData text: POINTS + point data radius_m, velocity_m_s, id.
std::string vtk_particles(const Engine& engine);
/// Grain–grain contact forces as VTK PolyData text: LINES + cell data fn_N; only contacts with
/// fn ≥ min_fraction × max fn are written (0 = all).
std::string vtk_force_chains(const Engine& engine, double min_fraction = 0.0);

}  // namespace dembeam::dem
