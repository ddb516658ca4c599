// Pile-segment cell (seed §3.1) on small cells: servo stress state, the pile consolidated at
// zero net lateral force (p0 bounded by the servo, removed from p, near zero over seeds),
// mirror symmetry of the push, bit-identical resume.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "dem/cells/cell_common.hpp"
#include "dem/cells/pile_segment_cell.hpp"

using namespace dembeam::dem;

namespace {

/// How often `what` occurs in `text`.
int occurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

/// One shared small packing (the expensive part), built once per test process.
const CellPacking& small_packing() {
  static const CellPacking p = [] {
    PileCellSpec s = PileSegmentCell::small_spec("126");
    s.spatial_sort = false;  // slot order = packing order (exact mirror test)
    return PileSegmentCell::make_packing(s, 7);
  }();
  return p;
}

PileCellSpec small_spec_depth(double depth) {
  PileCellSpec s = PileSegmentCell::small_spec("126");
  s.spatial_sort = false;
  s.depth_m = depth;
  return s;
}

}  // namespace

TEST_CASE("small cell: packing and servo stress state at depth", "[cells][pile]") {
  const CellPacking& pk = small_packing();
  INFO("grains " << pk.r.size() << ", porosity " << pk.porosity << ", steps " << pk.steps
                 << ", wall " << pk.wall_s << " s");
  REQUIRE(pk.converged);
  CHECK(pk.r.size() > 300);
  PileCellSpec s = small_spec_depth(2.0);
  PileSegmentCell cell = PileSegmentCell::from_packing(s, pk);
  const ConsolidationReport& c = cell.consolidation();
  REQUIRE(c.converged);
  const CellMonitors m = cell.monitors();
  // The servo stops when every wall is within stress_tolerance of its target; after the lateral
  // walls are fixed the state can only drift by the relaxation left (ufr < 5e-3), so the same
  // tolerance plus 1 % holds.
  const double tol = s.consolidation.stress_tolerance + 0.01;
  INFO("sigma_top " << m.sigma_top_Pa << " target " << s.vertical_stress_Pa() << " K0 "
                    << m.k0_measured << " porosity " << m.porosity << " kn " << m.kn_N_m);
  CHECK(std::fabs(m.sigma_top_Pa / s.vertical_stress_Pa() - 1.0) < tol);
  CHECK(std::fabs(m.sigma_front_Pa / (s.k0 * s.vertical_stress_Pa()) - 1.0) < tol);
  CHECK(std::fabs(m.sigma_side_Pa / (s.k0 * s.vertical_stress_Pa()) - 1.0) < tol);
  // No gravity: the vertical forces on all walls and the (frictional) pile balance; the
  // residual is the unbalanced force left, bounded by the ufr criterion × the contact forces
  // (≤ 1 % of the top-wall load here).
  const Engine& e = cell.engine();
  double fz = e.pile().force[2];
  for (const PlaneWall& w : e.planes()) fz += w.force[2];
  const double ftop = std::fabs(e.planes()[1].force[2]);
  INFO("vertical imbalance " << fz << " N of " << ftop << " N; pile carries " << e.pile().force[2]);
  CHECK(std::fabs(fz) < 0.01 * ftop);
  // Eq 2 stiffness at p = (1 + 2 K0) σ_v / 3
  CHECK(m.kn_N_m == Approx(s.gravel.stiffness_at(s.mean_stress_Pa(), s.grain_multiplier)).epsilon(1e-12));
  CHECK(m.kn_N_m == Approx(s.grain_multiplier * s.gravel.stiffness_at(s.mean_stress_Pa())).epsilon(1e-12));
}

TEST_CASE("small cell: stiffness_stress_Pa fixes Eq 2's stress for every depth", "[cells][pile]") {
  // a cell at 1 m and one at 3 m with the stiffness of a 20 kPa mean stress: the same kn, Eq 2
  // at 20 kPa (not at their own depths' mean stresses), and the consolidation targets of their
  // own depths
  for (double depth : {1.0, 3.0}) {
    PileCellSpec s = small_spec_depth(depth);
    s.stiffness_stress_Pa = 20e3;
    REQUIRE(s.validate().empty());
    REQUIRE(s.mean_stress_Pa() != Approx(20e3).epsilon(0.05));
    const PileSegmentCell cell = PileSegmentCell::from_packing(s, small_packing());
    const CellMonitors m = cell.monitors();
    CHECK(m.kn_N_m == Approx(s.gravel.stiffness_at(20e3, s.grain_multiplier)).epsilon(1e-12));
    CHECK(m.sigma_v_target_Pa == s.vertical_stress_Pa());
  }
  PileCellSpec bad = small_spec_depth(1.0);
  bad.stiffness_stress_Pa = -1.0;
  const std::vector<dembeam::Problem> pr = bad.validate();
  REQUIRE(pr.size() == 1);
  CHECK(pr[0].key == "cell.stiffness_stress_Pa");
}

