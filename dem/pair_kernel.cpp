// Scalar and AVX-512 kernels of pair_kernel.hpp: phase 1 evaluates each pair once, phase 2
// gathers each particle's sum. The vector law is contact_pair_t (contact_law.hpp) written with
// 8-lane intrinsics, operation by operation in the same order; tests/dem compares the two
// kernels bit for bit on every law option.
#include "dem/pair_kernel.hpp"

#include <immintrin.h>

// GCC 12's AVX-512 headers leave the pass-through operand of some intrinsics undefined on
// purpose (_mm512_undefined_pd); -Wmaybe-uninitialized then fires inside the headers.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <algorithm>
#include <cstdint>

namespace dembeam::dem {
namespace {

/// The fixed lane tree of pair_kernel.hpp.
inline double lane_sum(const double* a) {
  return ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
}

/// The result line of pair q (kPairResult values from f and tor): doubles, doubles rounded to
/// float, or floats (pair_kernel.hpp, single-precision pair state).
inline void store_result(const PairArrays& a, std::int64_t q, const double* f, const double* tor) {
  const double v[kPairResult] = {f[0], f[1], f[2], tor[0], tor[1], tor[2], 0.0, 0.0};
  if (a.line32) {
    float* res = reinterpret_cast<float*>(a.res) + kPairResult * (q - a.res_q0);
    for (int k = 0; k < kPairResult; ++k) res[k] = static_cast<float>(v[k]);
    return;
  }
  double* res = a.res + kPairResult * (q - a.res_q0);
  const bool f32 = a.hist32[0] != nullptr;
  for (int k = 0; k < kPairResult; ++k) res[k] = f32 ? static_cast<double>(static_cast<float>(v[k])) : v[k];
}

template <bool kFull>
void pairs_scalar(const LawParams& P, double dt, const PairArrays& a, std::int64_t qb,
                  std::int64_t qe) {
  const double* __restrict X = a.X;
  const double* __restrict V = a.V;
  const double* __restrict W = a.W;
  const double* __restrict R = a.R;
  const double* __restrict M = a.M;
  const double* __restrict C = a.C;
  double* __restrict hx = a.hist[0];
  double* __restrict hy = a.hist[1];
  double* __restrict hz = a.hist[2];
  const bool f32 = a.hist32[0] != nullptr;
  const auto load_h = [&](std::int64_t q, double* h) {
    if (f32) {
      for (int k = 0; k < 3; ++k) h[k] = static_cast<double>(a.hist32[k][q]);
    } else {
      h[0] = hx[q]; h[1] = hy[q]; h[2] = hz[q];
    }
  };
  const auto store_h = [&](std::int64_t q, const double* h) {
    if (f32) {
      for (int k = 0; k < 3; ++k) a.hist32[k][q] = static_cast<float>(h[k]);
    } else {
      hx[q] = h[0]; hy[q] = h[1]; hz[q] = h[2];
    }
  };
  const double zero3[3] = {0.0, 0.0, 0.0};
  const bool rolling = kFull && P.mu_roll > 0.0;
  const bool per_grain = kFull && P.per_grain;
  for (std::int64_t q = qb; q < qe; ++q) {
    const std::int32_t i = a.pi[q], j = a.pj[q];
    const double* xi = X + 3 * i;
    const double* xj = X + 3 * j;
    const double del[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
    const double ri = R[i], rj = R[j];
    const double radsum = ri + rj;
    if (rsq >= radsum * radsum) {  // not touching: the history ends (LAMMPS)
      store_h(q, zero3);
      store_result(a, q, zero3, zero3);
      if (rolling)
        for (int k = 0; k < kRollStride; ++k) a.roll[kRollStride * q + k] = 0.0;
      continue;
    }
    const double mi = M[i], mj = M[j];
    const double meff = mi * mj / (mi + mj);
    const double vr[3] = {V[3 * i] - V[3 * j], V[3 * i + 1] - V[3 * j + 1],
                          V[3 * i + 2] - V[3 * j + 2]};
    double h[3];
    load_h(q, h);
    double f[3], tor[3], mw[kRollStride] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    double iroll = 0.0;
    if (rolling) {
      for (int k = 3; k < kRollStride; ++k) mw[k] = a.roll[kRollStride * q + k];
      if (P.roll_eta > 0.0) iroll = rolling_inertia(mi, ri, mj, rj);
    }
    const double kfac = per_grain ? pair_stiffness_factor(C[i], C[j]) : 1.0;
    contact_pair_t<kFull>(P, dt, del, rsq, ri, rj, radsum, rj, meff, vr, W + 3 * i, W + 3 * j,
                          h, f, tor, mw, iroll, kfac);
    store_h(q, h);
    store_result(a, q, f, tor);
    if (rolling)
      for (int k = 0; k < kRollStride; ++k) a.roll[kRollStride * q + k] = mw[k];
  }
}

void gather_scalar(const LawParams& P, const PairArrays& a, Eigen::Index b, Eigen::Index e) {
  const bool rolling = P.mu_roll > 0.0;
  const float* res32 = reinterpret_cast<const float*>(a.res);
  for (Eigen::Index i = b; i < e; ++i) {
    const double ri = a.R[i];
    double acc[6][8] = {};
    const std::int64_t start = a.row[i], end = a.row[i + 1];
    for (std::int64_t p = start; p < end; ++p) {
      const int lane = static_cast<int>((p - start) & 7);
      const std::int64_t q = a.slot[p];
      double res[6];
      for (int k = 0; k < 6; ++k)
        res[k] = a.line32 ? static_cast<double>(res32[kPairResult * q + k]) : a.res[kPairResult * q + k];
      const bool upper = a.nbr[p] > i;
      for (int k = 0; k < 3; ++k) {
        acc[k][lane] += upper ? res[k] : -res[k];
        double t = -ri * res[3 + k];
        if (rolling) t = upper ? t - a.roll[kRollStride * q + k] : t + a.roll[kRollStride * q + k];
        acc[3 + k][lane] += t;
      }
    }
    for (int k = 0; k < 3; ++k) {
      a.F[3 * i + k] = lane_sum(acc[k]);
      a.T[3 * i + k] = lane_sum(acc[3 + k]);
    }
  }
}

// ------------------------------------------------------------------ AVX-512
#define DB_AVX512 __attribute__((target("avx512f,avx512vl,avx512dq")))

/// Prefetch (into all cache levels: prefetcht0) of base + n elements; the address is formed
/// as an integer, so it may lie past the end of the array (prefetches never fault). A
/// write-intent hint would compile to the same instruction in this portable build (no PRFCHW).
template <class T>
inline void prefetch(const T* base, std::int64_t n) {
  __builtin_prefetch(reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(base) +
                                                   static_cast<std::uintptr_t>(n) * sizeof(T)),
                     0, 3);
}

DB_AVX512 inline __m512d neg(__m512d x) { return _mm512_xor_pd(x, _mm512_set1_pd(-0.0)); }

DB_AVX512 inline double lane_sum_v(__m512d v) {
  const __m256d s4 = _mm256_add_pd(_mm512_castpd512_pd256(v), _mm512_extractf64x4_pd(v, 1));
  const __m128d s2 = _mm_add_pd(_mm256_castpd256_pd128(s4), _mm256_extractf128_pd(s4, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s2, _mm_unpackhi_pd(s2, s2)));
}

/// 8 records of 4 doubles (v[l] = lane l) to 4 vectors over the lanes, in lane order.
DB_AVX512 inline void transpose8x4(const __m256d* v, __m512d& a, __m512d& b, __m512d& c,
                                   __m512d& d) {
  const __m512d a0 = _mm512_insertf64x4(_mm512_castpd256_pd512(v[0]), v[2], 1);
  const __m512d a1 = _mm512_insertf64x4(_mm512_castpd256_pd512(v[1]), v[3], 1);
  const __m512d a2 = _mm512_insertf64x4(_mm512_castpd256_pd512(v[4]), v[6], 1);
  const __m512d a3 = _mm512_insertf64x4(_mm512_castpd256_pd512(v[5]), v[7], 1);
  const __m512d t0 = _mm512_unpacklo_pd(a0, a1), t1 = _mm512_unpackhi_pd(a0, a1);
  const __m512d t2 = _mm512_unpacklo_pd(a2, a3), t3 = _mm512_unpackhi_pd(a2, a3);
  a = _mm512_shuffle_f64x2(t0, t2, 0x88);
  c = _mm512_shuffle_f64x2(t0, t2, 0xDD);
  b = _mm512_shuffle_f64x2(t1, t3, 0x88);
  d = _mm512_shuffle_f64x2(t1, t3, 0xDD);
}

/// Loads block `blk` (4 doubles) of the records of the 8 lanes and transposes it.
DB_AVX512 inline void load_block(const double* S, const int* jj, int blk, __m512d& a,
                                 __m512d& b, __m512d& c, __m512d& d) {
  __m256d v[8];
  for (int l = 0; l < 8; ++l) v[l] = _mm256_loadu_pd(S + 12 * static_cast<std::int64_t>(jj[l]) + 4 * blk);
  transpose8x4(v, a, b, c, d);
}

/// contact_pair_t (contact_law.hpp) on 8 lanes, operation by operation in the same order (no
/// FMA): inputs per lane (i and j records, history h updated in place), outputs the force on
/// i (f) and the torque vector (t = tor). Lanes that do not touch are computed too and are
/// meaningless (the caller masks them).
template <bool kFull, bool kSlideBranch>
DB_AVX512 __attribute__((always_inline)) inline void law8(
    const LawParams& P, __m512d vdt, __m512d xi0, __m512d xi1, __m512d xi2, __m512d ri,
    __m512d vi0, __m512d vi1, __m512d vi2, __m512d mi, __m512d wi0, __m512d wi1, __m512d wi2,
    __m512d xj0, __m512d xj1, __m512d xj2, __m512d rj, __m512d vj0, __m512d vj1, __m512d vj2,
    __m512d mj, __m512d wj0, __m512d wj1, __m512d wj2, __m512d ci, __m512d cj, __m512d& h0,
    __m512d& h1, __m512d& h2, __m512d& f0, __m512d& f1, __m512d& f2, __m512d& t0, __m512d& t1,
    __m512d& t2) {
  const __m512d zero = _mm512_setzero_pd();
  const __m512d one = _mm512_set1_pd(1.0);
  const bool per_pair = kFull && P.per_pair, critical = kFull && P.critical;
  const bool no_tension = kFull && P.no_tension, rotate = kFull && P.rotate;
  const __m512d d0 = _mm512_sub_pd(xi0, xj0), d1 = _mm512_sub_pd(xi1, xj1),
                d2 = _mm512_sub_pd(xi2, xj2);
  const __m512d rsq = _mm512_add_pd(
      _mm512_add_pd(_mm512_mul_pd(d0, d0), _mm512_mul_pd(d1, d1)), _mm512_mul_pd(d2, d2));
  const __m512d radsum = _mm512_add_pd(ri, rj);
  const __m512d meff = _mm512_div_pd(_mm512_mul_pd(mi, mj), _mm512_add_pd(mi, mj));
  const __m512d vr0 = _mm512_sub_pd(vi0, vj0);
  const __m512d vr1 = _mm512_sub_pd(vi1, vj1);
  const __m512d vr2 = _mm512_sub_pd(vi2, vj2);
  const __m512d r = _mm512_sqrt_pd(rsq);
  const __m512d rinv = _mm512_div_pd(one, r);
  const __m512d rsqinv = _mm512_mul_pd(rinv, rinv);
  __m512d kn = _mm512_set1_pd(P.kn), kt = _mm512_set1_pd(P.kt);
  if (per_pair) {
    kn = _mm512_div_pd(_mm512_mul_pd(_mm512_set1_pd(P.e4), _mm512_mul_pd(ri, rj)), _mm512_add_pd(ri, rj));
    kt = _mm512_mul_pd(kn, _mm512_set1_pd(P.kt_ratio));
  }
  if (kFull && P.per_grain) {  // pair_stiffness_factor: c_i where c_i == c_j, else 2 c_i c_j / (c_i + c_j)
    const __m512d harm = _mm512_div_pd(_mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(2.0), ci), cj), _mm512_add_pd(ci, cj));
    const __m512d c = _mm512_mask_mov_pd(harm, _mm512_cmp_pd_mask(ci, cj, _CMP_EQ_OQ), ci);
    kn = _mm512_mul_pd(_mm512_set1_pd(P.kn), c);
    kt = _mm512_mul_pd(_mm512_set1_pd(P.kt), c);
  }
  __m512d cn, ct;
  if (critical) {
    cn = _mm512_mul_pd(_mm512_set1_pd(2.0 * P.cn), _mm512_sqrt_pd(_mm512_mul_pd(meff, kn)));
    ct = _mm512_mul_pd(_mm512_set1_pd(2.0 * P.ct), _mm512_sqrt_pd(_mm512_mul_pd(meff, kt)));
  } else {
    cn = _mm512_mul_pd(_mm512_set1_pd(P.cn), meff);
    ct = _mm512_mul_pd(_mm512_set1_pd(P.ct), meff);
  }
  // normal part
  const __m512d vnnr = _mm512_add_pd(
      _mm512_add_pd(_mm512_mul_pd(vr0, d0), _mm512_mul_pd(vr1, d1)), _mm512_mul_pd(vr2, d2));
  const __m512d vn0 = _mm512_mul_pd(_mm512_mul_pd(d0, vnnr), rsqinv);
  const __m512d vn1 = _mm512_mul_pd(_mm512_mul_pd(d1, vnnr), rsqinv);
  const __m512d vn2 = _mm512_mul_pd(_mm512_mul_pd(d2, vnnr), rsqinv);
  const __m512d vt0 = _mm512_sub_pd(vr0, vn0), vt1 = _mm512_sub_pd(vr1, vn1),
                vt2 = _mm512_sub_pd(vr2, vn2);
  const __m512d wr0 = _mm512_mul_pd(_mm512_add_pd(_mm512_mul_pd(ri, wi0), _mm512_mul_pd(rj, wj0)), rinv);
  const __m512d wr1 = _mm512_mul_pd(_mm512_add_pd(_mm512_mul_pd(ri, wi1), _mm512_mul_pd(rj, wj1)), rinv);
  const __m512d wr2 = _mm512_mul_pd(_mm512_add_pd(_mm512_mul_pd(ri, wi2), _mm512_mul_pd(rj, wj2)), rinv);
  const __m512d damp = _mm512_mul_pd(_mm512_mul_pd(cn, vnnr), rsqinv);
  __m512d ccel = _mm512_sub_pd(
      _mm512_mul_pd(_mm512_mul_pd(kn, _mm512_sub_pd(radsum, r)), rinv), damp);
  if (no_tension)
    ccel = _mm512_mask_mov_pd(ccel, _mm512_cmp_pd_mask(ccel, zero, _CMP_LT_OQ), zero);
  // tangential relative velocity at the contact point
  const __m512d vtr0 = _mm512_sub_pd(vt0, _mm512_sub_pd(_mm512_mul_pd(d2, wr1), _mm512_mul_pd(d1, wr2)));
  const __m512d vtr1 = _mm512_sub_pd(vt1, _mm512_sub_pd(_mm512_mul_pd(d0, wr2), _mm512_mul_pd(d2, wr0)));
  const __m512d vtr2 = _mm512_sub_pd(vt2, _mm512_sub_pd(_mm512_mul_pd(d1, wr0), _mm512_mul_pd(d0, wr1)));
  // shear history: increment, then back onto the tangent plane
  h0 = _mm512_add_pd(h0, _mm512_mul_pd(vtr0, vdt));
  h1 = _mm512_add_pd(h1, _mm512_mul_pd(vtr1, vdt));
  h2 = _mm512_add_pd(h2, _mm512_mul_pd(vtr2, vdt));
  const __m512d shr2 = _mm512_add_pd(
      _mm512_add_pd(_mm512_mul_pd(h0, h0), _mm512_mul_pd(h1, h1)), _mm512_mul_pd(h2, h2));
  const __m512d rsht = _mm512_mul_pd(
      _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(h0, d0), _mm512_mul_pd(h1, d1)), _mm512_mul_pd(h2, d2)),
      rsqinv);
  h0 = _mm512_sub_pd(h0, _mm512_mul_pd(rsht, d0));
  h1 = _mm512_sub_pd(h1, _mm512_mul_pd(rsht, d1));
  h2 = _mm512_sub_pd(h2, _mm512_mul_pd(rsht, d2));
  if (rotate) {
    const __m512d m2 = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(h0, h0), _mm512_mul_pd(h1, h1)), _mm512_mul_pd(h2, h2));
    const __mmask8 pos = _mm512_cmp_pd_mask(m2, zero, _CMP_GT_OQ);
    const __m512d s = _mm512_sqrt_pd(_mm512_div_pd(shr2, m2));
    h0 = _mm512_mask_mul_pd(h0, pos, h0, s);
    h1 = _mm512_mask_mul_pd(h1, pos, h1, s);
    h2 = _mm512_mask_mul_pd(h2, pos, h2, s);
  }
  __m512d fs0 = neg(_mm512_add_pd(_mm512_mul_pd(kt, h0), _mm512_mul_pd(ct, vtr0)));
  __m512d fs1 = neg(_mm512_add_pd(_mm512_mul_pd(kt, h1), _mm512_mul_pd(ct, vtr1)));
  __m512d fs2 = neg(_mm512_add_pd(_mm512_mul_pd(kt, h2), _mm512_mul_pd(ct, vtr2)));
  // Coulomb limit |F_t| <= f |F_n|: rescale the spring (LAMMPS); branch-free inside the
  // block, skipped (kSlideBranch) when no pair of the block slides: every write below is
  // masked by `slide`, so skipping it changes no bit
  const __m512d fn = _mm512_mul_pd(_mm512_set1_pd(P.mu), _mm512_abs_pd(_mm512_mul_pd(ccel, r)));
  const __m512d fs2sq = _mm512_add_pd(
      _mm512_add_pd(_mm512_mul_pd(fs0, fs0), _mm512_mul_pd(fs1, fs1)), _mm512_mul_pd(fs2, fs2));
  const __mmask8 slide = _mm512_cmp_pd_mask(fs2sq, _mm512_mul_pd(fn, fn), _CMP_GT_OQ);
  if (!kSlideBranch || slide != 0) {
    const __mmask8 nz = _mm512_mask_cmp_pd_mask(slide, shr2, zero, _CMP_NEQ_UQ);
    const __m512d s = _mm512_div_pd(fn, _mm512_sqrt_pd(fs2sq));
    const __m512d c = _mm512_div_pd(ct, kt);
    const __m512d cv0 = _mm512_mul_pd(c, vtr0), cv1 = _mm512_mul_pd(c, vtr1),
                  cv2 = _mm512_mul_pd(c, vtr2);
    h0 = _mm512_mask_mov_pd(h0, nz, _mm512_sub_pd(_mm512_mul_pd(s, _mm512_add_pd(h0, cv0)), cv0));
    h1 = _mm512_mask_mov_pd(h1, nz, _mm512_sub_pd(_mm512_mul_pd(s, _mm512_add_pd(h1, cv1)), cv1));
    h2 = _mm512_mask_mov_pd(h2, nz, _mm512_sub_pd(_mm512_mul_pd(s, _mm512_add_pd(h2, cv2)), cv2));
    const __mmask8 z = slide & static_cast<__mmask8>(~nz);
    fs0 = _mm512_mask_mov_pd(_mm512_mask_mul_pd(fs0, nz, fs0, s), z, zero);
    fs1 = _mm512_mask_mov_pd(_mm512_mask_mul_pd(fs1, nz, fs1, s), z, zero);
    fs2 = _mm512_mask_mov_pd(_mm512_mask_mul_pd(fs2, nz, fs2, s), z, zero);
  }
  f0 = _mm512_add_pd(_mm512_mul_pd(d0, ccel), fs0);
  f1 = _mm512_add_pd(_mm512_mul_pd(d1, ccel), fs1);
  f2 = _mm512_add_pd(_mm512_mul_pd(d2, ccel), fs2);
  t0 = _mm512_mul_pd(rinv, _mm512_sub_pd(_mm512_mul_pd(d1, fs2), _mm512_mul_pd(d2, fs1)));
  t1 = _mm512_mul_pd(rinv, _mm512_sub_pd(_mm512_mul_pd(d2, fs0), _mm512_mul_pd(d0, fs2)));
  t2 = _mm512_mul_pd(rinv, _mm512_sub_pd(_mm512_mul_pd(d0, fs1), _mm512_mul_pd(d1, fs0)));
}

