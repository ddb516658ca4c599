// The triaxial calibration cell of seed §2.2 (Fig. 1, Table 1): a cubic specimen between six
// servo walls, isotropic consolidation to σ3, then strain-controlled axial compression at a
// quasi-static rate (top and bottom walls kinematic, lateral walls servo-held at σ3).
// Outputs: deviator q = σ1 − σ3 and volumetric strain against axial strain, the initial modulus
// (least-squares slope of q(ε_a) over 0 ≤ ε_a ≤ modulus_strain), the peak deviator, the
// porosity after consolidation. Calibration (seed §2.2): kn (= ks) is scaled to a target
// initial modulus and f adjusted to a target peak deviator at each confining stress, and the
// exponent a of seed Eq 2 (k = k0 (p/pa)^a) is fitted to the calibrated (σ3, kn) pairs.
// One packing per gravel (radius expansion to `porosity`), re-consolidated for each σ3, as the
// seed's wall-loading procedure: "porosity can be achieved by the loading of boundaries".
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/cells/cell_common.hpp"
#include "dem/cells/packing.hpp"
#include "dem/spec.hpp"

namespace dembeam::dem {

/// A triaxial test series on one gravel (SI units).
struct TriaxialSpec {
  GravelSpec gravel = named_gravel("126");  ///< grains, f and Table 1 stiffness
  SizeDistribution distribution = SizeDistribution::kUniformByVolume;  ///< size distribution
  double grain_multiplier = 1.0;   ///< diameters × this [-]
  double porosity = 0.44;          ///< generation porosity of the radius expansion [-]
  double size_m = 0.25;            ///< cube edge [m]
  std::vector<double> confining_Pa = {50e3, 100e3};  ///< σ3 of the tests [Pa]
  std::vector<double> kn_N_m;      ///< kn = ks per σ3 [N/m] of the grains as simulated;
                                   ///< empty = gravel.stiffness_at(σ3, grain_multiplier)
  double friction = -1;            ///< grain f; −1 = the gravel's f [-]
  double inertial_number = 1e-3;   ///< sets ε̇ = I sqrt(σ3/ρ_s)/d_mean [-]
  double max_axial_strain = 0.10;  ///< end of compression [-]
  double modulus_strain = 0.002;   ///< fitting window of the initial modulus, 0..this [-]
  int samples = 200;               ///< rows recorded over the compression
  double local_damping = 0.7;      ///< PFC local damping [-]
  double dt_factor = 0.9;          ///< dt = this × stable step [-] (not the packing's: kPackingDtFactor)
  int threads = 1;                 ///< OpenMP threads (results do not depend on it)
  PackingControl packing;          ///< radius expansion
  ConsolidationControl consolidation;  ///< isotropic servo criteria

