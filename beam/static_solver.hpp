// Newton solver for the static pile equations R(u) = 0: SUNDIALS KINSOL (6.4.1) with line
// search, the Jacobian as a SUNMatrix_Sparse in CSC with a pattern fixed at construction, and
// SUNLinSol_KLU (pitfalls: docs/kinsol_klu.md). A dense Eigen LU Newton with the
// same acceptance rules is kept as a second backend, used only as the benchmark baseline.
// Expected numerical failure is returned as data (NewtonReport), never thrown.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>
#include <sundials/sundials_types.h>

#include "core/status.hpp"

namespace dembeam::beam {

/// CSC sparse matrix with SUNDIALS' index type (int64 on Debian); its pattern is fixed.
using SparseJacobian = Eigen::SparseMatrix<double, Eigen::ColMajor, sunindextype>;

/// A square nonlinear system with a fixed-pattern sparse Jacobian.
class NonlinearSystem {
 public:
  virtual ~NonlinearSystem() = default;
  /// Number of unknowns.
  virtual int size() const = 0;
  /// The compressed Jacobian pattern. Its values are scratch space for jacobian().
  virtual SparseJacobian& jacobian_pattern() = 0;
  /// r = R(u). kRecoverable: u outside the model's domain (the solver backs off / fails softly).
  virtual Status residual(const double* u, double* r) = 0;
  /// Every value of dR/du at u in the CSC order of jacobian_pattern() (explicit zeros kept).
  virtual Status jacobian(const double* u, double* values) = 0;
  /// Optional (false: not provided): r = R at the state u + du, a double u with a correction du
  /// of the size of its rounding, evaluated without rounding u + du to double, and m_i = the
  /// sum of the magnitudes of the terms row i is formed from (its rounding error is a small
  /// multiple of eps m_i). A system that provides it lets the solver refine a stalled iterate
  /// below the representation floor of double u (StaticSolver::solve).
  virtual bool split_residual(const double* /*u*/, const double* /*du*/, double* /*r*/, double* /*m*/,
                              Status* /*status*/) {
    return false;
  }
};

/// Controls of one Newton solve.
struct NewtonOptions {
  double residual_tolerance = 1e-10;  ///< on max_i |f_scale_i R_i|
  double step_tolerance = 1e-14;      ///< on max_i |u_scale_i Δu_i|
  int max_iterations = 50;
  bool line_search = true;            ///< KIN_LINESEARCH, else KIN_NONE (full Newton)
  double max_newton_step = 0.0;       ///< scaled L2 cap of one step; 0 = 1e3 sqrt(n)
  /// A solve that stalls above residual_tolerance is accepted only at its computed round-off
  /// floor, and only if its scaled residual is at most this (above it the system cannot be
  /// solved to a meaningful accuracy in double precision: not converged).
  double max_floor_residual = 1e-3;
  /// After convergence, count the negative pivots of the tangent's free block (LDLT):
  /// a positive count means the equilibrium found is unstable (e.g. P-Δ above buckling).
  bool check_stability = true;
};

/// Outcome of one Newton solve.
struct NewtonReport {
  bool converged = false;
  Status status = Status::kOk;     ///< kRecoverable: did not converge; kFatal: callback fatal
  int flag = 0;                    ///< KINSOL return flag (dense backend: 0 ok, -1 failed)
  std::string flag_name;           ///< KINGetReturnFlagName(flag) or a dense-backend label
  std::string message;             ///< last KINSOL error message or why it stopped
  long iterations = 0;             ///< nonlinear iterations
  long residual_evals = 0;
  long jacobian_evals = 0;
  long backtracks = 0;             ///< line-search step reductions
  long factorizations = 0;         ///< linear-solver setups (KLU factor/refactor or LU)
  double residual_initial = 0.0;   ///< max-norm of f_scale R at the initial guess
  double residual_final = 0.0;     ///< max-norm of f_scale R at the returned u
  /// Round-off floor of the scaled residual at the returned state (computed when the solve ends
  /// with a usable iterate; 0 if not computed): 64 eps max_i f_i m_i, with m_i the sum of the
  /// magnitudes of the terms of row i (NonlinearSystem::split_residual) plus Σ_j |J_ij du_j|
  /// for a refined state; Σ_j |J_ij u_j| (the representation floor of double u) for a system
  /// without split_residual.
  double roundoff_floor = 0.0;
  /// Refinement steps on the state u + du after the Newton iteration stalled above the
  /// tolerance (0: none). The state's residual is residual_final; u is returned rounded to
  /// double, which can move its residual up to the representation floor of double u
  /// (about 10 eps max_i f_i Σ_j |J_ij u_j|, far below any use of u).
  long refinements = 0;
  /// Converged above residual_tolerance, at (below) roundoff_floor: callers report it.
  bool at_floor = false;
  /// Negative pivots of the LDLT of the tangent's free block at a converged u (rows that are
  /// pure constraints, one nonzero on the diagonal, are left out); -1: not checked (option
  /// off, not converged, or the free block is not symmetric).
  int negative_pivots = -1;
  double wall_s = 0.0;
};

/// Newton solver bound to one NonlinearSystem (which must outlive it). Owns every SUNDIALS
/// handle (context, vectors, sparse matrix, KLU solver, KINSOL memory) for its lifetime.
class StaticSolver {
 public:
  /// kKinsolKlu: KINSOL + KLU (production); kDenseEigenLu: dense Newton (benchmark baseline).
  enum class Backend { kKinsolKlu, kDenseEigenLu };
  /// Creates every SUNDIALS object once (context, vectors, CSC matrix with the system's nnz,
  /// KLU with natural ordering, KINSOL memory). Throws InternalError if SUNDIALS refuses.
  explicit StaticSolver(NonlinearSystem& system, Backend backend = Backend::kKinsolKlu);
  /// Frees the SUNDIALS objects (KINSOL memory first, context last).
  ~StaticSolver();
  StaticSolver(const StaticSolver&) = delete;
  StaticSolver& operator=(const StaticSolver&) = delete;

