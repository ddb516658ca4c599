// The DEM engine: velocity-Verlet time stepping of spheres with rotation, full Verlet list from
// a cell grid, deterministic OpenMP force loop, walls, guards, monitors, checkpoint/restore.
//
// One step reads as its phases (MercuryDPM computeOneTimeStep order, STYLE §3.8):
//   integrate_first()  half kick + drift of grains, walls moved      (velocity Verlet, part 1)
//   update_neighbors() rebuild the lists if a grain or wall moved > skin/2 since the last build
//   compute_pairs()    grain–grain forces: each pair once, then each particle's sum over its
//                      row of the full list (dem/pair_kernel.hpp: scalar or AVX-512,
//                      identical bits)
//     integrate_final()  per block of rows, right after its sums: per particle its
//                        grain–wall/pile contacts, gravity, local damping, half kick
//                        (velocity Verlet, part 2)
//   compute_walls()    wall totals (force, moment, contacts) in a fixed order
//   check_guards()     non-finite values, blow-up; servo gains for the next step
//   observe            advance(n, observer) only: the observer sees the state step() would
//                      return with (it may read positions, velocities, forces, walls, time)
// (The step loop is in dem/engine.cpp; each phase in a file of its own: integration.cpp,
// neighbour_list.cpp, pair_sweep.cpp, engine_walls.cpp, guards.cpp; monitors in monitors.cpp.)
// Inside one advance(n) (same bits as n step() calls): every step but the last writes its pair
// results to per-thread rings (prepare_ring) instead of res_; and a step that the previous one
// has shown cannot rebuild skips integrate_first, each row getting its first half inside the
// sweep just before its pairs read it (when each thread has ahead_min_rows_ rows).
//
// Determinism: each pair is evaluated by one thread, which writes only that pair's history and
// results; then each particle's row of the full list is summed by one thread, which writes
// only the force and torque of its own particle, in a fixed order. No atomics, no per-thread
// partial sums, no scatter: the trajectory is bit-identical for ANY number of threads (and any
// schedule), not only for a given one. A particle takes −f of the pairs where it is the
// second one: Newton's third law bit for bit (pair_kernel.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <new>
#include <string>
#include <vector>

#include "core/status.hpp"
#include "dem/contact_law.hpp"
#include "dem/particles.hpp"
#include "dem/spec.hpp"
#include "dem/walls.hpp"

namespace dembeam::dem {

/// Allocator of 64-byte aligned storage (one cache line, one AVX-512 register).
template <class T>
struct Aligned64 {
  using value_type = T;
  Aligned64() = default;
  template <class U>
  Aligned64(const Aligned64<U>&) noexcept {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{64}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{64}); }
  template <class U>
  bool operator==(const Aligned64<U>&) const noexcept { return true; }
};
using AlignedDoubles = std::vector<double, Aligned64<double>>;

/// Outcome of advancing the engine. Expected numerical failure is data, never an exception.
struct StepReport {
  Status status = Status::kOk;   ///< kOk, or kFatal when a guard fired
  std::int64_t step = 0;         ///< step count at the end (or at the failure)
  std::int64_t particle = -1;    ///< id of the offending particle (-1: none / not particle)
  std::string cause;             ///< human-readable cause ("" when ok)
  double value = 0.0;            ///< the offending value (speed, energy, ...)
  /// True when no guard fired.
  bool ok() const { return status == Status::kOk; }
};

/// An axis-aligned box region [m].
struct Box {
  Eigen::Vector3d lo{0, 0, 0};  ///< lower corner [m]
  Eigen::Vector3d hi{1, 1, 1};  ///< upper corner [m]
  /// Volume [m^3].
  double volume() const { return (hi - lo).prod(); }
};

/// Quasi-static monitors (computed on demand, O(N + contacts)).
struct Monitors {
  double unbalanced_force_ratio = 0;  ///< mean |net force| / mean |contact force| [-] (PFC)
  double inertial_number = 0;         ///< I = γ̇ d/sqrt(p/ρ) with γ̇ ≈ v_rms/d_mean [-]
  double coordination = 0;            ///< Z = 2 C / N, grain–grain contacts only [-]
  int contacts = 0;                   ///< grain–grain contacts C (overlap > 0)
  int wall_contacts = 0;              ///< grain–wall and grain–pile contacts
  int rattlers = 0;                   ///< grains with fewer than 2 contacts (walls included)
  double kinetic_energy = 0;          ///< ½ Σ m v² [J]
  double rotational_energy = 0;       ///< ½ Σ I ω² [J]
  double elastic_energy = 0;          ///< Σ ½ k_n δ² + ½ k_t |ξ|² over all contacts [J]
  Eigen::Matrix3d stress_pair = Eigen::Matrix3d::Zero();  ///< virial of grain–grain forces / V
                                      ///< [Pa], compressive positive (= LAMMPS pressure NULL pair)
  Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();       ///< grain–grain + grain–wall [Pa]
  double mean_stress_pair = 0;        ///< tr(stress_pair)/3 [Pa]
  double mean_stress = 0;             ///< tr(stress)/3 [Pa]
  double volume = 0;                  ///< V used [m^3]
};

