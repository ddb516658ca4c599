#include "coupling/schemes/interface_acceleration.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "dem/cells/cell_common.hpp"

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
  used_ = dropped_ = limited_ = 0;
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
        const double rn = r.lpNorm<Eigen::Infinity>();
        if (spec_.max_update_ratio > 0 &&
            !((out - x).lpNorm<Eigen::Infinity>() <= spec_.max_update_ratio * rn)) {
          out = x + spec_.omega0 * r;  // the model's step is out of proportion: relaxation
          ++limited_;
        }
      }
      break;
    }
  }
  r_prev_ = r, hx_prev_ = hx, have_prev_ = true;
  return out;
}

namespace {
void put_vec(dem::BlobWriter& w, const Eigen::VectorXd& v) {
  w.i64(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) w.f64(v[i]);
}
/// A vector of `dim` values (or none when `may_be_empty`), all finite.
Eigen::VectorXd get_vec(dem::BlobReader& r, Eigen::Index dim, bool may_be_empty = false) {
  const std::int64_t n = r.i64();
  if (!(n == dim || (may_be_empty && n == 0))) r.fail("a vector of " + std::to_string(n) + " values, " + std::to_string(dim) + " expected");
  r.need_items(static_cast<std::uint64_t>(n), sizeof(double));
  Eigen::VectorXd v(n);
  for (std::int64_t i = 0; i < n; ++i) v[i] = r.f64();
  if (!v.allFinite()) r.fail("a non-finite value");
  return v;
}
}  // namespace

std::string InterfaceAccelerator::save() const {
  dem::BlobWriter w;
  w.str("dembeam-accelerator-1");
  w.i64(have_prev_), put_vec(w, r_prev_), put_vec(w, hx_prev_), w.f64(omega_);
  w.i64(static_cast<std::int64_t>(v_.size()));
  for (std::size_t k = 0; k < v_.size(); ++k) put_vec(w, v_[k]), put_vec(w, w_[k]), w.i64(tag_[k]);
  w.i64(step_), w.i64(used_), w.i64(dropped_);
  return w.b;
}

void InterfaceAccelerator::load(const std::string& blob, Eigen::Index dim) {
  dem::BlobReader r{blob, 0, "interface accelerator checkpoint"};
  if (r.str() != "dembeam-accelerator-1") throw UserError("not an interface-accelerator checkpoint", exit_code::kIo);
  const std::int64_t hp = r.i64();
  if (hp != 0 && hp != 1) r.fail("a corrupt flag");
  const bool have_prev = hp == 1;
  // before the first iteration the previous residual is empty; afterwards it has dim values
  Eigen::VectorXd r_prev = get_vec(r, dim, !have_prev), hx_prev = get_vec(r, dim, !have_prev);
  if (r_prev.size() != hx_prev.size()) r.fail("previous residual and H(x) of different sizes");
  const double omega = r.f64();
  if (!std::isfinite(omega)) r.fail("a non-finite relaxation factor");
  const std::int64_t n = r.i64();
  if (n < 0 || n > spec_.max_columns) r.fail(std::to_string(n) + " secant columns");
  std::deque<Eigen::VectorXd> v, w;
  std::vector<std::int64_t> raw_tag;
  for (std::int64_t k = 0; k < n; ++k) {
    v.push_back(get_vec(r, dim));
    w.push_back(get_vec(r, dim));
    raw_tag.push_back(r.i64());
  }
  const std::int64_t step = r.i64(), used = r.i64(), dropped = r.i64();
  // The raw tags are checked before any conversion: a cast to int would keep the low 32 bits
  // of a tag outside [0, 2^31) and could bring it into range.
  std::deque<int> tag;
  for (const std::int64_t t : raw_tag) {
    if (t < 0 || t > std::numeric_limits<int>::max()) r.fail("a secant-column step tag of " + std::to_string(t));
    if (t > step) r.fail("a secant column of a later step");
    tag.push_back(static_cast<int>(t));
  }
  if (step < 0 || step > 100000000 || used < 0 || used > spec_.max_columns || dropped < 0 || dropped > 100000000)
    r.fail("corrupt counters");
  r.finish();
  have_prev_ = have_prev, r_prev_ = std::move(r_prev), hx_prev_ = std::move(hx_prev), omega_ = omega;
  v_ = std::move(v), w_ = std::move(w), tag_ = std::move(tag);
  step_ = static_cast<int>(step), used_ = static_cast<int>(used), dropped_ = static_cast<int>(dropped);
}

}  // namespace dembeam::coupling
