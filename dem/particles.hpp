// Structure-of-arrays particle store (STYLE §3.7): one contiguous array per field; vectors as
// Eigen::Matrix3Xd (xyz contiguous per particle). Kernels take only the arrays they need.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace dembeam::dem {

/// All particle state, SI units. Index = storage slot (changes with the spatial sort);
/// `id` is the stable identity given by the caller.
struct ParticleStore {
  Eigen::Matrix3Xd x;      ///< centre positions [m]
  Eigen::Matrix3Xd v;      ///< velocities [m/s]
  Eigen::Matrix3Xd w;      ///< angular velocities [rad/s]
  Eigen::Matrix3Xd f;      ///< total force of the last force evaluation [N]
  Eigen::Matrix3Xd t;      ///< total torque of the last force evaluation [N m]
  Eigen::VectorXd r;       ///< radius [m]
  Eigen::VectorXd m;       ///< mass [kg]
  Eigen::VectorXd inv_m;   ///< 1/mass [1/kg]
  Eigen::VectorXd inv_i;   ///< 1/(moment of inertia) [1/(kg m^2)], solid sphere I = 0.4 m r^2
  Eigen::VectorXd kf;      ///< stiffness factor c_i [-] of the grain's ball springs: its ball has
                           ///< c_i times the law's stiffness (1 for every grain: the law's own;
                           ///< Engine::set_stiffness_factors)
  std::vector<std::int64_t> id;  ///< stable identity of each slot

  /// Number of particles.
  Eigen::Index size() const { return r.size(); }
  /// Resizes every array to n particles (contents unspecified).
  void resize(Eigen::Index n);
  /// Sets radius, density -> mass and inertia of slot i (solid sphere).
  void set_sphere(Eigen::Index i, double radius, double density);
  /// Appends particles at positions `pos` (3×n) with radii `rad` [m], at rest, ids continuing
  /// from the current count.
  void add(const Eigen::Matrix3Xd& pos, const Eigen::VectorXd& rad, double density);
  /// Reorders all fields: new slot k holds old slot perm[k].
  void permute(const std::vector<std::int32_t>& perm);
};

}  // namespace dembeam::dem
