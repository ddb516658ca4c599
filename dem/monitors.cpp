// Monitors on demand: stress, energies, coordination, porosity of a region, contacts and
// per-particle stress for output.
#include "dem/engine.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/check.hpp"
#include "dem/pair_kernel.hpp"

namespace dembeam::dem {

namespace {
/// Every touching pair once: f(i, j, entry, del = x_i − x_j, r_i + r_j) for each upper entry
/// (j > i) of the neighbour list whose spheres overlap.
template <class F>
void for_each_touching_pair(const ParticleStore& ps, const std::vector<std::int64_t>& row,
                            const std::vector<std::int32_t>& nbr, F&& f) {
  for (Eigen::Index i = 0; i < ps.size(); ++i) {
    for (std::int64_t p = row[static_cast<std::size_t>(i)]; p < row[static_cast<std::size_t>(i) + 1]; ++p) {
      const std::int32_t j = nbr[static_cast<std::size_t>(p)];
      if (j < i) continue;  // each pair once
      const Eigen::Vector3d del = ps.x.col(i) - ps.x.col(j);
      const double rs = ps.r[i] + ps.r[j];
      if (del.squaredNorm() >= rs * rs) continue;
      f(i, j, p, del, rs);
    }
  }
}
}  // namespace

// ------------------------------------------------------------------ monitors
Box Engine::domain() const {
  Box b;
  b.lo = p_.x.rowwise().minCoeff() - Eigen::Vector3d::Constant(p_.r.maxCoeff());
  b.hi = p_.x.rowwise().maxCoeff() + Eigen::Vector3d::Constant(p_.r.maxCoeff());
  for (const PlaneWall& w : planes_) {
    for (int a = 0; a < 3; ++a) {
      if (std::fabs(std::fabs(w.normal[a]) - 1.0) > 1e-12) continue;
      if (w.normal[a] > 0) b.lo[a] = w.point[a];
      else b.hi[a] = w.point[a];
    }
  }
  return b;
}

Eigen::Vector3d Engine::pair_force(std::int64_t p) const {
  const double* r = res_.data() + kPairResult * static_cast<std::size_t>(slot_[static_cast<std::size_t>(p)]);
  return {r[0], r[1], r[2]};
}

Monitors Engine::monitors(double volume) const {
  DB_CHECK(!observing_, "monitors() read by a step observer (inside advance() the pair results are an earlier step's)");
  Monitors m;
  const Eigen::Index n = p_.size();
  m.volume = volume > 0 ? volume : domain().volume();
  std::vector<int> nc(static_cast<std::size_t>(n), 0);
  double sum_fc = 0.0;
  long nfc = 0;
  for_each_touching_pair(p_, row_, nbr_, [&](Eigen::Index i, std::int32_t j, std::int64_t p,
                                             const Eigen::Vector3d& del, double rs) {
    const Eigen::Vector3d fi = pair_force(p);
    ++m.contacts;
    ++nc[static_cast<std::size_t>(i)];
    ++nc[static_cast<std::size_t>(j)];
    m.stress_pair += fi * del.transpose();
    sum_fc += fi.norm();
    ++nfc;
    const std::size_t nu = hist_.size() / 3, q = static_cast<std::size_t>(slot_[static_cast<std::size_t>(p)]);
    const double h[3] = {hist_[q], hist_[nu + q], hist_[2 * nu + q]};
    m.elastic_energy += contact_energy(law_, rs - del.norm(), p_.r[i], p_.r[j], h,
                                       pair_stiffness_factor(p_.kf[i], p_.kf[j]));
  });
  m.stress_pair /= m.volume;
  Eigen::Matrix3d sw = Eigen::Matrix3d::Zero();
  auto walls = [&](const WallContacts& wc, double mu, const PlaneWall* pw, const CylinderWall* cw) {
    for (std::size_t c = 0; c < wc.particle.size(); ++c) {
      const Eigen::Vector3d fw(wc.force[3 * c], wc.force[3 * c + 1], wc.force[3 * c + 2]);
      if (fw.squaredNorm() == 0.0) continue;
      const std::int32_t i = wc.particle[c];
      ++m.wall_contacts;
      ++nc[static_cast<std::size_t>(i)];
      // branch from the contact point to the centre
      Eigen::Vector3d branch;
      if (pw != nullptr) {
        const double dist = (p_.x.col(i) - pw->point).dot(pw->normal);
        branch = dist * pw->normal;
      } else if (cw->closed_bottom && p_.x(2, i) < cw->z_min) {  // toe plate: from its contact point
        branch = p_.x.col(i) - cw->centre - Eigen::Vector3d(wc.arm[3 * c], wc.arm[3 * c + 1], wc.arm[3 * c + 2]);
      } else {
        Eigen::Vector3d d = p_.x.col(i) - cw->centre;
        d[2] = 0;
        const double dh = d.norm();
        branch = d / dh * (dh - cw->radius);
      }
      sw += (-fw) * branch.transpose();
      sum_fc += fw.norm();
      ++nfc;
      const double delta = p_.r[i] - branch.norm();
      LawParams Pw = wall_law_;  // the grain's ball in series with a wall ball of its stiffness
      Pw.kn *= p_.kf[i];
      Pw.kt *= p_.kf[i];
      m.elastic_energy += contact_energy(Pw, delta, p_.r[i], p_.r[i], &wc.hist[3 * c]);
      (void)mu;
    }
  };
  for (const PlaneWall& w : planes_) walls(w.contacts, w.friction, &w, nullptr);
  for (const CylinderWall& cw : cyl_)
    if (cw.active) walls(cw.contacts, cw.friction, nullptr, &cw);
  m.stress = m.stress_pair + sw / m.volume;
  m.mean_stress_pair = m.stress_pair.trace() / 3.0;
  m.mean_stress = m.stress.trace() / 3.0;
  double sum_fu = 0.0, v2 = 0.0, dsum = 0.0, msum = 0.0;
  const Eigen::Vector3d g(spec_.gravity[0], spec_.gravity[1], spec_.gravity[2]);
  for (Eigen::Index i = 0; i < n; ++i) {
    sum_fu += p_.f.col(i).norm();
    m.kinetic_energy += 0.5 * p_.m[i] * p_.v.col(i).squaredNorm();
    m.rotational_energy += 0.5 / p_.inv_i[i] * p_.w.col(i).squaredNorm();
    v2 += p_.v.col(i).squaredNorm();
    dsum += 2.0 * p_.r[i];
    msum += p_.m[i];
    if (nc[static_cast<std::size_t>(i)] < 2) ++m.rattlers;
  }
  m.coordination = n > 0 ? 2.0 * m.contacts / static_cast<double>(n) : 0.0;
  m.unbalanced_force_ratio = nfc > 0 && sum_fc > 0 ? (sum_fu / n) / (sum_fc / nfc) : 0.0;
  const double rho = contact_.density;
  const double v_rms = std::sqrt(v2 / std::max<Eigen::Index>(n, 1));
  m.inertial_number = m.mean_stress > 0 ? v_rms / std::sqrt(m.mean_stress / rho) : 0.0;
  (void)dsum; (void)msum;
  return m;
}

double Engine::porosity(const Box& region) const {
  double solid = 0.0;
  const Eigen::Index n = p_.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double r = p_.r[i];
    const Eigen::Vector3d c = p_.x.col(i);
    bool inside = true, outside = false;
    for (int a = 0; a < 3; ++a) {
      if (c[a] + r <= region.lo[a] || c[a] - r >= region.hi[a]) outside = true;
      if (c[a] - r < region.lo[a] || c[a] + r > region.hi[a]) inside = false;
    }
    if (outside) continue;
    if (inside) { solid += 4.0 / 3.0 * std::numbers::pi * r * r * r; continue; }
    // cut sphere: midpoint quadrature over z slices and x strips, chords exact in y
    const int ns = 48;
    const double zlo = std::max(c[2] - r, region.lo[2]), zhi = std::min(c[2] + r, region.hi[2]);
    const double dz = (zhi - zlo) / ns;
    double vol = 0.0;
    for (int kz = 0; kz < ns; ++kz) {
      const double z = zlo + (kz + 0.5) * dz - c[2];
      const double rr2 = r * r - z * z;
      if (rr2 <= 0) continue;
      const double rr = std::sqrt(rr2);
      const double xlo = std::max(c[0] - rr, region.lo[0]), xhi = std::min(c[0] + rr, region.hi[0]);
      if (xhi <= xlo) continue;
      const double dx = (xhi - xlo) / ns;
      double area = 0.0;
      for (int kx = 0; kx < ns; ++kx) {
        const double x = xlo + (kx + 0.5) * dx - c[0];
        const double h2 = rr2 - x * x;
        if (h2 <= 0) continue;
        const double h = std::sqrt(h2);
        const double ylo = std::max(c[1] - h, region.lo[1]), yhi = std::min(c[1] + h, region.hi[1]);
        if (yhi > ylo) area += (yhi - ylo) * dx;
      }
      vol += area * dz;
    }
    solid += vol;
  }
  return 1.0 - solid / region.volume();
}

