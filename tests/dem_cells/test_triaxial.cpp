// Triaxial cell (seed §2.2) on a small specimen: isotropic consolidation reaches the target,
// the compression records a deviator, and the Eq 2 exponent fit reproduces the seed's a.
#include <catch2/catch.hpp>

#include <cmath>
#include <utility>

#include <Eigen/Dense>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "dem/cells/cell_common.hpp"
#include "dem/cells/triaxial_cell.hpp"

using namespace dembeam::dem;

namespace {
TriaxialSpec small_triaxial() {
  TriaxialSpec s;
  s.gravel = named_gravel("126");
  s.grain_multiplier = 1.0;
  s.size_m = 0.1;  // ≈ 7 mean diameters: a few hundred grains
  s.confining_Pa = {50e3};
  s.max_axial_strain = 0.02;
  s.samples = 20;
  s.packing.stages = 8;
  s.packing.steps_per_stage = 200;
  return s;
}
}  // namespace

TEST_CASE("triaxial: isotropic consolidation reaches the target stress", "[cells][triaxial]") {
  TriaxialSpec s = small_triaxial();
  const TriaxialPacking pk = make_triaxial_packing(s, 3);
  TriaxialResult r = run_triaxial(s, pk, 0, s.kn_at(0), s.gravel.friction);
  REQUIRE(r.step.ok());
  REQUIRE(r.consolidated);
  REQUIRE(!r.rows.empty());
  const TriaxialRow& r0 = r.rows.front();  // state at the end of consolidation
  INFO("grains " << r.particles << ", sigma1 " << r0.sigma1_Pa << ", sigma3 " << r0.sigma3_Pa
                 << ", porosity " << r.porosity_consolidated);
  // the servo criterion: every wall within stress_tolerance of σ3
  const double tol = s.consolidation.stress_tolerance;
  CHECK(std::fabs(r0.sigma1_Pa / 50e3 - 1.0) < tol);
  CHECK(std::fabs(r0.sigma3_Pa / 50e3 - 1.0) < tol);
  CHECK(std::fabs(r0.deviator_Pa) < 2.0 * tol * 50e3);
  // the compression mobilises a deviator and the axial strain reaches the requested end
  CHECK(r.rows.back().axial_strain == Approx(s.max_axial_strain).epsilon(0.02));
  CHECK(r.peak_deviator_Pa > 0.2 * 50e3);
  CHECK(r.initial_modulus_Pa > 0.0);
  // porosity of a random packing of near-monosized frictional spheres (wall-affected here)
  CHECK(r.porosity_consolidated > 0.33);
  CHECK(r.porosity_consolidated < 0.50);
}

TEST_CASE("triaxial: Eq 2 exponent fit reproduces the seed's a from Table 1", "[cells][triaxial]") {
  double k0 = 0;
  // soil 126: 4e5 at 50 kPa, 1e6 at 100 kPa: a = ln 2.5 / ln 2 = 1.3219 (seed: 1.33)
  CHECK(fit_eq2_exponent({50e3, 100e3}, {4e5, 1e6}, &k0) == Approx(std::log(2.5) / std::log(2.0)).epsilon(1e-12));
  CHECK(k0 == Approx(1e6).epsilon(1e-12));
  // soil 532 50→100 kPa: ln(1.4/0.6)/ln 2 = 1.2224 (seed: 1.23)
  CHECK(fit_eq2_exponent({50e3, 100e3}, {6e5, 1.4e6}, nullptr) == Approx(1.2224).epsilon(1e-4));
}

