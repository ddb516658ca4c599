// Up-front limits of a case ([limits] of every case kind): estimates of the memory, the DEM work
// and the output rows a case asks for, made from the validated spec before anything is
// allocated, and checked against the budget ([limits] max_memory_GB, max_grain_steps,
// max_output_rows). A case above a budget is refused at `dembeam check` and `run` (exit 2) with
// the estimate and how it was made. Also the warning rule for stresses beyond the gravel's range.
// Schema: cases/README.md, [limits].
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "beam/pile_spec.hpp"
#include "core/toml_reader.hpp"
#include "dem/cells/pile_segment_cell.hpp"
#include "dem/cells/triaxial_cell.hpp"
#include "dem/full3d/soil_body.hpp"

namespace dembeam::coupling {

/// The budget ([limits]). Defaults let every case of cases/ and validation/ run; the largest,
/// the paper-fidelity cell (187 093 grains), is estimated at 0.42 GB and 2e9 grain-steps.
struct LimitsSpec {
  double max_memory_GB = 16.0;      ///< estimated peak memory of the DEM grains and the stored results [GB]
  double max_grain_steps = 1e12;    ///< estimated grains × DEM steps of the pushes [-]
  double max_output_rows = 1e7;     ///< estimated rows of the longest table (profiles.csv) [-]
};

/// Reads [limits] (every key optional) with its rules.
LimitsSpec read_limits(TomlSection limits);
/// Its resolved table.
toml::table limits_toml(const LimitsSpec& l);

/// Expected number of grains whose solid volume is `solid_volume_m3`, drawn as
/// dem::sample_diameters draws them (d_min..d_max × multiplier, by volume or by number).
double expected_grains(double d_min_m, double d_max_m, dem::SizeDistribution distribution,
                       double multiplier, double solid_volume_m3);

/// Verlet-list pairs per grain (each pair once) the memory estimate counts: a consolidated
/// packing has about 3 contacts a grain plus the grains within the skin; the small test cell
/// lists 3.7 (its walls lower it), checked against this bound.
inline constexpr double kPairsPerGrain = 8.0;

/// The time step a pile-segment cell at `cell.depth_m` takes: dt_factor × dt_safety ×
/// √(m_min / kn), m_min of the smallest sieve diameter, kn of seed Eq 2 at the cell's mean
/// stress (dem::PileSegmentCell's rules; the grains drawn are no smaller, so the cell's dt is
/// at least this) [s].
double estimated_cell_dt(const dem::PileCellSpec& cell);

/// Peak bytes per grain of a DEM assembly: the ParticleStore (15 + 5 doubles and an id), the
/// positions of the last build, the per-grain rows of the neighbour list, the packed kernel
/// copy and the wall candidates, plus the neighbour list's pairs (kPairsPerGrain each: the
/// entries both ways, the history and pair results double-buffered across a rebuild, the
/// rolling state when μ_r > 0) and the packing's placement grid and checkpoint buffer.
double bytes_per_grain(bool rolling);

/// An estimate of a case's cost, and how it was made (one line each, for the messages).
struct CostEstimate {
  double grains = 0;       ///< grains alive at once
  double bytes = 0;        ///< peak memory [B]
  double row_bytes = 0;    ///< of which the stored output rows [B]
  double grain_steps = 0;  ///< Σ grains × push steps
  double output_rows = 0;  ///< rows of the longest table
  std::string grains_basis, steps_basis, rows_basis;
};

/// A pile-segment cell at `depths` (one engine alive at a time unless `cells_alive` > 1), each
/// pushed by `push_length_m` at the speed of `push` (or its inertial-number bound).
CostEstimate estimate_cells(const dem::PileCellSpec& cell, const std::vector<double>& depths,
                            double push_length_m, const dem::PushControl& push, std::size_t cells_alive);
/// A triaxial cell (one engine of size_m³ at a time): grains and memory.
CostEstimate estimate_triaxial(const dem::TriaxialSpec& t);
/// The full 3-D soil body: grains and memory.
CostEstimate estimate_body(const dem::SoilBodySpec& b);
/// Rows of profiles.csv of a pile analysis (load steps × nodes), with the bytes of the stored
/// step profiles, spring histories and tables.
CostEstimate estimate_pile_output(const beam::PileAnalysisSpec& a);

/// Adds one problem per budget `e` is above, on the [limits] key of that budget (its value the
/// budget, the rule the estimate and its basis).
void check_limits(TomlSection limits, const LimitsSpec& l, const CostEstimate& e);

/// The warning rule for stresses beyond the gravel's range: a DEM cell (or body) whose mean
/// stress p is more than kStressRangeFactor × the largest calibrated stress of the gravel's
/// Table 1 (seed Eq 2 extrapolated beyond a decade), or whose vertical stress is at least
/// kCrushingStressPa (gravel grains crush at tens of MPa, which the DEM does not model). Empty
/// when neither holds.
inline constexpr double kStressRangeFactor = 10.0;
inline constexpr double kCrushingStressPa = 10e6;
std::string stress_range_warning(const dem::GravelSpec& g, double depth_m, double sigma_v_Pa, double mean_Pa);
/// The warnings of pile-segment cells `cell` at `depths` (one per depth that breaks the rule).
std::vector<std::string> cell_stress_warnings(const dem::PileCellSpec& cell, const std::vector<double>& depths);
/// The warning rule for a thin segment: a pile-segment cell is a slice between frictionless top
/// and bottom walls, and, measured over the whole segment, its K and p_u fall as the segment
/// height h grows, counted in mean grain diameters (grains × s) (validation/coarse_graining, the
/// segment height: at 1.5 m in soil 126 a cell 4.4 grains high gives K 11–14 % and p_u 10–14 %
/// above the same grains 8.8 grains high, and they fall further above that). The cause is the
/// loose grain layers at the flat walls, paid for by a denser interior at one whole-segment
/// porosity; measured on the window clear of them (wall_zone_m of one mean grain diameter) the
/// 4.4- and 17.5-grain cells agree. Empty when h / (s d̄) ≥ kMinSegmentGrains or when
/// wall_zone_m ≥ s d̄.
inline constexpr double kMinSegmentGrains = 8.0;
std::string segment_height_warning(const dem::PileCellSpec& cell);
/// Every warning of pile-segment cells `cell` at `depths`: cell_stress_warnings, then the
/// segment-height rule (once).
std::vector<std::string> cell_warnings(const dem::PileCellSpec& cell, const std::vector<double>& depths);
/// The warning of the full body at the pile toe (σ_v = γ L, p = (1 + 2 K0) σ_v / 3), or none.
std::vector<std::string> body_stress_warnings(const dem::SoilBodySpec& body);

}  // namespace dembeam::coupling