/// Counters for reports and benchmarks.
struct EngineCounters {
  std::int64_t steps = 0;        ///< steps taken
  std::int64_t rebuilds = 0;     ///< neighbour-list builds (the first one included)
  std::int64_t listed_pairs = 0; ///< pairs in the current list (each pair counted once)
  std::int64_t ahead_steps = 0;  ///< steps whose first halves ran inside the sweep
  double phase_s[5] = {0, 0, 0, 0, 0};  ///< wall time per phase [s]: integrate_first +
                                        ///< update_neighbors, (unused), compute_pairs with
                                        ///< integrate_final, (unused: integrate_final runs
                                        ///< inside compute_pairs), compute_walls + guards
};

namespace detail {
/// The cell grid of a neighbour build (cells of the contact reach).
struct CellGrid {
  Eigen::Vector3d lo{0, 0, 0};
  double cs = 1, inv = 1;
  int nx = 1, ny = 1, nz = 1;
  int cell(const double* x) const {
    int ix = static_cast<int>((x[0] - lo[0]) * inv);
    int iy = static_cast<int>((x[1] - lo[1]) * inv);
    int iz = static_cast<int>((x[2] - lo[2]) * inv);
    ix = ix < 0 ? 0 : (ix >= nx ? nx - 1 : ix);
    iy = iy < 0 ? 0 : (iy >= ny ? ny - 1 : iy);
    iz = iz < 0 ? 0 : (iz >= nz ? nz - 1 : iz);
    return (iz * ny + iy) * nx + ix;
  }
};
}  // namespace detail

class Engine;

/// Called after every step of Engine::advance(n, observer), with the state that step() would
/// have returned with: particles, walls (positions, velocities, forces, contacts counts), time
/// and counters. Not the pair results: inside advance() they belong to an earlier step (the
/// rings), so monitors(), contacts(), particle_stress() and checkpoint() are refused (an
/// InternalError) while an observer runs.
using StepObserver = std::function<void(const Engine&)>;

/// The DEM engine. Usage: construct with validated specs, fill particles(), add walls,
/// initialize(), then step()/advance(n). Coupling drives walls/pile between calls.
class Engine {
 public:
  /// Validates both specs once; throws UserError (kBadInput) listing every problem.
  Engine(const ContactSpec& contact, const EngineSpec& engine);

  /// Particle arrays (add particles before initialize()).
  ParticleStore& particles() { return p_; }
  const ParticleStore& particles() const { return p_; }
  /// Adds a plane wall; returns its index in planes().
  int add_plane(const PlaneWall& wall);
  /// Plane walls (move kinematic ones by setting velocity, servo ones by target_stress).
  std::vector<PlaneWall>& planes() { return planes_; }
  const std::vector<PlaneWall>& planes() const { return planes_; }
  /// The pile cylinder (inactive until `pile().active = true`): cylinders()[0].
  CylinderWall& pile() { return cyl_.front(); }
  const CylinderWall& pile() const { return cyl_.front(); }
  /// Adds a vertical cylinder wall (e.g. one segment of a segmented pile, dem/segmented_pile.hpp)
  /// before initialize(); returns its index in cylinders(). Every cylinder, the pile included,
  /// is the same wall with the same contact code; a grain touches the ones whose [z_min, z_max)
  /// holds its centre, so a stack of cylinders with shared ends splits the contacts between them.
  int add_cylinder(const CylinderWall& wall);
  /// All cylinder walls: [0] = pile(), then those of add_cylinder() in order. Each reports its
  /// own force and moment; move them between steps by their velocity.
  std::vector<CylinderWall>& cylinders() { return cyl_; }
  const std::vector<CylinderWall>& cylinders() const { return cyl_; }
  /// Six frictionless fixed walls on the faces of `box`, named xlo,xhi,ylo,yhi,zlo,zhi.
  void add_box_walls(const Box& box, double friction = 0.0);

