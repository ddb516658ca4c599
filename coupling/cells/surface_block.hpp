// The near-surface block of the hybrid: a small full 3-D soil body with a free surface
// (dem/full3d/soil_body.hpp: the same preparation, porosity control, stiffness rule and coarse
// graining as the full model) around a short rigid stack of pile segments from the ground to
// `depth_m`, pushed in rigid translation (every segment at the same offset, at the full model's
// inertial-number bound, then relaxed: FullDemPileExecutor's evaluation). It gives one p(y)
// curve per segment (a depth bin), measured from the at-rest state as the full body's are, and
// these curves replace the slice cells in the top of the pile in Scheme A's curve set: a slice
// under its platen cannot form the passive wedge that heaves the free surface, the block can.
//
// The bins are LateralCells (SurfaceBlockBin) sharing one block: a bin's move to y moves the
// whole block to y when it is not there yet and records every bin's p there; a bin asked for a
// y the block has passed reads the record (Scheme A asks every cell for the same grid points in
// increasing order, so the block visits the grid points in order whatever the order of the
// bins' requests: the curves do not depend on the threads or the prefetch).
//
// The lowest segment of the block carries its closed toe (a toe plate resting on the soil below)
// and the block's base effect; its curve is not used (`bins()` = segments − 1): the curves cover
// the depths [0, depth_m − h], h = depth_m / segments.
//
// Assumption (stated): rigid translation. The pile's own deflection decreases with depth inside
// the block (validation/full3d_vs_hybrid/README.md gives its size at 0.1 D); the bins' curves are
// those of a pile moving with the same offset over the whole block.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "coupling/cells/full_dem_pile.hpp"
#include "coupling/cells/lateral_cell.hpp"
#include "dem/full3d/soil_body.hpp"

namespace dembeam::coupling {

/// A near-surface block of the hybrid ([hybrid] surface_block_* keys, cases/README.md).
struct SurfaceBlockSpec {
  double depth_m = 0.0;     ///< block depth (pile embedded in it) [m]; 0 = no block
  /// The body (embedded_m = depth_m, segments over it; gravel, porosity, coarse graining and
  /// pile diameter of the hybrid's cells; stiffness_stress_Pa = the cells' when set).
  dem::SoilBodySpec body;
  std::uint64_t seed = 1;   ///< packing seed
  BodyMoveControl move;     ///< the push (inertial-number bound, relaxation)
  bool active() const { return depth_m > 0.0; }
  /// Depths of the used bins (segment centres below the pile's ground level, all segments but the
  /// lowest) [m].
  std::vector<double> bin_depths_m() const;
  /// Bottom of the used bins: depth_m − depth_m / segments [m].
  double used_bottom_m() const;
};

/// The block shared by its bins (thread-safe: one move at a time).
class SurfaceBlock {
 public:
  /// Builds and settles the body, measures the at-rest forces (throws UserError kNumericalFault
  /// when the preparation fails; kBadInput on an invalid spec).
  static std::shared_ptr<SurfaceBlock> build(const SurfaceBlockSpec& spec);
  /// Used bins (segments − 1).
  int bins() const { return static_cast<int>(depth_.size()); }
  double bin_depth_m(int b) const { return depth_[static_cast<std::size_t>(b)]; }
  /// Moves the block to y [m] if it is not there yet (forwards only) and gives bin b's
  /// per-length reaction p [N/m] there (full pile, the half body doubled); y below the block's
  /// offset must be one it visited (kRecoverable otherwise).
  CellResponse move_to(int b, double y_m, int threads);
  /// The block's state (engine and records), and back.
  std::string checkpoint() const;
  void restore(const std::string& blob);
  /// γ z of bin b (the normalisation of its curve) [Pa].
  double vertical_stress_Pa(int b) const;
  /// The at-rest probe's tangent of bin b [N/m²].
  double probed_stiffness_N_m2(int b) const { return exec_->probed_stiffness_N_m2(b); }
  double diameter_m() const { return spec_.body.pile_diameter_m; }
  const dem::SoilBodyReport& report() const { return exec_->body().report(); }
  const FullDemPileExecutor& executor() const { return *exec_; }
  /// Offsets visited (0 first) and every bin's p there.
  const std::vector<double>& visited_y_m() const { return y_; }
  const std::vector<std::vector<double>>& visited_p_N_m() const { return p_; }
  CellMonitors monitors() const;

 private:
  SurfaceBlock() = default;
  SurfaceBlockSpec spec_;
  std::unique_ptr<FullDemPileExecutor> exec_;
  std::vector<double> depth_;
  std::vector<double> y_{0.0};
  std::vector<std::vector<double>> p_;
  double work_s_ = 0.0;
  mutable std::mutex mutex_;
};

/// One depth bin of a SurfaceBlock as a LateralCell.
class SurfaceBlockBin final : public LateralCell {
 public:
  SurfaceBlockBin(std::shared_ptr<SurfaceBlock> block, int bin, double k0_fallback);
  CellResponse move_to(double y_m) override;
  double y_m() const override { return y_; }
  double p_N_m() const override { return p_; }
  /// The bin's offset and p, and the whole block's state (restoring any bin restores the block).
  std::string checkpoint() const override;
  void restore(const std::string& blob) override;
  double depth_m() const override { return block_->bin_depth_m(bin_); }
  double diameter_m() const override { return block_->diameter_m(); }
  double vertical_stress_Pa() const override { return block_->vertical_stress_Pa(bin_); }
  double initial_stiffness_estimate() const override;
  CellMonitors monitors() const override;
  void set_threads(int threads) override { threads_ = std::max(threads, 1); }
  std::string name() const override { return "surface_block"; }
  const SurfaceBlock& block() const { return *block_; }

 private:
  std::shared_ptr<SurfaceBlock> block_;
  int bin_ = 0;
  double k0_ = 0.0;
  double y_ = 0.0, p_ = 0.0;
  int threads_ = 1;
};

/// A factory of the hybrid's cells with the block on top: cells 0 .. bins−1 are the block's bins
/// (the block built once, on the first call), the others come from `below`. `k0_of_depth`: the
/// bins' initial-stiffness fallback where the probe gives none.
CellFactory surface_block_factory(const SurfaceBlockSpec& spec, CellFactory below,
                                  std::function<double(double z, double D)> k0_of_depth);

}  // namespace dembeam::coupling
