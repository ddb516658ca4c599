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
  const std::size_t ns = sizes.size();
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
  std::vector<double> cost[2][2][3], ratio[2][3], cpu_ratio[2][3];
  for (int round = 0; round < rounds; ++round)
    for (int t = 0; t < 2; ++t)
      for (std::size_t k = 0; k < ns; ++k) {
        double c[2] = {0, 0}, u[2] = {0, 0};
        for (int o = 0; o < 2; ++o) {
          const int v = (o + round + t) % 2;
          Engine& e = *eng[v][k];
          e.set_threads(t + 1);
          const int steps = 2000000 / sizes[k];
          StepReport r = e.advance(2);
          const auto a = std::chrono::steady_clock::now();
          const double ua = dembeam::process_cpu_s();
          if (r.ok()) r = e.advance(steps);
          u[v] = dembeam::process_cpu_s() - ua;
          const auto b = std::chrono::steady_clock::now();
          if (!r.ok()) {
            std::fprintf(stderr, "N=%d: %s\n", sizes[k], r.cause.c_str());
            return 1;
          }
          c[v] = std::chrono::duration<double>(b - a).count() / steps / sizes[k] * 1e9;
          cost[v][t][k].push_back(c[v]);
        }
        ratio[t][k].push_back(c[1] / c[0]);
        cpu_ratio[t][k].push_back(u[1] / u[0]);
      }
  std::printf("rounds=%d%s (medians; ratio per-grain/one stiffness per turn: median [lowest, highest])\n", rounds,
              aa ? ", A/A: both one stiffness" : "");
  for (int t = 0; t < 2; ++t)
    for (std::size_t k = 0; k < ns; ++k) {
      const std::vector<double>& q = ratio[t][k];
      const std::vector<double>& w = cpu_ratio[t][k];
      std::printf("N=%d threads=%d: one stiffness %.1f ns, per-grain %.1f ns per particle-step, ratio %.3f [%.3f, %.3f], "
                  "CPU-time ratio %.3f [%.3f, %.3f]\n",
                  sizes[k], t + 1, tools::median(cost[0][t][k]), tools::median(cost[1][t][k]),
                  tools::median(q), *std::min_element(q.begin(), q.end()), *std::max_element(q.begin(), q.end()),
                  tools::median(w), *std::min_element(w.begin(), w.end()), *std::max_element(w.begin(), w.end()));
    }
  return 0;
}