TEST_CASE("small cell: the pile consolidates at zero net lateral force and p0 is removed from p",
          "[cells][pile]") {
  PileCellSpec s = small_spec_depth(2.0);
  PileSegmentCell cell = PileSegmentCell::from_packing(s, small_packing());
  REQUIRE(cell.consolidation().converged);
  const CellMonitors m = cell.monitors();
  // The servo consolidation stops only when |F_x| < tol · K0 σ_v D h_spec, tol the stress
  // tolerance under the energy criterion (ConsolidationCriterion), and p0 is that force per
  // metre of the current height.
  REQUIRE(s.consolidation.criterion == ConsolidationCriterion::kEnergy);
  const double tol = s.consolidation.stress_tolerance;
  const double bound = tol * s.k0 * s.vertical_stress_Pa() * s.pile_diameter_m * s.height_m / m.height_m;
  INFO("p0 " << cell.p0_N_m() << " N/m, bound " << bound << ", sigma_p " << cell.p0_noise_N_m()
             << " N/m, contacts " << m.pile_contacts << ", pile at x = "
             << cell.engine().pile().centre[0]);
  REQUIRE(m.pile_contacts >= 8);
  CHECK(std::fabs(cell.p0_N_m()) <= bound);
  CHECK(cell.consolidation().pile_force_error < tol);
  CHECK(cell.p_N_m() == cell.p_raw_N_m() - cell.p0_N_m());
  CHECK(cell.y_m() == 0.0);  // y = 0 is where the pile came to rest
  // The same packing with the pile held at the centre locks in a force far above that bound
  // (the soil in front, 0.3 m, and behind, 0.15 m, is compressed unequally by the walls).
  PileCellSpec held = s;
  held.pile_servo = false;
  PileSegmentCell h = PileSegmentCell::from_packing(held, small_packing());
  INFO("held pile: p0 " << h.p0_N_m() << " N/m");
  CHECK(std::fabs(h.p0_N_m()) > 4.0 * bound);
  CHECK(h.engine().pile().centre[0] == 0.0);
  // a push mobilises a resistance well above both the bound and the noise of p0
  PushControl ctrl;
  ctrl.relax = false;
  PushReport r = cell.push_to(0.1 * s.pile_diameter_m, ctrl);
  REQUIRE(r.ok());
  INFO("p(D/10) " << r.p_N_m << " N/m, I " << r.inertial_number);
  CHECK(r.p_N_m > 4.0 * cell.p0_noise_N_m());
  CHECK(r.p_N_m > 20.0 * bound);
  CHECK(r.p_N_m == cell.p_N_m());
}

TEST_CASE("small cell: the energy consolidation stops at the first check that meets it, near the long one",
          "[cells][pile]") {
  PileCellSpec s = small_spec_depth(2.0);
  const ConsolidationControl& cc = s.consolidation;
  REQUIRE(cc.criterion == ConsolidationCriterion::kEnergy);
  PileSegmentCell a = PileSegmentCell::from_packing(s, small_packing());
  const ConsolidationReport& c = a.consolidation();
  REQUIRE(c.converged);
  // the stop state meets the criterion: walls and pile within the stress tolerance, and the
  // kinetic energy (recomputed here from the engine) below its share of the elastic energy
  INFO("steps " << c.steps << ", stress error " << c.stress_error << ", pile " << c.pile_force_error
                << ", kinetic/elastic " << c.kinetic_energy_ratio);
  CHECK(c.stress_error < cc.stress_tolerance);
  CHECK(c.pile_force_error < cc.stress_tolerance);
  const Monitors em = a.engine().monitors();
  CHECK((em.kinetic_energy + em.rotational_energy) / em.elastic_energy == c.kinetic_energy_ratio);
  CHECK(c.kinetic_energy_ratio < cc.kinetic_energy_ratio);
  CHECK(c.steps % cc.check_every == 0);
  // ... and it stops as soon as met: one check earlier it was not
  PileCellSpec early = s;
  early.consolidation.max_steps = c.steps - cc.check_every;
  const PileSegmentCell e = PileSegmentCell::from_packing(early, small_packing());
  CHECK_FALSE(e.consolidation().converged);
  CHECK(e.consolidation().steps == c.steps - cc.check_every);
  // Against the long consolidation (static equilibrium held 3 checks, pile within 5e-3): both
  // stop with every wall within the stress tolerance δ of the same target, so their wall
  // stresses differ by at most 2δ; the push from either state then differs by the stress
  // level (2δ of p) and by the two residuals p0, each bounded by its pile tolerance
  // (δ and 5e-3 of K0 σ_v D h / h).
  PileCellSpec longer = s;
  longer.consolidation.criterion = ConsolidationCriterion::kEquilibrium;
  PileSegmentCell b = PileSegmentCell::from_packing(longer, small_packing());
  REQUIRE(b.consolidation().converged);
  INFO("long consolidation " << b.consolidation().steps << " steps, energy " << c.steps);
  CHECK(c.steps <= b.consolidation().steps);
  const CellMonitors ma = a.monitors(), mb = b.monitors();
  const double d = cc.stress_tolerance;
  CHECK(std::fabs(ma.sigma_top_Pa - mb.sigma_top_Pa) <= 2 * d * s.vertical_stress_Pa());
  CHECK(std::fabs(ma.sigma_front_Pa - mb.sigma_front_Pa) <= 2 * d * s.k0 * s.vertical_stress_Pa());
  CHECK(std::fabs(ma.sigma_side_Pa - mb.sigma_side_Pa) <= 2 * d * s.k0 * s.vertical_stress_Pa());
  PushControl ctrl;
  ctrl.relax = false;
  const double y = 0.04 * s.pile_diameter_m;
  const PushReport ra = a.push_to(y, ctrl), rb = b.push_to(y, ctrl);
  REQUIRE(ra.ok());
  REQUIRE(rb.ok());
  const double p0_scale = s.k0 * s.vertical_stress_Pa() * s.pile_diameter_m * s.height_m / ma.height_m;
  const double allowed = 2 * d * rb.p_N_m + (d + longer.consolidation.pile_force_tolerance) * p0_scale;
  INFO("p(0.04 D): energy " << ra.p_N_m << ", long " << rb.p_N_m << " N/m, allowed difference " << allowed);
  CHECK(std::fabs(ra.p_N_m - rb.p_N_m) <= allowed);
}

