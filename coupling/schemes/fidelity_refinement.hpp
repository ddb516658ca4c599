// Fidelity only where it changes the answer: each Scheme A cell's fidelity (a rung of a ladder
// of grain multipliers s_0 > s_1 > … ≥ 1) is chosen from how much the head deflection depends
// on the soil reaction at the cell's depth, refining one cell at a time until the estimated
// error of the head deflection is below a tolerance. Cell depths are given (explicit placement;
// adaptive_placement.hpp chooses depths, this chooses fidelities).
//
// Sensitivity (head_sensitivity): S_c = ∂y_head / ∂ln p_c, the change of the head deflection
// per relative change of cell c's whole reaction curve (every station's interpolated curve
// takes cell c's share scaled by 1 + ε), by a central difference on the cached curves: two
// beam solves per cell, no cell moves (the curves are read as they are, linear beyond their
// last point). Truncation O(ε²).
//
// Error of a cell's curve (assumption, stated): the coarse-graining error of a cell at grain
// multiplier s is e(s) = p_s − p_1 ∝ (s − 1)^q (zero at the true grain size s = 1; q =
// `order`, 1 by default). From two rungs s_c > s_f of one cell, Richardson:
//     e(s_f) ≈ R (p_{s_c} − p_{s_f}),    R = (s_f − 1)^q / ((s_c − 1)^q − (s_f − 1)^q).
// The curve error enters as one relative number per cell,
//     δ_c = R Σ_s g_s (p̂_c(ŷ_s) − p̂_f(ŷ_s)) / p̂_f(ŷ_s) / Σ_s g_s,   g_s = w_s t_{s,c} |p_s y_s|,
// the relative difference of the two curves at the deflections the stations reached (final
// load), weighted by each station's share t_{s,c} of the cell and its work w |p y| (by
// reciprocity its part in the head deflection; exact for linear springs under a head shear —
// the weight adaptive placement scores stations with). The cell's contribution to the head
// deflection error is −S_c δ_c (p_true ≈ p_f (1 − δ_c)); the estimate is Σ_c |S_c δ_c| (no
// cancellation between cells assumed) against tolerance · |y_head|.
//
// Loop (refine_fidelity): every cell starts with rungs 0 and 1 (two are needed for an error),
// the finer in use; each pass runs Scheme A on the cells in use (cached curves reused: no DEM
// work is repeated), extends each cell's coarser rung over the range asked of the finer, and
// computes S, δ and the estimate. Adaptive: the cell with the largest |S_c δ_c| that has a
// finer rung moves one rung down; uniform (the comparison): every cell does. Stop when the
// estimate is below the tolerance, or when no cell that matters can be refined.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "coupling/schemes/scheme_a.hpp"

namespace dembeam::coupling {

struct FidelitySpec {
  enum class Mode {
    kFixed,     ///< every cell at the cell case's fidelity (no refinement)
    kAdaptive,  ///< refine the cell with the largest contribution, one at a time
    kUniform,   ///< refine every cell together (the uniform-fidelity comparison)
  };
  Mode mode = Mode::kFixed;
  std::vector<double> multipliers{4.0, 3.0, 2.5, 2.0};  ///< the ladder, coarse to fine: ≥ 1, decreasing
  double tolerance = 0.05;  ///< stop when the estimate ≤ tolerance · |y_head| (final load) [-]
  double order = 1.0;       ///< q of e(s) ∝ (s − 1)^q [-]
  double epsilon = 1e-3;    ///< relative step of the central-difference sensitivities [-]
  bool scale_height = true; ///< DEM cells: segment height ∝ s (equal height in grains), else the cell case's
};
/// "fixed" | "adaptive" | "uniform".
std::string to_string(FidelitySpec::Mode mode);

/// Sensitivities of the head deflection to each cell's reaction.
struct HeadSensitivity {
  bool ok = false;                        ///< every perturbed solve converged at every load step
  std::vector<std::vector<double>> step;  ///< [c][k]: ∂y_head/∂ln p_c at load step k + 1 [m]
  std::vector<double> final_m;            ///< [c]: at the final load step [m]
};

/// S_c by central differences of step ε on the cached curves of `set` (no cell moves; the
/// set's scales are reset to none afterwards).
HeadSensitivity head_sensitivity(const beam::PileAnalysisSpec& spec, std::shared_ptr<CurveSet> set,
                                 double epsilon, const beam::AnalysisOptions& options = {});

/// R of the error model: e(s_fine) ≈ R (p_coarse − p_fine) (0 when s_fine = 1).
double richardson_factor(double s_coarse, double s_fine, double order);

/// Σ_s g_s (p̂_coarse − p̂_fine)/p̂_fine / Σ_s g_s of cell c (see above) at the final load step of
/// `run` (springs recorded), the cells at `depths`; 0 when no station weighs on the cell.
double weighted_relative_difference(const beam::PileAnalysisResult& run, const std::vector<double>& depths, int c,
                                    const MonotoneCurve& coarse, const MonotoneCurve& fine);

/// Builds cell c at depth z [m], diameter D [m], at rung k of the ladder.
using RungCellFactory = std::function<std::unique_ptr<LateralCell>(int rung, int c, double depth_m, double diameter_m)>;

/// One pass of the loop.
struct FidelityPass {
  std::vector<int> rung;               ///< rung of every cell in use
  double head_deflection_m = 0;        ///< final load
  std::vector<double> sensitivity_m;   ///< S_c [m]
  std::vector<double> curve_error;     ///< δ_c [-]
  std::vector<double> contribution_m;  ///< −S_c δ_c [m]
  double estimate_m = 0;               ///< Σ |S_c δ_c| [m]
  std::vector<int> refined;            ///< cells moved one rung down after this pass
  /// Work up to this pass's estimate (the refinement's cells so far, every rung): cells made,
  /// their moves, their move time summed [s], and the process CPU time since the refinement
  /// began (std::clock: every thread; packings and consolidations included) [s].
  int cells_made = 0;
  long cell_moves = 0;
  double cells_work_s = 0, cpu_s = 0;
};

struct FidelityResult {
  std::vector<FidelityPass> passes;
  bool converged = false;   ///< the last estimate ≤ tolerance · |y_head|
  bool complete = true;     ///< every Scheme A run and sensitivity solve converged
  std::string message;      ///< why the loop stopped
  std::shared_ptr<CurveSet> cells;  ///< the cells in use at the end (their curves cached)
  std::vector<int> rung;            ///< rung of every cell at the end
  /// [c][k]: every rung computed of cell c (k ≤ rung[c]); their moves and move time are the
  /// DEM work of the whole loop.
  std::vector<std::vector<std::shared_ptr<CellCurveCache>>> ladder;
  long cell_moves = 0;      ///< all rungs of all cells
  double cells_work_s = 0;  ///< move time summed over all rungs of all cells [s]
};

/// The loop above on cells at `depths` (strictly increasing) of a pile of diameter D. `scheme`
/// is used for every Scheme A run (grid, threads, prefetch, analysis options).
FidelityResult refine_fidelity(const beam::PileAnalysisSpec& spec, const std::vector<double>& depths, double D,
                               const RungCellFactory& cells, const FidelitySpec& fidelity,
                               const SchemeAOptions& scheme = {});

}  // namespace dembeam::coupling
