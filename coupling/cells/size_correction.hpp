// The grain-size correction of a coarse-grained cell ([gravel] size_correction,
// docs/gravel_py.md A21). A cell whose grains are s times larger than the gravel's
// (grain_multiplier s) measures the p–y curve of a gravel s times coarser; the seed's Eq 3
// (dense branch) says by how much: the initial slope scales with β(d) = k d + 0.925 and the
// ultimate resistance with μ(d) = k' d + 0.867 (d the mean grain size in mm, k, k' of the
// gradation). "eq3" maps the cell's curve back to the true grain size d with
//
//     a = β(d) / β(s d)   (K)         b = μ(d) / μ(s d)   (p_u)
//     p ↦ b · p           y ↦ y · b / a.
//
// Derivation: every curve of the Eq 5a family, p = p_u f(K y / p_u) (f = tanh for Eq 5a; the
// hyperbola f(x) = x / (1 + x) is the same family), maps onto
//     P(Y) = b p(Y a / b) = b p_u f(K (a / b) Y / p_u) = (b p_u) f((a K) Y / (b p_u)),
// which is the same family with K ↦ a K and p_u ↦ b p_u, exactly. A live cell is read the same
// way: the beam's offset Y (true gravel) puts the cell at y = Y a / b and its reaction b p(y)
// is the answer; its tangent is a dp/dy. So a py-cell curve (mapped after the push), the curves
// of Scheme A and the live cells of Scheme B (both through SizeCorrectedCell) are one map.
// At s = 1, a = b = 1 exactly and the map is the identity bit for bit.
#pragma once

#include <memory>
#include <string>

#include "coupling/cells/lateral_cell.hpp"
#include "dem/spec.hpp"

namespace dembeam::coupling {

/// [gravel] size_correction.
enum class SizeCorrectionLaw {
  kNone,  ///< the cell's curve as measured (a coarse-grained cell is a coarser gravel)
  kEq3,   ///< mapped to the true grain size by the seed's Eq 3 (dense branch)
};
/// "none" | "eq3".
std::string to_string(SizeCorrectionLaw law);

/// The map of one cell's curve onto the true grain size.
struct SizeCorrection {
  SizeCorrectionLaw law = SizeCorrectionLaw::kNone;
  double a = 1.0;  ///< K factor β(d) / β(s d) [-]
  double b = 1.0;  ///< p_u factor μ(d) / μ(s d) [-]
  /// True when the map changes nothing (law none, or s = 1).
  bool identity() const { return a == 1.0 && b == 1.0; }
  /// True-gravel offset of a cell offset: y · b / a [m].
  double true_y(double y_cell) const { return identity() ? y_cell : y_cell * (b / a); }
  /// True-gravel reaction of a cell reaction: b · p [N/m].
  double true_p(double p_cell) const { return identity() ? p_cell : b * p_cell; }
  /// Cell offset of a true-gravel offset: y · a / b [m].
  double cell_y(double y_true) const { return identity() ? y_true : y_true * (a / b); }
};

/// The correction of a cell of `gravel` with grains × grain_multiplier under `law`: Eq 3 of the
/// gravel's gradation (126 homogeneous, 532 inhomogeneous) at the mean sieve size
/// d = (d_min + d_max) / 2 (A3) and at s d. UserError (kBadInput) for "eq3" on a custom gravel
/// (the case loader refuses that case first).
SizeCorrection size_correction(SizeCorrectionLaw law, const dem::GravelSpec& gravel, double grain_multiplier);

/// A LateralCell seen at the true grain size: move_to(Y) moves `inner` to c.cell_y(Y) and reports
/// c.true_y / c.true_p of its answer; the initial-stiffness estimate is a × the inner one's.
/// Checkpoints are the inner cell's. With an identity map the inner cell is returned unwrapped.
std::unique_ptr<LateralCell> size_corrected(std::unique_ptr<LateralCell> inner, const SizeCorrection& c);
/// The cell inside a size_corrected() one (the cell itself when it is not wrapped).
LateralCell& uncorrected(LateralCell& cell);
const LateralCell& uncorrected(const LateralCell& cell);

}  // namespace dembeam::coupling
