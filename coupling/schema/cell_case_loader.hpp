// TOML case files of the DEM cells: [case] kind = "triaxial" (seed §2.2) or
// "py_cell" (seed §3.1), mapped onto dem::TriaxialSpec / dem::PileCellSpec and checked once;
// every problem is reported with file, line, key, value and rule, unknown keys included.
// resolved_cell_case_toml() writes every default filled in; loading it gives the same spec.
// Schema: cases/README.md, "Schema of kinds py_cell and triaxial" (and the case files under cases/triaxial_*, cases/py_cell_*).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/toml_reader.hpp"
#include "coupling/cells/size_correction.hpp"
#include "coupling/schema/limits.hpp"
#include "dem/cells/pile_segment_cell.hpp"
#include "dem/cells/triaxial_cell.hpp"

namespace dembeam::coupling {

/// What a cell case runs.
enum class CellCaseKind {
  kTriaxial,  ///< triaxial tests (and optionally the calibration) on one gravel
  kPyCell,    ///< pile-segment cells at one or several depths → p–y curves
};

/// Calibration request of a triaxial case ([calibration] present).
struct CellCalibrationSpec {
  bool enabled = false;                        ///< [calibration] table given
  std::vector<double> target_modulus_Pa;       ///< one per confining stress [Pa]
  std::vector<double> target_peak_deviator_Pa; ///< one per confining stress [Pa] (0 = keep f);
                                               ///< from the angles when those are given
  std::vector<double> target_peak_friction_angle_deg;  ///< one per confining stress [deg]
  dem::CalibrationControl control;             ///< iterations, tolerance, start values
};

/// How the p–y curve is recorded ([push]).
struct PushCurveSpec {
  double y_max_m = 0.1;           ///< push to this offset (seed p_u at 0.1 m) [m]
  double sample_every_m = 1e-3;   ///< one curve row per this much pile travel [m]
  dem::PushControl control;       ///< rate (I bound or speed), relax per sample
  double k_window_m = 5e-3;       ///< fitting window of the initial slope K, 0 < y ≤ this [m]
  double pu_band_m = 5e-3;        ///< p_u = mean p over y_max − band ≤ y ≤ y_max [m]
  int checkpoint_every = 10;      ///< samples between checkpoints (0 = only at the end)
};

/// Output options ([output]).
struct CellOutputSpec {
  bool plots = true;              ///< run scripts/plot_cells.py when python3 is available
  int vtk_every = 0;              ///< VTK snapshot every this many samples (0 = start and end)
  bool vtk = true;                ///< write ParaView snapshots at all
};

/// A loaded cell case.
struct CellCaseSpec {
  std::string name;               ///< [case] name (output folder name)
  std::string question;           ///< [case] question (free text)
  CellCaseKind kind = CellCaseKind::kTriaxial;  ///< [case] kind
  std::string gravel_preset = "126";  ///< [gravel] name: 126, 532 or custom
  std::uint64_t seed = 1;         ///< [case] seed of the packing
  /// [gravel] size_correction: how a coarse-grained cell's curve is read (py_cell only; A21)
  SizeCorrectionLaw size_correction = SizeCorrectionLaw::kNone;
  dem::TriaxialSpec triaxial;     ///< kind = triaxial
  CellCalibrationSpec calibration;///< kind = triaxial, optional
  dem::PileCellSpec cell;         ///< kind = py_cell (depth_m = depths_m.front())
  std::vector<double> depths_m;   ///< kind = py_cell: depths H of the cells [m]
  PushCurveSpec push;             ///< kind = py_cell
  CellOutputSpec output;          ///< [output]
  LimitsSpec limits;              ///< [limits]: the budget of the up-front estimates
};

/// Result of loading: spec set only when report.ok().
struct CellCaseLoad {
  std::optional<CellCaseSpec> spec;  ///< the validated case
  ValidationReport report;           ///< every problem found
};

/// Read, parse and validate a cell case file. Never throws for bad input.
CellCaseLoad load_cell_case_file(const std::filesystem::path& file);
/// The same from text; `name` stands for the file name in messages.
CellCaseLoad load_cell_case_string(const std::string& text, const std::string& name);
/// The fully resolved case as TOML text: loading it again gives an identical CellCaseSpec.
std::string resolved_cell_case_toml(const CellCaseSpec& spec);

/// The [gravel] table of a cell case (preset or custom grains, size distribution, grain
/// multiplier, coarse-graining law, rolling resistance, size correction), read and checked by
/// the one set of rules of the cell cases; the full 3-D DEM pile case reads its [gravel] with
/// it too and passes no `size_correction` (the key is then unknown there: it maps p–y curves).
void read_gravel_table(TomlSection g, std::string& preset, dem::GravelSpec& gravel,
                       dem::SizeDistribution& distribution, double& grain_multiplier,
                       SizeCorrectionLaw* size_correction = nullptr);
/// A problem of GravelSpec::validate on field `field` (d_min, table_p, ...) reported on the
/// [gravel] key it is read from (d_min_mm, table_stress_Pa, ...), its value in the file's unit;
/// nothing when that key has a problem already. The numeric rules of [gravel] are the spec's.
void report_gravel_problem(TomlSection& gravel, const std::string& field, const Problem& problem,
                           const ValidationReport& report);
/// That table resolved (every default filled in): loading it again gives the same values.
/// `size_correction` is written when given.
toml::table gravel_table_toml(const std::string& preset, const dem::GravelSpec& gravel,
                              dem::SizeDistribution distribution, double grain_multiplier,
                              const SizeCorrectionLaw* size_correction = nullptr);

/// The radius-expansion keys packing_initial_scale, packing_stages, packing_steps_per_stage,
/// packing_relax_steps, packing_relax_ufr, packing_relax_stress_ratio, packing_friction,
/// packing_coarse_fraction of a table ([numerics] of a cell
/// case, [full_dem] of a full 3-D DEM pile case) with their rules.
void read_packing_keys(TomlSection& table, dem::PackingControl& packing);
/// Those keys of `packing` into a resolved table (what read_packing_keys reads back).
void write_packing_keys(toml::table& table, const dem::PackingControl& packing);

/// File vocabulary of the enums.
std::string to_string(CellCaseKind k);
/// "uniform_by_volume" / "uniform_by_number".
std::string to_string(dem::SizeDistribution d);
/// "overburden" / "calibrated_50kPa".
std::string to_string(dem::TopPressure t);
/// "scaled_stiffness" | "constant_stiffness" (the [gravel] coarse_graining key).
std::string to_string(dem::CoarseGraining c);
/// "friction" | "rolling_friction" | "friction_and_rolling" (the [calibration] adjust key).
std::string to_string(dem::StrengthParameter a);
/// "converged" | "not_converged" | "above_reach" | "below_reach" | "failed".
std::string to_string(dem::CalibrationOutcome o);

}  // namespace dembeam::coupling