/// 8×8 transpose: rows v[0..7] (one 8-double record each) to columns c[0..7] (c[k] lane l =
/// v[l][k]); its own inverse.
DB_AVX512 inline void transpose8x8(const __m512d* v, __m512d* c) {
  const __m512d t0 = _mm512_unpacklo_pd(v[0], v[1]), t1 = _mm512_unpackhi_pd(v[0], v[1]);
  const __m512d t2 = _mm512_unpacklo_pd(v[2], v[3]), t3 = _mm512_unpackhi_pd(v[2], v[3]);
  const __m512d t4 = _mm512_unpacklo_pd(v[4], v[5]), t5 = _mm512_unpackhi_pd(v[4], v[5]);
  const __m512d t6 = _mm512_unpacklo_pd(v[6], v[7]), t7 = _mm512_unpackhi_pd(v[6], v[7]);
  // t0 = {v0[0] v1[0] v0[2] v1[2] v0[4] v1[4] v0[6] v1[6]}, t1 the same of the odd elements
  const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t1, t3, 0x88);
  const __m512d u2 = _mm512_shuffle_f64x2(t0, t2, 0xDD), u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD);
  const __m512d u4 = _mm512_shuffle_f64x2(t4, t6, 0x88), u5 = _mm512_shuffle_f64x2(t5, t7, 0x88);
  const __m512d u6 = _mm512_shuffle_f64x2(t4, t6, 0xDD), u7 = _mm512_shuffle_f64x2(t5, t7, 0xDD);
  // u0 = {v0[0] v1[0] v0[4] v1[4] v2[0] v3[0] v2[4] v3[4]}, u2 the same of [2] and [6], ...
  c[0] = _mm512_shuffle_f64x2(u0, u4, 0x88);
  c[4] = _mm512_shuffle_f64x2(u0, u4, 0xDD);
  c[1] = _mm512_shuffle_f64x2(u1, u5, 0x88);
  c[5] = _mm512_shuffle_f64x2(u1, u5, 0xDD);
  c[2] = _mm512_shuffle_f64x2(u2, u6, 0x88);
  c[6] = _mm512_shuffle_f64x2(u2, u6, 0xDD);
  c[3] = _mm512_shuffle_f64x2(u3, u7, 0x88);
  c[7] = _mm512_shuffle_f64x2(u3, u7, 0xDD);
}

