// The engine's set-up and its step loop: construction, walls added, time step, initialize(),
// step() and advance(n) as the named phases of engine.hpp. The phases live in
// dem/integration.cpp (kick + drift, the final kick), dem/neighbour_list.cpp (lists and wall
// candidates), dem/pair_sweep.cpp (grain–grain forces), dem/engine_walls.cpp (wall motion,
// wall contacts, servos), dem/guards.cpp and dem/monitors.cpp.
#include "dem/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "dem/engine_internal.hpp"
#include "dem/pair_kernel.hpp"

namespace dembeam::dem {

int effective_threads(int requested) {
  return requested > 0 ? requested : omp_get_max_threads();
}

using engine_internal::fmt;

Engine::Engine(const ContactSpec& contact, const EngineSpec& engine)
    : contact_(contact), spec_(engine) {
  std::vector<Problem> pr = contact.validate();
  std::vector<Problem> pe = engine.validate();
  pr.insert(pr.end(), pe.begin(), pe.end());
  if (!pr.empty())
    throw UserError("invalid DEM configuration:\n" + format_problems(pr), exit_code::kBadInput);
  resolve();
}

void Engine::resolve() {
  law_ = resolve_law(contact_, false, 0.0);
  wall_law_ = resolve_law(contact_, true, 0.0);
  law_.per_grain = !law_.per_pair && p_.kf.size() > 0 && (p_.kf.array() != 1.0).any();
}

void Engine::set_stiffness_factors(const Eigen::VectorXd& c) {
  if (c.size() != p_.size())
    throw UserError("stiffness factors: " + std::to_string(c.size()) + " values for " +
                        std::to_string(p_.size()) + " grains",
                    exit_code::kBadInput);
  for (Eigen::Index i = 0; i < c.size(); ++i)
    if (!(c[i] > 0) || !std::isfinite(c[i]))
      throw UserError("stiffness factor of grain slot " + std::to_string(i) + " is " + fmt(c[i]) +
                          ": must be finite and > 0",
                      exit_code::kBadInput);
  if (law_.per_pair && (c.array() != 1.0).any())
    throw UserError("stiffness factors need a ball-series or contact stiffness law (the ball-modulus law "
                    "sets each pair's stiffness from the radii)",
                    exit_code::kBadInput);
  p_.kf = c;
  resolve();
  if (use_aos_)
    for (Eigen::Index i = 0; i < p_.size(); ++i) pack_aos(i);
}

void Engine::set_contact(const ContactSpec& contact) {
  std::vector<Problem> pr = contact.validate();
  if (!pr.empty())
    throw UserError("invalid contact law:\n" + format_problems(pr), exit_code::kBadInput);
  contact_ = contact;
  resolve();
  // rolling resistance switched on or off: its per-pair array (kept while it stays on, so
  // a change of f or μ_r leaves the rolling springs as they are)
  const std::size_t nroll =
      law_.mu_roll > 0.0 && !urow_.empty() ? kRollStride * static_cast<std::size_t>(urow_.back()) : 0;
  if (!urow_.empty() && roll_.size() != nroll) roll_.assign(nroll, 0.0);
}

int Engine::add_plane(const PlaneWall& wall) {
  PlaneWall w = wall;
  w.normal.normalize();
  w.point_at_build = w.point;
  planes_.push_back(w);
  rebuild_pending_ = true;
  return static_cast<int>(planes_.size()) - 1;
}

int Engine::add_cylinder(const CylinderWall& wall) {
  DB_CHECK(wall.radius > 0 && wall.z_min < wall.z_max,
           "cylinder wall " << wall.name << ": radius " << wall.radius << ", z range ["
                            << wall.z_min << ", " << wall.z_max << ")");
  CylinderWall c = wall;
  c.centre_at_build = c.centre;
  cyl_.push_back(c);
  rebuild_pending_ = true;
  return static_cast<int>(cyl_.size()) - 1;
}

void Engine::add_box_walls(const Box& box, double friction) {
  const char* names[6] = {"xlo", "xhi", "ylo", "yhi", "zlo", "zhi"};
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const double area = (box.hi[b] - box.lo[b]) * (box.hi[c] - box.lo[c]);
    for (int s = 0; s < 2; ++s) {
      PlaneWall w;
      w.name = names[2 * a + s];
      w.point = s == 0 ? box.lo : box.hi;
      w.normal = Eigen::Vector3d::Zero();
      w.normal[a] = s == 0 ? 1.0 : -1.0;
      w.friction = friction;
      w.area = area;
      add_plane(w);
    }
  }
}