  /// Checks the time step (refuses dt > dt_safety sqrt(m_min/k_max)), sorts the particles in
  /// cell order (if enabled and no history exists yet), builds the lists and evaluates the
  /// forces at the initial state. Returns a failed report (kFatal) on refusal.
  StepReport initialize();
  /// One time step (after initialize()).
  StepReport step();
  /// n steps; stops early on the first failed report.
  StepReport advance(std::int64_t n);
  /// n steps as advance(n), calling `observe` after each step that passed its guards (not after
  /// a failed one). The same bits as n calls of step() with the same observer between them.
  StepReport advance(std::int64_t n, const StepObserver& observe);

  /// Critical time step sqrt(m_min / k_max) [s] for the current grains and law.
  double critical_dt() const;
  /// Largest accepted time step, dt_safety * critical_dt() [s].
  double stable_dt() const { return spec_.dt_safety * critical_dt(); }
  /// Current time step [s].
  double dt() const { return spec_.dt; }
  /// Changes the time step; refused (returns a failed report) above stable_dt().
  StepReport set_dt(double dt);
  /// Replaces the contact law (e.g. stress-dependent stiffness of seed Eq 2 for this cell);
  /// histories are kept. Validated; throws UserError (kBadInput) on invalid input.
  void set_contact(const ContactSpec& contact);
  /// Gives each grain (by slot) its ball's stiffness factor c_i (ParticleStore::kf): its ball
  /// springs are c_i times the law's (kn, kt); a grain pair's contact stiffness is the law's
  /// times pair_stiffness_factor(c_i, c_j) (the balls in series), a grain–wall contact's c_i
  /// times the law's (the wall a ball of the grain's stiffness). All 1: the law's own, bit for
  /// bit. Histories are kept; the critical time step follows the largest c_i. Ball-series and
  /// contact stiffness modes only; throws UserError (kBadInput) on a count mismatch or a
  /// factor that is not finite and > 0. Grains added later get c = 1.
  void set_stiffness_factors(const Eigen::VectorXd& c);
  /// Current contact law.
  const ContactSpec& contact() const { return contact_; }
  /// Engine numerics.
  const EngineSpec& spec() const { return spec_; }
  /// Sets the PFC local damping coefficient α [-].
  void set_local_damping(double alpha) { spec_.local_damping = alpha; }
  /// Sets gravity [m/s^2].
  void set_gravity(const Eigen::Vector3d& g) { for (int k = 0; k < 3; ++k) spec_.gravity[k] = g[k]; }
  /// Sets the number of OpenMP threads (0 = OpenMP default). Results do not depend on it.
  void set_threads(int n) { spec_.threads = n; }
  /// Sets all velocities and angular velocities to zero (quasi-static preparation).
  void zero_velocities();
  /// Scales all radii by `factor` (radius expansion; mass and inertia follow) and forces a
  /// neighbour rebuild at the next step.
  void scale_radii(double factor);
  /// Rows per thread from which advance() runs a step's first halves inside the sweep
  /// (dem/README.md; a tuning knob, not part of the state: results do not depend on it).
  void set_ahead_min_rows(Eigen::Index rows) { ahead_min_rows_ = rows; }
  /// Pair-kernel variant bits for in-process A/B comparisons (PairArrays::variant; a knob
  /// for measurements, not part of the state: every variant gives the same bits).
  void set_kernel_variant(int bits) { kernel_variant_ = bits; }
  /// Forces a neighbour rebuild at the next step (histories are carried over).
  void force_rebuild() { rebuild_pending_ = true; }

  /// Monitors over the whole assembly, stress with volume V (default: bounding box of the
  /// plane walls if there are 6 axis-aligned ones, else of the grains).
  Monitors monitors(double volume = 0.0) const;
  /// Porosity of `region`: 1 − (solid volume inside)/volume, spheres cut by the region
  /// boundary counted by their inside part.
  double porosity(const Box& region) const;
  /// Bounding box of the walls (6 axis-aligned planes), or of the grains.
  Box domain() const;

  /// Time [s] and counters.
  double time() const { return time_; }
  const EngineCounters& counters() const { return counters_; }