/// kState: 0 double history and lines; 1 float history, double lines rounded to float; 2 float
/// history and 32-byte float lines (pair_kernel.hpp, single-precision pair state).
/// kSlideBranch: see law8 (false: kVariantNoSlideBranch).
template <bool kFull, int kState, bool kSlideBranch>
DB_AVX512 void pairs_avx512(const LawParams& P, double dt, const PairArrays& a, std::int64_t qb,
                            std::int64_t qe) {
  constexpr std::int64_t kRecAhead = 32;  // pairs (records of j prefetched)
  constexpr std::int64_t kAhead = 256;    // pairs (history; 2 KB of each component)
  const __m512d zero = _mm512_setzero_pd();
  const __m512d vdt = _mm512_set1_pd(dt);
  for (std::int64_t q = qb; q < qe; q += 8) {
    const std::int64_t left = qe - q;
    const __mmask8 live = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1u);
    // Software prefetch (the hardware prefetchers of the 2-core Zen 5 VM leave these loops
    // waiting on memory; dem/README.md "Performance notes")
    // (the records of j: i runs in order and the hardware follows it; prefetching the i
    // records too was 2–3 % slower)
    for (std::int64_t k = q + kRecAhead; k < std::min(q + kRecAhead + 8, qe); ++k) {
      const std::int64_t rj = 12 * static_cast<std::int64_t>(a.pj[k]);
      prefetch(a.S, rj);
      prefetch(a.S, rj + 11);
    }
    if constexpr (kState == 0) {
      prefetch(a.hist[0], q + kAhead);
      prefetch(a.hist[1], q + kAhead);
      prefetch(a.hist[2], q + kAhead);
    } else {
      prefetch(a.hist32[0], q + kAhead);
      prefetch(a.hist32[1], q + kAhead);
      prefetch(a.hist32[2], q + kAhead);
    }
    prefetch(a.pi, q + 2 * kAhead);
    prefetch(a.pj, q + 2 * kAhead);
    // dead lanes repeat the block's first pair: valid addresses, masked off
    alignas(32) int ii[8], jj[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(ii),
                       _mm256_mask_loadu_epi32(_mm256_set1_epi32(a.pi[q]), live, a.pi + q));
    _mm256_store_si256(reinterpret_cast<__m256i*>(jj),
                       _mm256_mask_loadu_epi32(_mm256_set1_epi32(a.pj[q]), live, a.pj + q));
    __m512d xi0, xi1, xi2, ri, xj0, xj1, xj2, rj;
    load_block(a.S, ii, 0, xi0, xi1, xi2, ri);
    load_block(a.S, jj, 0, xj0, xj1, xj2, rj);
    const __m512d d0 = _mm512_sub_pd(xi0, xj0), d1 = _mm512_sub_pd(xi1, xj1),
                  d2 = _mm512_sub_pd(xi2, xj2);
    const __m512d rsq = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(d0, d0), _mm512_mul_pd(d1, d1)), _mm512_mul_pd(d2, d2));
    const __m512d radsum = _mm512_add_pd(ri, rj);
    // touching = !(rsq >= radsum²): NaN counts as touching, as in the scalar kernel
    const __mmask8 touch =
        _mm512_mask_cmp_pd_mask(live, rsq, _mm512_mul_pd(radsum, radsum), _CMP_NGE_UQ);
    double* const res = a.res + kPairResult * (q - a.res_q0);
    float* const res32 = reinterpret_cast<float*>(a.res) + kPairResult * (q - a.res_q0);
    if (touch == 0) {
      if constexpr (kState == 0) {
        _mm512_mask_storeu_pd(a.hist[0] + q, live, zero);
        _mm512_mask_storeu_pd(a.hist[1] + q, live, zero);
        _mm512_mask_storeu_pd(a.hist[2] + q, live, zero);
      } else {
        for (int k = 0; k < 3; ++k) _mm256_mask_storeu_ps(a.hist32[k] + q, live, _mm256_setzero_ps());
      }
      if constexpr (kState == 2) {
        for (int l = 0; l < 8 && l < left; ++l) _mm256_store_ps(res32 + kPairResult * l, _mm256_setzero_ps());
      } else {
        for (int l = 0; l < 8 && l < left; ++l) _mm512_store_pd(res + kPairResult * l, zero);
      }
      continue;
    }
    __m512d vi0, vi1, vi2, mi, wi0, wi1, wi2, vj0, vj1, vj2, mj, wj0, wj1, wj2, ci, cj;
    load_block(a.S, ii, 1, vi0, vi1, vi2, mi);
    load_block(a.S, ii, 2, wi0, wi1, wi2, ci);
    load_block(a.S, jj, 1, vj0, vj1, vj2, mj);
    load_block(a.S, jj, 2, wj0, wj1, wj2, cj);
    __m512d h0, h1, h2;
    if constexpr (kState == 0) {
      h0 = _mm512_maskz_loadu_pd(live, a.hist[0] + q);
      h1 = _mm512_maskz_loadu_pd(live, a.hist[1] + q);
      h2 = _mm512_maskz_loadu_pd(live, a.hist[2] + q);
    } else {
      h0 = _mm512_cvtps_pd(_mm256_maskz_loadu_ps(live, a.hist32[0] + q));
      h1 = _mm512_cvtps_pd(_mm256_maskz_loadu_ps(live, a.hist32[1] + q));
      h2 = _mm512_cvtps_pd(_mm256_maskz_loadu_ps(live, a.hist32[2] + q));
    }
    __m512d f0, f1, f2, t0, t1, t2;
    law8<kFull, kSlideBranch>(P, vdt, xi0, xi1, xi2, ri, vi0, vi1, vi2, mi, wi0, wi1, wi2, xj0, xj1,
                              xj2, rj, vj0, vj1, vj2, mj, wj0, wj1, wj2, ci, cj, h0, h1, h2, f0,
                              f1, f2, t0, t1, t2);
    // history (zero where not touching); results one line per pair (zero where not touching)
    if constexpr (kState == 0) {
      _mm512_mask_storeu_pd(a.hist[0] + q, live, _mm512_maskz_mov_pd(touch, h0));
      _mm512_mask_storeu_pd(a.hist[1] + q, live, _mm512_maskz_mov_pd(touch, h1));
      _mm512_mask_storeu_pd(a.hist[2] + q, live, _mm512_maskz_mov_pd(touch, h2));
    } else {  // rounding to nearest, as static_cast<float> in the scalar kernel
      _mm256_mask_storeu_ps(a.hist32[0] + q, live, _mm512_cvtpd_ps(_mm512_maskz_mov_pd(touch, h0)));
      _mm256_mask_storeu_ps(a.hist32[1] + q, live, _mm512_cvtpd_ps(_mm512_maskz_mov_pd(touch, h1)));
      _mm256_mask_storeu_ps(a.hist32[2] + q, live, _mm512_cvtpd_ps(_mm512_maskz_mov_pd(touch, h2)));
    }
    const __m512d cols[8] = {_mm512_maskz_mov_pd(touch, f0), _mm512_maskz_mov_pd(touch, f1),
                             _mm512_maskz_mov_pd(touch, f2), _mm512_maskz_mov_pd(touch, t0),
                             _mm512_maskz_mov_pd(touch, t1), _mm512_maskz_mov_pd(touch, t2),
                             zero, zero};
    __m512d lines[8];
    transpose8x8(cols, lines);
    const int nl = live == 0xFF ? 8 : static_cast<int>(left);
    if constexpr (kState == 0) {
      if (live == 0xFF) {
        for (int l = 0; l < 8; ++l) _mm512_store_pd(res + kPairResult * l, lines[l]);
      } else {
        for (int l = 0; l < left; ++l) _mm512_store_pd(res + kPairResult * l, lines[l]);
      }
    } else if constexpr (kState == 1) {
      for (int l = 0; l < nl; ++l)
        _mm512_store_pd(res + kPairResult * l, _mm512_cvtps_pd(_mm512_cvtpd_ps(lines[l])));
    } else {
      for (int l = 0; l < nl; ++l) _mm256_store_ps(res32 + kPairResult * l, _mm512_cvtpd_ps(lines[l]));
    }
  }
}