TEST_CASE("triaxial: rolling resistance raises the peak strength of the same packing and the calibration moves μ_r towards a target angle",
          "[cells][triaxial]") {
  // The spheres' weakness is their free rolling: on one packing and kn, a rolling resistance
  // μ_r = 0.3 must raise q_peak (the assembly can no longer shear by rolling alone), and the
  // calibration with adjust = rolling_friction must end nearer its target than it started.
  TriaxialSpec s = small_triaxial();
  const TriaxialPacking pk = make_triaxial_packing(s, 3);
  const TriaxialResult free = run_triaxial(s, pk, 0, s.kn_at(0), s.gravel.friction);
  TriaxialSpec sr = s;
  sr.gravel.rolling_friction = 0.3;
  const TriaxialResult roll = run_triaxial(sr, pk, 0, s.kn_at(0), s.gravel.friction);
  REQUIRE(free.step.ok());
  REQUIRE(roll.step.ok());
  INFO("phi_peak free " << free.peak_friction_angle_deg << " deg, mu_r 0.3 " << roll.peak_friction_angle_deg);
  CHECK(roll.peak_deviator_Pa > 1.1 * free.peak_deviator_Pa);
  // peak_deviator_of_angle inverts the reported angle: φ = asin(q / (q + 2σ3)) at σ1 = σ3 + q
  CHECK(peak_deviator_of_angle(50e3, 30.0) == Approx(2 * 50e3 * 0.5 / 0.5).epsilon(1e-12));
  const double target_phi = 0.5 * (free.peak_friction_angle_deg + roll.peak_friction_angle_deg);
  CalibrationControl c;
  c.adjust = StrengthParameter::kRollingFriction;
  c.max_iterations = 3;
  c.tolerance = 0.03;
  c.rolling_start = 0.02;
  const CalibrationTarget tg{50e3, free.initial_modulus_Pa, peak_deviator_of_angle(50e3, target_phi)};
  const CalibrationResult cal = calibrate_triaxial(s, pk, {tg}, c);
  REQUIRE(cal.points.size() == 1);
  const CalibrationPoint& p = cal.points[0];
  INFO("target phi " << target_phi << ", mu_r " << p.rolling_friction << ", residuals E " << p.modulus_residual
                     << " q " << p.peak_residual << ", iterations " << p.iterations);
  REQUIRE(p.history.size() >= 2);
  const double q_first = p.history.front()[4], q_last = p.history.back()[4];
  CHECK(std::fabs(q_last - tg.peak_deviator_Pa) < std::fabs(q_first - tg.peak_deviator_Pa));
  CHECK(p.friction == s.gravel.friction);  // f kept: only μ_r (and kn) move
  // the target lies between μ_r = 0 and 0.3, and so does the calibrated value (q_peak rises
  // with μ_r); the residuals reported are those of the last test
  CHECK(p.rolling_friction > 0.0);
  CHECK(p.rolling_friction < 0.3);
  CHECK(p.peak_residual == Approx(q_last / tg.peak_deviator_Pa - 1.0).epsilon(1e-12));
  if (p.converged) CHECK(std::fabs(p.peak_residual) < c.tolerance);
}

