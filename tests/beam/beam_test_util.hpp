// Small test springs and helpers for the beam tests (independent of beam/py/).
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <string_view>

#include "beam/pile_analysis.hpp"
#include "beam/soil_reaction.hpp"

namespace dembeam::beam::test {

/// p = k y (Winkler) [k in N/m^2].
class LinearSpring final : public SoilReaction {
 public:
  explicit LinearSpring(double k) : k_(k) {}
  Status trial(double y, SoilResponse* out) override {
    out->p = k_ * y;
    out->dp_dy = k_;
    return Status::kOk;
  }
  void commit() override {}
  void revert() override {}
  std::string_view name() const override { return "test_linear"; }
  double initial_stiffness() const override { return k_; }
  std::unique_ptr<SoilReaction> fresh_copy() const override { return std::make_unique<LinearSpring>(k_); }

 private:
  double k_;
};

/// Nonlinear elastic p = p_u tanh(k0 y / p_u); |p'''| <= 2 p_u (k0/p_u)^3.
class TanhSpring final : public SoilReaction {
 public:
  TanhSpring(double pu, double k0) : pu_(pu), k0_(k0) {}
  Status trial(double y, SoilResponse* out) override {
    const double t = std::tanh(k0_ * y / pu_);
    out->p = pu_ * t;
    out->dp_dy = k0_ * (1.0 - t * t);
    return Status::kOk;
  }
  void commit() override {}
  void revert() override {}
  std::string_view name() const override { return "test_tanh"; }
  double ultimate_resistance() const override { return pu_; }
  double reference_displacement() const override { return pu_ / k0_; }
  double initial_stiffness() const override { return k0_; }
  std::unique_ptr<SoilReaction> fresh_copy() const override { return std::make_unique<TanhSpring>(pu_, k0_); }
  /// Bound of |d^3 p / dy^3| [N/m^4].
  double third_derivative_bound() const { return 2.0 * pu_ * std::pow(k0_ / pu_, 3); }

 private:
  double pu_, k0_;
};

/// Softening: p = p_u (y/y0) exp(1 - |y|/y0): peak p_u at |y| = y0, then decline to 0.
class SofteningSpring final : public SoilReaction {
 public:
  SofteningSpring(double pu, double y0) : pu_(pu), y0_(y0) {}
  Status trial(double y, SoilResponse* out) override {
    const double e = std::exp(1.0 - std::abs(y) / y0_);
    out->p = pu_ * y / y0_ * e;
    out->dp_dy = pu_ / y0_ * e * (1.0 - std::abs(y) / y0_);
    return Status::kOk;
  }
  void commit() override {}
  void revert() override {}
  std::string_view name() const override { return "test_softening"; }
  double ultimate_resistance() const override { return pu_; }
  double reference_displacement() const override { return y0_; }
  double initial_stiffness() const override { return pu_ / y0_ * std::exp(1.0); }
  std::unique_ptr<SoilReaction> fresh_copy() const override { return std::make_unique<SofteningSpring>(pu_, y0_); }

 private:
  double pu_, y0_;
};

/// A pile of one prismatic section: total length `length_m`, stick-up `stick_up_m`.
inline PileAnalysisSpec single_section_pile(double length_m, double stick_up_m, double diameter_m,
                                            double ei_Nm2, int elements) {
  PileAnalysisSpec s;
  s.pile.stick_up_m = stick_up_m;
  SectionSpec sec;
  sec.length_m = length_m;
  sec.diameter_m = diameter_m;
  sec.bending_stiffness_Nm2 = ei_Nm2;
  s.pile.sections = {sec};
  s.pile.elements = elements;
  // Closed-form (linear) checks scale freely: no deflection limit.
  s.solver.max_deflection_m = std::numeric_limits<double>::infinity();
  return s;
}

/// One force-controlled step to (H, M).
inline void one_force_step(PileAnalysisSpec* s, double shear_N, double moment_Nm) {
  s->loading = LoadingSpec{};
  s->loading.control = ControlKind::kForce;
  s->loading.head_shear_N = {shear_N};
  s->loading.head_moment_Nm = {moment_Nm};
}

}  // namespace dembeam::beam::test