TEST_CASE("small cell: the adaptive servo meets the equilibrium criterion, deterministic, and is the PFC "
          "servo bit for bit at gain_max 1",
          "[cells][pile]") {
  PileCellSpec s = small_spec_depth(2.0);
  s.consolidation.criterion = ConsolidationCriterion::kEquilibrium;
  REQUIRE(s.consolidation.servo == ConsolidationServo::kPfc);  // the default
  PileCellSpec ad = s;
  ad.consolidation.servo = ConsolidationServo::kAdaptive;
  const ConsolidationControl& cc = ad.consolidation;
  PileSegmentCell a = PileSegmentCell::from_packing(ad, small_packing());
  const ConsolidationReport& c = a.consolidation();
  REQUIRE(c.converged);
  INFO("adaptive: " << c.steps << " steps, stress error " << c.stress_error << ", ufr " << c.ufr << ", pile "
                    << c.pile_force_error);
  // the stop state meets the criterion, recomputed here from the walls and the engine
  const CellMonitors m = a.monitors();
  const double sv = s.vertical_stress_Pa();
  CHECK(std::fabs(m.sigma_top_Pa - sv) < cc.stress_tolerance * sv);
  CHECK(std::fabs(m.sigma_front_Pa - s.k0 * sv) < cc.stress_tolerance * s.k0 * sv);
  CHECK(std::fabs(m.sigma_back_Pa - s.k0 * sv) < cc.stress_tolerance * s.k0 * sv);
  CHECK(a.engine().monitors().unbalanced_force_ratio == c.ufr);
  CHECK(c.ufr < cc.ufr_tolerance);
  CHECK(c.pile_force_error < cc.pile_force_tolerance);
  // the walls' own gains are back
  for (const PlaneWall& w : a.engine().planes()) CHECK(w.servo_alpha == PlaneWall{}.servo_alpha);
  CHECK(a.engine().pile().servo_alpha == CylinderWall{}.servo_alpha);
  // not met one check earlier: the equilibrium held hold_checks checks ending at the stop
  PileCellSpec early = ad;
  early.consolidation.max_steps = c.steps - cc.check_every;
  CHECK_FALSE(PileSegmentCell::from_packing(early, small_packing()).consolidation().converged);
  // deterministic: again, and on 2 threads, the same bits
  PileCellSpec ad2 = ad;
  ad2.threads = 2;
  const PileSegmentCell b = PileSegmentCell::from_packing(ad2, small_packing());
  CHECK(b.consolidation().steps == c.steps);
  CHECK(b.engine().particles().x == a.engine().particles().x);
  CHECK(b.p0_N_m() == a.p0_N_m());
  // at gain_max = 1 the gain never leaves the walls' own: the PFC servo's state bit for bit
  PileCellSpec one = ad;
  one.consolidation.gain_max = 1.0;
  const PileSegmentCell o = PileSegmentCell::from_packing(one, small_packing());
  const PileSegmentCell p = PileSegmentCell::from_packing(s, small_packing());
  CHECK(o.consolidation().steps == p.consolidation().steps);
  CHECK(o.engine().particles().x == p.engine().particles().x);
  CHECK(o.p0_N_m() == p.p0_N_m());
  // against the PFC servo's stop: both walls within δ of one target (wall stresses within
  // 2δ), the push from either within the stress level's 2δ of p and the two residuals p0,
  // each within its pile tolerance of K0 σ_v D h / h
  INFO("PFC servo: " << p.consolidation().steps << " steps");
  REQUIRE(p.consolidation().converged);
  CHECK(c.steps <= p.consolidation().steps);
  const CellMonitors mp = p.monitors();
  const double d = cc.stress_tolerance;
  CHECK(std::fabs(m.sigma_top_Pa - mp.sigma_top_Pa) <= 2 * d * sv);
  CHECK(std::fabs(m.sigma_side_Pa - mp.sigma_side_Pa) <= 2 * d * s.k0 * sv);
  PileSegmentCell pc = PileSegmentCell::from_packing(s, small_packing());
  PushControl ctrl;
  ctrl.relax = false;
  const double y = 0.04 * s.pile_diameter_m;
  const PushReport ra = a.push_to(y, ctrl), rp = pc.push_to(y, ctrl);
  REQUIRE(ra.ok());
  REQUIRE(rp.ok());
  const double p0_scale = s.k0 * sv * s.pile_diameter_m * s.height_m / m.height_m;
  const double allowed = 2 * d * rp.p_N_m + 2 * cc.pile_force_tolerance * p0_scale;
  INFO("p(0.04 D): adaptive " << ra.p_N_m << ", PFC " << rp.p_N_m << " N/m, allowed difference " << allowed);
  CHECK(std::fabs(ra.p_N_m - rp.p_N_m) <= allowed);
}

TEST_CASE("small cells over three packing seeds: mean p0 below 2 % of p(0.04 D)", "[cells][pile]") {
  // The criterion for no locked-in force: over packing seeds the residual p0 averages
  // to (nearly) zero, far below the resistance at a small displacement y = 0.04 D.
  PileCellSpec s = small_spec_depth(2.0);
  double p0_sum = 0.0, p_sum = 0.0;
  const int seeds = 3;
  for (int seed = 1; seed <= seeds; ++seed) {
    const CellPacking pk = PileSegmentCell::make_packing(s, static_cast<std::uint64_t>(10 + seed));
    PileSegmentCell cell = PileSegmentCell::from_packing(s, pk);
    REQUIRE(cell.consolidation().converged);
    PushControl ctrl;
    const PushReport r = cell.push_to(0.04 * s.pile_diameter_m, ctrl);
    REQUIRE(r.ok());
    INFO("seed " << seed << ": p0 " << cell.p0_N_m() << " N/m, p(0.04 D) " << r.p_N_m);
    CHECK(r.p_N_m > 0.0);
    p0_sum += cell.p0_N_m();
    p_sum += r.p_N_m;
  }
  INFO("mean p0 " << p0_sum / seeds << " N/m, mean p(0.04 D) " << p_sum / seeds << " N/m");
  CHECK(std::fabs(p0_sum / seeds) < 0.02 * (p_sum / seeds));
}

