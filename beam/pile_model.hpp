// Discrete pile–soil system: assembly of the nonlinear residual
//   R(u) = (K_b - K_g) u + Σ_stations N p(N u) w + K_springs u - F_ext(load)
// and of its Jacobian on a CSC pattern built once, for cubic Hermite elements on p–y springs.
//
// Sign conventions (SI): z depth [m] positive down; w lateral deflection [m]; θ = dw/dz
// slope [rad]; bending moment M = EI w'' [N m]; shear V = EI w''' + P w' [N] (so dV/dz = -p + q,
// dM/dz = V). A positive head shear H and a positive head moment M_h both push the head towards
// +w (LPILE convention); M_h is work-conjugate to -θ. Springs resist with p(w) (same sign as w).
//
// Prescribed DOFs (head deflection under displacement control, zero head slope for a fixed
// head, an infinitely stiff toe spring) replace their residual row by s_i (u_i - ū_i), with s_i a
// stiffness scale of that row; the Jacobian pattern is unchanged.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <functional>
#include <memory>
#include <sundials/sundials_types.h>
#include <vector>

#include "beam/hermite_element.hpp"
#include "beam/pile_mesh.hpp"
#include "beam/pile_spec.hpp"
#include "beam/soil_reaction.hpp"
#include "beam/static_solver.hpp"
#include "core/status.hpp"

namespace dembeam::beam {

/// Makes the spring of one station: depth below ground [m] and pile width [m] -> a virgin
/// SoilReaction, or nullptr where there is no soil (the station then resists nothing). Layering, p-multipliers and the p–y law are the factory's business.
using SpringFactory =
    std::function<std::unique_ptr<SoilReaction>(double depth_m, double diameter_m)>;

/// The load applied in one (sub-)step.
struct LoadState {
  double head_shear_N = 0.0;       ///< kForce: applied head shear [N]
  double head_moment_Nm = 0.0;     ///< kForce: applied head moment [N m] (ignored for a fixed head)
  double load_factor = 0.0;        ///< multiplier of the distributed loads [-]
  double head_deflection_m = 0.0;  ///< kDisplacement: prescribed head deflection [m]
};

/// Internal forces and soil reaction at the nodes of a solution.
struct NodeProfile {
  std::vector<double> z_m;        ///< node depth [m]
  std::vector<double> y_m;        ///< deflection [m]
  std::vector<double> theta_rad;  ///< slope dw/dz [rad]
  std::vector<double> M_Nm;       ///< bending moment EI w'' [N m] (from element end forces)
  std::vector<double> V_N;        ///< shear EI w''' + P w' [N] (from element end forces)
  std::vector<double> p_N_m;      ///< soil resistance per length [N/m] (extrapolated from stations)
};

/// The pile–soil system of one analysis. Owns one SoilReaction per station.
class PileModel final : public NonlinearSystem {
 public:
  /// Builds mesh, springs (one `factory` call per station) and the Jacobian pattern.
  PileModel(const PileSpec& pile, const HeadSpec& head, ControlKind control,
            std::vector<DistributedLoad> distributed, const SpringFactory& factory);

  /// The mesh (nodes, elements, spring stations).
  const PileMesh& mesh() const { return mesh_; }
  /// Number of unknowns (2 per node).
  int dofs() const { return mesh_.dofs(); }
  /// DOF index of the head deflection (always 0) and head slope (always 1).
  static constexpr int kHeadW = 0, kHeadTheta = 1;

  /// Select the load of the next evaluations.
  void set_load(const LoadState& load) { load_ = load; }
  /// The load of the evaluations.
  const LoadState& load() const { return load_; }

