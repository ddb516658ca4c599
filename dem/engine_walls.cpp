// Walls: their motion at the start of a step, the grain–wall and grain–cylinder contacts
// (evaluated per particle inside the sweep), their totals, and the PFC servo.
#include "dem/engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dembeam::dem {

// ------------------------------------------------------------------ walls moved
void Engine::move_walls() {
  // walls move with their (kinematic or servo) velocity; a wall that moved more than skin/2
  // since the last build forces a rebuild (folded into the displacement reduction)
  const double dt = spec_.dt;
  double wd2 = 0.0;
  for (PlaneWall& w : planes_) {
    if (w.motion != WallMotion::kFixed) w.point += dt * w.velocity;
    wd2 = std::max(wd2, (w.point - w.point_at_build).squaredNorm());
  }
  for (CylinderWall& c : cyl_) {
    if (!c.active) continue;
    c.centre += dt * c.velocity;
    wd2 = std::max(wd2, (c.centre - c.centre_at_build).squaredNorm());
  }
  const double half = 0.5 * spec_.skin;
  md2_ = (rebuild_pending_ || wd2 > half * half) ? std::numeric_limits<double>::infinity() : 0.0;
  ke_part_.assign(static_cast<std::size_t>(effective_threads(spec_.threads)), 0.0);
  md2_part_.assign(ke_part_.size(), 0.0);
  acc_part_.assign(ke_part_.size(), 0.0);
  best_v2_ = -1.0;
  best_slot_ = -1;
}

// ------------------------------------------------------------------ phase 4: walls
void Engine::wall_contact(Eigen::Index i, std::int32_t wall, std::int32_t c, double* fi, double* ti) {
  const double zero3[3] = {0, 0, 0};
  const double ri = p_.r[i];
  const double* xi = p_.x.col(i).data();
  double del[3], arm[3], vr[3];
  double rsq;
  const Eigen::Vector3d* vw;
  WallContacts* wc;
  LawParams P = wall_law_;
  if (law_.per_grain) {  // the grain's ball (c_i k) in series with a wall ball of the same stiffness
    P.kn *= p_.kf[i];
    P.kt *= p_.kf[i];
  }
  if (wall < static_cast<std::int32_t>(planes_.size())) {
    const PlaneWall& w = planes_[static_cast<std::size_t>(wall)];
    wc = const_cast<WallContacts*>(&w.contacts);
    const double dist = (xi[0] - w.point[0]) * w.normal[0] + (xi[1] - w.point[1]) * w.normal[1] +
                        (xi[2] - w.point[2]) * w.normal[2];
    if (dist >= ri) {
      double* h = &wc->hist[3 * static_cast<std::size_t>(c)];
      double* fw = &wc->force[3 * static_cast<std::size_t>(c)];
      h[0] = h[1] = h[2] = 0.0;
      fw[0] = fw[1] = fw[2] = 0.0;
      return;
    }
    P.mu = w.friction;
    vw = &w.velocity;
    const double dd = std::max(dist, 1e-9 * ri);
    for (int k = 0; k < 3; ++k) {
      del[k] = dd * w.normal[k];
      arm[k] = xi[k] - dist * w.normal[k] - w.point[k];
    }
    rsq = dd * dd;
  } else {  // a vertical cylinder (the pile or a pile segment), grains outside
    CylinderWall& w = cyl_[static_cast<std::size_t>(wall) - planes_.size()];
    wc = &w.contacts;
    const double dx = xi[0] - w.centre[0], dy = xi[1] - w.centre[1], z = xi[2];
    const double dh = std::sqrt(dx * dx + dy * dy);
    const double gap = dh - w.radius;
    if (w.closed_bottom && z < w.z_min) {  // below a closed toe: the nearest point of its disc
      const double s = dh > w.radius ? w.radius / dh : 1.0;  // (face, or rim when outside)
      del[0] = dx - s * dx; del[1] = dy - s * dy; del[2] = z - w.z_min;
      rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
      if (rsq >= ri * ri) {
        double* h = &wc->hist[3 * static_cast<std::size_t>(c)];
        double* fw = &wc->force[3 * static_cast<std::size_t>(c)];
        h[0] = h[1] = h[2] = 0.0;
        fw[0] = fw[1] = fw[2] = 0.0;
        return;
      }
      const double floor = 1e-9 * ri;
      if (rsq < floor * floor) {  // centre on the disc: push straight down
        del[0] = del[1] = 0.0; del[2] = -floor;
        rsq = floor * floor;
      }
      arm[0] = s * dx; arm[1] = s * dy; arm[2] = w.z_min - w.centre[2];
    } else {
      if (gap >= ri || z < w.z_min || z >= w.z_max || dh == 0.0) {  // z ∈ [z_min, z_max)
        double* h = &wc->hist[3 * static_cast<std::size_t>(c)];
        double* fw = &wc->force[3 * static_cast<std::size_t>(c)];
        h[0] = h[1] = h[2] = 0.0;
        fw[0] = fw[1] = fw[2] = 0.0;
        return;
      }
      const double n0 = dx / dh, n1 = dy / dh;
      const double gg = std::max(gap, 1e-9 * ri);
      del[0] = gg * n0; del[1] = gg * n1; del[2] = 0.0;
      arm[0] = w.radius * n0; arm[1] = w.radius * n1; arm[2] = z - w.centre[2];
      rsq = gg * gg;
    }
    P.mu = w.friction;
    vw = &w.velocity;
  }
  for (int k = 0; k < 3; ++k) vr[k] = p_.v(k, i) - (*vw)[k];
  double f[3];
  double* h = &wc->hist[3 * static_cast<std::size_t>(c)];
  if (P.mu == 0.0) {  // frictionless: the normal force only (contact_normal_t)
    if (needs_full(P)) contact_normal_t<true>(P, del, rsq, ri, ri, ri, p_.m[i], vr, f);
    else contact_normal_t<false>(P, del, rsq, ri, ri, ri, p_.m[i], vr, f);
    h[0] = h[1] = h[2] = 0.0;
    for (int k = 0; k < 3; ++k) fi[k] += f[k];
  } else {
    double tw[3], tj[3];
    contact_force(P, spec_.dt, del, rsq, ri, 0.0, ri, ri, p_.m[i], vr, p_.w.col(i).data(), zero3, h, f, tw, tj);
    for (int k = 0; k < 3; ++k) {
      fi[k] += f[k];
      ti[k] += tw[k];
    }
  }
  for (int k = 0; k < 3; ++k) {
    wc->force[3 * static_cast<std::size_t>(c) + k] = -f[k];
    wc->arm[3 * static_cast<std::size_t>(c) + k] = arm[k];
  }
}

