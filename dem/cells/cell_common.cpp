#include "dem/cells/cell_common.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

#include "core/check.hpp"
#include "core/exit_codes.hpp"

namespace dembeam::dem {

namespace {
StopHook g_stop_hook = nullptr;
PhaseCheckObserver g_check_observer = nullptr;
}  // namespace

void set_phase_check_observer(PhaseCheckObserver observer) { g_check_observer = observer; }

void notify_phase_check(const PhaseCheck& check) {
  if (g_check_observer != nullptr) g_check_observer(check);
}

void set_preparation_stop_hook(StopHook hook) { g_stop_hook = hook; }

void poll_preparation_stop(const char* phase, std::int64_t step) {
  if (g_stop_hook != nullptr && g_stop_hook())
    throw UserError(std::string("stopped during the ") + phase + " at step " + std::to_string(step),
                    exit_code::kInterrupted);
}

ConsolidationReport consolidate(Engine& engine, const ConsolidationControl& ctrl,
                                WallAreaUpdate update, void* ctx) {
  ConsolidationReport rep;
  int passed = 0;
  while (rep.steps < ctrl.max_steps) {
    poll_preparation_stop("consolidation", rep.steps);
    if (update) update(engine, ctx);
    rep.step = engine.advance(ctrl.check_every);
    rep.steps += ctrl.check_every;
    if (!rep.step.ok()) return rep;
    double err = 0.0;
    for (const PlaneWall& w : engine.planes()) {
      if (w.motion != WallMotion::kServo || w.target_stress <= 0) continue;
      err = std::max(err, std::fabs(w.normal_stress() - w.target_stress) / w.target_stress);
    }
    const CylinderWall& pile = engine.pile();
    double pile_err = 0.0;
    if (pile.active && pile.servo_force_scale > 0) {
      // the pile's lateral servo: residual net force of the grains against its scale
      double f2 = 0.0;
      for (int a = 0; a < 2; ++a)
        if (pile.servo_axes[a] != 0) f2 += pile.force[a] * pile.force[a];
      pile_err = std::sqrt(f2) / pile.servo_force_scale;
    }
    rep.stress_error = err;
    rep.pile_force_error = pile_err;
    const Monitors m = engine.monitors();
    rep.ufr = m.unbalanced_force_ratio;
    rep.kinetic_energy_ratio = m.elastic_energy > 0 ? (m.kinetic_energy + m.rotational_energy) / m.elastic_energy
                                                    : std::numeric_limits<double>::infinity();
    notify_phase_check({"consolidation", rep.steps, err, rep.ufr, pile_err, rep.kinetic_energy_ratio, m.elastic_energy, 0.0});
    if (ctrl.criterion == ConsolidationCriterion::kEnergy) {
      if (err < ctrl.stress_tolerance && pile_err < ctrl.stress_tolerance &&
          rep.kinetic_energy_ratio < ctrl.kinetic_energy_ratio) {
        rep.converged = true;
        return rep;
      }
      continue;
    }
    if (err < ctrl.stress_tolerance && rep.ufr < ctrl.ufr_tolerance &&
        pile_err < ctrl.pile_force_tolerance) {
      if (++passed >= ctrl.hold_checks) {
        rep.converged = true;
        return rep;
      }
    } else {
      passed = 0;
    }
  }
  return rep;
}

void require_rule(std::vector<Problem>& out, bool ok, const std::string& key, double v, const std::string& rule) {
  if (ok) return;
  std::ostringstream os;
  os.precision(9);
  os << v;
  out.push_back(Problem::of(key, os.str(), rule));
}

int plane_index(const Engine& engine, const std::string& name) {
  for (std::size_t i = 0; i < engine.planes().size(); ++i)
    if (engine.planes()[i].name == name) return static_cast<int>(i);
  DB_CHECK(false, "no plane wall named " << name);
  return -1;
}

}  // namespace dembeam::dem