/// kLine32: the lines are 32-byte float lines (pair_kernel.hpp, single-precision pair state),
/// widened to double before the same operations. kTable: kVariantTableGather.
template <bool kLine32, bool kTable>
DB_AVX512 void gather_avx512(const PairArrays& a, Eigen::Index b, Eigen::Index e) {
  // Entry k of a row goes to lane k mod 8, as in the scalar kernel; here a lane is a whole
  // result line {f, tor, 0, 0} times a scale line {±1, ±1, ±1, −r_i, −r_i, −r_i, 0, 0} (−1 for
  // a lower entry: −f exactly), so lane l's accumulator holds all six sums of lane l, and the
  // fixed lane tree is 7 additions of lines. A dead lane reads a line of zeros: it adds +0 or
  // −0, which leaves its lane as it is. Element for element the scalar kernel's operations.
  constexpr Eigen::Index kRowAhead = 8;  // rows (the results of their entries prefetched)
  constexpr std::int64_t kAhead = 512;   // entries (neighbour and slot streams)
  alignas(64) static const double kZeroLine[kPairResult] = {};
  const __m512d zero = _mm512_setzero_pd();
  const __m512i res_base = _mm512_set1_epi64(static_cast<long long>(reinterpret_cast<std::uintptr_t>(a.res)));
  const __m512i zero_line = _mm512_set1_epi64(static_cast<long long>(reinterpret_cast<std::uintptr_t>(kZeroLine)));
  constexpr int kLineShift = kLine32 ? 5 : 6;  // 32 (64) B per line
  alignas(64) double scale[2][kPairResult] = {};
  for (int k = 0; k < 3; ++k) { scale[0][k] = 1.0; scale[1][k] = -1.0; }
  const __m512d up3 = _mm512_load_pd(scale[0]), lo3 = _mm512_load_pd(scale[1]);
  for (Eigen::Index i = b; i < e; ++i) {
    const std::int64_t start = a.row[i], end = a.row[i + 1];
    if constexpr (kTable) {
      if (i + kRowAhead < e)
        for (std::int64_t p = a.row[i + kRowAhead], pe = a.row[i + kRowAhead + 1]; p < pe; ++p)
          prefetch(a.res, (kLine32 ? kPairResult / 2 : kPairResult) * static_cast<std::int64_t>(a.slot[p]));
    } else if (i + kRowAhead < e && a.row[i + kRowAhead + 1] > a.row[i + kRowAhead]) {
      // the lines of the first 8 entries of row i + kRowAhead without a loop (a dead lane
      // prefetches the row's first line again); a longer row's further entries in a loop
      const std::int64_t ps = a.row[i + kRowAhead], pe = a.row[i + kRowAhead + 1];
      const std::int64_t cnt = pe - ps;
      const __mmask8 lv = cnt >= 8 ? __mmask8(0xFF) : __mmask8((1u << cnt) - 1u);
      const __m512i qp = _mm512_cvtepi32_epi64(_mm256_mask_loadu_epi32(_mm256_set1_epi32(a.slot[ps]), lv, a.slot + ps));
      alignas(64) std::uintptr_t pa[8];
      _mm512_store_si512(pa, _mm512_add_epi64(res_base, _mm512_slli_epi64(qp, kLineShift)));
      for (int l = 0; l < 8; ++l) __builtin_prefetch(reinterpret_cast<const void*>(pa[l]), 0, 3);
      for (std::int64_t p = ps + 8; p < pe; ++p)
        prefetch(a.res, (kLine32 ? kPairResult / 2 : kPairResult) * static_cast<std::int64_t>(a.slot[p]));
    }
    prefetch(a.row, i + 64);
    const double nr = -a.R[i];
    // the scale lines of an upper and of a lower entry, in registers (kTable: in a table
    // rewritten per row)
    if constexpr (kTable) scale[0][3] = scale[0][4] = scale[0][5] = scale[1][3] = scale[1][4] = scale[1][5] = nr;
    const __m512d nrv = _mm512_set1_pd(nr);
    const __m512d s_up = _mm512_mask_mov_pd(up3, 0x38, nrv), s_lo = _mm512_mask_mov_pd(lo3, 0x38, nrv);
    const __m256i vi_idx = _mm256_set1_epi32(static_cast<int>(i));
    __m512d acc[8] = {zero, zero, zero, zero, zero, zero, zero, zero};
    for (std::int64_t p = start; p < end; p += 8) {
      const std::int64_t left = end - p;
      const __mmask8 live = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1u);
      prefetch(a.nbr, p + kAhead);
      prefetch(a.slot, p + kAhead);
      const __m256i jv = _mm256_maskz_loadu_epi32(live, a.nbr + p);
      const __mmask8 lower = _mm256_mask_cmpgt_epi32_mask(live, vi_idx, jv);  // j < i
      const __m512i qv = _mm512_cvtepi32_epi64(_mm256_maskz_loadu_epi32(live, a.slot + p));
      alignas(64) std::uintptr_t src[8];
      alignas(64) std::int64_t sel[8];
      _mm512_store_si512(src, _mm512_mask_mov_epi64(
                                  zero_line, live, _mm512_add_epi64(res_base, _mm512_slli_epi64(qv, kLineShift))));
      if constexpr (kTable) _mm512_store_si512(sel, _mm512_maskz_mov_epi64(lower, _mm512_set1_epi64(kPairResult)));
      for (int l = 0; l < 8; ++l) {
        __m512d line;
        if constexpr (kLine32) line = _mm512_cvtps_pd(_mm256_load_ps(reinterpret_cast<const float*>(src[l])));
        else line = _mm512_load_pd(reinterpret_cast<const double*>(src[l]));
        __m512d sc;
        if constexpr (kTable) sc = _mm512_load_pd(scale[0] + sel[l]);
        else sc = _mm512_mask_blend_pd(static_cast<__mmask8>(0u - ((lower >> l) & 1u)), s_up, s_lo);
        acc[l] = _mm512_add_pd(acc[l], _mm512_mul_pd(sc, line));
      }
    }
    const __m512d sum = _mm512_add_pd(
        _mm512_add_pd(_mm512_add_pd(acc[0], acc[4]), _mm512_add_pd(acc[2], acc[6])),
        _mm512_add_pd(_mm512_add_pd(acc[1], acc[5]), _mm512_add_pd(acc[3], acc[7])));
    _mm512_mask_storeu_pd(a.F + 3 * i, 0x07, sum);
    _mm512_mask_storeu_pd(a.T + 3 * i, 0x07,
                          _mm512_castsi512_pd(_mm512_alignr_epi64(_mm512_castpd_si512(sum),
                                                                  _mm512_castpd_si512(sum), 3)));
  }
}

}  // namespace

