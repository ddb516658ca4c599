// dem_stiffness_factor_ab: the in-process A/B of per-grain stiffness factors
// (Engine::set_stiffness_factors) against one stiffness, on the peers' reference scene with the
// gravel's law (ball series of the scene's contact stiffness, critical damping ζ = 0.1, rotated
// shear spring, no tension: the full kernel the cells and the 3-D body run). Engine A has
// every factor 1 (the law's stiffness, today's path), engine B every grain its own factor
// c_i = 1 + 0.01 (i mod 7) / 7 (the per-grain path; the stiffness within 1 % of A's). Per
// size, in every round each thread count runs a turn of each (about 2e6 particle-steps after
// 2 untimed steps, the order alternating by round), so the two are timed seconds apart on the
// same scene. Prints per size and thread count the median cost of each and the median, lowest
// and highest of the per-turn ratios B / A, in wall and in process CPU time. A measurement,
// not a test:
//   build/tools/dem/dem_stiffness_factor_ab 6      # ROUNDS
//   build/tools/dem/dem_stiffness_factor_ab 6 aa   # both engines with factors 1 (A/A: the
//                                                  # tool's own spread)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "core/cpu_clock.hpp"
#include "ab_turns.hpp"
#include "scene_sizes.hpp"

int main(int argc, char** argv) {
  const bool aa = argc == 3 && std::string(argv[2]) == "aa";
  if ((argc != 2 && !aa) || std::atoi(argv[1]) < 1) {
    std::fprintf(stderr, "usage: dem_stiffness_factor_ab ROUNDS [aa]\n");
    return 2;
  }
  using namespace dembeam::dem;
  const int rounds = std::atoi(argv[1]);
  const std::vector<int>& sizes = tools::kSizes;
  std::vector<std::unique_ptr<Engine>> eng[2];  // [0] one stiffness, [1] per-grain factors
  for (int n : sizes) {
    const PackingFile pack = read_packing(reference_packing_file(DEMBEAM_PEERS_DIR, n));
    for (int v = 0; v < 2; ++v) {
      eng[v].push_back(make_reference_scene(pack, 1, true));
      Engine& e = *eng[v].back();
      ContactSpec c = e.contact();
      c.stiffness_mode = StiffnessMode::kBallSeries;  // balls of 2 kn: the scene's contact stiffness
      c.kn *= 2.0;
      c.kt = c.kn;
      c.damping_mode = DampingMode::kCriticalRatio;
      c.zeta_n = c.zeta_t = 0.1;
      c.projection = ShearProjection::kRotate;
      c.no_tension = true;
      e.set_contact(c);
      Eigen::VectorXd f = Eigen::VectorXd::Ones(e.particles().size());
      if (v == 1 && !aa)
        for (Eigen::Index i = 0; i < f.size(); ++i) f[i] = 1.0 + 0.01 * static_cast<double>(i % 7) / 7.0;
      e.set_stiffness_factors(f);
      if (const StepReport r = e.advance(100); !r.ok()) {
        std::fprintf(stderr, "N=%d: %s\n", n, r.cause.c_str());
        return 1;
      }
    }
  }
  std::printf("rounds=%d%s (medians; ratio per-grain/one stiffness per turn: median [lowest, highest])\n", rounds,
              aa ? ", A/A: both one stiffness" : "");
  return tools::run_ab_turns(
      rounds,
      [&](int v, std::size_t k, int threads) -> Engine& {
        eng[v][k]->set_threads(threads);
        return *eng[v][k];
      },
      "one stiffness", "per-grain");
}
