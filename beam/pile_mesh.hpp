// Finite-element mesh of a pile: nodes along the depth axis z (positive down, head at
// z = -stick_up), cubic Hermite elements, and the soil-spring integration stations (Gauss points
// of the embedded elements). A node is always placed at every section break and at the ground
// surface, so no element straddles the ground or a section change.
#pragma once

#include <vector>

#include "beam/pile_spec.hpp"

namespace dembeam::beam {

/// One beam element between nodes `first_node` and `first_node + 1`.
struct BeamElement {
  int first_node = 0;
  double length_m = 0.0;
  double bending_stiffness_Nm2 = 0.0;  ///< EI of the section [N m^2]
  double diameter_m = 0.0;             ///< outer diameter [m]
  bool embedded = false;               ///< below the ground surface (carries springs)
};

/// A soil-spring integration station: one Gauss point of an embedded element.
struct SpringStation {
  int element = 0;
  double xi = 0.0;          ///< local coordinate in [0, 1]
  double z_m = 0.0;         ///< depth below ground [m]
  double weight_m = 0.0;    ///< Gauss weight times element length [m]
  double diameter_m = 0.0;  ///< pile width at the station [m]
};

/// Nodes, elements and stations of one pile.
struct PileMesh {
  std::vector<double> z_m;               ///< node depths, head (0) to toe [m]
  std::vector<BeamElement> elements;     ///< head to toe
  std::vector<SpringStation> stations;   ///< element by element, Gauss order
  int ground_node = 0;                   ///< index of the node at z = 0
  int stations_per_element = 0;          ///< Gauss points per embedded element

  /// Number of nodes.
  int nodes() const { return static_cast<int>(z_m.size()); }
  /// Number of unknowns: (w, θ) per node, node-major (2 i = w_i, 2 i + 1 = θ_i).
  int dofs() const { return 2 * nodes(); }
  /// Mean element length [m].
  double mean_element_length() const;
};

/// Build the mesh of `pile`: pile.elements elements distributed over the segments between
/// section breaks and the ground in proportion to their length (at least one each), uniform
/// within a segment. Throws InternalError (DB_CHECK) on a spec the loader should have rejected.
PileMesh build_pile_mesh(const PileSpec& pile);

}  // namespace dembeam::beam