  /// NonlinearSystem: number of unknowns.
  int size() const override { return dofs(); }
  /// Residual with prescribed DOFs enforced [N, N m]. Trial-evaluates every spring at u.
  Status residual(const double* u, double* r) override;
  /// Jacobian values (CSC order of jacobian_pattern()) at u; reuses the tangents of the last
  /// residual call when u is the same point.
  Status jacobian(const double* u, double* values) override;
  /// Residual at the state u + du (du: a correction of the size of u's rounding; nullptr = 0)
  /// and the magnitudes of its terms; prescribed DOFs enforced. Trial-evaluates every spring
  /// at u + du. Element internal forces are formed from the element deformations
  /// (element_end_forces), accurate to a few ulps of the element forces.
  bool split_residual(const double* u, const double* du, double* r, double* m, Status* status) override;
  /// The Jacobian pattern (values are scratch; refilled by jacobian()).
  SparseJacobian& jacobian_pattern() override { return jac_; }
  /// Row scale s_i of a prescribed DOF [N/m or N m/rad] (diagonal beam stiffness there).
  double row_scale(int dof) const { return row_scale_[dof]; }

  /// Residual without prescribed-DOF rows: internal minus external generalised forces. Its
  /// entry at a prescribed DOF is the support reaction needed there.
  Status raw_residual(const Eigen::VectorXd& u, Eigen::VectorXd* r);

  /// Linear tangent at u = 0 with each spring's initial stiffness, head free (no head spring,
  /// no fixity, no prescribed head deflection); toe springs/fixities kept. Used for the head
  /// stiffness matrix.
  SparseJacobian initial_tangent_free_head() const;

  /// Accept the last trial of every spring (call right after a converged solve, whose last
  /// residual evaluation is at the solution).
  void commit();
  /// Forget every spring trial since the last commit (failed attempt).
  void revert();

  /// Whether DOF `dof` is prescribed (its row is s_i (u_i - ū_i)).
  bool is_prescribed(int dof) const { return prescribed_[dof]; }

  /// Node profile of the solution u (trial-evaluates the springs at u).
  Status profile(const Eigen::VectorXd& u, NodeProfile* out);
  /// Deflection and resistance at every station for the solution of the last residual call.
  const std::vector<double>& station_y() const { return st_y_; }
  const std::vector<double>& station_p() const { return st_p_; }
  /// The spring of station i (read-only use: name, backbone sampling via fresh_copy()).
  const SoilReaction& spring(int i) const { return *springs_[i]; }
  /// Number of spring stations (= mesh().stations.size()).
  int stations() const { return static_cast<int>(springs_.size()); }
  /// Head shear [N] and head moment [N m] acting on the pile for solution u: applied values,
  /// or the support reactions where the head DOF is prescribed.
  Status head_actions(const Eigen::VectorXd& u, double* shear_N, double* moment_Nm);

 private:
  Status evaluate_springs(const double* u, const double* du = nullptr);
  void element_dofs(int e, const double* u, Vec4* ue) const;
  /// Internal minus external forces at u + du (du may be nullptr) from st_p_; m (may be
  /// nullptr) receives the magnitudes of the terms of each row.
  void assemble_raw(const double* u, const double* du, double* r, double* m) const;
  /// End forces of element e at u + du: from its deformations, plus (K_b - K_g) du_e.
  Vec4 element_forces(int e, const double* u, const double* du, Vec4* magnitude) const;
  double prescribed_value(int dof) const;

  PileMesh mesh_;
  HeadSpec head_;
  ControlKind control_;
  double axial_N_;
  double toe_shear_k_, toe_moment_k_;
  std::vector<DistributedLoad> distributed_;
  std::vector<std::unique_ptr<SoilReaction>> springs_;
  std::vector<Mat4> k_el_;                   // K_b - K_g per element
  std::vector<Vec4> q_el_;                   // ∫ N q dz per element at load factor 1
  std::vector<std::array<sunindextype, 16>> el_idx_;  // value positions of element blocks
  std::vector<std::vector<sunindextype>> row_idx_;    // value positions of each prescribed row
  std::vector<sunindextype> diag_idx_;
  std::vector<char> prescribed_;
  std::vector<double> row_scale_;
  SparseJacobian jac_;
  LoadState load_;
  // Station state of the last spring evaluation.
  std::vector<double> st_y_, st_p_, st_k_, last_u_, last_du_;  // last_du_ empty: du = 0
  bool have_eval_ = false;
};

}  // namespace dembeam::beam
