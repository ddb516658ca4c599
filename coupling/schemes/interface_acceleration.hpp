// Acceleration of the interface fixed point x = H(x) of a partitioned coupling (x: cell
// offsets [m]; H: cells, then beam). Plain iteration x_{k+1} = H(x_k), constant under-relaxation,
// Aitken's dynamic relaxation (Irons–Tuck / Küttler–Wall) and IQN-ILS (Degroote et al. 2009,
// the interface quasi-Newton with an inverse Jacobian from a least-squares model, as in
// preCICE). Robust to constant data: a zero residual is a converged iterate (no update, no
// division), and secant columns that are zero or (nearly) linearly dependent on newer ones are
// dropped by a filtered modified Gram–Schmidt QR (relative tolerance `filter`, preCICE QR2-like),
// so duplicate columns (zero load increments, repeated iterates) never make the least-squares
// problem singular.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <string>

namespace dembeam::coupling {

enum class Acceleration { kNone, kConstant, kAitken, kIqnIls };

std::string to_string(Acceleration a);

struct AccelerationSpec {
  Acceleration method = Acceleration::kIqnIls;
  double omega0 = 0.5;      ///< first (and constant) relaxation factor [-]
  double omega_max = 2.0;   ///< Aitken |ω| cap [-]
  int max_columns = 50;     ///< IQN-ILS secant pairs kept [-]
  int reuse_steps = 0;      ///< IQN-ILS: keep columns of this many previous steps [-]
  double filter = 1e-8;     ///< IQN-ILS: drop a column whose orthogonal part is < filter × its norm
  /// IQN-ILS: an update x_{k+1} − x_k larger (‖·‖∞) than this × ‖r_k‖∞ (the plain iteration's
  /// step) is replaced by the relaxation x_k + omega0 r_k (a least-squares model fitted to
  /// noisy secants can extrapolate far beyond the residual); 0 = unbounded [-]
  double max_update_ratio = 0.0;
};

class InterfaceAccelerator {
 public:
  explicit InterfaceAccelerator(AccelerationSpec spec) : spec_(spec) {}
  /// New step: forget this step's history (IQN-ILS keeps `reuse_steps` previous steps' columns).
  void begin_step();
  /// Given the iterate x_k and H(x_k), the next iterate x_{k+1}.
  Eigen::VectorXd next(const Eigen::VectorXd& x, const Eigen::VectorXd& hx);
  /// Columns used by the last IQN-ILS update, and dropped by the filter so far (this step).
  int columns_used() const { return used_; }
  int columns_dropped() const { return dropped_; }
  /// IQN-ILS updates replaced by relaxation under max_update_ratio (this step).
  int updates_limited() const { return limited_; }
  double omega() const { return omega_; }
  /// Complete state as a blob (resume of a checkpointed coupling), and back.
  std::string save() const;
  /// load() refuses (UserError kIo) a blob that is damaged or whose vectors do not have `dim`
  /// values (the interface's size: one per cell).
  void load(const std::string& blob, Eigen::Index dim);

 private:
  AccelerationSpec spec_;
  bool have_prev_ = false;
  Eigen::VectorXd r_prev_, hx_prev_;
  double omega_ = 0.0;
  // IQN-ILS secant pairs (newest first): V = Δr, W = ΔH(x); step tag for reuse.
  std::deque<Eigen::VectorXd> v_, w_;
  std::deque<int> tag_;
  int step_ = 0;
  int used_ = 0, dropped_ = 0;
  int limited_ = 0;  // per step, not saved (a checkpoint lies between steps)
};

}  // namespace dembeam::coupling