TEST_CASE("small cell: the mirrored push gives the mirrored curve", "[cells][pile]") {
  // Mirror in x (front at −x, push −x) and in y: the engine's arithmetic is sign-symmetric and
  // the slot order is kept (spatial sort off), so the curves agree to the last bit.
  PileCellSpec s = small_spec_depth(1.0);
  PileSegmentCell a = PileSegmentCell::from_packing(s, small_packing());
  PileCellSpec sx = s;
  sx.push_sign = -1;
  PileSegmentCell bx = PileSegmentCell::from_packing(sx, mirror_packing(small_packing(), 0));
  PileSegmentCell by = PileSegmentCell::from_packing(s, mirror_packing(small_packing(), 1));
  PushControl ctrl;
  ctrl.relax = false;
  for (int k = 1; k <= 4; ++k) {
    const double y = 0.004 * k;
    PushReport ra = a.push_to(y, ctrl), rb = bx.push_to(y, ctrl), rc = by.push_to(y, ctrl);
    REQUIRE(ra.ok());
    REQUIRE(rb.ok());
    REQUIRE(rc.ok());
    CHECK(rb.p_N_m == ra.p_N_m);
    CHECK(rc.p_N_m == ra.p_N_m);
    CHECK(by.monitors().pile_force_y_N == -a.monitors().pile_force_y_N);
    CHECK(bx.monitors().pile_force_x_N == -a.monitors().pile_force_x_N);
  }
  CHECK(a.p_N_m() > 0.0);
}

TEST_CASE("small cell: a resumed push equals an uninterrupted one", "[cells][pile]") {
  PileCellSpec s = small_spec_depth(1.0);
  s.spatial_sort = true;
  PileSegmentCell a = PileSegmentCell::from_packing(s, small_packing());
  PushControl ctrl;  // with relaxation: the whole push_to path
  REQUIRE(a.push_to(0.004, ctrl).ok());
  const std::string snap = a.checkpoint();
  std::vector<double> pa;
  for (int k = 2; k <= 4; ++k) pa.push_back(a.push_to(0.004 * k, ctrl).p_N_m);
  // a different cell object (different consolidation history) restored from the blob
  PileCellSpec s2 = s;
  s2.depth_m = 3.0;
  PileSegmentCell b = PileSegmentCell::from_packing(s, small_packing());
  b.restore(snap);
  for (int k = 2; k <= 4; ++k) CHECK(b.push_to(0.004 * k, ctrl).p_N_m == pa[static_cast<std::size_t>(k - 2)]);
  // the whole grain state agrees bit for bit (the blobs themselves are not compared: the
  // engine writes raw structs, whose padding bytes are unspecified)
  const ParticleStore& pa_ = a.engine().particles();
  const ParticleStore& pb_ = b.engine().particles();
  CHECK((pa_.x.array() == pb_.x.array()).all());
  CHECK((pa_.v.array() == pb_.v.array()).all());
  CHECK((pa_.w.array() == pb_.w.array()).all());
  CHECK(a.engine().planes()[1].point[2] == b.engine().planes()[1].point[2]);
  CHECK_THROWS(b.restore(std::string("garbage")));
}

TEST_CASE("porosity control: the search brackets and meets a monotone n(x)", "[cells][packing]") {
  // synthetic n(x) = 0.40 + 0.04 x on x ∈ [−1, 1] (x < 0: less friction, denser)
  PorosityControl c;
  auto trial = [](double x) {
    PorosityTrial t;
    t.porosity = 0.40 + 0.04 * x;
    return t;
  };
  for (double target : {0.37, 0.39, 0.40, 0.415, 0.435}) {
    const PorosityControlReport r = search_compaction(target, c, trial);
    INFO(r.message);
    CHECK(r.reached);
    CHECK(std::fabs(r.porosity - target) <= c.tolerance);
    CHECK(std::fabs(r.parameter - (target - 0.40) / 0.04) <= c.tolerance / 0.04);
    CHECK(static_cast<int>(r.trials.size()) <= c.max_trials);
  }
  // too dense and too loose: not reached, the closest is the bound, the message says so
  const PorosityControlReport d = search_compaction(0.30, c, trial);
  INFO(d.message);
  CHECK_FALSE(d.reached);
  CHECK(d.porosity == Approx(0.36));
  CHECK(d.parameter == -1.0);
  CHECK(d.message.find("NOT reached") != std::string::npos);
  CHECK(d.message.find("below the densest") != std::string::npos);
  // one sentence: the target, whose porosity it is, the porosity kept, the rule, each once
  CHECK(d.message == porosity_target_missed(false, 0.30, d.porosity, d.message.substr(d.message.find("the target is"))));
  CHECK(occurrences(d.message, "NOT reached") == 1);
  CHECK(occurrences(d.message, "0.3 ") == 1);
  const PorosityControlReport l = search_compaction(0.50, c, trial);
  INFO(l.message);
  CHECK_FALSE(l.reached);
  CHECK(l.porosity == Approx(0.44));
  CHECK(l.message.find("above the loosest") != std::string::npos);
  // the knob's mapping: friction only below 0, growth porosity only above
  CHECK(c.friction_at(-0.5, 0.25) == Approx(0.125));
  CHECK(c.friction_at(0.7, 0.25) == 0.25);
  CHECK(c.generation_porosity_at(-0.3, 0.43) == Approx(0.43 + c.generation_offset));
  CHECK(c.generation_porosity_at(1.0, 0.43) == Approx(0.43 - c.prestress_offset));
}