void Engine::compute_walls() {
  // totals over each wall's candidates in candidate order: independent of the thread count
  auto finish = [](WallContacts& wc, Eigen::Vector3d& force, Eigen::Vector3d& moment, int& nc) {
    force.setZero();
    moment.setZero();
    nc = 0;
    for (std::size_t c = 0; c < wc.particle.size(); ++c) {
      const Eigen::Vector3d fc(wc.force[3 * c], wc.force[3 * c + 1], wc.force[3 * c + 2]);
      if (fc.squaredNorm() == 0.0) continue;
      const Eigen::Vector3d arm(wc.arm[3 * c], wc.arm[3 * c + 1], wc.arm[3 * c + 2]);
      force += fc;
      moment += arm.cross(fc);
      ++nc;
    }
  };
  for (PlaneWall& w : planes_) finish(w.contacts, w.force, w.moment, w.n_contacts);
  for (CylinderWall& cw : cyl_)
    if (cw.active) finish(cw.contacts, cw.force, cw.moment, cw.n_contacts);
}

// ------------------------------------------------------------------ servo
void Engine::update_servos() {
  // PFC servo: v = G (σ_target − σ), G = α A / (k_n N_c Δt), α < 1 bounds the stress change
  // per step; |v| <= v_max.
  const double kn = law_.per_pair ? law_.e4 * 0.5 * p_.r.mean() : wall_law_.kn;
  for (PlaneWall& w : planes_) {
    if (w.motion != WallMotion::kServo) continue;
    const double g = w.servo_alpha * w.area / (kn * std::max(w.n_contacts, 1) * spec_.dt);
    double vn = g * (w.target_stress - w.normal_stress());
    vn = std::clamp(vn, -w.servo_max_velocity, w.servo_max_velocity);
    w.velocity = vn * w.normal;
  }
  for (CylinderWall& c : cyl_) {
    if (!c.active || (c.servo_axes[0] == 0 && c.servo_axes[1] == 0)) continue;
    // the cylinder moves with the net lateral force of the grains on it, towards zero force
    const double g = c.servo_alpha / (kn * std::max(c.n_contacts, 1) * spec_.dt);
    for (int a = 0; a < 2; ++a)
      if (c.servo_axes[a] != 0)
        c.velocity[a] = std::clamp(g * c.force[a], -c.servo_max_velocity, c.servo_max_velocity);
  }
}

}  // namespace dembeam::dem
