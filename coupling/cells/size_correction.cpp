#include "coupling/cells/size_correction.hpp"

#include "beam/py/gravel_fitted.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"

namespace dembeam::coupling {

std::string to_string(SizeCorrectionLaw law) { return law == SizeCorrectionLaw::kEq3 ? "eq3" : "none"; }

SizeCorrection size_correction(SizeCorrectionLaw law, const dem::GravelSpec& gravel, double s) {
  SizeCorrection c;
  c.law = law;
  if (law == SizeCorrectionLaw::kNone || s == 1.0) return c;  // a = b = 1: the identity
  using G = beam::py::GravelPy::Gradation;
  G g;
  if (gravel.name == "126") g = G::kHomogeneous;
  else if (gravel.name == "532") g = G::kInhomogeneous;
  else
    throw UserError("size_correction = \"eq3\" needs gravel 126 or 532 (Eq 3 is fitted to their gradations), not \"" +
                        gravel.name + "\"",
                    exit_code::kBadInput);
  const double d_mm = 0.5 * (gravel.d_min + gravel.d_max) * 1e3;  // A3: the mean sieve size
  const beam::py::GravelBetaMu t = beam::py::gravel_beta_mu_eq3(d_mm, g);
  const beam::py::GravelBetaMu cg = beam::py::gravel_beta_mu_eq3(s * d_mm, g);
  c.a = t.beta / cg.beta;
  c.b = t.mu / cg.mu;
  return c;
}

namespace {

class SizeCorrectedCell final : public LateralCell {
 public:
  SizeCorrectedCell(std::unique_ptr<LateralCell> inner, SizeCorrection c) : in_(std::move(inner)), c_(c) {}
  CellResponse move_to(double y) override {
    CellResponse r = in_->move_to(c_.cell_y(y));
    r.y_m = c_.true_y(r.y_m);
    r.p_N_m = c_.true_p(r.p_N_m);
    return r;
  }
  double y_m() const override { return c_.true_y(in_->y_m()); }
  double p_N_m() const override { return c_.true_p(in_->p_N_m()); }
  std::string checkpoint() const override { return in_->checkpoint(); }
  void restore(const std::string& blob) override { in_->restore(blob); }
  double depth_m() const override { return in_->depth_m(); }
  double diameter_m() const override { return in_->diameter_m(); }
  double vertical_stress_Pa() const override { return in_->vertical_stress_Pa(); }
  double initial_stiffness_estimate() const override { return c_.a * in_->initial_stiffness_estimate(); }
  CellMonitors monitors() const override {
    CellMonitors m = in_->monitors();
    m.p0_N_m = c_.true_p(m.p0_N_m), m.p0_noise_N_m = c_.true_p(m.p0_noise_N_m);
    return m;
  }
  void set_threads(int threads) override { in_->set_threads(threads); }
  std::string name() const override { return in_->name() + "_size_corrected"; }
  LateralCell& inner() const { return *in_; }

 private:
  std::unique_ptr<LateralCell> in_;
  SizeCorrection c_;
};

}  // namespace

LateralCell& uncorrected(LateralCell& cell) {
  if (auto* w = dynamic_cast<SizeCorrectedCell*>(&cell)) return w->inner();
  return cell;
}
const LateralCell& uncorrected(const LateralCell& cell) {
  if (const auto* w = dynamic_cast<const SizeCorrectedCell*>(&cell)) return w->inner();
  return cell;
}

std::unique_ptr<LateralCell> size_corrected(std::unique_ptr<LateralCell> inner, const SizeCorrection& c) {
  if (c.identity()) return inner;
  return std::make_unique<SizeCorrectedCell>(std::move(inner), c);
}

}  // namespace dembeam::coupling