  /// Solve R(u) = 0 from the initial guess u (overwritten with the last iterate). u_scale and
  /// f_scale must be strictly positive (typical 1/|u_i| and 1/|R_i|). On return the system's
  /// last residual evaluation is at the returned u.
  NewtonReport solve(Eigen::VectorXd& u, const Eigen::VectorXd& u_scale,
                     const Eigen::VectorXd& f_scale, const NewtonOptions& options);

  /// The backend chosen at construction.
  Backend backend() const { return backend_; }

 private:
  NewtonReport solve_kinsol(Eigen::VectorXd& u, const Eigen::VectorXd& u_scale,
                            const Eigen::VectorXd& f_scale, const NewtonOptions& options);
  NewtonReport solve_dense(Eigen::VectorXd& u, const Eigen::VectorXd& u_scale,
                           const Eigen::VectorXd& f_scale, const NewtonOptions& options);
  /// Max-norm of f_scale R(u) at u (re-evaluates; leaves the system's trial state at u).
  Status scaled_residual_norm(const Eigen::VectorXd& u, const Eigen::VectorXd& f_scale,
                              double* norm, Eigen::VectorXd* r);
  /// Round-off floor of the scaled residual at the state u + du (NewtonReport::roundoff_floor).
  double roundoff_floor(const Eigen::VectorXd& u, const Eigen::VectorXd& du, const Eigen::VectorXd& f_scale);
  /// Refinement of a stalled iterate u: du -= J(u)^-1 R(u + du) (split_residual, the Jacobian
  /// factorised once) while the scaled residual falls by half a step and is above the
  /// tolerance. Returns false (du = 0) when the system has no split_residual.
  bool refine(const Eigen::VectorXd& u, const Eigen::VectorXd& f_scale, const NewtonOptions& opt,
              Eigen::VectorXd* du, NewtonReport* rep);
  /// Negative pivots of the tangent's free block at u (see NewtonReport::negative_pivots).
  int count_negative_pivots(const Eigen::VectorXd& u);
  /// The acceptance rules shared by both backends, once the iteration has stopped at u with a
  /// usable residual: tolerance, else refinement (refine) and round-off floor (bounded), then
  /// the stability count. u becomes the (refined) state rounded to double; leaves the
  /// system's last trial at u.
  void accept(Eigen::VectorXd& u, const Eigen::VectorXd& f_scale, const NewtonOptions& opt,
              NewtonReport* rep);

  struct Kinsol;  // RAII SUNDIALS handles
  NonlinearSystem& system_;
  Backend backend_;
  std::unique_ptr<Kinsol> kin_;
};

}  // namespace dembeam::beam