TEST_CASE("porosity control: a small cell reaches its target porosity - one out of reach is reported",
          "[cells][packing]") {
  // The shared packing (target 0.43) and a denser target: both within the control tolerance,
  // the denser with less compaction friction (the knob's direction). The denser target is 0.42:
  // with kn ∝ s these ×2 grains overlap half as much as with the true grains' kn, and even
  // frictionless compaction stops at about 0.417 in this small cell.
  const CellPacking& a = small_packing();
  INFO(a.control.message);
  REQUIRE(a.control.active);
  CHECK(a.control.reached);
  PileCellSpec s = PileSegmentCell::small_spec("126");
  const double tol = s.packing.control.tolerance;
  CHECK(std::fabs(a.porosity - 0.43) <= tol);
  s.spatial_sort = false;
  s.porosity = 0.42;
  const CellPacking b = PileSegmentCell::make_packing(s, 7);
  INFO(b.control.message);
  CHECK(b.control.reached);
  CHECK(std::fabs(b.porosity - 0.42) <= tol);
  CHECK(b.control.parameter < a.control.parameter);
  // the measured porosity of the kept packing is the one reported (not the target)
  PileSegmentCell cell = PileSegmentCell::from_packing(small_spec_depth(1.0), a);
  // re-consolidation at 1 m (σ_v ≈ 14 kPa, packing at 10 kPa) moves it by overlaps only
  CHECK(std::fabs(cell.monitors().porosity - a.porosity) < 0.01);
  // 0.30 is below random close packing of these near-monosized spheres: not reachable
  s.porosity = 0.30;
  const CellPacking c = PileSegmentCell::make_packing(s, 7);
  INFO(c.control.message);
  CHECK_FALSE(c.control.reached);
  CHECK(c.control.message.find("NOT reached") != std::string::npos);
  CHECK(c.porosity > 0.30 + 0.03);
  // the kept packing is the closest of the trials
  for (const PorosityTrial& t : c.control.trials) CHECK(t.porosity >= c.porosity);
}

TEST_CASE("pile cell packing: every packing stage runs at kPackingDtFactor, the spec's dt_factor is not the packing's",
          "[cells][packing]") {
  // as the triaxial cell's: a spec that differs only in dt_factor packs the same bits
  PileCellSpec s = PileSegmentCell::small_spec("126");
  s.spatial_sort = false;
  s.dt_factor = 0.5;
  REQUIRE(s.packing.friction < 0);  // the porosity search (automatic control)
  const CellPacking b = PileSegmentCell::make_packing(s, 7);
  const CellPacking& a = small_packing();
  CHECK(a.steps == b.steps);
  CHECK(a.x == b.x);
  CHECK(a.r == b.r);
  CHECK(a.porosity == b.porosity);
}

TEST_CASE("small cell, half symmetry: servo state, frictionless mirror, p(0) within noise",
          "[cells][pile]") {
  PileCellSpec s = small_spec_depth(2.0);
  s.half_symmetry = true;
  const CellPacking pk = PileSegmentCell::make_packing(s, 7);
  INFO(pk.control.message);
  CHECK(pk.control.reached);
  PileSegmentCell cell = PileSegmentCell::from_packing(s, pk);
  REQUIRE(cell.consolidation().converged);
  const CellMonitors m = cell.monitors();
  const double tol = s.consolidation.stress_tolerance + 0.01;
  CHECK(std::fabs(m.sigma_top_Pa / s.vertical_stress_Pa() - 1.0) < tol);
  CHECK(std::fabs(m.sigma_front_Pa / (s.k0 * s.vertical_stress_Pa()) - 1.0) < tol);
  const Engine& e = cell.engine();
  const PlaneWall& mirror = e.planes()[static_cast<std::size_t>(plane_index(e, "mirror"))];
  // frictionless mirror: only a normal (y) force, no shear in x or z
  INFO("mirror force " << mirror.force.transpose());
  CHECK(mirror.normal_stress() > 0.0);
  CHECK(std::fabs(mirror.force[0]) <= 1e-12 * std::fabs(mirror.force[1]));
  CHECK(std::fabs(mirror.force[2]) <= 1e-12 * std::fabs(mirror.force[1]));
  // p0: the half cell's p is doubled, and so is the servo's bound on p0 (the force scale is
  // that of the half pile); the energy criterion holds the pile to the stress tolerance
  REQUIRE(s.consolidation.criterion == ConsolidationCriterion::kEnergy);
  const double bound = s.consolidation.stress_tolerance * s.k0 * s.vertical_stress_Pa() *
                       s.pile_diameter_m * s.height_m / m.height_m;
  CHECK(std::fabs(cell.p0_N_m()) <= bound);
  CHECK(cell.engine().pile().centre[1] == 0.0);  // no servo across the mirror plane
  PushControl ctrl;
  ctrl.relax = false;
  const PushReport r = cell.push_to(0.1 * s.pile_diameter_m, ctrl);
  REQUIRE(r.ok());
  CHECK(r.p_N_m > 4.0 * m.p_noise_N_m);
}

