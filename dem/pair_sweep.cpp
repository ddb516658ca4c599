// The grain–grain phase: each pair once, then each particle's sum over its row, per block of
// rows followed by its integrate_final; the row split across threads and the result rings of
// advance().
#include "dem/engine.hpp"

#include <omp.h>

#include <algorithm>

#include "core/check.hpp"
#include "dem/pair_kernel.hpp"

namespace dembeam::dem {

// ------------------------------------------------------------------ phase 3: grain–grain
Engine::RowSplit Engine::row_split(int nth, int t) const {
  // Rows go to threads in blocks of kRowBlock as schedule(static) would. Rows [ea, re) pair
  // with later threads' particles (export rows); before the barrier of compute_pairs each
  // thread evaluates them, and its leading rows [rb, lead) so that every thread evaluates
  // about as many pairs as the busiest exporter (the barrier then waits for nobody).
  const Eigen::Index n = p_.size();
  const Eigen::Index nb = (n + kRowBlock - 1) / kRowBlock;
  const auto first_row = [&](int k) {
    const Eigen::Index q = nb / nth, r = nb % nth;
    return std::min(n, (q * k + std::min<Eigen::Index>(k, r)) * kRowBlock);
  };
  const auto export_row = [&](int k) {
    const Eigen::Index b = first_row(k), e = first_row(k + 1);
    if (k + 1 >= nth) return e;
    return std::clamp<Eigen::Index>(reach_[static_cast<std::size_t>(e)], b, e);
  };
  const auto U = [&](Eigen::Index r) { return urow_[static_cast<std::size_t>(r)]; };
  std::int64_t most = 0;
  for (int k = 0; k < nth; ++k) most = std::max(most, U(first_row(k + 1)) - U(export_row(k)));
  RowSplit s;
  s.rb = first_row(t);
  s.re = first_row(t + 1);
  s.ea = export_row(t);
  const std::int64_t want = most - (U(s.re) - U(s.ea));
  s.lead = static_cast<Eigen::Index>(
      std::lower_bound(urow_.begin() + s.rb, urow_.begin() + s.ea, U(s.rb) + want) - urow_.begin());
  return s;
}

void Engine::prepare_ring(int nth) {
  // Serial, once per list and thread count. Thread t evaluates its ring pairs
  // [U(rb), U(ea)) in increasing q (the leading ones before the barrier, then block by block),
  // and the sums of block B = [b, e) run when the pairs up to qw(B) = U(min(max(e, lead), ea))
  // are written. Pair q sits at (q − U(rb)) mod R, so R > qw(B) − q for every entry of B that
  // reads a ring pair q keeps every line until its last reader. Export pairs (read by later
  // threads too) get a line each after the ring.
  const std::size_t nt = static_cast<std::size_t>(nth);
  std::vector<RowSplit> sp(nt);
  for (int t = 0; t < nth; ++t) sp[static_cast<std::size_t>(t)] = row_split(nth, t);
  const auto U = [&](Eigen::Index r) { return urow_[static_cast<std::size_t>(r)]; };
  ring_len_.assign(nt, 1);
  ring_seg_.assign(nt + 1, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    const RowSplit& s = sp[t];
    std::int64_t R = 1;
    for (Eigen::Index b = s.rb; b < s.re; b += kRowBlock) {
      const Eigen::Index e = std::min(s.re, b + kRowBlock);
      const std::int64_t qw = U(std::min(std::max(e, s.lead), s.ea)) - 1;
      for (std::int64_t p = row_[static_cast<std::size_t>(b)]; p < row_[static_cast<std::size_t>(e)]; ++p) {
        const std::int64_t q = slot_[static_cast<std::size_t>(p)];
        if (q >= U(s.rb) && q < U(s.ea)) R = std::max(R, qw - q + 1);
      }
    }
    ring_len_[t] = R;
    ring_seg_[t + 1] = ring_seg_[t] + R + (U(s.re) - U(s.ea));
  }
  // (single_pair_state: 32-byte lines, half of it)
  ring_.resize((spec_.single_pair_state ? kPairResult / 2 : kPairResult) * static_cast<std::size_t>(ring_seg_[nt]));
  rslot_.resize(slot_.size());
  for (std::size_t p = 0; p < slot_.size(); ++p) {
    const std::int64_t q = slot_[p];  // a pair of the last thread t with U(rb_t) <= q
    const std::size_t owner = static_cast<std::size_t>(
        std::upper_bound(sp.begin(), sp.end(), q, [&](std::int64_t v, const RowSplit& s) { return v < U(s.rb); }) -
        sp.begin()) - 1;
    const RowSplit& s = sp[owner];
    const std::int64_t line = q < U(s.ea) ? (q - U(s.rb)) % ring_len_[owner]
                                          : ring_len_[owner] + (q - U(s.ea));
    rslot_[p] = static_cast<std::int32_t>(ring_seg_[owner] + line);
  }
  ring_threads_ = nth;
  ring_lists_ = lists_gen_;
}

void Engine::compute_pairs(bool ahead, bool bound, bool unread) {
  const Eigen::Index n = p_.size();
  const std::int64_t nu = static_cast<std::int64_t>(pi_.size());
  PairArrays a;
  a.X = p_.x.data(); a.V = p_.v.data(); a.W = p_.w.data(); a.R = p_.r.data(); a.M = p_.m.data();
  a.C = p_.kf.data();
  a.S = aos_.data();
  a.row = row_.data(); a.nbr = nbr_.data(); a.slot = slot_.data();
  a.pi = pi_.data(); a.pj = pj_.data();
  for (int k = 0; k < 3; ++k) a.hist[k] = hist_.data() + k * nu;
  const bool f32 = spec_.single_pair_state;
  DB_CHECK(!f32 || hist32_.size() == 3 * static_cast<std::size_t>(nu), "compute_pairs: float history not sized");
  if (f32)
    for (int k = 0; k < 3; ++k) a.hist32[k] = hist32_.data() + k * nu;
  a.res = res_.data();
  a.roll = roll_.empty() ? nullptr : roll_.data();
  a.F = p_.f.data(); a.T = p_.t.data();
  a.variant = kernel_variant_;
  const PairKernel kernel = use_aos_ ? PairKernel::kAvx512 : PairKernel::kScalar;
  const LawParams P = law_;
  const double dt = spec_.dt;
  double lbest = -1.0;
  std::int32_t lslot = -1;
  // One sweep over each thread's rows, block by block: a block's pairs (its upper entries),
  // then its sums, its wall contacts and its half kick, while its pair results are in cache.
  // A row's sum needs its pairs with lower particles: those of the same thread were evaluated
  // in earlier blocks (or this one); those with another thread's particles are evaluated
  // before one barrier, by the thread of the lower particle (its "export" rows, the rows from
  // reach_ on). Every pair still sees the velocities before any kick of the step: a block's
  // pairs read particles of that block and later ones of the same thread only, and the kick
  // of a block comes after them. Rows go to threads in blocks as schedule(static) would.
  const int nth = omp_get_num_threads(), th = omp_get_thread_num();
  DB_CHECK(reach_.size() == static_cast<std::size_t>(n) + 1 && fwd_.size() == static_cast<std::size_t>(n) &&
               ke_part_.size() >= static_cast<std::size_t>(nth) && md2_part_.size() >= static_cast<std::size_t>(nth) &&
               acc_part_.size() >= static_cast<std::size_t>(nth),
           "compute_pairs: lists not derived, or more threads than partial sums");
  const RowSplit sp = row_split(nth, th);
  const Eigen::Index rb = sp.rb, re = sp.re, ea = sp.ea, lead = sp.lead;
  const auto U = [&](Eigen::Index r) { return urow_[static_cast<std::size_t>(r)]; };
  // With `unread` (another step of this advance() follows, so nobody reads this step's pair
  // results after it), the results go to ring_ instead of res_: each thread's pairs of rows
  // below its export rows into a ring of its own, long enough that no line is overwritten
  // before the last sum that reads it; its export pairs to a region of their own
  // (prepare_ring). The rings stay in cache where res_ would not.
  // (not with rolling resistance: the scalar gather finds a pair's rolling moment by its slot)
  const bool ring = unread && a.roll == nullptr && ring_threads_ == nth && ring_lists_ == lists_gen_;
  if (th == 0) {  // (read by step_once only, after the region)
    ring_team_ = nth;
    ring_used_ = ring;
  }
  // single_pair_state: the rings hold 32-byte lines of floats (ring_ as floats)
  const std::int64_t lw = f32 ? kPairResult / 2 : kPairResult;  // doubles per ring line
  if (ring) {
    a.res = ring_.data();
    a.slot = rslot_.data();
    a.line32 = f32;
  }
  const std::int64_t seg = ring ? ring_seg_[static_cast<std::size_t>(th)] : 0;
  const std::int64_t rlen = ring ? ring_len_[static_cast<std::size_t>(th)] : 0;
  const auto evaluate = [&](std::int64_t qb, std::int64_t qe) {
    if (!ring || qb >= qe) {
      if (qb < qe) pair_evaluate(kernel, P, dt, a, qb, qe);
      return;
    }
    PairArrays ar = a;
    if (qb >= U(ea)) {  // export pairs
      ar.res = ring_.data() + lw * (seg + rlen);
      ar.res_q0 = U(ea);
      pair_evaluate(kernel, P, dt, ar, qb, qe);
      return;
    }
    while (qb < qe) {  // ring pairs, in runs that do not wrap
      const std::int64_t off = (qb - U(rb)) % rlen, len = std::min(qe - qb, rlen - off);
      ar.res = ring_.data() + lw * (seg + off);
      ar.res_q0 = qb;
      pair_evaluate(kernel, P, dt, ar, qb, qb + len);
      qb += len;
    }
  };
  // With `ahead` (integrate_first was not run) the rows get their first half (first_half)
  // just before a pair reads them, in runs of at least kAheadRows rows, some blocks ahead of
  // their sums, so that a row's data is still in cache for its sums and kick (fwd_: the
  // furthest particle paired with a row up to r). After the barrier a thread reads only its
  // own rows, so each thread does its own rows' first halves.
  constexpr Eigen::Index kAheadRows = 1024;
  Eigen::Index front = rb;  // rows [rb, front) have had their first half
  double cur_md2 = 0.0;     // their largest squared displacement since the build
  const auto first_half_to = [&](Eigen::Index upto) {
    if (front < upto) {
      upto = std::min(ea, std::max(upto, front + kAheadRows));  // [ea, re): before the barrier
      first_half(front, upto, cur_md2);
      front = upto;
    }
  };
  const auto furthest = [&](Eigen::Index r) { return static_cast<Eigen::Index>(fwd_[static_cast<std::size_t>(r)]) + 1; };
  if (ahead) {  // before the barrier: what the export and leading pairs read
    if (ea < re) first_half(ea, re, cur_md2);  // this thread's export rows
    Eigen::Index need = rb;
    if (rb > 0) need = std::max(need, furthest(rb - 1));      // read by earlier threads' exports
    if (lead > rb) need = std::max(need, furthest(lead - 1)); // read by this thread's leading pairs
    need = std::min(need, ea);
    if (front < need) {
      first_half(front, need, cur_md2);
      front = need;
    }
#pragma omp barrier
  }
  evaluate(U(ea), U(re));
  evaluate(U(rb), U(lead));
#pragma omp barrier
  double ke = 0.0, a2max = 0.0;
  for (Eigen::Index b = rb; b < re; b += kRowBlock) {
    const Eigen::Index e = std::min(re, b + kRowBlock);
    const Eigen::Index eb = std::max(b, lead), ee = std::min(e, ea);
    if (ahead) first_half_to(std::max(e, furthest(e - 1)));
    if (eb < ee) evaluate(U(eb), U(ee));
    pair_gather(kernel, P, a, b, e);
    integrate_final(b, e, ke, lbest, lslot, bound ? &a2max : nullptr);
  }
  ke_part_[static_cast<std::size_t>(th)] = ke;
  md2_part_[static_cast<std::size_t>(th)] = cur_md2;
  acc_part_[static_cast<std::size_t>(th)] = a2max;
#pragma omp critical(dem_argmax)
  {
    if (lslot >= 0 && (lbest > best_v2_ || (lbest == best_v2_ && lslot < best_slot_))) {
      best_v2_ = lbest;
      best_slot_ = lslot;
    }
  }
}

}  // namespace dembeam::dem
