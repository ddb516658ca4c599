// Neighbour lists: the full Verlet list from a cell grid (CSR by row, histories carried over),
// the pair numbering derived from it, the spatial sort, and the wall candidate lists.
#include "dem/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "dem/pair_kernel.hpp"

namespace dembeam::dem {

// ------------------------------------------------------------------ phase 2: neighbours
void Engine::update_neighbors() {
  const double half = 0.5 * spec_.skin;
  if (!(md2_ > half * half)) return;  // same decision on every thread (md2_ is shared)
  build_lists();  // by the whole team (orphaned worksharing; serial outside a region)
#pragma omp single
  {
    build_wall_candidates();
    rebuild_pending_ = false;
    ++counters_.rebuilds;
  }
}

namespace {

using detail::CellGrid;

CellGrid make_grid(const ParticleStore& p, double skin) {
  CellGrid g;
  const Eigen::Vector3d lo = p.x.rowwise().minCoeff(), hi = p.x.rowwise().maxCoeff();
  g.lo = lo;
  g.cs = 2.0 * p.r.maxCoeff() + skin;
  const double n = static_cast<double>(p.size());
  const Eigen::Vector3d ext = (hi - lo).cwiseMax(1e-12);
  // keep the cell count O(N): cells of the contact size, enlarged if the grains are sparse
  while ((std::floor(ext[0] / g.cs) + 1) * (std::floor(ext[1] / g.cs) + 1) *
             (std::floor(ext[2] / g.cs) + 1) > 4.0 * n + 64.0)
    g.cs *= 1.25;
  g.inv = 1.0 / g.cs;
  g.nx = static_cast<int>(std::floor(ext[0] / g.cs)) + 1;
  g.ny = static_cast<int>(std::floor(ext[1] / g.cs)) + 1;
  g.nz = static_cast<int>(std::floor(ext[2] / g.cs)) + 1;
  return g;
}

}  // namespace

void Engine::sort_spatially() {
  const Eigen::Index n = p_.size();
  const CellGrid g = make_grid(p_, spec_.skin);
  std::vector<std::pair<int, std::int32_t>> key(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    key[static_cast<std::size_t>(i)] = {g.cell(p_.x.col(i).data()), static_cast<std::int32_t>(i)};
  std::stable_sort(key.begin(), key.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::int32_t> perm(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = key[k].second;
  p_.permute(perm);
}

void Engine::build_lists() {
  // Called by every thread of the team (or by one thread outside a parallel region). Scratch
  // lives in build_ and is reused across builds (no page faults from fresh allocations).
  const Eigen::Index n = p_.size();
  BuildScratch& S = build_;
#pragma omp single
  {
    S.grid = make_grid(p_, spec_.skin);
    const CellGrid& g = S.grid;
    const std::size_t ncell = static_cast<std::size_t>(g.nx) * g.ny * g.nz;
    // counting sort of the grains into cells (slot order inside a cell: deterministic)
    S.pc.resize(static_cast<std::size_t>(n));
    S.clist.resize(static_cast<std::size_t>(n));
    S.cstart.assign(ncell + 1, 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      S.pc[static_cast<std::size_t>(i)] = g.cell(p_.x.col(i).data());
      ++S.cstart[static_cast<std::size_t>(S.pc[static_cast<std::size_t>(i)]) + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) S.cstart[c + 1] += S.cstart[c];
    S.fill.assign(S.cstart.begin(), S.cstart.end() - 1);
    for (Eigen::Index i = 0; i < n; ++i)
      S.clist[static_cast<std::size_t>(S.fill[static_cast<std::size_t>(S.pc[static_cast<std::size_t>(i)])]++)] =
          static_cast<std::int32_t>(i);
    S.local.resize(static_cast<std::size_t>(omp_get_num_threads()));
    S.row.resize(static_cast<std::size_t>(n) + 1);
    S.row[0] = 0;
    S.urow.resize(static_cast<std::size_t>(n) + 1);
    S.urow[0] = 0;
  }  // implicit barrier
  const CellGrid& g = S.grid;
  const double* X = p_.x.data();
  const double* R = p_.r.data();
  const double skin = spec_.skin;
  const int tid = omp_get_thread_num(), T = omp_get_num_threads();
  const Eigen::Index b = n * tid / T, e = n * (tid + 1) / T;
  std::vector<std::int32_t>& out = S.local[static_cast<std::size_t>(tid)];
  out.clear();
  for (Eigen::Index i = b; i < e; ++i) {
    const std::size_t start = out.size();
    const double* xi = X + 3 * i;
    const int c = S.pc[static_cast<std::size_t>(i)];
    const int ix = c % g.nx, iy = (c / g.nx) % g.ny, iz = c / (g.nx * g.ny);
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = iz + dz;
      if (z < 0 || z >= g.nz) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = iy + dy;
        if (y < 0 || y >= g.ny) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = ix + dx;
          if (x < 0 || x >= g.nx) continue;
          const std::size_t cc = static_cast<std::size_t>((z * g.ny + y) * g.nx + x);
          for (std::int32_t q = S.cstart[cc]; q < S.cstart[cc + 1]; ++q) {
            const std::int32_t j = S.clist[static_cast<std::size_t>(q)];
            if (j == i) continue;
            const double* xj = X + 3 * j;
            const double d0 = xi[0] - xj[0], d1 = xi[1] - xj[1], d2 = xi[2] - xj[2];
            const double cut = R[i] + R[j] + skin;
            if (d0 * d0 + d1 * d1 + d2 * d2 < cut * cut) out.push_back(j);
          }
        }
      }
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(start), out.end());
    S.row[static_cast<std::size_t>(i) + 1] = static_cast<std::int64_t>(out.size() - start);
    S.urow[static_cast<std::size_t>(i) + 1] = static_cast<std::int64_t>(
        out.end() - std::upper_bound(out.begin() + static_cast<std::ptrdiff_t>(start), out.end(),
                                     static_cast<std::int32_t>(i)));
  }
#pragma omp barrier
#pragma omp single
  {
    for (Eigen::Index i = 0; i < n; ++i) {
      S.row[static_cast<std::size_t>(i) + 1] += S.row[static_cast<std::size_t>(i)];
      S.urow[static_cast<std::size_t>(i) + 1] += S.urow[static_cast<std::size_t>(i)];
    }
    const std::size_t np = static_cast<std::size_t>(S.row[static_cast<std::size_t>(n)]);
    const std::size_t nu = static_cast<std::size_t>(S.urow[static_cast<std::size_t>(n)]);
    S.nbr.resize(np);
    S.hist.resize(3 * nu);  // every pair is written below (zero or carried over)
    S.hist32.resize(spec_.single_pair_state ? 3 * nu : 0);
    S.res.resize(kPairResult * nu);
    S.roll.resize(law_.mu_roll > 0.0 ? kRollStride * nu : 0);
  }  // implicit barrier
  const std::size_t nu = S.hist.size() / 3, nuo = hist_.size() / 3;
  const std::int64_t pb = S.row[static_cast<std::size_t>(b)];
  std::copy(out.begin(), out.end(), S.nbr.begin() + pb);
  const std::int64_t ub = S.urow[static_cast<std::size_t>(b)], ue = S.urow[static_cast<std::size_t>(e)];
  for (std::size_t k = 0; k < 3; ++k)
    std::fill(S.hist.begin() + static_cast<std::ptrdiff_t>(k * nu) + ub, S.hist.begin() + static_cast<std::ptrdiff_t>(k * nu) + ue, 0.0);
  std::fill(S.res.begin() + kPairResult * ub, S.res.begin() + kPairResult * ue, 0.0);
  const bool roll_carry = !S.roll.empty() && roll_.size() == kRollStride * nuo;
  // single_pair_state: the steps' history is hist32_ (hist_ may be older)
  const bool old32 = spec_.single_pair_state && hist32_.size() == 3 * nuo;
  if (!S.roll.empty())
    std::fill(S.roll.begin() + kRollStride * ub, S.roll.begin() + kRollStride * ue, 0.0);
  // carry the tangential history (and the rolling springs) over by matching (i, j) among the upper entries (the tails
  // of the rows, sorted by j)
  if (nuo > 0) {
    for (Eigen::Index i = b; i < e; ++i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      const std::int64_t oe = row_[ii + 1], os = oe - (urow_[ii + 1] - urow_[ii]);
      const std::int64_t ne = S.row[ii + 1], ns = ne - (S.urow[ii + 1] - S.urow[ii]);
      std::int64_t po = os;
      for (std::int64_t pn = ns; pn < ne && po < oe; ++pn) {
        const std::int32_t j = S.nbr[static_cast<std::size_t>(pn)];
        while (po < oe && nbr_[static_cast<std::size_t>(po)] < j) ++po;
        if (po < oe && nbr_[static_cast<std::size_t>(po)] == j) {
          const std::size_t qo = static_cast<std::size_t>(urow_[ii] + (po - os));
          const std::size_t qn = static_cast<std::size_t>(S.urow[ii] + (pn - ns));
          for (std::size_t k = 0; k < 3; ++k)
            S.hist[k * nu + qn] = old32 ? static_cast<double>(hist32_[k * nuo + qo]) : hist_[k * nuo + qo];
          if (roll_carry)
            for (std::size_t k = 3; k < kRollStride; ++k)
              S.roll[kRollStride * qn + k] = roll_[kRollStride * qo + k];
        }
      }
    }
  }
  if (!S.hist32.empty())
    for (std::size_t k = 0; k < 3; ++k)
      for (std::int64_t q = ub; q < ue; ++q)
        S.hist32[k * nu + static_cast<std::size_t>(q)] = static_cast<float>(S.hist[k * nu + static_cast<std::size_t>(q)]);
#pragma omp barrier
#pragma omp single
  {
    row_.swap(S.row);
    nbr_.swap(S.nbr);
    hist_.swap(S.hist);
    hist32_.swap(S.hist32);
    res_.swap(S.res);
    urow_.swap(S.urow);
    roll_.swap(S.roll);
    x_build_ = p_.x;
    counters_.listed_pairs = static_cast<std::int64_t>(nbr_.size() / 2);
  }  // implicit barrier
  derive_pairs();  // a fresh build is symmetric by construction
}

bool Engine::derive_pairs() {
  // Called by every thread of the team, or serially. Each pair q is found from its upper entry
  // (row i), and from its lower entry (row i, j < i) by a binary search of i among row j's upper
  // entries.
  const Eigen::Index n = row_.empty() ? 0 : p_.size();  // never built: nothing to derive
#pragma omp single
  {
    derive_ok_ = true;
    ++lists_gen_;
    const std::size_t nu = urow_.empty() ? 0 : static_cast<std::size_t>(urow_.back());
    pi_.resize(nu);
    pj_.resize(nu);
    slot_.resize(nbr_.size());
  }  // implicit barrier
#pragma omp for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    const std::int64_t start = row_[ii], end = row_[ii + 1], us = end - (urow_[ii + 1] - urow_[ii]);
    for (std::int64_t p = us; p < end; ++p) {
      const std::int64_t q = urow_[ii] + (p - us);
      pi_[static_cast<std::size_t>(q)] = static_cast<std::int32_t>(i);
      pj_[static_cast<std::size_t>(q)] = nbr_[static_cast<std::size_t>(p)];
      slot_[static_cast<std::size_t>(p)] = static_cast<std::int32_t>(q);
    }
    for (std::int64_t p = start; p < us; ++p) {
      const std::size_t j = static_cast<std::size_t>(nbr_[static_cast<std::size_t>(p)]);
      const std::int64_t je = row_[j + 1], jus = je - (urow_[j + 1] - urow_[j]);
      const auto first = nbr_.begin() + jus, last = nbr_.begin() + je;
      const auto it = std::lower_bound(first, last, static_cast<std::int32_t>(i));
      if (it == last || *it != static_cast<std::int32_t>(i)) {
#pragma omp atomic write
        derive_ok_ = false;
        slot_[static_cast<std::size_t>(p)] = 0;
        continue;
      }
      slot_[static_cast<std::size_t>(p)] = static_cast<std::int32_t>(urow_[j] + (it - first));
    }
  }  // implicit barrier
#pragma omp single
  {
    reach_.resize(static_cast<std::size_t>(n) + 1);
    reach_[static_cast<std::size_t>(n)] = static_cast<std::int32_t>(n);
    for (Eigen::Index r = n - 1; r >= 0; --r) {
      const std::size_t rr = static_cast<std::size_t>(r);
      std::int32_t lo = static_cast<std::int32_t>(r);
      if (row_[rr] != row_[rr + 1]) lo = std::min(lo, nbr_[static_cast<std::size_t>(row_[rr])]);
      reach_[rr] = std::min(lo, reach_[rr + 1]);
    }
    fwd_.resize(static_cast<std::size_t>(n));
    std::int32_t hi = -1;
    for (Eigen::Index r = 0; r < n; ++r) {
      const std::size_t rr = static_cast<std::size_t>(r);
      hi = std::max(hi, static_cast<std::int32_t>(r));
      if (row_[rr] != row_[rr + 1]) hi = std::max(hi, nbr_[static_cast<std::size_t>(row_[rr + 1] - 1)]);
      fwd_[rr] = hi;
    }
    if (derive_ok_ && n > 0) prepare_ring(omp_get_num_threads());
  }  // implicit barrier
  return derive_ok_;
}

namespace {

/// Rebuilds one wall's candidate list (slots with `near(i)`), carrying ξ by slot.
template <class Near>
void rebuild_candidates(WallContacts& wc, Eigen::Index n, Near near) {
  WallContacts nw;
  std::size_t po = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!near(i)) continue;
    nw.particle.push_back(static_cast<std::int32_t>(i));
    while (po < wc.particle.size() && wc.particle[po] < i) ++po;
    if (po < wc.particle.size() && wc.particle[po] == i) {
      nw.hist.insert(nw.hist.end(), wc.hist.begin() + static_cast<std::ptrdiff_t>(3 * po),
                     wc.hist.begin() + static_cast<std::ptrdiff_t>(3 * po + 3));
    } else {
      nw.hist.insert(nw.hist.end(), 3, 0.0);
    }
  }
  nw.force.assign(nw.hist.size(), 0.0);
  nw.arm.assign(nw.hist.size(), 0.0);
  wc = std::move(nw);
}

}  // namespace