namespace {
long g_polls = 0, g_stop_after = 0;
bool stop_after_polls() { return ++g_polls > g_stop_after; }
/// Runs `f` with the preparation stop hook answering "stop" from poll number `after` + 1 on;
/// returns the message of the UserError (kInterrupted) it must throw, and the polls made.
template <class F>
std::string stopped(long after, F&& f, long* polls = nullptr) {
  g_polls = 0, g_stop_after = after;
  set_preparation_stop_hook(&stop_after_polls);
  std::string what;
  try {
    f();
  } catch (const dembeam::UserError& e) {
    CHECK(e.exit_code() == dembeam::exit_code::kInterrupted);
    what = e.what();
  }
  set_preparation_stop_hook(nullptr);
  if (polls) *polls = g_polls;
  return what;
}
}  // namespace

TEST_CASE("the stop hook is polled while grains are placed, during the growth and inside a push",
          "[cells][pile][interrupt]") {
  // placing grains (before any DEM step), then the first growth stage: each phase named
  CHECK_THAT(stopped(0, [] { PileSegmentCell::make_packing(PileSegmentCell::small_spec("126"), 7); }),
             Catch::Contains("placing grains"));
  const long grains = static_cast<long>(small_packing().r.size());
  // one poll per 256 grains while placing (plus the tries), then the growth stages
  CHECK_THAT(stopped((grains + 255) / 256, [] { PileSegmentCell::make_packing(PileSegmentCell::small_spec("126"), 7); }),
             Catch::Contains("grain growth"));
  // a push polls every 200 steps: a stop after the third poll ends it at step 400 of the push
  PileSegmentCell c = PileSegmentCell::from_packing(small_spec_depth(1.0), small_packing());
  const std::int64_t before = c.engine().counters().steps;
  PushControl ctrl;
  ctrl.relax = false;
  long polls = 0;
  const std::string what = stopped(3, [&] { c.push_to(0.01, ctrl); }, &polls);
  CHECK_THAT(what, Catch::Contains("stopped during the push at step " + std::to_string(before + 600)));
  CHECK(polls == 4);
  CHECK(c.engine().counters().steps == before + 600);
}

TEST_CASE("small cell: z_profile partitions the segment, and the wall layers are as loose as a flat wall allows",
          "[cells][pile]") {
  // The cell-height study's diagnostic and the reason for wall_zone_m. Slabs of δ = r_min / 10.
  PileCellSpec s = small_spec_depth(1.0);
  PileSegmentCell cell = PileSegmentCell::from_packing(s, small_packing());
  REQUIRE(cell.push_to(0.004, PushControl{}).ok());
  const CellMonitors m = cell.monitors();
  const double r = 0.5 * s.gravel.d_min * s.grain_multiplier;
  const int bins = static_cast<int>(std::ceil(m.height_m / (0.1 * r)));
  const std::vector<CellZSlab> z = cell.z_profile(bins);
  REQUIRE(static_cast<int>(z.size()) == bins);
  const double dz = z[0].z_hi_m - z[0].z_lo_m;
  // a partition: the slabs' p per metre averaged over the height is p, and their porosities
  // averaged are 1 − the grains' volume between the top and bottom walls over the soil's (the
  // slabs do not cut the grains at the lateral walls and the pile, which they overlap a little)
  double p = 0, n = 0;
  for (const CellZSlab& sl : z) p += sl.p_raw_N_m * dz / m.height_m, n += sl.porosity * dz / m.height_m;
  CHECK(p == Approx(cell.p_raw_N_m()).epsilon(1e-12).margin(1e-9 * std::fabs(m.pile_force_x_N)));
  CHECK(cell.p_raw_window_N_m(0.0, m.height_m) == Approx(cell.p_raw_N_m()).epsilon(1e-12));
  {
    const Engine& e = cell.engine();
    const Box b = e.domain();
    const double R = 0.5 * s.pile_diameter_m;
    const double soil = (b.hi[0] - b.lo[0]) * (b.hi[1] - b.lo[1]) * m.height_m -
                        std::numbers::pi * R * R * m.height_m;  // no mirror: the whole pile
    double solid = 0;
    for (Eigen::Index i = 0; i < e.particles().size(); ++i) {
      const double ri = e.particles().r[i], zi = e.particles().x(2, i);
      solid += 4.0 / 3.0 * std::numbers::pi * ri * ri * ri;
      for (const double c : {b.lo[2] - (zi - ri), (zi + ri) - b.hi[2]})  // caps beyond the walls
        if (c > 0) solid -= std::numbers::pi * c * c * (3 * ri - c) / 3.0;
    }
    CHECK(n == Approx(1.0 - solid / soil).epsilon(1e-10));
  }
  // Within δ of a flat wall a grain of radius R ≥ r whose centre is at R − ε (ε: its wall
  // overlap) has a section of radius a ≤ sqrt(2 R (t + ε)) at height t. Two grains reaching
  // into the layer have centres whose heights differ from R_i − R_j by |e| ≤ δ + ε, so their
  // axes are at least 2 sqrt(R_i R_j) (1 − |e| / r) apart, and the discs of radius
  // sqrt(r R_i) (1 − |e| / r) about them do not overlap: Σ π r R_i ≤ A / (1 − |e|/r)². The solid
  // fraction of the layer is therefore at most (δ + 2ε) / r / (1 − (δ + ε)/r)².
  const Engine& e = cell.engine();
  const double zb = e.domain().lo[2], zt = e.domain().hi[2];
  double eps = 0;
  for (Eigen::Index i = 0; i < e.particles().size(); ++i) {
    const double ri = e.particles().r[i], zi = e.particles().x(2, i);
    eps = std::max({eps, ri - (zi - zb), ri - (zt - zi)});
  }
  const double delta = dz;
  const double bound = 1.0 - (delta + 2 * eps) / r / std::pow(1.0 - (delta + eps) / r, 2);
  INFO("eps / r " << eps / r << ", layer bound " << bound << ", bottom " << z.front().porosity << ", top "
                  << z.back().porosity << ", middle " << z[z.size() / 2].porosity << ", segment " << m.porosity);
  CHECK(bound > m.porosity);  // geometry alone makes the wall layers looser than the segment
  CHECK(z.front().porosity >= bound);
  CHECK(z.back().porosity >= bound);
  // and so a window that leaves the walls out is denser than the segment
  PileCellSpec w = s;
  w.wall_zone_m = 0.5 * r;
  PileSegmentCell cw = PileSegmentCell::from_packing(w, small_packing());
  const auto [lo, hi] = cw.window_m();
  CHECK(lo == 0.5 * r);
  CHECK(hi == Approx(cw.monitors().height_m - 0.5 * r).epsilon(1e-15));
  CHECK(cw.monitors().porosity < m.porosity - 0.005);
  // p and p0 of the window: the force of its grains per metre of it
  CHECK(cw.p_raw_N_m() == cw.p_raw_window_N_m(lo, hi));
  CHECK(cw.p0_N_m() == Approx(cw.p_raw_N_m()).epsilon(1e-12));
}