TEST_CASE("triaxial calibration round trip: (kn, f, μ_r) of a forward run are found again from its E and φ_peak",
          "[cells][triaxial][calibration]") {
  // A forward test at known grain parameters gives (E*, q*). The calibration, started from
  // kn × 1.8 and μ_r = 0.05, must meet both within its tolerance and so land on the known
  // parameters to first order. The bounds come from the calibration's own tests, fitted as
  // ln E = a + α ln kn + b μ_r (α = 1 for a fixed elastic fabric) and q = c + s μ_r + t ln kn:
  //   α |ln(kn/kn*)| ≤ |e_E| + |b| |Δμ_r| + 3 rms_E,   s |Δμ_r| ≤ |e_q| q* + |t| |ln(kn/kn*)| + 3 rms_q.
  TriaxialSpec s = small_triaxial();
  s.gravel.friction = 0.5;
  s.max_axial_strain = 0.03;
  s.samples = 30;
  const TriaxialPacking pk = make_triaxial_packing(s, 5);
  const double kn_true = s.kn_at(0), mr_true = 0.15;
  TriaxialSpec sf = s;
  sf.gravel.rolling_friction = mr_true;
  const TriaxialResult fwd = run_triaxial(sf, pk, 0, kn_true, 0.5);
  REQUIRE(fwd.step.ok());
  REQUIRE(fwd.initial_modulus_Pa > 0);
  CalibrationControl c;
  c.adjust = StrengthParameter::kRollingFriction;
  c.rolling_start = 0.05;
  c.kn_start_N_m = 1.8 * kn_true;
  c.tolerance = 0.02;
  c.max_iterations = 8;
  const CalibrationTarget tg{50e3, fwd.initial_modulus_Pa, fwd.peak_deviator_Pa};
  const CalibrationResult cal = calibrate_triaxial(s, pk, {tg}, c);
  REQUIRE(cal.points.size() == 1);
  const CalibrationPoint& p = cal.points[0];
  INFO("forward: E " << fwd.initial_modulus_Pa << " Pa, phi " << fwd.peak_friction_angle_deg << " deg; found kn "
                     << p.kn_N_m << " (true " << kn_true << "), mu_r " << p.rolling_friction << " (true " << mr_true
                     << "), dq/dmu_r " << p.peak_slope << " Pa, residuals E " << p.modulus_residual << " q "
                     << p.peak_residual << ", " << p.iterations << " tests");
  REQUIRE(p.outcome == CalibrationOutcome::kConverged);
  CHECK(p.converged);
  CHECK(std::fabs(p.modulus_residual) < c.tolerance);
  CHECK(std::fabs(p.peak_residual) < c.tolerance);
  CHECK(p.friction == 0.5);  // f kept: only μ_r and kn move
  REQUIRE(p.peak_slope > 0);  // q_peak rises with μ_r
  // least squares over the history rows (kn, f, μ_r, E, q, φ)
  const std::size_t n = p.history.size();
  REQUIRE(n >= 4);
  Eigen::MatrixXd A1(n, 3), A2(n, 3);
  Eigen::VectorXd y1(n), y2(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& h = p.history[k];
    A1.row(k) << 1.0, std::log(h[0]), h[2];
    y1[k] = std::log(h[3]);
    A2.row(k) << 1.0, h[2], std::log(h[0]);
    y2[k] = h[4];
  }
  const Eigen::VectorXd c1 = A1.colPivHouseholderQr().solve(y1), c2 = A2.colPivHouseholderQr().solve(y2);
  // the residual standard error of each fit: n − 3 degrees of freedom (3 fitted coefficients)
  const double dof = static_cast<double>(n) - 3.0;
  const double rms_e = std::sqrt((A1 * c1 - y1).squaredNorm() / dof), rms_q = std::sqrt((A2 * c2 - y2).squaredNorm() / dof);
  const double alpha = c1[1], b = c1[2], slope = c2[1], t = c2[2];
  REQUIRE(slope > 0);
  REQUIRE(alpha > 0);
  const double dmu = std::fabs(p.rolling_friction - mr_true), dlnk = std::fabs(std::log(p.kn_N_m / kn_true));
  INFO("fits: d ln E/d ln kn " << alpha << ", d ln E/d mu_r " << b << " (rms " << rms_e << "), dq/d mu_r " << slope << ", dq/d ln kn " << t
                                  << " (rms " << rms_q << " Pa)");
  CHECK(alpha * dlnk <= std::fabs(p.modulus_residual) + std::fabs(b) * dmu + 3.0 * rms_e);
  CHECK(dmu <= (std::fabs(p.peak_residual) * tg.peak_deviator_Pa + std::fabs(t) * dlnk + 3.0 * rms_q) / slope);
  // the history's last row is the reported test
  CHECK(p.history.back()[4] == p.last.peak_deviator_Pa);
  CHECK(p.history.back()[5] == p.last.peak_friction_angle_deg);

  // a target beyond the strongest grains allowed is reported out of reach, with the φ_peak at
  // the bound (here f ≤ 0.6, μ_r ≤ 0.2 on the ray of f = 0.5, μ_r = 0.15: f hits 0.6 first)
  CalibrationControl r = c;
  r.adjust = StrengthParameter::kFrictionAndRolling;
  r.friction_start = 0.5;
  r.rolling_start = 0.15;
  r.friction_max = 0.6;
  r.rolling_max = 0.2;
  r.kn_start_N_m = kn_true;
  r.tolerance = 0.05;
  r.max_iterations = 3;
  const CalibrationTarget far{50e3, fwd.initial_modulus_Pa, peak_deviator_of_angle(50e3, 70.0)};
  const CalibrationPoint q = calibrate_triaxial(s, pk, {far}, r).points.at(0);
  INFO("out of reach: phi at the bound " << q.reach_phi_deg << " deg, f " << q.friction << ", mu_r "
                                         << q.rolling_friction << ", " << q.iterations << " tests");
  CHECK(q.outcome == CalibrationOutcome::kAboveReach);
  CHECK(!q.converged);
  CHECK(q.friction == Approx(0.6).epsilon(1e-12));
  CHECK(q.rolling_friction == Approx(0.15 * 0.6 / 0.5).epsilon(1e-12));  // on the ray
  CHECK(q.reach_phi_deg == q.last.peak_friction_angle_deg);
  CHECK(q.reach_phi_deg < 70.0);
  CHECK(q.reach_phi_deg > fwd.peak_friction_angle_deg);  // stronger grains than the forward run
}