  /// Full state as one core/blob payload (no frame of its own: the saved object that holds it
  /// frames, versions and checksums it); restore() continues bit-identically.
  std::string checkpoint() const;
  /// Restores a payload of checkpoint(). Throws UserError (kIo) when it does not parse (counts
  /// that do not fit, trailing bytes, inconsistent content).
  void restore(const std::string& blob);
  /// checkpoint() written atomically to `file`, framed by core/blob (kind kDemEngineState,
  /// version kEngineStateVersion).
  void save_checkpoint(const std::filesystem::path& file) const;
  /// restore() from a file of save_checkpoint(): UserError (kIo) naming the file when it is
  /// unreadable, damaged, of another kind or version (the unframed files of engine layout 9 and
  /// before: bad magic number) or does not parse.
  void load_checkpoint(const std::filesystem::path& file);

  /// Grain–grain contacts of the current list with overlap > 0: slots (i, j) and the normal
  /// force magnitude on i [N] (for VTK force chains).
  void contacts(std::vector<std::int32_t>* i, std::vector<std::int32_t>* j,
                std::vector<double>* fn) const;
  /// Per-particle stress tensors σ = (1/V_p) Σ_c F ⊗ branch [Pa] (V_p = sphere volume),
  /// compressive positive; 9 values per particle, row-major.
  std::vector<double> particle_stress() const;

 private:
  // phases of step()
  void move_walls();
  StepReport step_once(bool another);  // `another`: a step of this advance() follows
  void first_half(Eigen::Index b, Eigen::Index e, double& md2);  // rows [b, e): kick + drift
  void integrate_first();
  void finish_final();
  void update_neighbors();
  // ahead: first halves inside the sweep; bound: the bound of the next step's
  // kick (acc_part_); unread: nobody reads this step's pair results (ring_ instead of res_)
  void compute_pairs(bool ahead, bool bound, bool unread);
  void compute_walls();
  void integrate_final(Eigen::Index b, Eigen::Index e, double& ke, double& lbest,
                       std::int32_t& lslot, double* amax2);
  StepReport check_guards();
  // helpers
  void wall_contact(Eigen::Index i, std::int32_t wall, std::int32_t c, double* fi, double* ti);
  Eigen::Vector3d pair_force(std::int64_t entry) const;  // of an upper entry of row i: force on i
  bool derive_pairs();  // pi_, pj_, slot_ from the lists; false: the full list is not symmetric
  void sync_history();  // single_pair_state: hist_ from hist32_
  static constexpr Eigen::Index kRowBlock = 256;  // rows per block of compute_pairs
  struct RowSplit {
    Eigen::Index rb = 0, re = 0;  // the thread's rows [rb, re)
    Eigen::Index ea = 0;          // [ea, re): its export rows (pairs with later threads)
    Eigen::Index lead = 0;        // [rb, lead): its rows evaluated before the barrier
  };
  RowSplit row_split(int nth, int t) const;  // thread t of nth in compute_pairs
  void prepare_ring(int nth);                // ring_, rslot_ for nth threads (serial)
  StepReport check_initial_overlaps() const;  // initialize(): overlaps above the tolerance
  void check_consistent() const;  // restore(): array sizes and indices agree (UserError kIo)
  void build_lists();
  void build_wall_candidates();
  void sort_spatially();
  void resolve();
  void update_servos();
  double damped(double f, double v) const;
  StepReport refuse_dt(double dt) const;