double Engine::critical_dt() const {
  if (p_.size() == 0) return std::numeric_limits<double>::infinity();
  const double m_min = p_.m.minCoeff();
  double k_max;
  if (law_.per_pair) {  // k_ball = 4 Ē R (seed Eq 1) of the largest ball
    k_max = law_.e4 * p_.r.maxCoeff() * std::max(1.0, law_.kt_ratio);
  } else if (contact_.stiffness_mode == StiffnessMode::kBallSeries) {
    k_max = std::max(contact_.kn, contact_.kt);  // ball stiffness (spec §5: t_c = sqrt(m/kn))
  } else {
    k_max = std::max(law_.kn, contact_.kt);
  }
  if (law_.per_grain) k_max *= p_.kf.maxCoeff();  // the stiffest grain's ball
  return std::sqrt(m_min / k_max);
}

StepReport Engine::refuse_dt(double dt) const {
  StepReport r;
  r.status = Status::kFatal;
  r.step = counters_.steps;
  r.value = dt;
  r.cause = "time step " + fmt(dt) + " s refused: above the stable limit " + fmt(stable_dt()) +
            " s (= dt_safety " + fmt(spec_.dt_safety) + " x sqrt(m_min/k_max) = " +
            fmt(critical_dt()) + " s); reduce dt or the stiffness";
  return r;
}

StepReport Engine::set_dt(double dt) {
  if (!(dt > 0) || dt > stable_dt()) return refuse_dt(dt);
  spec_.dt = dt;
  return {};
}

void Engine::zero_velocities() {
  p_.v.setZero();
  p_.w.setZero();
}

void Engine::scale_radii(double factor) {
  for (Eigen::Index i = 0; i < p_.size(); ++i) p_.set_sphere(i, p_.r[i] * factor, contact_.density);
  rebuild_pending_ = true;
  r_min_ = p_.r.minCoeff();
}

StepReport Engine::initialize() {
  DB_CHECK(p_.size() > 0, "initialize() with no particles");
  resolve();
  r_min_ = p_.r.minCoeff();
  if (spec_.dt > stable_dt()) return refuse_dt(spec_.dt);
  if (spec_.spatial_sort && nbr_.empty()) sort_spatially();
  rebuild_pending_ = true;
  const double dt = spec_.dt;
  spec_.dt = 0.0;  // forces of the initial state: no history increment, no motion, no kick
  move_walls();    // (dt = 0: nothing moves; arms the first build)
  const int nt = effective_threads(spec_.threads);
  // a region of its own (also when inactive: a team of one), so that the orphaned worksharing
  // of the build binds to it even when initialize() is called inside someone else's parallel
  // region (the hybrid builds its cells on several threads)
#pragma omp parallel num_threads(nt) if (p_.size() >= spec_.parallel_min)
  update_neighbors();
  spec_.dt = dt;
  if (StepReport ov = check_initial_overlaps(); !ov.ok()) return ov;
  spec_.dt = 0.0;
  use_aos_ = prepare_aos();
  if (use_aos_)
    for (Eigen::Index i = 0; i < p_.size(); ++i) pack_aos(i);
#pragma omp parallel num_threads(nt) if (p_.size() >= spec_.parallel_min)
  compute_pairs(false, false, false);  // (with the wall contacts and the kick, integrate_final)
  sync_history();
  finish_final();
  compute_walls();
  spec_.dt = dt;
  initialized_ = true;
  StepReport r = check_guards();
  return r;
}

StepReport Engine::step() { return step_once(false); }

void Engine::sync_history() {
  if (!spec_.single_pair_state) return;
  DB_CHECK(hist32_.size() == hist_.size(), "sync_history: float history not sized");
  for (std::size_t k = 0; k < hist_.size(); ++k) hist_[k] = static_cast<double>(hist32_[k]);
}

StepReport Engine::advance(std::int64_t n) { return advance(n, StepObserver{}); }

StepReport Engine::advance(std::int64_t n, const StepObserver& observe) {
  DB_CHECK(!observing_, "advance() called from a step observer");
  StepReport r;
  next_known_ = false;
  for (std::int64_t s = 0; s < n; ++s) {
    r = step_once(s + 1 < n);
    if (!r.ok()) return r;
    if (observe) {
      struct Flag {  // cleared also when the observer throws
        bool& f;
        explicit Flag(bool& b) : f(b) { f = true; }
        ~Flag() { f = false; }
      } flag(observing_);
      observe(*this);
    }
  }
  r.step = counters_.steps;
  return r;
}