TEST_CASE("triaxial: E_50 is half the peak over the interpolated strain at half the peak", "[cells][triaxial]") {
  TriaxialResult r;
  r.peak_deviator_Pa = 100.0;
  for (auto [e, q] : {std::pair{0.0, 0.0}, {0.001, 30.0}, {0.002, 70.0}, {0.004, 100.0}, {0.006, 90.0}}) {
    TriaxialRow row;
    row.axial_strain = e;
    row.deviator_Pa = q;
    r.rows.push_back(row);
  }
  // q = 50 between 0.001 (30) and 0.002 (70): ε_50 = 0.0015, E_50 = 50 / 0.0015
  CHECK(secant_modulus_50(r) == Approx(50.0 / 0.0015).epsilon(1e-12));
  CHECK(modulus_of(r, ModulusMeasure::kSecant50) == secant_modulus_50(r));
  r.initial_modulus_Pa = 7.0;
  CHECK(modulus_of(r, ModulusMeasure::kInitial) == 7.0);
  TriaxialResult none;
  CHECK(secant_modulus_50(none) == 0.0);
}

namespace {
long g_tri_polls = 0, g_tri_stop_at = -1;
bool tri_stop_hook() { return ++g_tri_polls == g_tri_stop_at; }
}  // namespace

TEST_CASE("the stop hook is polled inside a triaxial shearing (every 200 steps), a rerun from the packing is the uninterrupted test",
          "[cells][triaxial][interrupt]") {
  TriaxialSpec s = small_triaxial();
  const TriaxialPacking pk = make_triaxial_packing(s, 3);
  // the uninterrupted test, its polls counted (consolidation, then the shearing)
  g_tri_polls = 0, g_tri_stop_at = -1;
  set_preparation_stop_hook(&tri_stop_hook);
  const TriaxialResult full = run_triaxial(s, pk, 0, s.kn_at(0), s.gravel.friction);
  const long total = g_tri_polls;
  REQUIRE(full.step.ok());
  REQUIRE(total > 2);
  // a stop at the last poll: inside the shearing, before its last piece of at most 200 steps
  g_tri_polls = 0, g_tri_stop_at = total;
  std::string what;
  try {
    run_triaxial(s, pk, 0, s.kn_at(0), s.gravel.friction);
  } catch (const dembeam::UserError& e) {
    CHECK(e.exit_code() == dembeam::exit_code::kInterrupted);
    what = e.what();
  }
  set_preparation_stop_hook(nullptr);
  INFO(what);
  CHECK(what.find("triaxial shearing") != std::string::npos);
  const std::size_t at = what.find("at step ");
  REQUIRE(at != std::string::npos);
  const long step = std::stol(what.substr(at + 8));
  CHECK(step < full.steps);
  CHECK(step >= full.steps - 200);
  // --resume redoes an interrupted test from the saved packing: the same test, bit for bit
  const TriaxialResult again = run_triaxial(s, pk, 0, s.kn_at(0), s.gravel.friction);
  REQUIRE(again.rows.size() == full.rows.size());
  for (std::size_t i = 0; i < full.rows.size(); ++i) {
    CHECK(again.rows[i].axial_strain == full.rows[i].axial_strain);
    CHECK(again.rows[i].deviator_Pa == full.rows[i].deviator_Pa);
  }
  CHECK(again.peak_deviator_Pa == full.peak_deviator_Pa);
}

TEST_CASE("triaxial packing: every packing stage runs at kPackingDtFactor, the spec's dt_factor is not the packing's",
          "[cells][triaxial][packing]") {
  // the porosity search's compactions and the growth take the one packing dt factor, as the
  // pile-segment cell's do: a triaxial spec that differs only in dt_factor packs the same bits
  TriaxialSpec a = small_triaxial();
  TriaxialSpec b = a;
  b.dt_factor = 0.5;
  REQUIRE(a.packing.friction < 0);  // the porosity search (automatic control)
  const TriaxialPacking pa = make_triaxial_packing(a, 3);
  const TriaxialPacking pb = make_triaxial_packing(b, 3);
  REQUIRE(pa.x.cols() > 0);
  CHECK(pa.steps == pb.steps);
  CHECK(pa.x == pb.x);
  CHECK(pa.r == pb.r);
  CHECK(pa.porosity == pb.porosity);
}
