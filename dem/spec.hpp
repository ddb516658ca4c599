// Typed, validated-once configuration of the DEM engine (STYLE §3: config validated once into
// typed structs; kernels are check-free afterwards). Every Spec has validate() returning ALL
// problems (key, value, rule), never throwing.
#pragma once

#include <string>
#include <vector>

#include "core/problem.hpp"

namespace dembeam::dem {

/// How the contact stiffness of a grain–grain pair is obtained.
enum class StiffnessMode {
  kContact,      ///< kn, kt are the contact stiffnesses directly (LAMMPS gran/hooke/history)
  kBallSeries,   ///< kn, kt are per-ball stiffnesses; contact = two balls in series (PFC, seed
                 ///< Eq 1 convention): k_c = k_i k_j /(k_i + k_j) = k/2 for equal balls
  kBallModulus,  ///< per-ball k_i = 4 E R_i (seed Eq 1, kn = ks = 4ĒR), then in series
};

/// How the tangential spring is brought back onto the current contact plane each step.
enum class ShearProjection {
  kPlain,   ///< remove the normal component, length not restored (LAMMPS hooke/history)
  kRotate,  ///< remove the normal component and restore the length (rigid rotation, PFC)
};

/// The rolling resistance of a grain pair (Ai, Chen, Rotter & Ooi 2011, Powder Technol. 206,
/// the two types used for quasi-static packings).
enum class RollingModel {
  kElasticPlastic,  ///< type C / PFC's rrlinear: a rolling spring M_k −= k_r Δθ_b (the bending
                    ///< part of the relative rotation), |M_k| ≤ μ_r R̄ |F_n|, k_r = k_t R̄²
                    ///< (Iwashita & Oda 1998), an optional dashpot −η_r 2√(I_r k_r) ω_b while
                    ///< below the limit
  kConstantTorque,  ///< type A: M = −μ_r R̄ |F_n| ω̂_rel whenever the pair turns (no spring,
                    ///< so no static moment below the limit; it chatters at rest)
};

/// How the viscous (dashpot) damping of a contact is specified.
enum class DampingMode {
  kGammaMeff,      ///< c_n = gamma_n m_eff (LAMMPS gamman, 1/s); c_t = gamma_t m_eff
  kCriticalRatio,  ///< c = 2 zeta sqrt(m_eff k) for normal (zeta_n) and shear (zeta_t)
};

/// The (single) grain material and contact law, in SI units. One stateless law with options
/// covers both the PFC linear model of the seed and LAMMPS gran/hooke/history.
struct ContactSpec {
  StiffnessMode stiffness_mode = StiffnessMode::kContact;  ///< see StiffnessMode
  double kn = 1.0e6;          ///< normal stiffness [N/m] (contact or per-ball, see mode)
  double kt = 1.0e6;          ///< tangential stiffness [N/m] (contact or per-ball)
  double youngs_modulus = 0;  ///< Ē [Pa], used with kBallModulus (k_i = 4 Ē R_i)
  double kt_over_kn = 1.0;    ///< ks/kn with kBallModulus [-]
  double friction = 0.25;     ///< Coulomb coefficient f [-] (|F_t| <= f |F_n|)
  DampingMode damping_mode = DampingMode::kGammaMeff;  ///< see DampingMode
  double gamma_n = 0.0;       ///< normal viscous damping gamma_n [1/s] (kGammaMeff)
  double gamma_t = 0.0;       ///< tangential viscous damping gamma_t [1/s] (kGammaMeff)
  double zeta_n = 0.0;        ///< normal critical damping ratio [-] (kCriticalRatio)
  double zeta_t = 0.0;        ///< tangential critical damping ratio [-] (kCriticalRatio)
  ShearProjection projection = ShearProjection::kPlain;  ///< see ShearProjection
  bool no_tension = false;    ///< clamp the total normal force at >= 0 (PFC); LAMMPS: false
  double rolling_friction = 0.0;  ///< rolling resistance coefficient mu_r [-] (0 = off)
  RollingModel rolling_model = RollingModel::kElasticPlastic;  ///< see RollingModel
  double rolling_damping = 0.0;   ///< η_r, critical ratio of the rolling dashpot [-]
                                  ///< (kElasticPlastic only; 0 = off)
  double density = 2600.0;    ///< grain density [kg/m^3]

