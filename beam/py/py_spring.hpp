// PySpring: a library p–y backbone (any model, with its p-multiplier) plus the bounding-backbone
// unloading rule of py_history.hpp, behind the one soil-reaction interface of the beam.
#pragma once

#include <memory>
#include <string_view>

#include "beam/py/py_history.hpp"
#include "beam/soil_reaction.hpp"

namespace dembeam::beam::py {

/// A formula p–y spring at one integration station. Holds its curve and two copies of the
/// history: committed_ (last accepted state) and trial_ (result of the last trial()).
class PySpring final : public SoilReaction {
 public:
  /// Spring on the given curve, in the virgin state.
  explicit PySpring(SpringCurve curve);

  /// p [N/m] and dp/dy [N/m^2] at y [m] from the committed history (never modifies it).
  /// Returns kRecoverable for a non-finite y.
  Status trial(double y, SoilResponse* out) override;
  /// Accept the last trial (no-op if there was none since the last commit).
  void commit() override;
  /// Forget all trials since the last commit.
  void revert() override;

  /// Model name of the curve ("api_sand", "gravel_fitted", ...).
  std::string_view name() const override;
  /// Characteristic displacement of the backbone [m] (see curve_reference_displacement).
  double reference_displacement() const override;
  /// Largest |p| of the backbone including the p-multiplier [N/m]; +inf for linear springs.
  double ultimate_resistance() const override;
  /// Initial tangent of the virgin backbone [N/m^2], p-multiplier included.
  double initial_stiffness() const override;
  /// A virgin spring on the same curve.
  std::unique_ptr<SoilReaction> fresh_copy() const override;

  /// The curve (for reports and sampling).
  const SpringCurve& curve() const { return curve_; }
  /// Last committed history.
  const PyHistory& committed_history() const { return committed_; }
  /// History produced by the last trial (equals the committed one after commit/revert).
  const PyHistory& trial_history() const { return trial_; }

 private:
  SpringCurve curve_;
  PyHistory committed_;
  PyHistory trial_;
};

}  // namespace dembeam::beam::py