namespace {
std::vector<PhaseCheck> g_relaxation_checks;
void record_relaxation(const PhaseCheck& c) {
  if (std::string(c.phase) == "relaxation") g_relaxation_checks.push_back(c);
}
/// The small cell's grains grown in the porosity control's growth box at x = 0 (the loose gas
/// of the search) with `ratio` as PackingControl::relax_stress_ratio: every relaxation check,
/// the engine at the end.
std::unique_ptr<Engine> grow_small_gas(double ratio, std::vector<PhaseCheck>& checks) {
  const PileCellSpec s = PileSegmentCell::small_spec("126");
  const Box region = s.box();
  Exclusion ex;
  ex.active = true;
  ex.radius = 0.5 * s.pile_diameter_m;
  const PorosityControl& pc = s.packing.control;
  const Box box = enlarged_region(region, ex, s.porosity, pc.generation_porosity_at(0.0, s.porosity) - s.porosity);
  const Gradation g{s.gravel.d_min, s.gravel.d_max, s.distribution, s.grain_multiplier};
  auto e = make_cell_engine(s.gravel, s.packing_stress_Pa, s.grain_multiplier, s.local_damping,
                            0.2 * s.gravel.d_min * s.grain_multiplier, 1, false, kGrownOverlapTolerance);
  e->add_box_walls(box, 0.0);
  e->pile().active = true;
  e->pile().radius = ex.radius;
  e->pile().centre = {0.0, 0.0, 0.5 * s.height_m};
  PackingControl pk = s.packing;
  pk.friction = s.gravel.friction;
  pk.relax_stress_ratio = ratio;
  g_relaxation_checks.clear();
  set_phase_check_observer(&record_relaxation);
  const StepReport r = grow_grains(*e, region, box, ex, g, s.porosity, pk, 7, s.packing_stress_Pa);
  set_phase_check_observer(nullptr);
  REQUIRE(r.ok());
  checks = g_relaxation_checks;
  return e;
}
}  // namespace

TEST_CASE("growth relaxation: the stress stop ends at the first check below its share of the packing stress, on the "
          "capped relaxation's path",
          "[cells][packing]") {
  const PileCellSpec s = PileSegmentCell::small_spec("126");
  const double ratio = 0.01, limit = ratio * s.packing_stress_Pa;
  std::vector<PhaseCheck> stop, capped;
  const auto e = grow_small_gas(ratio, stop);
  grow_small_gas(0.0, capped);
  REQUIRE_FALSE(stop.empty());
  INFO("stress stop after " << stop.size() << " checks (mean stress " << stop.back().mean_stress << " Pa, limit "
                            << limit << " Pa); without it " << capped.size() << " checks, ufr at the end "
                            << capped.back().ufr);
  // the stop state meets the criterion, recomputed from the engine ...
  CHECK(e->monitors().mean_stress == stop.back().mean_stress);
  CHECK(stop.back().mean_stress < limit);
  // ... and no check before met it, nor the ratio's criterion
  for (std::size_t k = 0; k + 1 < stop.size(); ++k) {
    CHECK(stop[k].mean_stress >= limit);
    CHECK(stop[k].ufr >= s.packing.relax_ufr);
  }
  // in the loose gas the unbalanced-force ratio alone relaxes longer (here to the cap), and the
  // stop only cuts that relaxation short: the same states, check by check
  CHECK(capped.size() > stop.size());
  REQUIRE(capped.size() >= stop.size());
  for (std::size_t k = 0; k < stop.size(); ++k) {
    CHECK(capped[k].mean_stress == stop[k].mean_stress);
    CHECK(capped[k].ufr == stop[k].ufr);
  }
}

