// The grain–grain force kernel over the full neighbour list (each pair listed in both rows).
//
// Why a full list: each particle's row is processed by one thread that writes only that
// particle's force and torque — no reactions to scatter, no atomics, no gather pass — so the
// result does not depend on the thread count or schedule. The pair (i, j) is evaluated twice,
// once from each side; the law (contact_force_t) is written so that the evaluation from j is
// the exact IEEE negation of the one from i (every operation is symmetric in (i, j) or flips
// sign exactly), so both copies of the shear history stay exact negatives of each other and
// Newton's third law holds bit for bit.
//
// Summation order: the contributions of a row are summed in 8 lanes (entry k of the row into
// lane k mod 8), then the lanes by the fixed tree ((l0+l4)+(l2+l6))+((l1+l5)+(l3+l7)). The
// scalar kernel and the AVX-512 kernel (8 doubles per register) follow this same order and the
// same operations (no FMA contraction), so they give identical bits; the AVX-512 one is taken
// when the CPU has it (runtime dispatch; the build stays portable).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "dem/contact_law.hpp"

namespace dembeam::dem {

/// The arrays one sweep of the kernel reads and writes (SoA; planar per-entry arrays).
struct PairArrays {
  const double* X = nullptr;          ///< positions, xyz per particle [m]
  const double* V = nullptr;          ///< velocities [m/s]
  const double* W = nullptr;          ///< angular velocities [rad/s]
  const double* R = nullptr;          ///< radii [m]
  const double* M = nullptr;          ///< masses [kg]
  const double* S = nullptr;          ///< per-particle records {x,y,z,r, v,m, ω,0} (12 doubles;
                                      ///< AVX-512 kernel only: 3 loads + a transpose per 8
                                      ///< neighbours instead of 11 gathers)
  const std::int64_t* row = nullptr;  ///< N+1 row starts of the full list
  const std::int32_t* nbr = nullptr;  ///< j of each entry (rows sorted by j)
  const std::int64_t* urow = nullptr; ///< N+1 starts of each row's upper entries (j > i) in pf
  double* hist[3] = {nullptr, nullptr, nullptr};  ///< ξ components per entry [m], in/out
  double* pf[3] = {nullptr, nullptr, nullptr};    ///< out: force on i of the upper entries
                                                  ///< (j > i), compact by urow [N]
  double* F = nullptr;                ///< out: Σ pair forces per particle [N]
  double* T = nullptr;                ///< out: Σ pair torques per particle [N m]
};

/// Which implementation evaluates the rows.
enum class PairKernel { kScalar, kAvx512 };

/// True when this CPU can run the AVX-512 kernel (avx512f, avx512vl, avx512dq).
bool avx512_available();

/// The implementation that `pair_rows` will use for law P when `allow_vector` is set: AVX-512
/// when available and P has no rolling resistance (the vector kernel does not implement it),
/// else scalar.
PairKernel choose_pair_kernel(const LawParams& P, bool allow_vector);

/// Rows [b, e): for each particle i the forces of all its listed neighbours, the shear history
/// of every entry updated (zeroed when not touching), F/T of i written, pf written for the
/// entries with j > i. Results are identical for both kernels.
void pair_rows(PairKernel kernel, const LawParams& P, double dt, const PairArrays& a,
               Eigen::Index b, Eigen::Index e);

}  // namespace dembeam::dem
