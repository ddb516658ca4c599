// The full 3-D DEM soil body coupled to the FE pile: the reference model of the hybrid.
//
// Scheme (the choice, and why): Scheme B's quasi-static, implicit partitioned coupling
// (coupling/schemes/scheme_b.hpp: per load step, interface offsets x → DEM → beam → H(x), accelerated by
// IQN-ILS, cut-backs, checkpoint/resume) with the soil body as its CellExecutor: each embedded
// pile segment is one "cell" of the executor, bound to the beam station nearest its centre, and
// one evaluation moves ALL segments of the one body together (restored to the step-start
// state, pushed at a bounded inertial number, held and relaxed), so the segments interact
// through the grains as a bending pile does. Why this scheme: (1) a DEM evaluation is an
// expensive, slightly noisy black box without a tangent, which is what IQN-ILS is built for; (2)
// every evaluation restarts from the step-start state, so the soil's history depends only on the
// converged path of the pile, never on the coupling iterates (as the hybrid's cells); (3) the
// beam stays the SUNDIALS static solver of every other run and the pieces (accelerator,
// step control, checkpoints, reports) are the ones the hybrid is judged with, so the comparison
// differs in the soil model only. A dynamic scheme (beam inertia with explicit sub-cycling) was
// not chosen: quasi-static piles need no inertia and it would add a time-scale parameter.
//
// Interface quantities. The body is a half model (mirror plane through the axis), so the full
// pile's reaction is twice the half segment's. The reaction of segment k is measured from its
// at-rest state: ΔF_k = F_k − F⁰_k, F⁰_k the force of the grains on it after the settled body
// is relaxed once more at zero offset (the residual of a wished-in-place pile in a discrete
// packing; a zero load then gives exactly zero head deflection). Scheme B's bound station s(k)
// (Gauss weight w_s) carries the segment's whole force: p_s = −2 ΔF_k,x / w_s (lumped at the
// station nearest the segment centre; the beam's other stations carry no soil). The per-length
// soil reaction of the segment is p_k = −2 ΔF_k,x / h_k (= p_s w_s / h_k), reported as such.
// The interface stiffness of each "cell" comes from a probe of the body at start (all segments
// moved by probe_m, relaxed, ΔF/probe), lumped the same way.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "beam/pile_analysis.hpp"
#include "coupling/cells/cell_executor.hpp"
#include "coupling/schemes/scheme_b.hpp"
#include "dem/full3d/soil_body.hpp"

namespace dembeam::coupling {

/// How the soil body is driven by one evaluation.
struct BodyMoveControl {
  double inertial_number_max = 1e-3;  ///< bound on I = (v/D) d_mean / sqrt(p_ref/ρ_s) [-]
  double relax_ufr = 1e-2;            ///< relax after the move until the ratio is below [-]
  std::int64_t relax_max_steps = 20000;  ///< relax at most this many steps
  double probe_m = 0.0;               ///< offset of the stiffness probe [m]; 0 = 0.002 D
  /// An evaluation whose offsets move a segment by more than this × D from the step start is
  /// refused with Status::kRecoverable (Scheme B cuts the step back) before the body moves;
  /// 0 = unbounded [-]
  double max_move_D = 0.1;
};

/// The soil body as Scheme B's cell executor: cell k = embedded segment k (toe up).
class FullDemPileExecutor final : public CellExecutor {
 public:
  /// Takes the settled body; measures the at-rest forces F⁰ and probes the stiffness (a guard
  /// firing there is reported by failure(), the executor is then unusable).
  /// `station_weight_m[k]`: the Gauss weight of the beam station bound to segment k (the
  /// lumping of the interface); see bind_segments().
  FullDemPileExecutor(dem::SoilBody body, const BodyMoveControl& ctrl,
                      std::vector<double> station_weight_m);
  int cells() const override { return n_; }
  const std::vector<CellInfo>& info() const override { return info_; }
  void begin_step() override;
  Status evaluate(const std::vector<double>& y_m, std::vector<double>* p_N_m, std::string* message) override;
  void restore_step() override;
  /// The body's state is one blob: cell 0 carries it, the other cells an empty string.
  std::string checkpoint(int c) override;
  std::string step_start(int c) override;
  void set_state(int c, const std::string& blob) override;
  std::vector<CellMonitors> monitors() override;
  double last_wall_s() const override { return wall_s_; }

