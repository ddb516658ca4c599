// The grain–grain force kernels: each pair evaluated once, then each particle's sum gathered
// in a fixed order.
//
// The neighbour list is full (each pair listed in both rows, rows sorted by j, so a row's
// upper entries j > i are its tail). A pair (i < j) is numbered q by its upper entry in row i
// (q = urow[i] + offset in the tail): its shear history and its results live at q only.
//  1. pair_evaluate: pairs [qb, qe) in q order, 8 per vector across rows (AVX-512) or one by
//     one (scalar): the law (contact_force_t), the history at q updated (zeroed when not
//     touching), the results at q written: the force on i and the torque vector tor (the
//     torque on particle k of the pair is −r_k tor), zero when not touching.
//  2. pair_gather (once every pair of its rows is evaluated): each row i adds the results of
//     its entries (slot[p] = q of entry p) in row order: +f for upper entries, −f for lower
//     ones, −r_i tor for both. One thread per row, writing only its own particle: no
//     scatter, no atomics, no per-thread partial sums.
//
// Bits: the law is exactly antisymmetric (every operation symmetric in (i, j) or flipping sign
// exactly), so −f and tor are bit for bit what an evaluation from j's side would give, and the
// sums equal those of a row-by-row sweep over the full list. Summation order: the entries of
// a row are summed in 8 lanes (entry k of the row into lane k mod 8), then the lanes by the
// fixed tree ((l0+l4)+(l2+l6))+((l1+l5)+(l3+l7)). Non-touching pairs add exact zeros, which
// leave a lane unchanged (a lane starts at +0 and is never −0). The scalar and AVX-512
// kernels follow the same order and operations (no FMA contraction), so they give identical
// bits, for any thread count; the AVX-512 one is taken when the CPU has it (runtime dispatch;
// the build stays portable).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "dem/contact_law.hpp"

namespace dembeam::dem {

/// Doubles per pair in PairArrays::res: {f_x, f_y, f_z, tor_x, tor_y, tor_z, 0, 0} (one
/// 64-byte line per pair; the array is 64-byte aligned). With PairArrays::line32 the same
/// eight values as floats (one 32-byte line per pair).
inline constexpr int kPairResult = 8;

// Single-precision pair state (PairArrays::hist32, EngineSpec::single_pair_state): the law and
// the sums stay in double; the history is stored as float (12 B per pair instead of 24) and
// the results are rounded to float (f and tor), in 64-byte double lines (res_) or in 32-byte
// float lines (line32: the rings). Rounding to nearest is symmetric, so −f is still exactly
// the force on j and the bits still do not depend on the thread count; both kernels round
// the same values the same way.

/// The arrays the kernels read and write (SoA particles; planar history; pair results AoS).
struct PairArrays {
  const double* X = nullptr;          ///< positions, xyz per particle [m] (scalar)
  const double* V = nullptr;          ///< velocities [m/s] (scalar)
  const double* W = nullptr;          ///< angular velocities [rad/s] (scalar)
  const double* R = nullptr;          ///< radii [m]
  const double* M = nullptr;          ///< masses [kg] (scalar)
  const double* C = nullptr;          ///< stiffness factors c_i [-] (scalar; read only when
                                      ///< LawParams::per_grain)
  const double* S = nullptr;          ///< per-particle records {x,y,z,r, v,m, ω,c} (12 doubles;
                                      ///< AVX-512 only: 3 loads + a transpose per 8 particles
                                      ///< instead of 11 gathers)
  const std::int64_t* row = nullptr;  ///< N+1 row starts of the full list
  const std::int32_t* nbr = nullptr;  ///< j of each entry (rows sorted by j)
  const std::int32_t* slot = nullptr; ///< pair q of each entry
  const std::int32_t* pi = nullptr;   ///< i of pair q (i < j)
  const std::int32_t* pj = nullptr;   ///< j of pair q
  double* hist[3] = {nullptr, nullptr, nullptr};  ///< ξ of pair q, seen from i [m], in/out
  float* hist32[3] = {nullptr, nullptr, nullptr}; ///< single-precision state: ξ as float (then
                                      ///< hist is not used, and the results are rounded to float)
  bool line32 = false;                ///< single-precision state only: res holds 32-byte lines
                                      ///< of 8 floats (read as float*)
  double* res = nullptr;              ///< out: kPairResult doubles per pair (see above);
                                      ///< pair_evaluate writes pair q at res + kPairResult (q − res_q0),
                                      ///< pair_gather reads entry p at res + kPairResult slot[p]
  std::int64_t res_q0 = 0;            ///< the pair written at res (pair_evaluate)
  double* roll = nullptr;             ///< in/out: rolling doubles of pair q, kRollStride per
                                      ///< pair (applied moment, then the rolling spring;
                                      ///< scalar kernel with rolling resistance only)
  int variant = 0;                    ///< AVX-512 kernels: older forms for in-process A/B
                                      ///< (kVariant*; 0 = the current ones; same bits)
  double* F = nullptr;                ///< out: Σ pair forces per particle [N]
  double* T = nullptr;                ///< out: Σ pair torques per particle [N m]
};

/// PairArrays::variant bits: the previous forms of two parts of the AVX-512 kernels, kept so
/// that `dem_kernel_ab` can time them against the current ones in one process (dem/README.md
/// "Performance"). Every variant gives the same bits.
/// kVariantTableGather: the gather's scale lines from a table in memory, rewritten per row,
/// and the next rows' result lines prefetched in a loop per entry.
inline constexpr int kVariantTableGather = 1;
/// kVariantNoSlideBranch: the Coulomb limit evaluated for every block of pairs (branch-free),
/// not only for blocks where some pair slides.
inline constexpr int kVariantNoSlideBranch = 2;

/// Which implementation evaluates the pairs and the sums.
enum class PairKernel { kScalar, kAvx512 };

/// True when this CPU can run the AVX-512 kernel (avx512f, avx512vl, avx512dq).
bool avx512_available();

/// The implementation for law P when `allow_vector` is set: AVX-512 when available and P has
/// no rolling resistance (the vector kernel does not implement it), else scalar.
PairKernel choose_pair_kernel(const LawParams& P, bool allow_vector);

/// Phase 1: pairs [qb, qe) evaluated once each; hist, res (and roll) written at q.
void pair_evaluate(PairKernel kernel, const LawParams& P, double dt, const PairArrays& a,
                   std::int64_t qb, std::int64_t qe);

/// Phase 2: F and T of rows [b, e) from res (and roll), after phase 1 of every pair.
void pair_gather(PairKernel kernel, const LawParams& P, const PairArrays& a, Eigen::Index b,
                 Eigen::Index e);

}  // namespace dembeam::dem