  /// kn for test i [N/m].
  double kn_at(std::size_t i) const;
  /// All violated rules (empty = valid).
  std::vector<Problem> validate(const std::string& prefix = "triaxial") const;
};

/// One recorded row of a compression.
struct TriaxialRow {
  double axial_strain = 0;       ///< ε_a, compression positive [-]
  double volumetric_strain = 0;  ///< ε_v = −ΔV/V0, compression positive [-]
  double deviator_Pa = 0;        ///< q = σ1 − σ3 (wall stresses) [Pa]
  double sigma1_Pa = 0;          ///< mean of top and bottom wall stresses [Pa]
  double sigma3_Pa = 0;          ///< mean lateral wall stress [Pa]
  double porosity = 0;           ///< [-]
  double ufr = 0;                ///< unbalanced-force ratio [-]
  double inertial_number = 0;    ///< engine-measured I [-]
};

/// Result of one test at one σ3.
struct TriaxialResult {
  double confining_Pa = 0;       ///< σ3 target [Pa]
  double kn_N_m = 0;             ///< kn = ks used [N/m]
  double friction = 0;           ///< f used [-]
  double porosity_consolidated = 0;  ///< after isotropic consolidation [-]
  bool consolidated = false;     ///< servo criteria met
  double initial_modulus_Pa = 0; ///< slope of q(ε_a) over the window [Pa]
  double peak_deviator_Pa = 0;   ///< max q [Pa]
  double peak_axial_strain = 0;  ///< ε_a at max q [-]
  double peak_friction_angle_deg = 0;  ///< asin((σ1−σ3)/(σ1+σ3)) at peak [deg]
  double strain_rate_1_s = 0;    ///< ε̇ used [1/s]
  int particles = 0;             ///< grains
  std::int64_t steps = 0;        ///< DEM steps (consolidation + compression)
  double wall_s = 0;             ///< wall time [s]
  StepReport step;               ///< engine status (guards)
  std::vector<TriaxialRow> rows; ///< the curve
};

/// A packing for the triaxial series (grains in the cube, at rest).
struct TriaxialPacking {
  Eigen::Matrix3Xd x;   ///< centres [m]
  Eigen::VectorXd r;    ///< radii [m]
  Box box;              ///< wall box [m]
  std::int64_t steps = 0;  ///< DEM steps of the generation
  double wall_s = 0;    ///< [s]
  double porosity = 0;  ///< after the packing's consolidation at the first σ3 [-]
  PorosityControlReport control;  ///< the automatic porosity control (active = false: legacy)
};

/// Progress callback: (fraction done 0..1, short text).
using TriaxialProgress = std::function<void(double, const std::string&)>;

/// Generates the series' packing (radius expansion in the cube). With packing.friction = −1
/// (default) the porosity after consolidation at the first σ3 with the test friction is
/// controlled to spec.porosity (PorosityControl); ≥ 0: legacy, radius expansion at
/// spec.porosity in the fixed cube (porosity set later by the servo). UserError on a bad spec.
TriaxialPacking make_triaxial_packing(const TriaxialSpec& spec, std::uint64_t seed);
/// One test at σ3 = spec.confining_Pa[i] with kn, f given (consolidation + compression).
TriaxialResult run_triaxial(const TriaxialSpec& spec, const TriaxialPacking& packing,
                            std::size_t i, double kn_N_m, double friction,
                            const TriaxialProgress& progress = {});

/// Targets of the calibration at one σ3.
struct CalibrationTarget {
  double confining_Pa = 0;       ///< σ3 [Pa]
  double initial_modulus_Pa = 0; ///< target initial modulus [Pa]
  double peak_deviator_Pa = 0;   ///< target peak deviator [Pa]; 0 = keep f
};

/// Which grain parameters the calibration adjusts to the target peak deviator.
enum class StrengthParameter {
  kFriction,            ///< the contact friction f (spheres: the seed's reading)
  kRollingFriction,     ///< the rolling resistance μ_r at the starting f (shape read as rolling)
  kFrictionAndRolling,  ///< f and μ_r together, in the ratio of their starting values
};

/// Which modulus of the compression the calibration meets.
enum class ModulusMeasure {
  kInitial,   ///< least-squares slope of q(ε_a) over 0 ≤ ε_a ≤ modulus_strain
  kSecant50,  ///< E_50 = ½ q_peak / ε_a at q = ½ q_peak (first crossing, interpolated)
};

/// How one calibration point ended (a status, never a message to parse).
enum class CalibrationOutcome {
  kConverged,        ///< both residuals within the tolerance
  kNotConverged,     ///< iterations used up inside the reach
  kAboveReach,       ///< the target q_peak exceeds q_peak at the strength bound (f_max, μ_r max)
  kBelowReach,       ///< the target q_peak is below q_peak at the lowest strength
  kFailed,           ///< a test stopped (engine guard) or gave no modulus
};

/// Calibration controls.
struct CalibrationControl {
  int max_iterations = 6;        ///< tests per σ3 at most
  double tolerance = 0.05;       ///< relative error on E and q_peak accepted [-]
  double kn_start_N_m = 0;       ///< first kn; 0 = gravel.stiffness_at(σ3, s)
  double friction_start = -1;    ///< first f; −1 = the gravel's f
  StrengthParameter adjust = StrengthParameter::kFriction;  ///< what meets q_peak
  double rolling_start = -1;     ///< first μ_r; −1 = the gravel's μ_r (0.1 when that is 0 and
                                 ///< μ_r is adjusted)
  double friction_max = 2.0;     ///< upper bound of f [-]
  double rolling_max = 1.0;      ///< upper bound of μ_r [-]
  ModulusMeasure modulus = ModulusMeasure::kInitial;  ///< which modulus meets the target
};

/// E_50 of a test: ½ q_peak / ε_a at the first row where q reaches ½ q_peak, ε_a linearly
/// interpolated between the rows around it [Pa]; 0 without a positive peak.
double secant_modulus_50(const TriaxialResult& r);

/// The modulus `m` measures on a test [Pa].
double modulus_of(const TriaxialResult& r, ModulusMeasure m);

/// Peak deviator q = σ1 − σ3 of a peak friction angle φ at σ3: q = 2 σ3 sin φ / (1 − sin φ).
double peak_deviator_of_angle(double confining_Pa, double phi_deg);

/// Calibration result at one σ3 (the last test and the iteration history).
struct CalibrationPoint {
  CalibrationTarget target;      ///< what was asked
  double kn_N_m = 0;             ///< calibrated kn = ks [N/m]
  double friction = 0;           ///< calibrated f [-]
  double rolling_friction = 0;   ///< calibrated (or kept) μ_r [-]
  double modulus_residual = 0;   ///< last E / target − 1 [-]
  double peak_residual = 0;      ///< last q_peak / target − 1 (0 without a target) [-]
  bool converged = false;        ///< both errors within tolerance
  CalibrationOutcome outcome = CalibrationOutcome::kNotConverged;  ///< how it ended
  double reach_phi_deg = 0;      ///< φ_peak at the strength bound the target lies beyond
                                 ///< (kAboveReach / kBelowReach), else 0 [deg]
  double peak_slope = 0;         ///< dq_peak/dx of the last secant (x = the adjusted
                                 ///< parameter, f or μ_r; the f·μ_r ray: its scale) [Pa]
  int iterations = 0;            ///< tests run
  TriaxialResult last;           ///< the final test
  std::vector<std::vector<double>> history;  ///< rows: kn, f, μ_r, E, q_peak, φ_peak per
                                             ///< iteration (E as ctrl.modulus measures it)
};

/// Whole calibration: per-σ3 points and the fitted Eq 2 exponent.
struct CalibrationResult {
  std::vector<CalibrationPoint> points;  ///< one per target
  double exponent_a = 0;         ///< least-squares slope of ln kn against ln σ3 (seed Eq 2)
  double k0_N_m = 0;             ///< k at pa = 100 kPa from the fit [N/m]
};

/// Calibrates kn to the modulus (kn ← kn E_t/E: the modulus of a fixed fabric scales with kn)
/// and the strength parameter x (CalibrationControl::adjust: f, μ_r, or both along the ray of
/// their starting values) to the peak deviator: q_peak(x) is taken as increasing, the tests
/// bracket the target, and x moves by secant steps inside the bracket (bisection when a step
/// leaves it). A target beyond q_peak at the bound x_max, or below q_peak at the smallest x
/// tried with x → 0 (μ_r = 0, or f at 1 % of its start), is reported as out of reach with the
/// φ_peak there, not chased. One packing for all tests.
CalibrationResult calibrate_triaxial(const TriaxialSpec& spec, const TriaxialPacking& packing,
                                     const std::vector<CalibrationTarget>& targets,
                                     const CalibrationControl& ctrl,
                                     const TriaxialProgress& progress = {});

/// Least-squares exponent a of k = k0 (p/pa)^a through (p_i, k_i) [Pa, N/m]; returns a and
/// writes k0 at pa = 100 kPa.
double fit_eq2_exponent(const std::vector<double>& p_Pa, const std::vector<double>& k_N_m,
                        double* k0_at_100kPa);

}  // namespace dembeam::dem
