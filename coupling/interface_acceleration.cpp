#include "coupling/interface_acceleration.hpp"

#include <cmath>
#include <vector>

namespace dembeam::coupling {

std::string to_string(Acceleration a) {
  switch (a) {
    case Acceleration::kNone: return "none";
    case Acceleration::kConstant: return "constant";
    case Acceleration::kAitken: return "aitken";
    case Acceleration::kIqnIls: return "iqn_ils";
  }
  return "?";
}

void InterfaceAccelerator::begin_step() {
  have_prev_ = false;
  omega_ = spec_.omega0;
  ++step_;
  used_ = dropped_ = 0;
  while (!tag_.empty() && tag_.back() < step_ - spec_.reuse_steps) v_.pop_back(), w_.pop_back(), tag_.pop_back();
}

Eigen::VectorXd InterfaceAccelerator::next(const Eigen::VectorXd& x, const Eigen::VectorXd& hx) {
  const Eigen::VectorXd r = hx - x;
  if (!have_prev_) omega_ = spec_.omega0;
  Eigen::VectorXd out;
  switch (spec_.method) {
    case Acceleration::kNone:
      out = hx;
      break;
    case Acceleration::kConstant:
      out = x + spec_.omega0 * r;
      break;
    case Acceleration::kAitken: {
      if (have_prev_) {
        const Eigen::VectorXd dr = r - r_prev_;
        const double den = dr.squaredNorm();
        if (den > 0.0) {
          const double w = -omega_ * r_prev_.dot(dr) / den;
          if (std::isfinite(w)) omega_ = std::copysign(std::min(std::abs(w), spec_.omega_max), w);
        }
      }
      out = x + omega_ * r;
      break;
    }
    case Acceleration::kIqnIls: {
      if (have_prev_) {
        const Eigen::VectorXd dv = r - r_prev_, dw = hx - hx_prev_;
        v_.push_front(dv), w_.push_front(dw), tag_.push_front(step_);
        while (static_cast<int>(v_.size()) > spec_.max_columns) v_.pop_back(), w_.pop_back(), tag_.pop_back();
      }
      // Filtered modified Gram–Schmidt on V (newest first): Q R = V_kept.
      const int n = static_cast<int>(r.size());
      std::vector<Eigen::VectorXd> q;
      std::vector<int> kept;
      std::vector<std::vector<double>> rcol;  // R column of each kept vector
      for (int j = 0; j < static_cast<int>(v_.size()); ++j) {
        Eigen::VectorXd u = v_[j];
        const double nrm0 = u.norm();
        std::vector<double> rc(q.size() + 1, 0.0);
        for (std::size_t i = 0; i < q.size(); ++i) rc[i] = q[i].dot(u), u -= rc[i] * q[i];
        const double nrm = u.norm();
        if (!(nrm0 > 0.0) || nrm <= spec_.filter * nrm0 || !std::isfinite(nrm)) {
          ++dropped_;
          continue;
        }
        rc[q.size()] = nrm;
        q.push_back(u / nrm);
        kept.push_back(j);
        rcol.push_back(rc);
      }
      used_ = static_cast<int>(kept.size());
      if (kept.empty()) {
        out = x + spec_.omega0 * r;  // no model yet (or all columns constant): relaxation
      } else {
        // α = argmin ||V α + r||: R α = −Qᵀ r (back substitution).
        const int m = static_cast<int>(kept.size());
        Eigen::VectorXd b(m), alpha(m);
        for (int i = 0; i < m; ++i) b[i] = -q[i].dot(r);
        for (int i = m - 1; i >= 0; --i) {
          double s = b[i];
          for (int k = i + 1; k < m; ++k) s -= rcol[k][i] * alpha[k];
          alpha[i] = s / rcol[i][i];
        }
        out = hx;
        for (int i = 0; i < m; ++i) out += alpha[i] * w_[kept[i]];
        (void)n;
      }
      break;
    }
  }
  r_prev_ = r, hx_prev_ = hx, have_prev_ = true;
  return out;
}

}  // namespace dembeam::coupling