  /// Why the preparation failed ("" = ready).
  const std::string& failure() const { return failure_; }
  /// The body (its engine and segments: the current state).
  const dem::SoilBody& body() const { return body_; }
  /// Reaction of segment k from its at-rest state along +x, ΔF_k,x [N] (half body, last state).
  double reaction_N(int k) const;
  /// Per-length soil reaction of the full pile at segment k, −2 ΔF_k,x / h_k [N/m].
  double p_per_length_N_m(int k) const;
  /// Height of segment k [m].
  double height_m(int k) const;
  /// Gauss weight of the beam station bound to segment k [m].
  double station_weight_m(int k) const { return w_[static_cast<std::size_t>(k)]; }
  /// Interface stiffness of segment k from the probe: −2 ΔF_k,x / (probe h_k) [N/m²].
  double probed_stiffness_N_m2(int k) const { return k_probe_[static_cast<std::size_t>(k)]; }
  /// Evaluations refused by the move bound so far.
  long refused() const { return refused_; }
  /// Moves (the at-rest relaxation and the probe included) and their DEM steps so far (the
  /// push and the relaxation; the engine's own counter goes back with every restore).
  long moves() const { return moves_; }
  std::int64_t move_steps() const { return move_steps_; }
  std::int64_t relax_steps() const { return relax_steps_; }
  /// Threads of the body's engine (results do not depend on it).
  void set_threads(int threads) { body_.engine().set_threads(std::max(threads, 1)); }

 private:
  Status move_and_relax(const std::vector<double>& x, std::string* message);
  dem::SoilBody body_;
  BodyMoveControl ctrl_;
  int n_ = 0;                          // embedded segments (cells)
  std::vector<double> w_;              // station weights [m]
  std::vector<double> f0_;             // at-rest F_x per segment [N]
  std::vector<double> k_probe_;        // [N/m²]
  std::vector<CellInfo> info_;
  std::string start_;                  // step-start blob
  double speed_ = 0;                   // push speed [m/s]
  double wall_s_ = 0;
  long moves_ = 0;
  long refused_ = 0;
  std::int64_t move_steps_ = 0, relax_steps_ = 0;
  std::string failure_;
};

/// Everything a full 3-D run needs: the beam analysis (pile, head, load path, solver; its soil
/// profile is not used), the body and its driving, the coupling controls.
struct FullDemPileSpec {
  beam::PileAnalysisSpec analysis;
  dem::SoilBodySpec body;
  std::uint64_t seed = 1;
  BodyMoveControl move;
  SchemeBSpec coupling = default_coupling();
  /// Scheme B controls for a DEM body: IQN-ILS, tolerances at the DEM's noise level.
  static SchemeBSpec default_coupling();
  /// All violated rules (empty = valid): geometry of body and beam must agree.
  std::vector<Problem> validate() const;
};

/// Result of a full 3-D run.
struct FullDemPileResult {
  SchemeBResult coupling;              ///< the Scheme B result (beam steps, reports, cell x/p)
  dem::SoilBodyReport body;            ///< the body's preparation
  std::vector<double> segment_depth_m; ///< segment centres below the ground [m]
  std::vector<double> segment_height_m;///< [m]
  /// per segment, per converged sub-step: per-length reaction p_k [N/m] (cell_p rescaled)
  std::vector<std::vector<double>> segment_p_N_m;
};

/// Station (index into the mesh) bound to each embedded segment of `body_spec` and its weight.
void bind_segments(const beam::PileMesh& mesh, const dem::SoilBodySpec& body_spec,
                   std::vector<int>* station, std::vector<double>* weight_m);

/// Builds the body and the executor (the first half of run_full_dem_pile): the executor, or
/// null when the preparation failed (res->coupling then says why, status kFatal); res->body
/// is the body's report either way. Throws UserError (kBadInput) on an invalid spec.
std::unique_ptr<FullDemPileExecutor> prepare_full_dem_pile(const FullDemPileSpec& spec, int threads,
                                                           FullDemPileResult* res);
/// Fills the per-segment fields of `res` (depths, heights, per-length p of every converged
/// sub-step) from res->coupling and the executor (the second half of run_full_dem_pile).
void collect_segments(const FullDemPileExecutor& exec, FullDemPileResult* res);

/// Builds the body, the executor and runs the coupled load path. Throws UserError (kBadInput)
/// on an invalid spec; a failed preparation or coupling is reported in the result.
FullDemPileResult run_full_dem_pile(const FullDemPileSpec& spec, int threads,
                                    std::unique_ptr<FullDemPileExecutor>* keep = nullptr);

}  // namespace dembeam::coupling
