// Scalar and AVX-512 row kernels of the full neighbour list (see pair_kernel.hpp). The vector
// kernel is contact_force_t (contact_law.hpp) written with 8-lane intrinsics, operation by
// operation in the same order; tests/dem compares the two bit for bit on every law option.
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

template <bool kFull>
void rows_scalar(const LawParams& P, double dt, const PairArrays& a, Eigen::Index b,
                 Eigen::Index e) {
  const double* __restrict X = a.X;
  const double* __restrict V = a.V;
  const double* __restrict W = a.W;
  const double* __restrict R = a.R;
  const double* __restrict M = a.M;
  double* __restrict hx = a.hist[0];
  double* __restrict hy = a.hist[1];
  double* __restrict hz = a.hist[2];
  double* __restrict px = a.pf[0];
  double* __restrict py = a.pf[1];
  double* __restrict pz = a.pf[2];
  for (Eigen::Index i = b; i < e; ++i) {
    const double* xi = X + 3 * i;
    const double ri = R[i], mi = M[i];
    double acc[6][8] = {};
    const std::int64_t start = a.row[i], end = a.row[i + 1];
    // upper entries (j > i) are the tail of the row; their pair forces are stored compactly
    const std::int64_t off = a.urow[i] - (end - (a.urow[i + 1] - a.urow[i]));
    for (std::int64_t p = start; p < end; ++p) {
      const int lane = static_cast<int>((p - start) & 7);
      const std::int32_t j = a.nbr[p];
      const double* xj = X + 3 * j;
      const double del[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
      const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
      const double rj = R[j];
      const double radsum = ri + rj;
      if (rsq >= radsum * radsum) {  // not touching: the history ends (LAMMPS)
        hx[p] = hy[p] = hz[p] = 0.0;
        if (j > i) px[p + off] = py[p + off] = pz[p + off] = 0.0;
        continue;
      }
      const double mj = M[j];
      const double meff = mi * mj / (mi + mj);
      const double vr[3] = {V[3 * i] - V[3 * j], V[3 * i + 1] - V[3 * j + 1],
                            V[3 * i + 2] - V[3 * j + 2]};
      double h[3] = {hx[p], hy[p], hz[p]};
      double f[3], ti[3], tj[3];
      contact_force_t<kFull>(P, dt, del, rsq, ri, rj, radsum, rj, meff, vr, W + 3 * i,
                             W + 3 * j, h, f, ti, tj);
      hx[p] = h[0]; hy[p] = h[1]; hz[p] = h[2];
      if (j > i) { px[p + off] = f[0]; py[p + off] = f[1]; pz[p + off] = f[2]; }
      for (int k = 0; k < 3; ++k) {
        acc[k][lane] += f[k];
        acc[3 + k][lane] += ti[k];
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

/// Prefetch of base + n elements; the address is formed as an integer, so it may lie past
/// the end of the array (prefetches never fault).
template <int kHint, class T>
inline void prefetch(const T* base, std::int64_t n) {
  _mm_prefetch(reinterpret_cast<const char*>(reinterpret_cast<std::uintptr_t>(base) +
                                             static_cast<std::uintptr_t>(n) * sizeof(T)),
               static_cast<_mm_hint>(kHint));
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

template <bool kFull>
DB_AVX512 void rows_avx512(const LawParams& P, double dt, const PairArrays& a, Eigen::Index b,
                           Eigen::Index e) {
  constexpr Eigen::Index kRecAhead = 8;  // rows
  constexpr std::int64_t kAhead = 256;   // entries (2 KB of each planar stream)
  const __m512d zero = _mm512_setzero_pd();
  const __m512d vdt = _mm512_set1_pd(dt);
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d vkn = _mm512_set1_pd(P.kn), vkt = _mm512_set1_pd(P.kt);
  const __m512d ve4 = _mm512_set1_pd(P.e4), vktr = _mm512_set1_pd(P.kt_ratio);
  const __m512d vcn = _mm512_set1_pd(P.cn), vct = _mm512_set1_pd(P.ct);
  const __m512d v2cn = _mm512_set1_pd(2.0 * P.cn), v2ct = _mm512_set1_pd(2.0 * P.ct);
  const __m512d vmu = _mm512_set1_pd(P.mu);
  const bool per_pair = kFull && P.per_pair, critical = kFull && P.critical;
  const bool no_tension = kFull && P.no_tension, rotate = kFull && P.rotate;
  const double* X = a.X;
  const double* V = a.V;
  const double* W = a.W;
  for (Eigen::Index i = b; i < e; ++i) {
    const std::int64_t start = a.row[i], end = a.row[i + 1];
    const std::int64_t off = a.urow[i] - (end - (a.urow[i + 1] - a.urow[i]));
    double* const pf0 = a.pf[0] + off;  // + p: the compact slot of an upper entry
    double* const pf1 = a.pf[1] + off;
    double* const pf2 = a.pf[2] + off;
    const __m512d xi0 = _mm512_set1_pd(X[3 * i]), xi1 = _mm512_set1_pd(X[3 * i + 1]),
                  xi2 = _mm512_set1_pd(X[3 * i + 2]);
    const __m512d vi0 = _mm512_set1_pd(V[3 * i]), vi1 = _mm512_set1_pd(V[3 * i + 1]),
                  vi2 = _mm512_set1_pd(V[3 * i + 2]);
    const __m512d wi0 = _mm512_set1_pd(W[3 * i]), wi1 = _mm512_set1_pd(W[3 * i + 1]),
                  wi2 = _mm512_set1_pd(W[3 * i + 2]);
    const __m512d ri = _mm512_set1_pd(a.R[i]), mi = _mm512_set1_pd(a.M[i]);
    const __m512d nri = neg(ri);
    const __m256i vi_idx = _mm256_set1_epi32(static_cast<int>(i));
    __m512d af0 = zero, af1 = zero, af2 = zero, at0 = zero, at1 = zero, at2 = zero;
    // Software prefetch (measured: the hardware prefetchers of the 2-core Zen 5 VM leave
    // this loop waiting on memory; see dem/README.md "Performance notes"): the records of the
    // neighbours of the row kRecAhead rows on (random reads, two lines per record) ...
    if (i + kRecAhead < e) {
      for (std::int64_t q = a.row[i + kRecAhead], qe = a.row[i + kRecAhead + 1]; q < qe; ++q) {
        const std::int64_t rec = 12 * static_cast<std::int64_t>(a.nbr[q]);
        prefetch<_MM_HINT_T0>(a.S, rec);
        prefetch<_MM_HINT_T0>(a.S, rec + 11);
      }
    }
    prefetch<_MM_HINT_T0>(a.row, i + 64);
    prefetch<_MM_HINT_T0>(a.urow, i + 64);
    for (std::int64_t p = start; p < end; p += 8) {
      const std::int64_t left = end - p;
      const __mmask8 live = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1u);
      const __m256i jv = _mm256_maskz_loadu_epi32(live, a.nbr + p);
      const __mmask8 upper = _mm256_mask_cmpgt_epi32_mask(live, jv, vi_idx);  // j > i
      // ... and the streams read and written in place (history, pair forces, neighbours),
      // kAhead entries on
      prefetch<_MM_HINT_ET0>(a.hist[0], p + kAhead);
      prefetch<_MM_HINT_ET0>(a.hist[1], p + kAhead);
      prefetch<_MM_HINT_ET0>(a.hist[2], p + kAhead);
      prefetch<_MM_HINT_ET0>(pf0, p + kAhead);
      prefetch<_MM_HINT_ET0>(pf1, p + kAhead);
      prefetch<_MM_HINT_ET0>(pf2, p + kAhead);
      prefetch<_MM_HINT_T0>(a.nbr, p + 2 * kAhead);
      // the neighbours' records (dead lanes read particle i itself: valid, and masked off)
      alignas(32) int jj[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(jj), _mm256_mask_mov_epi32(vi_idx, live, jv));
      __m512d xj0, xj1, xj2, rj;
      load_block(a.S, jj, 0, xj0, xj1, xj2, rj);
      const __m512d d0 = _mm512_sub_pd(xi0, xj0), d1 = _mm512_sub_pd(xi1, xj1),
                    d2 = _mm512_sub_pd(xi2, xj2);
      const __m512d rsq = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(d0, d0), _mm512_mul_pd(d1, d1)), _mm512_mul_pd(d2, d2));
      const __m512d radsum = _mm512_add_pd(ri, rj);
      // touching = !(rsq >= radsum²): NaN counts as touching, as in the scalar kernel
      const __mmask8 touch =
          _mm512_mask_cmp_pd_mask(live, rsq, _mm512_mul_pd(radsum, radsum), _CMP_NGE_UQ);
      if (touch == 0) {
        _mm512_mask_storeu_pd(a.hist[0] + p, live, zero);
        _mm512_mask_storeu_pd(a.hist[1] + p, live, zero);
        _mm512_mask_storeu_pd(a.hist[2] + p, live, zero);
        _mm512_mask_storeu_pd(pf0 + p, upper, zero);
        _mm512_mask_storeu_pd(pf1 + p, upper, zero);
        _mm512_mask_storeu_pd(pf2 + p, upper, zero);
        continue;
      }
      __m512d vj0, vj1, vj2, mj, wj0, wj1, wj2, pad;
      load_block(a.S, jj, 1, vj0, vj1, vj2, mj);
      load_block(a.S, jj, 2, wj0, wj1, wj2, pad);
      (void)pad;
      const __m512d meff = _mm512_div_pd(_mm512_mul_pd(mi, mj), _mm512_add_pd(mi, mj));
      const __m512d vr0 = _mm512_sub_pd(vi0, vj0);
      const __m512d vr1 = _mm512_sub_pd(vi1, vj1);
      const __m512d vr2 = _mm512_sub_pd(vi2, vj2);
      __m512d h0 = _mm512_maskz_loadu_pd(live, a.hist[0] + p);
      __m512d h1 = _mm512_maskz_loadu_pd(live, a.hist[1] + p);
      __m512d h2 = _mm512_maskz_loadu_pd(live, a.hist[2] + p);

      const __m512d r = _mm512_sqrt_pd(rsq);
      const __m512d rinv = _mm512_div_pd(one, r);
      const __m512d rsqinv = _mm512_mul_pd(rinv, rinv);
      __m512d kn = vkn, kt = vkt;
      if (per_pair) {
        kn = _mm512_div_pd(_mm512_mul_pd(ve4, _mm512_mul_pd(ri, rj)), _mm512_add_pd(ri, rj));
        kt = _mm512_mul_pd(kn, vktr);
      }
      __m512d cn, ct;
      if (critical) {
        cn = _mm512_mul_pd(v2cn, _mm512_sqrt_pd(_mm512_mul_pd(meff, kn)));
        ct = _mm512_mul_pd(v2ct, _mm512_sqrt_pd(_mm512_mul_pd(meff, kt)));
      } else {
        cn = _mm512_mul_pd(vcn, meff);
        ct = _mm512_mul_pd(vct, meff);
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
      // Coulomb limit |F_t| <= f |F_n|: rescale the spring (LAMMPS)
      const __m512d fn = _mm512_mul_pd(vmu, _mm512_abs_pd(_mm512_mul_pd(ccel, r)));
      const __m512d fs2sq = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(fs0, fs0), _mm512_mul_pd(fs1, fs1)), _mm512_mul_pd(fs2, fs2));
      const __mmask8 slide = _mm512_mask_cmp_pd_mask(touch, fs2sq, _mm512_mul_pd(fn, fn), _CMP_GT_OQ);
      if (slide) {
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
      const __m512d f0 = _mm512_add_pd(_mm512_mul_pd(d0, ccel), fs0);
      const __m512d f1 = _mm512_add_pd(_mm512_mul_pd(d1, ccel), fs1);
      const __m512d f2 = _mm512_add_pd(_mm512_mul_pd(d2, ccel), fs2);
      const __m512d tor0 = _mm512_mul_pd(rinv, _mm512_sub_pd(_mm512_mul_pd(d1, fs2), _mm512_mul_pd(d2, fs1)));
      const __m512d tor1 = _mm512_mul_pd(rinv, _mm512_sub_pd(_mm512_mul_pd(d2, fs0), _mm512_mul_pd(d0, fs2)));
      const __m512d tor2 = _mm512_mul_pd(rinv, _mm512_sub_pd(_mm512_mul_pd(d0, fs1), _mm512_mul_pd(d1, fs0)));
      // stores: history (zero where not touching), pair force of the upper entries
      _mm512_mask_storeu_pd(a.hist[0] + p, live, _mm512_maskz_mov_pd(touch, h0));
      _mm512_mask_storeu_pd(a.hist[1] + p, live, _mm512_maskz_mov_pd(touch, h1));
      _mm512_mask_storeu_pd(a.hist[2] + p, live, _mm512_maskz_mov_pd(touch, h2));
      _mm512_mask_storeu_pd(pf0 + p, upper, _mm512_maskz_mov_pd(touch, f0));
      _mm512_mask_storeu_pd(pf1 + p, upper, _mm512_maskz_mov_pd(touch, f1));
      _mm512_mask_storeu_pd(pf2 + p, upper, _mm512_maskz_mov_pd(touch, f2));
      af0 = _mm512_mask_add_pd(af0, touch, af0, f0);
      af1 = _mm512_mask_add_pd(af1, touch, af1, f1);
      af2 = _mm512_mask_add_pd(af2, touch, af2, f2);
      at0 = _mm512_mask_add_pd(at0, touch, at0, _mm512_mul_pd(nri, tor0));
      at1 = _mm512_mask_add_pd(at1, touch, at1, _mm512_mul_pd(nri, tor1));
      at2 = _mm512_mask_add_pd(at2, touch, at2, _mm512_mul_pd(nri, tor2));
    }
    a.F[3 * i] = lane_sum_v(af0);
    a.F[3 * i + 1] = lane_sum_v(af1);
    a.F[3 * i + 2] = lane_sum_v(af2);
    a.T[3 * i] = lane_sum_v(at0);
    a.T[3 * i + 1] = lane_sum_v(at1);
    a.T[3 * i + 2] = lane_sum_v(at2);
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

void pair_rows(PairKernel kernel, const LawParams& P, double dt, const PairArrays& a,
               Eigen::Index b, Eigen::Index e) {
  const bool full = needs_full(P);
  if (kernel == PairKernel::kAvx512) {
    if (full) rows_avx512<true>(P, dt, a, b, e);
    else rows_avx512<false>(P, dt, a, b, e);
  } else {
    if (full) rows_scalar<true>(P, dt, a, b, e);
    else rows_scalar<false>(P, dt, a, b, e);
  }
}

}  // namespace dembeam::dem