  ContactSpec contact_;
  EngineSpec spec_;
  LawParams law_, wall_law_;
  ParticleStore p_;
  std::vector<PlaneWall> planes_;
  std::vector<CylinderWall> cyl_ = std::vector<CylinderWall>(1);  // [0] = pile()
  bool initialized_ = false;
  bool rebuild_pending_ = true;
  double time_ = 0;
  double r_min_ = 0;
  EngineCounters counters_;
  // neighbour list (full list: each pair in both rows; CSR by row i, rows sorted by j). A pair
  // i < j is numbered q by its upper entry: q = urow_[i] + its place among row i's entries
  // j > i (the tail of the row).
  Eigen::Matrix3Xd x_build_;              // positions at the last build
  std::vector<std::int64_t> row_;         // N+1 row starts
  std::vector<std::int32_t> nbr_;         // j of each entry
  std::vector<std::int64_t> urow_;        // N+1 starts of each row's upper entries (j > i)
  std::vector<double> hist_;              // ξ of pair q seen from i [m], planar: x, y, z blocks
  std::vector<float> hist32_;             // single_pair_state: ξ as float, the one the steps
                                          // read and write; hist_ holds the same values after
                                          // step(), advance(), a build and restore()
  AlignedDoubles res_;                    // per pair q: {force on i [N], tor [N], 0, 0}
                                          // (kPairResult doubles; torque on k = −r_k tor)
  std::vector<double> roll_;              // per pair q: kRollStride rolling doubles (applied
                                          // moment, rolling spring) [N m] (rolling only)
  // derived from the lists at each build and restore (not part of the state)
  std::vector<std::int32_t> pi_, pj_;     // the two particles of pair q
  std::vector<std::int32_t> slot_;        // pair q of each entry
  std::vector<std::int32_t> reach_;       // N+1: reach_[r] = the lowest particle paired with
                                          // a particle ≥ r (min of r and their first entries)
  std::vector<std::int32_t> fwd_;         // N: fwd_[r] = the highest particle paired with a
                                          // particle ≤ r (max of r and their last entries)
  bool derive_ok_ = true;                 // shared flag of derive_pairs()
  std::int64_t lists_gen_ = 0;            // derive_pairs() calls (a new list or a restore)
  // pair results of the steps whose results nobody reads (compute_pairs `unread`): per thread a
  // ring of ring_len_ lines then one line per export pair, from line ring_seg_[t]; rslot_ is
  // the line of each entry (derived data, not part of the state)
  AlignedDoubles ring_;
  std::vector<std::int32_t> rslot_;
  std::vector<std::int64_t> ring_len_, ring_seg_;
  int ring_threads_ = 0;                  // the team ring_ is laid out for
  int ring_team_ = 0;                     // the team of the last compute_pairs
  bool ring_used_ = false;                // the last compute_pairs wrote ring_, not res_
  bool observing_ = false;                // a StepObserver runs (pair results not readable)
  std::int64_t ring_lists_ = -1;
  // per-particle records {x, y, z, r, v, m, ω, c} (12 doubles) for the vector kernel, packed
  // in integrate_first (derived data, not part of the state)
  std::vector<double> aos_;
  bool use_aos_ = false;
  void pack_aos(Eigen::Index i);
  bool prepare_aos();  // kernel choice; sizes aos_
  // scratch of build_lists(), reused across builds (not part of the state)
  struct BuildScratch {
    detail::CellGrid grid;
    std::vector<int> pc;
    std::vector<std::int32_t> cstart, clist, fill;
    std::vector<std::vector<std::int32_t>> local;
    std::vector<std::int64_t> row, urow;
    std::vector<std::int32_t> nbr;
    std::vector<double> hist;
    std::vector<float> hist32;
    AlignedDoubles res;
    std::vector<double> roll;
  } build_;
  std::vector<std::int64_t> wrow_;        // N+1 starts of each particle's wall candidates
  std::vector<std::pair<std::int32_t, std::int32_t>> went_;  // (wall, candidate) entries
  // guard scratch (per step)
  double max_v2_ = 0;
  std::int32_t max_v2_slot_ = -1;
  double ke_ = 0;
  bool nonfinite_ = false;
  // shared accumulators of the parallel region of a step (members: shared by the team)
  double md2_ = 0;          // max squared displacement since the build (inf = rebuild)
  std::vector<double> ke_part_;  // Σ m v² of each thread's rows (summed in thread order)
  std::vector<double> md2_part_; // each thread's largest displacement² of its first halves (ahead)
  std::vector<double> acc_part_; // each thread's largest |F|²/m² (bound)
  double next_md2_ = 0;          // a bound of the next step's md2_ (step_once)
  bool next_known_ = false;      // next_md2_ is valid (between the steps of one advance())
  Eigen::Index ahead_min_rows_ = 32768;  // see set_ahead_min_rows()
  int kernel_variant_ = 0;               // see set_kernel_variant()
  double best_v2_ = -1;     // max v² and its slot
  std::int32_t best_slot_ = -1;
};

/// The core/blob version of a DEM engine state saved on its own (save_checkpoint). The layout
/// history of the payload: 2 full neighbour list, planar history, specs field by field; 3
/// compact pair forces of the upper entries; 4 history and results per pair; 5 core/blob's
/// FNV-1a-64; 6 any number of cylinder walls; 7 a cylinder's closed bottom; 8 each cylinder's
/// lateral force servo; 9 the rolling model, its damping and springs; 10 no frame of its own
/// (one core/blob payload, the same bytes as 9's payload); 11 each grain's stiffness factor
/// (ParticleStore::kf). A change of the payload bumps it and the version of every saved object
/// that holds an engine state.
inline constexpr std::uint32_t kEngineStateVersion = 11;

/// Number of OpenMP threads the engine will use for `requested` (0 = default).
int effective_threads(int requested);

}  // namespace dembeam::dem