void Engine::contacts(std::vector<std::int32_t>* ci, std::vector<std::int32_t>* cj,
                      std::vector<double>* fn) const {
  DB_CHECK(!observing_, "contacts() read by a step observer (inside advance() the pair results are an earlier step's)");
  ci->clear(); cj->clear(); fn->clear();
  for_each_touching_pair(p_, row_, nbr_, [&](Eigen::Index i, std::int32_t j, std::int64_t p,
                                             const Eigen::Vector3d& del, double) {
    const Eigen::Vector3d fi = pair_force(p);
    ci->push_back(static_cast<std::int32_t>(i));
    cj->push_back(j);
    fn->push_back(fi.dot(del.normalized()));
  });
}

std::vector<double> Engine::particle_stress() const {
  DB_CHECK(!observing_, "particle_stress() read by a step observer (inside advance() the pair results are an earlier step's)");
  const Eigen::Index n = p_.size();
  std::vector<Eigen::Matrix3d> s(static_cast<std::size_t>(n), Eigen::Matrix3d::Zero());
  for_each_touching_pair(p_, row_, nbr_, [&](Eigen::Index i, std::int32_t j, std::int64_t p,
                                             const Eigen::Vector3d& del, double) {
    const Eigen::Vector3d fi = pair_force(p);
    const Eigen::Vector3d nn = del.normalized();
    s[static_cast<std::size_t>(i)] += fi * (nn * p_.r[i]).transpose();   // branch centre->contact reversed
    s[static_cast<std::size_t>(j)] += (-fi) * (-nn * p_.r[j]).transpose();
  });
  std::vector<double> out(9 * static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double vp = 4.0 / 3.0 * std::numbers::pi * std::pow(p_.r[i], 3);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) out[9 * static_cast<std::size_t>(i) + 3 * a + b] = s[static_cast<std::size_t>(i)](a, b) / vp;
  }
  return out;
}

}  // namespace dembeam::dem