  /// All violated rules (empty = valid).
  std::vector<Problem> validate(const std::string& prefix = "contact") const;
};

/// How the contact stiffness follows a coarse-graining grain multiplier s (every diameter × s).
/// The modulus of a packing of linear-spring grains scales as kn / d (the seed's Eq 1 form,
/// kn = 4 Ē R: the same Ē needs kn ∝ R), so grains s times larger keep the assembly's modulus
/// only if kn and ks grow ∝ s.
enum class CoarseGraining {
  kScaledStiffness,   ///< kn, ks ∝ s (the Eq 2 anchor scaled the same way): constant modulus
  kConstantStiffness, ///< kn, ks as for the true grains: the modulus falls about as 1/s
};

/// A named gravel of the seed's Table 1 with the stress-dependent stiffness of seed Eq 2,
/// k = k0 (p/pa)^a, here anchored at the calibrated point (p_ref, k_ref).
struct GravelSpec {
  std::string name;            ///< "126" or "532" (seed Table 1)
  double d_min = 0;            ///< smallest sieve diameter [m]
  double d_max = 0;            ///< largest sieve diameter [m]
  double friction = 0;         ///< f [-]
  double density = 2600.0;     ///< grain density [kg/m^3]
  double exponent = 1.0;       ///< a of seed Eq 2 [-]
  std::vector<double> table_p;  ///< calibrated confining stresses [Pa] (Table 1)
  std::vector<double> table_k;  ///< calibrated kn = ks [N/m] at those stresses (Table 1)
  double rolling_friction = 0;  ///< rolling resistance μ_r of grain pairs (limit moment
                                ///< μ_r R̄ |F_n|; 0 = free spheres) [-]
  RollingModel rolling_model = RollingModel::kElasticPlastic;  ///< see RollingModel
  double rolling_damping = 0;   ///< η_r of the rolling dashpot [-] (elastic-plastic model)
  CoarseGraining coarse_graining = CoarseGraining::kScaledStiffness;  ///< law for s ≠ 1

  /// Stiffness kn = ks [N/m] at confining stress p [Pa] of grains × grain_multiplier: the
  /// Table 1 value when p is one of the calibrated stresses, otherwise seed Eq 2,
  /// k = k_ref (p / p_ref)^a with p_ref the nearest calibrated stress (pa = p_ref); then × s
  /// under kScaledStiffness.
  double stiffness_at(double p, double grain_multiplier = 1.0) const;
  /// A ContactSpec with the PFC ball-series convention, this gravel's f, rolling resistance
  /// (μ_r, model, η_r) and density and
  /// kn = ks = stiffness_at(p, grain_multiplier).
  ContactSpec contact_at(double p, double grain_multiplier = 1.0) const;
  std::vector<Problem> validate(const std::string& prefix = "gravel") const;
};

/// The seed's named gravels: "126" (12.5–16 mm, f 0.25, a 1.33) and "532" (5–32 mm, f 0.24,
/// a 1.23). Throws UserError (kBadInput) for an unknown name.
GravelSpec named_gravel(const std::string& name);

/// Engine-wide numerics.
struct EngineSpec {
  double dt = 1.0e-5;             ///< requested time step [s]
  double dt_safety = 0.5;         ///< dt must be <= dt_safety * sqrt(m_min/k_max) (spec §5)
  double skin = 1.0e-3;           ///< Verlet skin [m]; rebuild when a particle moved > skin/2
  double gravity[3] = {0, 0, 0};  ///< body acceleration [m/s^2]
  double local_damping = 0.0;     ///< PFC local non-viscous damping alpha [-] (0.7 quasi-static)
  int threads = 0;                ///< OpenMP threads (0 = leave OpenMP default)
  double blowup_step_fraction = 0.25;  ///< guard: |v| dt > this * r_min in one step = blow-up
  double ke_limit = 0.0;          ///< guard: total kinetic energy above this [J] = blow-up (0 off)
  bool spatial_sort = true;       ///< reorder particles in cell order at initialize()
  long parallel_min = 4096;       ///< fewer particles than this: loops run on one thread
                                  ///< (fork/join costs more; results do not depend on it)
  double initial_overlap_tolerance = 0.25;  ///< initialize() refuses grain pairs overlapping
                                  ///< more than this fraction of the smaller radius [-]
  bool vector_kernel = true;      ///< AVX-512 pair kernel when the CPU has it (same bits as
                                  ///< the scalar kernel; false forces scalar, for tests)
  bool single_pair_state = false; ///< tangential history and pair results stored as float (the
                                  ///< law and the sums in double; dem/pair_kernel.hpp): fewer
                                  ///< bytes per pair, another trajectory than the default's;
                                  ///< measured slower (dem/README.md "Performance"). Not in
                                  ///< the checkpoint: restore() keeps the restoring engine's
                                  ///< choice (and rounds a double history to float)

  std::vector<Problem> validate(const std::string& prefix = "engine") const;
};

}  // namespace dembeam::dem
