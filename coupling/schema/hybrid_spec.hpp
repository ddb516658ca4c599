// Typed description of a hybrid run (`kind = "hybrid"`): a pile analysis whose soil reaction
// comes from lateral soil cells (DEM pile-segment cells, or stand-ins with a known law) at
// chosen depths, coupled by Scheme A (monotonic, cached curves) or Scheme B (partitioned,
// path-dependent). Filled by the case loader; SI units.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "beam/pile_spec.hpp"
#include "coupling/schemes/adaptive_placement.hpp"
#include "coupling/schemes/fidelity_refinement.hpp"
#include "coupling/cells/dem_cell.hpp"
#include "coupling/cells/size_correction.hpp"
#include "coupling/schemes/scheme_a.hpp"
#include "coupling/schemes/scheme_b.hpp"
#include "coupling/cells/stand_in_cell.hpp"
#include "coupling/cells/surface_block.hpp"
#include "dem/cells/pile_segment_cell.hpp"

namespace dembeam::coupling {

struct HybridSpec {
  /// The pile case ([pile], [head], [soil], [loading], [solver]) — as a fitted-spring run; the
  /// soil profile also gives σ'v for the normalisation and the fitted curves for comparison.
  beam::PileAnalysisSpec analysis;

  enum class Scheme {
    kMonotonic,    ///< Scheme A: cached monotone cell curves (monotonic loading only)
    kPartitioned,  ///< Scheme B: implicit partitioned coupling per step (unload/reload/cyclic)
  };
  Scheme scheme = Scheme::kMonotonic;

  enum class Placement {
    kExplicit,      ///< cells at cell_depths_m
    kAdaptive,      ///< adaptive_placement (Scheme A only) with `adaptive`
    kEveryStation,  ///< one cell per spring station (stand-in verification runs)
  };
  Placement placement = Placement::kExplicit;
  std::vector<double> cell_depths_m;  ///< kExplicit: strictly increasing depths [m]
  AdaptiveSpec adaptive;              ///< kAdaptive
  /// Each cell's grain multiplier from a ladder, refined where the head deflection depends on it
  /// (coupling/schemes/fidelity_refinement.hpp; DEM cells, Scheme A, explicit placement). The
  /// cell case gives everything else; kFixed: its own grain multiplier.
  FidelitySpec fidelity;

  enum class CellKind {
    kDem,      ///< dem::PileSegmentCell from one packing re-consolidated per depth
    kStandIn,  ///< StandInCell on the soil profile's library curve (fitted gravel equations)
  };
  CellKind cell_kind = CellKind::kDem;
  StandInCell::Path stand_in_path = StandInCell::Path::kMasing;  ///< kStandIn
  dem::PileCellSpec dem_cell;        ///< kDem: base cell (depth_m set per cell); pile_diameter_m = the pile's D
  std::uint64_t dem_seed = 1;        ///< kDem: packing seed
  DemCellOptions dem_options;        ///< kDem: push control, inertial-number flag
  /// kDem: the cell case's [gravel] size_correction, read as the map of every cell (both
  /// schemes: SizeCorrectedCell around each DEM cell, coupling/cells/size_correction.hpp)
  SizeCorrection size_correction;
  /// kDem, Scheme A, explicit placement: the near-surface block whose bins replace the slice
  /// cells over [0, surface_block.used_bottom_m()] (coupling/cells/surface_block.hpp; inactive
  /// when its depth is 0)
  SurfaceBlockSpec surface_block;

  CurveGrid grid;                    ///< Scheme A: cached-point grid and push limit (in D)
  SchemeBSpec partitioned;           ///< Scheme B: acceleration, tolerances, interface stiffness
  int threads = 0;                   ///< threads across cells (0 = OpenMP default)
  bool prefetch = true;              ///< Scheme A look-ahead (false: cells extended lazily, one at a time)
  /// The cell cache's folder (coupling/cells/cell_cache.hpp; set by `dembeam run` from --cache,
  /// --no-cache, $DEMBEAM_CACHE): packings, consolidated cells and Scheme A curves are taken from
  /// it when there and stored into it. Empty = no cache.
  std::string cache_dir;
  /// Run checkpoint (set by `dembeam run`: OUT/hybrid_checkpoint.bin; empty = none). Scheme A:
  /// the cells' curves and states, rewritten after every concurrent extension; Scheme B: the
  /// whole coupling state, rewritten after every converged load step (SchemeBCheckpoint).
  std::string checkpoint_file;
  /// Continue from checkpoint_file when it exists (`dembeam run --resume DIR`).
  bool resume = false;
  /// core/blob case hash of the resolved case and cell case texts: checkpoint_file is framed
  /// with it, and a file of another case is refused (exit 3).
  std::uint64_t case_hash = 0;
};

}  // namespace dembeam::coupling
