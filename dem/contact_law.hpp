// The stateless linear contact law (STYLE §1.2: laws get their history passed in, LAMMPS
// style). One law with options covers the PFC linear model of the seed (ball stiffnesses in
// series, seed Eq 1) and LAMMPS pair gran/hooke/history (the benchmark scene).
#pragma once

#include <cmath>

#include "dem/spec.hpp"

namespace dembeam::dem {

/// ContactSpec resolved once into kernel constants (no checks in the kernel).
struct LawParams {
  double kn = 0;           ///< contact normal stiffness [N/m] (unless per_pair)
  double kt = 0;           ///< contact tangential stiffness [N/m] (unless per_pair)
  bool per_pair = false;   ///< kBallModulus: k_c = 4Ē R_i R_j /(R_i + R_j) (balls in series)
  double e4 = 0;           ///< 4 Ē [Pa] (per_pair)
  double kt_ratio = 1;     ///< kt/kn (per_pair)
  double mu = 0;           ///< Coulomb f [-]
  bool critical = false;   ///< damping as critical ratios (else gamma * m_eff)
  double cn = 0;           ///< gamma_n [1/s] or zeta_n [-]
  double ct = 0;           ///< gamma_t [1/s] or zeta_t [-]
  bool rotate = false;     ///< ShearProjection::kRotate
  bool no_tension = false; ///< clamp the normal force at >= 0
  double mu_roll = 0;      ///< rolling resistance [-]
  bool roll_spring = true; ///< RollingModel::kElasticPlastic (else kConstantTorque)
  double roll_eta = 0;     ///< η_r, critical ratio of the rolling dashpot [-]
  bool per_grain = false;  ///< grains with their own stiffness factors c_i (ParticleStore::kf,
                           ///< not all 1): k_c = kn · pair_stiffness_factor(c_i, c_j)
};

/// The factor of a grain pair whose balls carry c_i and c_j times the law's ball stiffness k:
/// the two balls in series give k c_i c_j / (c_i + c_j) = (k/2) · 2 c_i c_j / (c_i + c_j), the
/// law's contact stiffness (k/2, LawParams::kn) times the harmonic mean of the factors; exactly
/// c_i when c_i == c_j (a uniform body keeps its bits), symmetric in (i, j) bit for bit (2 c_i
/// is exact).
inline double pair_stiffness_factor(double ci, double cj) {
  return ci == cj ? ci : 2.0 * ci * cj / (ci + cj);
}

/// Per-pair rolling doubles (engine roll_ stride): the moment mw applied this step [N m] and
/// the rolling spring's moment M_k [N m] carried to the next step (elastic-plastic model).
inline constexpr int kRollStride = 6;

/// Resolves a validated ContactSpec for grain–grain (wall = false) or grain–wall contacts.
/// Walls carry the grains' stiffness: in the ball modes the wall is a ball of the same
/// stiffness in series (k_c = k/2; seed §3.1); `wall_friction` replaces f for walls.
LawParams resolve_law(const ContactSpec& s, bool wall, double wall_friction);

/// The normal part of the law (contact_pair_t): distance, its inverses, the stiffnesses and
/// dashpots of P's options, the normal relative speed and ccel = F_n / r.
struct NormalTerms {
  double r, rinv, rsqinv, kn, kt, cn, ct, vnnr, ccel;
};

template <bool kFull>
[[gnu::always_inline]] inline NormalTerms normal_terms(const LawParams& P, const double* del,
                                                       double rsq, double radi, double radsum,
                                                       double rstiff_j, double meff,
                                                       const double* vr, double kfac = 1.0) {
  NormalTerms t;
  t.r = std::sqrt(rsq);
  t.rinv = 1.0 / t.r;
  t.rsqinv = t.rinv * t.rinv;
  t.kn = P.kn;
  t.kt = P.kt;
  if (kFull && P.per_pair) {  // seed Eq 1: k_i = 4 Ē R_i, the two balls in series
    t.kn = P.e4 * (radi * rstiff_j) / (radi + rstiff_j);  // symmetric in (i, j), bit for bit
    t.kt = t.kn * P.kt_ratio;
  }
  if (kFull && P.per_grain) {  // the pair's factor (pair_stiffness_factor) on the law's stiffness
    t.kn = P.kn * kfac;
    t.kt = P.kt * kfac;
  }
  if (kFull && P.critical) {  // c = 2 ζ sqrt(m_eff k)
    t.cn = 2.0 * P.cn * std::sqrt(meff * t.kn);
    t.ct = 2.0 * P.ct * std::sqrt(meff * t.kt);
  } else {  // LAMMPS: c = γ m_eff
    t.cn = P.cn * meff;
    t.ct = P.ct * meff;
  }
  t.vnnr = vr[0] * del[0] + vr[1] * del[1] + vr[2] * del[2];
  const double damp = t.cn * t.vnnr * t.rsqinv;
  t.ccel = t.kn * (radsum - t.r) * t.rinv - damp;
  if (kFull && P.no_tension && t.ccel < 0.0) t.ccel = 0.0;
  return t;
}

/// One linear spring–dashpot contact with an incremental tangential spring
/// (LAMMPS pair_gran_hooke_history.cpp compute(), reproduced operation by operation):
///   F_n = k_n δ − c_n v_n (δ = R_i + R_j − r, v_n > 0 approaching),
///   ξ += v_t dt; ξ −= (ξ·n) n (plain projection, or rotation keeping |ξ|),
///   F_t = −k_t ξ − c_t v_t, |F_t| ≤ f |F_n| by scaling ξ (Coulomb).
/// Inputs: del = x_i − x_j (or particle − wall contact foot) [m], rsq = |del|² [m²], radii for
/// the lever arms (radj = 0 for walls), radsum = R_i + R_j [m], rstiff_j the radius used for
/// the per-pair stiffness (= radi for walls), meff [kg], vr = v_i − v_j [m/s], angular
/// velocities [rad/s], dt [s]; hist = ξ [m] of this contact, updated in place; kfac the pair's
/// stiffness factor (pair_stiffness_factor; read only when P.per_grain).
/// Outputs: f = force on i [N], ti / tj = torques on i / j [N m] (tj unused for walls).
/// kFull = false is the LAMMPS hooke/history fast path (contact stiffness, γ m_eff damping,
/// plain projection, no clamp, no rolling) with the option branches folded at compile time;
/// kFull = true honours every option of P. Both give identical results where both apply.
///
/// contact_pair_t is the law itself with the torques left as the pair's torque vector tor
/// (torque on i = −radi tor, on j = −radj tor, the same for both sides) and the rolling
/// moment mw[0..2] (torque on i −= mw, on j += mw; written only when rolling resistance is
/// on); contact_force_t adds the torques up.
///
/// Rolling resistance (P.mu_roll > 0), with R̄ = R_i R_j/(R_i + R_j) (R_i for a wall) and the
/// limit M_m = μ_r R̄ |F_n| (Ai et al. 2011):
///  * elastic-plastic (type C, PFC rrlinear): mw[3..5] is the spring moment M_k carried from
///    the last step (in/out). ω_b = (ω_i − ω_j) less its component along the normal (twist is
///    not resisted); M_k is brought onto the contact plane (length kept), then
///    M_k += k_r ω_b dt with k_r = k_t R̄² (Iwashita & Oda 1998: the rolling spring's
///    rotational frequency matches the shear spring's, Wensrich & Katterfeld 2012), and
///    |M_k| ≤ M_m. Below the limit a dashpot adds 2 η_r √(I_r k_r) ω_b, with
///    I_r = (1/(I_i + m_i R_i²) + 1/(I_j + m_j R_j²))⁻¹ = iroll (only read when η_r > 0).
///    mw = M_k + dashpot.
///  * constant torque (type A): mw = M_m (ω_i − ω_j)/|ω_i − ω_j| (mw[3..5] untouched).
template <bool kFull>
[[gnu::always_inline]] inline void contact_pair_t(
    const LawParams& P, double dt, const double* del, double rsq, double radi, double radj,
    double radsum, double rstiff_j, double meff, const double* vr, const double* wi,
    const double* wj, double* hist, double* f, double* tor, double* mw, double iroll = 0.0,
    double kfac = 1.0) {
  const NormalTerms nt = normal_terms<kFull>(P, del, rsq, radi, radsum, rstiff_j, meff, vr, kfac);
  const double r = nt.r, rinv = nt.rinv, rsqinv = nt.rsqinv, kt = nt.kt, ct = nt.ct;
  const double vnnr = nt.vnnr, ccel = nt.ccel;
  const double vn0 = del[0] * vnnr * rsqinv, vn1 = del[1] * vnnr * rsqinv,
               vn2 = del[2] * vnnr * rsqinv;
  const double vt0 = vr[0] - vn0, vt1 = vr[1] - vn1, vt2 = vr[2] - vn2;
  const double wr0 = (radi * wi[0] + radj * wj[0]) * rinv;
  const double wr1 = (radi * wi[1] + radj * wj[1]) * rinv;
  const double wr2 = (radi * wi[2] + radj * wj[2]) * rinv;
  // tangential relative velocity at the contact point: v_t − (wr × del)
  const double vtr0 = vt0 - (del[2] * wr1 - del[1] * wr2);
  const double vtr1 = vt1 - (del[0] * wr2 - del[2] * wr0);
  const double vtr2 = vt2 - (del[1] * wr0 - del[0] * wr1);
  // shear history: increment, then back onto the current tangent plane
  hist[0] += vtr0 * dt;
  hist[1] += vtr1 * dt;
  hist[2] += vtr2 * dt;
  // |ξ| before the projection (LAMMPS shrmag); only its zero-ness or value is needed when
  // sliding or rotating, so keep the square and take the root lazily
  const double shr2 = hist[0] * hist[0] + hist[1] * hist[1] + hist[2] * hist[2];
  const double rsht = (hist[0] * del[0] + hist[1] * del[1] + hist[2] * del[2]) * rsqinv;
  hist[0] -= rsht * del[0];
  hist[1] -= rsht * del[1];
  hist[2] -= rsht * del[2];
  if (kFull && P.rotate) {  // rigid rotation of ξ with the contact plane: keep its length
    const double m2 = hist[0] * hist[0] + hist[1] * hist[1] + hist[2] * hist[2];
    if (m2 > 0.0) {
      const double s = std::sqrt(shr2 / m2);
      hist[0] *= s;
      hist[1] *= s;
      hist[2] *= s;
    }
  }
  double fs0 = -(kt * hist[0] + ct * vtr0);
  double fs1 = -(kt * hist[1] + ct * vtr1);
  double fs2 = -(kt * hist[2] + ct * vtr2);
  // Coulomb limit |F_t| <= f |F_n|: rescale the spring (LAMMPS)
  const double fn = P.mu * std::fabs(ccel * r);
  const double fs2sq = fs0 * fs0 + fs1 * fs1 + fs2 * fs2;
  if (fs2sq > fn * fn) {
    if (shr2 != 0.0) {
      const double s = fn / std::sqrt(fs2sq);
      const double c = ct / kt;
      hist[0] = s * (hist[0] + c * vtr0) - c * vtr0;
      hist[1] = s * (hist[1] + c * vtr1) - c * vtr1;
      hist[2] = s * (hist[2] + c * vtr2) - c * vtr2;
      fs0 *= s;
      fs1 *= s;
      fs2 *= s;
    } else {
      fs0 = fs1 = fs2 = 0.0;
    }
  }
  f[0] = del[0] * ccel + fs0;
  f[1] = del[1] * ccel + fs1;
  f[2] = del[2] * ccel + fs2;
  tor[0] = rinv * (del[1] * fs2 - del[2] * fs1);
  tor[1] = rinv * (del[2] * fs0 - del[0] * fs2);
  tor[2] = rinv * (del[0] * fs1 - del[1] * fs0);
  if (kFull && P.mu_roll > 0.0) {
    const double w0 = wi[0] - wj[0], w1 = wi[1] - wj[1], w2 = wi[2] - wj[2];
    const double reff = radj > 0.0 ? radi * radj / (radi + radj) : radi;
    const double mmax = P.mu_roll * reff * std::fabs(ccel * r);
    if (P.roll_spring) {  // elastic-plastic rolling spring (type C)
      const double wn = (w0 * del[0] + w1 * del[1] + w2 * del[2]) * rsqinv;
      const double b0 = w0 - wn * del[0], b1 = w1 - wn * del[1], b2 = w2 - wn * del[2];
      double* mk = mw + 3;
      // onto the current contact plane, length kept (the contact turned with the grains)
      const double k2 = mk[0] * mk[0] + mk[1] * mk[1] + mk[2] * mk[2];
      if (k2 > 0.0) {
        const double kn_ = (mk[0] * del[0] + mk[1] * del[1] + mk[2] * del[2]) * rsqinv;
        mk[0] -= kn_ * del[0]; mk[1] -= kn_ * del[1]; mk[2] -= kn_ * del[2];
        const double p2 = mk[0] * mk[0] + mk[1] * mk[1] + mk[2] * mk[2];
        if (p2 > 0.0) {
          const double sc = std::sqrt(k2 / p2);
          mk[0] *= sc; mk[1] *= sc; mk[2] *= sc;
        }
      }
      const double kr = kt * reff * reff;
      mk[0] += kr * b0 * dt; mk[1] += kr * b1 * dt; mk[2] += kr * b2 * dt;
      const double m2 = mk[0] * mk[0] + mk[1] * mk[1] + mk[2] * mk[2];
      if (m2 > mmax * mmax) {  // fully mobilised: the spring slips at the limit, no dashpot
        const double sc = mmax / std::sqrt(m2);
        mk[0] *= sc; mk[1] *= sc; mk[2] *= sc;
        mw[0] = mk[0]; mw[1] = mk[1]; mw[2] = mk[2];
      } else {
        const double cr = P.roll_eta > 0.0 ? 2.0 * P.roll_eta * std::sqrt(iroll * kr) : 0.0;
        mw[0] = mk[0] + cr * b0; mw[1] = mk[1] + cr * b1; mw[2] = mk[2] + cr * b2;
      }
    } else {  // constant torque (type A), M = μ_r R̄ |F_n| ω̂_rel
      const double wm = std::sqrt(w0 * w0 + w1 * w1 + w2 * w2);
      mw[0] = mw[1] = mw[2] = 0.0;
      if (wm > 0.0) {
        const double m = mmax / wm;
        mw[0] = m * w0; mw[1] = m * w1; mw[2] = m * w2;
      }
    }
  }
}

/// I_r of the rolling dashpot for grains of masses m_i, m_j and radii R_i, R_j (solid spheres,
/// I = 0.4 m R²: I + m R² = 1.4 m R²) [kg m²].
inline double rolling_inertia(double mi, double ri, double mj, double rj) {
  const double a = 1.4 * mi * ri * ri, b = 1.4 * mj * rj * rj;
  return a * b / (a + b);
}

/// contact_pair_t with the torques on i (ti) and j (tj) added up. It keeps no rolling spring
/// between calls (walls have no rolling resistance; the engine's grain pairs carry theirs).
template <bool kFull>
[[gnu::always_inline]] inline void contact_force_t(
    const LawParams& P, double dt, const double* del, double rsq, double radi, double radj,
    double radsum, double rstiff_j, double meff, const double* vr, const double* wi,
    const double* wj, double* hist, double* f, double* ti, double* tj) {
  double tor[3], mw[kRollStride] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  contact_pair_t<kFull>(P, dt, del, rsq, radi, radj, radsum, rstiff_j, meff, vr, wi, wj, hist, f, tor, mw);
  for (int k = 0; k < 3; ++k) {
    ti[k] = -radi * tor[k];
    tj[k] = -radj * tor[k];
  }
  if (kFull && P.mu_roll > 0.0)
    for (int k = 0; k < 3; ++k) {
      ti[k] -= mw[k];
      tj[k] += mw[k];
    }
}

/// A frictionless contact (P.mu = 0: the tangential force is zero whatever the history):
/// the normal force of contact_pair_t only, f = del ccel: the full law's f but for the sign of
/// components that are zero (which changes no sum they enter). No torque, no history.
template <bool kFull>
inline void contact_normal_t(const LawParams& P, const double* del, double rsq, double radi,
                             double radsum, double rstiff_j, double meff, const double* vr,
                             double* f) {
  const NormalTerms nt = normal_terms<kFull>(P, del, rsq, radi, radsum, rstiff_j, meff, vr);
  f[0] = del[0] * nt.ccel;
  f[1] = del[1] * nt.ccel;
  f[2] = del[2] * nt.ccel;
}

/// True when P needs the full kernel (any option beyond LAMMPS hooke/history).
inline bool needs_full(const LawParams& P) {
  return P.per_pair || P.per_grain || P.critical || P.no_tension || P.rotate || P.mu_roll > 0.0;
}

/// contact_force_t dispatched on the options of P (see contact_force_t).
inline void contact_force(const LawParams& P, double dt, const double* del, double rsq,
                          double radi, double radj, double radsum, double rstiff_j,
                          double meff, const double* vr, const double* wi, const double* wj,
                          double* hist, double* f, double* ti, double* tj) {
  if (needs_full(P))
    contact_force_t<true>(P, dt, del, rsq, radi, radj, radsum, rstiff_j, meff, vr, wi, wj, hist, f, ti, tj);
  else
    contact_force_t<false>(P, dt, del, rsq, radi, radj, radsum, rstiff_j, meff, vr, wi, wj, hist, f, ti, tj);
}

/// Elastic energy stored in one contact [J]: ½ k_n δ² + ½ k_t |ξ|² (for energy checks).
inline double contact_energy(const LawParams& P, double delta, double radi, double rstiff_j,
                             const double* hist, double kfac = 1.0) {
  double kn = P.kn, kt = P.kt;
  if (P.per_grain) {
    kn = P.kn * kfac;
    kt = P.kt * kfac;
  }
  if (P.per_pair) {
    kn = P.e4 * (radi * rstiff_j) / (radi + rstiff_j);
    kt = kn * P.kt_ratio;
  }
  return 0.5 * kn * delta * delta +
         0.5 * kt * (hist[0] * hist[0] + hist[1] * hist[1] + hist[2] * hist[2]);
}

}  // namespace dembeam::dem