bool avx512_available() {
  static const bool ok = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                         __builtin_cpu_supports("avx512dq");
  return ok;
}

PairKernel choose_pair_kernel(const LawParams& P, bool allow_vector) {
  return allow_vector && avx512_available() && !(P.mu_roll > 0.0) ? PairKernel::kAvx512
                                                                  : PairKernel::kScalar;
}

namespace {

template <bool kFull, bool kSlideBranch>
void pairs_avx512_state(const LawParams& P, double dt, const PairArrays& a, std::int64_t qb,
                        std::int64_t qe) {
  if (a.hist32[0] == nullptr) pairs_avx512<kFull, 0, kSlideBranch>(P, dt, a, qb, qe);
  else if (!a.line32) pairs_avx512<kFull, 1, kSlideBranch>(P, dt, a, qb, qe);
  else pairs_avx512<kFull, 2, kSlideBranch>(P, dt, a, qb, qe);
}

}  // namespace

void pair_evaluate(PairKernel kernel, const LawParams& P, double dt, const PairArrays& a,
                   std::int64_t qb, std::int64_t qe) {
  const bool full = needs_full(P);
  if (kernel == PairKernel::kAvx512) {
    const bool branch = (a.variant & kVariantNoSlideBranch) == 0;
    if (full) {
      if (branch) pairs_avx512_state<true, true>(P, dt, a, qb, qe);
      else pairs_avx512_state<true, false>(P, dt, a, qb, qe);
    } else {
      if (branch) pairs_avx512_state<false, true>(P, dt, a, qb, qe);
      else pairs_avx512_state<false, false>(P, dt, a, qb, qe);
    }
  } else {
    if (full) pairs_scalar<true>(P, dt, a, qb, qe);
    else pairs_scalar<false>(P, dt, a, qb, qe);
  }
}

void pair_gather(PairKernel kernel, const LawParams& P, const PairArrays& a, Eigen::Index b,
                 Eigen::Index e) {
  if (kernel == PairKernel::kAvx512) {
    const bool table = (a.variant & kVariantTableGather) != 0;
    if (a.line32) {
      if (table) gather_avx512<true, true>(a, b, e);
      else gather_avx512<true, false>(a, b, e);
    } else {
      if (table) gather_avx512<false, true>(a, b, e);
      else gather_avx512<false, false>(a, b, e);
    }
  } else {
    gather_scalar(P, a, b, e);
  }
}

}  // namespace dembeam::dem
