// Velocity Verlet of the grains: the first half (kick + drift, integrate_first / first_half)
// and the final half (wall contacts, gravity, local damping, kick: integrate_final, run by
// compute_pairs per block of rows), and the kernel records packed for the vector kernel.
#include "dem/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/engine_internal.hpp"
#include "dem/pair_kernel.hpp"

namespace dembeam::dem {

using engine_internal::local_damp;
using engine_internal::write_record;

// ------------------------------------------------------------------ phase 1: kick + drift
void Engine::first_half(Eigen::Index b, Eigen::Index e, double& md2) {
  // rows [b, e): local damping, the first half kick and the drift; the kernel records packed
  // from registers; the largest squared displacement since the build into md2
  const double dt = spec_.dt, dtf = 0.5 * dt, alpha = spec_.local_damping;
  double* X = p_.x.data();
  double* V = p_.v.data();
  double* W = p_.w.data();
  const double* F = p_.f.data();
  const double* T = p_.t.data();
  const double* im = p_.inv_m.data();
  const double* ii = p_.inv_i.data();
  const double* XB = x_build_.data();
  const bool pack = use_aos_;
  double* S = aos_.data();
  const double* R = p_.r.data();
  const double* M = p_.m.data();
  const double* C = p_.kf.data();
  const bool damp = alpha > 0.0;
  for (Eigen::Index i = b; i < e; ++i) {
    const double mi = im[i], ji = ii[i];
    double d2 = 0.0;
    double x[3], v[3], w[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index a = 3 * i + k;
      const double fd = damp ? local_damp(F[a], V[a], alpha) : F[a];
      const double td = damp ? local_damp(T[a], W[a], alpha) : T[a];
      v[k] = V[a] + dtf * fd * mi;
      x[k] = X[a] + dt * v[k];
      w[k] = W[a] + dtf * td * ji;
      V[a] = v[k]; X[a] = x[k]; W[a] = w[k];
      const double d = x[k] - XB[a];
      d2 += d * d;
    }
    md2 = std::max(md2, d2);
    if (pack) write_record(S + 12 * i, x, R[i], v, M[i], w, C[i]);  // pack_aos, from registers
  }
}

void Engine::integrate_first() {
  // the whole assembly, in runs of 1024 rows shared out as `omp for schedule(static)` does
  const Eigen::Index n = p_.size();
  constexpr Eigen::Index kRun = 1024;
  const Eigen::Index runs = (n + kRun - 1) / kRun;
#pragma omp for schedule(static) reduction(max : md2_)
  for (Eigen::Index c = 0; c < runs; ++c) first_half(c * kRun, std::min(n, (c + 1) * kRun), md2_);
  // (implicit barrier: md2_ and the packed records are final for every thread from here on)
}

void Engine::pack_aos(Eigen::Index i) {
  write_record(aos_.data() + 12 * i, p_.x.data() + 3 * i, p_.r[i], p_.v.data() + 3 * i, p_.m[i],
               p_.w.data() + 3 * i, p_.kf[i]);
}

bool Engine::prepare_aos() {
  const bool use = choose_pair_kernel(law_, spec_.vector_kernel) == PairKernel::kAvx512;
  if (use && aos_.size() != 12 * static_cast<std::size_t>(p_.size()))
    aos_.assign(12 * static_cast<std::size_t>(p_.size()), 0.0);
  return use;
}

// ------------------------------------------------------------------ phase 5: walls + kick
void Engine::integrate_final(Eigen::Index b, Eigen::Index e, double& ke, double& lbest,
                             std::int32_t& lslot, double* amax2) {
  // rows [b, e), right after their pair sums (compute_pairs): wall contacts, gravity, local
  // damping, the second half kick; Σ m v² into ke and the fastest particle into lbest/lslot.
  // With amax2: also the largest |F|² / m² of the rows (total force, before local damping),
  // which bounds the next step's first half kick (step_once)
  const double dtf = 0.5 * spec_.dt, alpha = spec_.local_damping;
  double a2max = amax2 ? *amax2 : 0.0;
  const double g0 = spec_.gravity[0], g1 = spec_.gravity[1], g2 = spec_.gravity[2];
  double* F = p_.f.data();
  double* T = p_.t.data();
  double* V = p_.v.data();
  double* W = p_.w.data();
  const double* M = p_.m.data();
  const double* im = p_.inv_m.data();
  const double* ii = p_.inv_i.data();
  for (Eigen::Index i = b; i < e; ++i) {
    double f0 = F[3 * i], f1 = F[3 * i + 1], f2 = F[3 * i + 2];
    double t0 = T[3 * i], t1 = T[3 * i + 1], t2 = T[3 * i + 2];
    if (wrow_[static_cast<std::size_t>(i)] != wrow_[static_cast<std::size_t>(i) + 1]) {
      double fw[3] = {f0, f1, f2}, tw[3] = {t0, t1, t2};
      for (std::int64_t q = wrow_[static_cast<std::size_t>(i)]; q < wrow_[static_cast<std::size_t>(i) + 1]; ++q)
        wall_contact(i, went_[static_cast<std::size_t>(q)].first, went_[static_cast<std::size_t>(q)].second, fw, tw);
      f0 = fw[0]; f1 = fw[1]; f2 = fw[2];
      t0 = tw[0]; t1 = tw[1]; t2 = tw[2];
    }
    f0 += M[i] * g0; f1 += M[i] * g1; f2 += M[i] * g2;
    F[3 * i] = f0; F[3 * i + 1] = f1; F[3 * i + 2] = f2;
    T[3 * i] = t0; T[3 * i + 1] = t1; T[3 * i + 2] = t2;
    if (alpha > 0.0) {
      f0 = local_damp(f0, V[3 * i], alpha); f1 = local_damp(f1, V[3 * i + 1], alpha);
      f2 = local_damp(f2, V[3 * i + 2], alpha);
      t0 = local_damp(t0, W[3 * i], alpha); t1 = local_damp(t1, W[3 * i + 1], alpha);
      t2 = local_damp(t2, W[3 * i + 2], alpha);
    }
    V[3 * i] += dtf * f0 * im[i]; V[3 * i + 1] += dtf * f1 * im[i]; V[3 * i + 2] += dtf * f2 * im[i];
    W[3 * i] += dtf * t0 * ii[i]; W[3 * i + 1] += dtf * t1 * ii[i]; W[3 * i + 2] += dtf * t2 * ii[i];
    const double v2 = V[3 * i] * V[3 * i] + V[3 * i + 1] * V[3 * i + 1] + V[3 * i + 2] * V[3 * i + 2];
    ke += M[i] * v2;
    if (!(v2 <= lbest)) {  // also catches NaN
      lbest = std::isnan(v2) ? std::numeric_limits<double>::infinity() : v2;
      lslot = static_cast<std::int32_t>(i);
    }
    if (amax2) {
      const double a2 = (F[3 * i] * F[3 * i] + F[3 * i + 1] * F[3 * i + 1] + F[3 * i + 2] * F[3 * i + 2]) * (im[i] * im[i]);
      if (!(a2 <= a2max)) a2max = std::isnan(a2) ? std::numeric_limits<double>::infinity() : a2;
    }
  }
  if (amax2) *amax2 = a2max;
}

void Engine::finish_final() {
  double mv2 = 0.0;  // Σ m v², the threads' partial sums in thread order
  for (double k : ke_part_) mv2 += k;
  ke_ = 0.5 * mv2;
  max_v2_ = best_v2_;
  max_v2_slot_ = best_slot_;
  nonfinite_ = !std::isfinite(mv2) || !std::isfinite(best_v2_);
}

}  // namespace dembeam::dem