TEST_CASE("growth relaxation: the packing from the stress stop has the capped relaxation's porosity and p within "
          "their noise",
          "[cells][packing]") {
  // Two packings of one seed, the growth relaxed to the stress stop and to the ratio's
  // criterion (the cap): different microstates of one procedure. Both meet the porosity
  // target; the first compaction (x = 0, the natural packing) of each lands within the
  // control's tolerance of the other's; p at 0.04 D after the consolidation at 2 m differs by
  // less than 3 sigma of the two cells' discreteness noise of p (CellMonitors::p_noise_N_m).
  PileCellSpec s = small_spec_depth(2.0);
  PileCellSpec t = s;
  t.packing.relax_stress_ratio = 0.01;
  const CellPacking a = PileSegmentCell::make_packing(s, 7), b = PileSegmentCell::make_packing(t, 7);
  REQUIRE(a.control.reached);
  REQUIRE(b.control.reached);
  REQUIRE(a.control.trials.front().parameter == 0.0);
  REQUIRE(b.control.trials.front().parameter == 0.0);
  INFO("n(0): capped " << a.control.trials.front().porosity << ", stress stop " << b.control.trials.front().porosity);
  CHECK(std::fabs(a.control.trials.front().porosity - b.control.trials.front().porosity) <= s.packing.control.tolerance);
  PileSegmentCell ca = PileSegmentCell::from_packing(s, a), cb = PileSegmentCell::from_packing(t, b);
  REQUIRE(ca.consolidation().converged);
  REQUIRE(cb.consolidation().converged);
  PushControl ctrl;
  const PushReport ra = ca.push_to(0.04 * s.pile_diameter_m, ctrl), rb = cb.push_to(0.04 * s.pile_diameter_m, ctrl);
  REQUIRE(ra.ok());
  REQUIRE(rb.ok());
  const double na = ca.monitors().p_noise_N_m, nb = cb.monitors().p_noise_N_m;
  INFO("p(0.04 D): capped " << ra.p_N_m << " (noise " << na << "), stress stop " << rb.p_N_m << " (noise " << nb
                            << ") N/m");
  CHECK(std::fabs(ra.p_N_m - rb.p_N_m) <= 3.0 * std::hypot(na, nb));
}

TEST_CASE("consolidated porosity control: the small cell consolidated at depth meets a target its first packing misses",
          "[cells][packing]") {
  // The shared packing (packed to 0.43) consolidates at 1.5 m to n_c0, looser than it was
  // packed by 1-3e-3. A consolidated target 0.005 below n_c0 (inside the reach 0.417-0.43 of
  // these grains, see above), to ±1e-3, is missed by packing to the target itself, so the
  // control re-targets the packing; the cell consolidated from the packing kept has, bit for
  // bit, the porosity the control reports, within its tolerance of the target.
  PileCellSpec s = small_spec_depth(1.5);
  const double nc0 = PileSegmentCell::from_packing(s, small_packing()).monitors().porosity;
  s.porosity = std::round((nc0 - 0.005) * 1e4) / 1e4;
  s.porosity_target.state = PorosityTargetState::kConsolidated;
  s.porosity_target.tolerance = 1e-3;
  const CellPacking pk = PileSegmentCell::make_packing(s, 7);
  const ConsolidatedPorosityReport& r = pk.consolidated_control;
  INFO("n_c0 " << nc0 << "; " << r.message);
  REQUIRE(r.active);
  CHECK(r.target == s.porosity);
  CHECK(r.depth_m == 1.5);
  REQUIRE(r.reached);
  CHECK(std::fabs(r.porosity - s.porosity) <= s.porosity_target.tolerance);
  CHECK(r.trials.size() >= 2);  // the first packing (to the target itself) misses by more than the tolerance
  CHECK(std::fabs(r.trials.front().consolidated_porosity - s.porosity) > s.porosity_target.tolerance);
  CHECK(static_cast<int>(r.trials.size()) <= s.porosity_target.max_trials);
  // the re-targeted packing is denser than the target: the consolidation of these grains loosens or compacts
  // by the first trial's packed − consolidated difference, which the second target carries
  const ConsolidatedPorosityTrial& t0 = r.trials[0];
  CHECK(r.trials[1].packing_target == Approx(t0.packed_porosity + (s.porosity - t0.consolidated_porosity)).margin(1e-15));
  const PileSegmentCell cell = PileSegmentCell::from_packing(s, pk);
  CHECK(cell.monitors().porosity == r.porosity);
  // the message names every packing; the blob keeps the report
  CHECK(r.message.find("after " + std::to_string(r.trials.size()) + " packings") != std::string::npos);
  const CellPacking back = packing_from_blob(packing_to_blob(pk));
  CHECK(back.consolidated_control.active);
  CHECK(back.consolidated_control.porosity == r.porosity);
  REQUIRE(back.consolidated_control.trials.size() == r.trials.size());
  CHECK(back.consolidated_control.trials.back().packed_porosity == r.trials.back().packed_porosity);
  CHECK(back.consolidated_control.message == r.message);
  CHECK(back.x == pk.x);
  // a consolidated 0.40 is below the densest these grains pack to (about 0.417, above): after
  // max_trials packings the status says so and the closest is kept, never claimed
  s.porosity = 0.40;
  s.porosity_target.max_trials = 2;
  const CellPacking far = PileSegmentCell::make_packing(s, 7);
  const ConsolidatedPorosityReport& f = far.consolidated_control;
  INFO(f.message);
  CHECK_FALSE(f.reached);
  CHECK(f.message.find("NOT reached") != std::string::npos);
  CHECK(occurrences(f.message, "NOT reached") == 1);
  CHECK(f.message.find("of the consolidated cell (porosity_target_state = \"consolidated\")") != std::string::npos);
  CHECK(f.trials.size() == 2);
  CHECK(f.porosity > 0.40 + 0.01);
  for (const ConsolidatedPorosityTrial& t : f.trials) CHECK(t.consolidated_porosity >= f.porosity);
  // a packing of the default state has no consolidated report, and its blob no such block
  CHECK_FALSE(small_packing().consolidated_control.active);
  CHECK_FALSE(packing_from_blob(packing_to_blob(small_packing())).consolidated_control.active);
}