StepReport Engine::step_once(bool another) {
  DB_CHECK(initialized_, "step() before initialize()");
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  move_walls();
  use_aos_ = prepare_aos();
  // The first halves run inside the sweep (`ahead`) when the previous step of this advance()
  // has shown that this step cannot rebuild: next_md2_ bounds every particle's squared
  // displacement since the build after this step's drift. Otherwise integrate_first runs and
  // decides exactly (so the rebuilds, and the bits, are those of step() after step()).
  // Only when each thread has at least ahead_min_rows_ rows (its share of the data does not
  // fit the cache): it then saves 6–14 % of a step on one thread at 50k–100k grains and 2–5 %
  // on two at 100k, while at 20k–50k on two it cost 0–3 % (in-process A/B, dem/README.md
  // "Performance").
  const int nt = effective_threads(spec_.threads);
  const int team = p_.size() >= spec_.parallel_min ? nt : 1;
  const bool big = p_.size() / team >= ahead_min_rows_;
  const bool bound_next = another && big;  // bound the next step's displacements (for `ahead`)
  const double half = 0.5 * spec_.skin;
  const bool ahead = big && next_known_ && std::max(md2_, next_md2_) <= half * half;  // (NaN: no)
  const std::int64_t builds = counters_.rebuilds;
  if (ahead) ++counters_.ahead_steps;
  // the rings for the team compute_pairs last ran on (after a restore, or a new thread count;
  // a build prepares them itself, in derive_pairs)
  if (another && ring_team_ > 0 && !row_.empty() && (ring_threads_ != ring_team_ || ring_lists_ != lists_gen_))
    prepare_ring(ring_team_);
  next_known_ = false;
  // One parallel region per step; the phases below contain orphaned worksharing and barriers
  // bound to it (fork, 2 barriers, join). Outside a region (tiny systems) the same code runs
  // serially.
  clock::time_point t1;
#pragma omp parallel num_threads(nt) if (p_.size() >= spec_.parallel_min)
  {
    const bool master = omp_get_thread_num() == 0;
    if (!ahead) integrate_first();
    update_neighbors();
    if (master) t1 = clock::now();
    compute_pairs(ahead, bound_next, another);  // pairs, sums, and per block of rows the wall contacts and the kick
  }
  const auto t3 = clock::now();
  finish_final();
  compute_walls();      // wall totals (force, moment) in a fixed order
  ++counters_.steps;
  time_ += spec_.dt;
  StepReport r = check_guards();
  if (r.ok()) update_servos();
  // A failed step of advance() that wrote its pair results to the rings: res_ holds an older
  // step's, which monitors(), contacts() and checkpoint() would show as this step's. They
  // cannot be recomputed (the histories have moved on), so they read NaN instead.
  if (!r.ok() && another && ring_used_) std::fill(res_.begin(), res_.end(), std::numeric_limits<double>::quiet_NaN());
  if (!another || !r.ok()) sync_history();
  if (bound_next && r.ok()) {
    // |x' − x_build| <= |x − x_build| + dt |v'|, |v'| <= |v| + dt/2 (1 + α) |F|/m (local
    // damping changes each component by at most α of it); 0.1 % of the half skin covers
    // the rounding
    double md2 = ahead ? 0.0 : md2_, a2 = 0.0;
    if (ahead)
      for (double m : md2_part_) md2 = std::max(md2, m);
    if (counters_.rebuilds != builds) md2 = 0.0;  // x_build_ = x after the drift
    for (double m : acc_part_) a2 = std::max(a2, m);
    const double dt = spec_.dt;
    const double alpha = spec_.local_damping > 0.0 ? spec_.local_damping : 0.0;  // as the kick
    const double bound = std::sqrt(md2) + dt * (std::sqrt(std::max(max_v2_, 0.0)) +
                                                 0.5 * dt * (1.0 + alpha) * std::sqrt(a2));
    next_md2_ = bound * bound / (0.999 * 0.999);
    next_known_ = true;
  }
  const auto t4 = clock::now();
  const auto sec = [](auto x, auto y) { return std::chrono::duration<double>(y - x).count(); };
  counters_.phase_s[0] += sec(t0, t1);  // walls moved + integrate_first + update_neighbors
  counters_.phase_s[2] += sec(t1, t3);  // compute_pairs incl. first halves (ahead) and integrate_final
  counters_.phase_s[4] += sec(t3, t4);
  return r;
}
}  // namespace dembeam::dem
