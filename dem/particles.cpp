#include "dem/particles.hpp"

#include <numbers>

namespace dembeam::dem {

void ParticleStore::resize(Eigen::Index n) {
  x.resize(3, n); v.resize(3, n); w.resize(3, n); f.resize(3, n); t.resize(3, n);
  r.resize(n); m.resize(n); inv_m.resize(n); inv_i.resize(n); kf.resize(n);
  id.resize(static_cast<std::size_t>(n));
}

void ParticleStore::set_sphere(Eigen::Index i, double radius, double density) {
  r[i] = radius;
  m[i] = density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  inv_m[i] = 1.0 / m[i];
  inv_i[i] = 1.0 / (0.4 * m[i] * radius * radius);
}

void ParticleStore::add(const Eigen::Matrix3Xd& pos, const Eigen::VectorXd& rad, double density) {
  const Eigen::Index n0 = size(), n = pos.cols();
  ParticleStore old = *this;
  resize(n0 + n);
  if (n0 > 0) {
    x.leftCols(n0) = old.x; v.leftCols(n0) = old.v; w.leftCols(n0) = old.w;
    f.leftCols(n0) = old.f; t.leftCols(n0) = old.t;
    r.head(n0) = old.r; m.head(n0) = old.m; inv_m.head(n0) = old.inv_m; inv_i.head(n0) = old.inv_i;
    kf.head(n0) = old.kf;
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index i = n0 + k;
    x.col(i) = pos.col(k);
    v.col(i).setZero(); w.col(i).setZero(); f.col(i).setZero(); t.col(i).setZero();
    set_sphere(i, rad[k], density);
    kf[i] = 1.0;
    id[static_cast<std::size_t>(i)] = (n0 > 0 ? old.id.back() + 1 : 0) + k;
  }
}

void ParticleStore::permute(const std::vector<std::int32_t>& perm) {
  ParticleStore old = *this;
  for (std::size_t k = 0; k < perm.size(); ++k) {
    const Eigen::Index o = perm[k], i = static_cast<Eigen::Index>(k);
    x.col(i) = old.x.col(o); v.col(i) = old.v.col(o); w.col(i) = old.w.col(o);
    f.col(i) = old.f.col(o); t.col(i) = old.t.col(o);
    r[i] = old.r[o]; m[i] = old.m[o]; inv_m[i] = old.inv_m[o]; inv_i[i] = old.inv_i[o];
    kf[i] = old.kf[o];
    id[k] = old.id[static_cast<std::size_t>(o)];
  }
}

}  // namespace dembeam::dem