void Engine::build_wall_candidates() {
  const Eigen::Index n = p_.size();
  const double skin = spec_.skin;
  for (PlaneWall& w : planes_) {
    rebuild_candidates(w.contacts, n, [&](Eigen::Index i) {
      return (p_.x.col(i) - w.point).dot(w.normal) < p_.r[i] + skin;
    });
    w.point_at_build = w.point;
  }
  for (CylinderWall& cw : cyl_) {
    if (!cw.active) continue;
    rebuild_candidates(cw.contacts, n, [&](Eigen::Index i) {
      const double dx = p_.x(0, i) - cw.centre[0], dy = p_.x(1, i) - cw.centre[1];
      const double z = p_.x(2, i);
      const double reach = cw.radius + p_.r[i] + skin;
      return dx * dx + dy * dy < reach * reach && z > cw.z_min - p_.r[i] - skin &&
             z < cw.z_max + p_.r[i] + skin;
    });
    cw.centre_at_build = cw.centre;
  }
  // per-particle CSR of its wall candidates (wall index, candidate index), so that the wall
  // contacts are evaluated by the thread that owns the particle, inside the gather loop
  wrow_.assign(static_cast<std::size_t>(n) + 1, 0);
  auto count = [&](const WallContacts& wc) {
    for (std::int32_t i : wc.particle) ++wrow_[static_cast<std::size_t>(i) + 1];
  };
  for (const PlaneWall& w : planes_) count(w.contacts);
  for (const CylinderWall& cw : cyl_)
    if (cw.active) count(cw.contacts);
  for (Eigen::Index i = 0; i < n; ++i) wrow_[static_cast<std::size_t>(i) + 1] += wrow_[static_cast<std::size_t>(i)];
  went_.resize(static_cast<std::size_t>(wrow_[static_cast<std::size_t>(n)]));
  std::vector<std::int32_t> fill(wrow_.begin(), wrow_.end() - 1);
  auto put = [&](const WallContacts& wc, std::int32_t wall) {
    for (std::size_t c = 0; c < wc.particle.size(); ++c)
      went_[static_cast<std::size_t>(fill[static_cast<std::size_t>(wc.particle[c])]++)] = {wall, static_cast<std::int32_t>(c)};
  };
  for (std::size_t w = 0; w < planes_.size(); ++w) put(planes_[w].contacts, static_cast<std::int32_t>(w));
  for (std::size_t k = 0; k < cyl_.size(); ++k)
    if (cyl_[k].active) put(cyl_[k].contacts, static_cast<std::int32_t>(planes_.size() + k));
}

}  // namespace dembeam::dem
