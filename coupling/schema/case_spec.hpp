// A dembeam case: what the user asked for in one TOML file, as typed structs. Loaded and
// validated once by coupling/schema/case_loader.cpp; everything downstream trusts it.
#pragma once

#include <string>

#include "beam/pile_spec.hpp"
#include "coupling/cells/full_dem_pile.hpp"
#include "coupling/schema/hybrid_spec.hpp"
#include "coupling/schema/limits.hpp"

namespace dembeam::coupling {

/// What a case runs.
enum class CaseKind {
  kPile,    ///< laterally loaded pile on formula p–y springs (fitted gravel, API sand, ...)
  kHybrid,  ///< the same pile with DEM cells (or stand-ins) at chosen depths ([hybrid])
  kFullDemPile,  ///< the pile in one full 3-D DEM soil body ([gravel], [full_dem])
};

/// kFullDemPile: the soil body, its driving and the coupling ([gravel] and [full_dem]).
struct FullDemCaseSpec {
  /// body (extents, porosity target, grains, numerics; pile geometry from [pile]), seed,
  /// move control, Scheme B controls; `analysis` is copied in when the run starts.
  FullDemPileSpec run;
  std::string gravel_preset = "126";  ///< [gravel] name
  bool vtk = false;                   ///< ParaView snapshots at rest and after every load step
};

/// What a run writes besides the always-written tables.
struct OutputSpec {
  bool plots = true;            ///< draw PNGs with scripts/plot_pile.py when python3 is there
  bool critical_length = true;  ///< head deflection against embedded length for the last load
};

struct CaseSpec {
  std::string name;         ///< [case] name: identifier, also the default output folder name
  std::string question;     ///< [case] question the case answers (free text)
  CaseKind kind = CaseKind::kPile;
  beam::PileAnalysisSpec analysis;
  OutputSpec output;
  LimitsSpec limits;        ///< [limits]: the budget of the up-front estimates
  /// kHybrid: everything but `analysis` (which is copied in when the run starts).
  HybridSpec hybrid;
  /// kHybrid with DEM cells: the py_cell case file that describes the cells (gravel, cell
  /// geometry, numerics, push control), as an absolute path.
  std::string cell_case_file;
  /// kFullDemPile: everything but `analysis`.
  FullDemCaseSpec full_dem;
};

}  // namespace dembeam::coupling
