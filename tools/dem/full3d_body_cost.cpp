// Cost of the full 3-D soil body per grain-step (validation/full3d_vs_hybrid/README.md):
// builds the default-extent body (8D front, 4D behind, 4D side, 2D below the toe) of a pile of
// diameter D and embedded length L at grain multiplier s, then times `steps` steps of the
// settled body with every segment pushed at the inertial-number speed, on 1 and on 2 threads.
// Prints wall time and the process's CPU time (std::clock: on a shared machine the CPU time
// per grain-step is the figure that does not depend on the other users' load).
// Usage: full3d_body_cost [s=4] [D=0.25] [L=1.0] [steps=2000] [segments=4] [settle_max=20000]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "dem/full3d/soil_body.hpp"

using namespace dembeam::dem;

int main(int argc, char** argv) {
  SoilBodySpec s;
  s.grain_multiplier = argc > 1 ? std::atof(argv[1]) : 4.0;
  s.pile_diameter_m = argc > 2 ? std::atof(argv[2]) : 0.25;
  s.embedded_m = argc > 3 ? std::atof(argv[3]) : 1.0;
  const long steps = argc > 4 ? std::atol(argv[4]) : 2000;
  s.segments = argc > 5 ? std::atoi(argv[5]) : 4;
  s.settle_max_steps = argc > 6 ? std::atol(argv[6]) : 20000;
  s.threads = 2;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  SoilBody b = SoilBody::build(s, 1);
  const double t_build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double c_build = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const SoilBodyReport& r = b.report();
  std::printf("body: s %.2f, D %.3f m, L %.2f m: %d grains, porosity %.4f, kn %.4g N/m, dt %.4g s, "
              "%lld preparation steps in %.1f s wall, %.1f s CPU (%s, ufr %.3g, vertical residual %.3g)\n",
              s.grain_multiplier, s.pile_diameter_m, s.embedded_m, r.grains, r.porosity, r.kn_N_m,
              b.engine().dt(), static_cast<long long>(r.steps), t_build, c_build,
              r.settled ? "settled" : "NOT settled", r.ufr, r.vertical_residual);
  if (!r.step.ok()) {
    std::printf("preparation failed: %s\n", r.step.cause.c_str());
    return 1;
  }
  const double d_mean = 0.5 * (s.gravel.d_min + s.gravel.d_max) * s.grain_multiplier;
  const double v = 1e-3 * s.pile_diameter_m * std::sqrt(s.reference_stress_Pa() / s.gravel.density) / d_mean;
  const std::string start = b.engine().checkpoint();
  for (int threads : {1, 2}) {
    b.engine().restore(start);
    b.engine().set_threads(threads);
    for (int k = 0; k < b.pile().size(); ++k) b.pile().set_velocity(b.engine(), k, {v, 0.0});
    const auto t1 = std::chrono::steady_clock::now();
    const std::clock_t c1 = std::clock();
    const StepReport sr = b.engine().advance(steps);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    const double cpu = static_cast<double>(std::clock() - c1) / CLOCKS_PER_SEC;
    const double gs = static_cast<double>(steps) * r.grains;
    std::printf("push at %.4g m/s (I = 1e-3), %d thread(s): %ld steps, wall %.2f s = %.3g s per grain-step, "
                "CPU %.2f s = %.3g CPU-s per grain-step%s\n",
                v, threads, steps, t, t / gs, cpu, cpu / gs, sr.ok() ? "" : " (guard fired)");
  }
  return 0;
}
