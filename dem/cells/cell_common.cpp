#include "dem/cells/cell_common.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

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

namespace {

// kAdaptive: the gain of one servo wall (plane ≥ 0) or of the pile (plane = −1), and its error
// at the last check (a plane's σ_target − σ; the pile's lateral force on its servo axes).
struct ServoGain {
  int plane = -1;
  double alpha0 = 0;   // its servo_alpha on entry
  double m = 1.0;      // gain multiplier
  Eigen::Vector2d e{0, 0};
  bool primed = false; // e holds a check
};

Eigen::Vector2d servo_error(const Engine& en, const ServoGain& g, const Eigen::Vector2d& pile_axes) {
  Eigen::Vector2d e{0, 0};
  if (g.plane >= 0) {
    const PlaneWall& w = en.planes()[static_cast<std::size_t>(g.plane)];
    e[0] = w.target_stress - w.normal_stress();
  } else {
    for (int a = 0; a < 2; ++a)
      if (pile_axes[a] != 0) e[a] = en.pile().force[a];
  }
  return e;
}

void set_servo_alpha(Engine& en, int plane, double alpha) {
  if (plane >= 0) en.planes()[static_cast<std::size_t>(plane)].servo_alpha = alpha;
  else en.pile().servo_alpha = alpha;
}

}  // namespace

ConsolidationReport consolidate(Engine& engine, const ConsolidationControl& ctrl,
                                WallAreaUpdate update, void* ctx) {
  ConsolidationReport rep;
  int passed = 0;
  const Eigen::Vector2d pile_axes = engine.pile().servo_axes;
  std::vector<ServoGain> gains;
  if (ctrl.servo == ConsolidationServo::kAdaptive) {
    for (std::size_t i = 0; i < engine.planes().size(); ++i) {
      const PlaneWall& w = engine.planes()[i];
      if (w.motion == WallMotion::kServo && w.target_stress > 0) {
        ServoGain g;
        g.plane = static_cast<int>(i);
        g.alpha0 = w.servo_alpha;
        gains.push_back(g);
      }
    }
    if (engine.pile().active && (pile_axes[0] != 0 || pile_axes[1] != 0)) {
      ServoGain g;
      g.alpha0 = engine.pile().servo_alpha;
      gains.push_back(g);
    }
  }
  struct Restore {  // the walls' own gains back, however consolidate() returns
    Engine& en;
    const std::vector<ServoGain>& g;
    ~Restore() {
      for (const ServoGain& x : g) set_servo_alpha(en, x.plane, x.alpha0);
    }
  } restore{engine, gains};
  while (rep.steps < ctrl.max_steps) {
    poll_preparation_stop("consolidation", rep.steps);
    if (update) update(engine, ctx);
    rep.step = engine.advance(ctrl.check_every);
    rep.steps += ctrl.check_every;
    if (!rep.step.ok()) return rep;
    for (ServoGain& x : gains) {  // kAdaptive: up while the error keeps its sign, down when it turns
      const Eigen::Vector2d e = servo_error(engine, x, pile_axes);
      if (x.primed) {
        const double d = e.dot(x.e);
        if (d > 0) x.m = std::min(x.m * ctrl.gain_up, ctrl.gain_max);
        else if (d < 0) x.m = std::max(x.m / ctrl.gain_down, 1.0);
      }
      x.e = e;
      x.primed = true;
      set_servo_alpha(engine, x.plane, x.alpha0 * x.m);
    }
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
