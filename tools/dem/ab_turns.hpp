// Shared by the in-process A/B tools (dem_pair_state_ab, dem_kernel_ab, dem_stiffness_factor_ab):
// two variants A and B timed turn by turn on the reference scene at the three benchmark sizes.
// In every round each thread count (1, 2) runs a turn of each variant at each size (about 2e6
// particle-steps after 2 untimed steps), the order alternating by round and thread count, so
// the two are timed seconds apart. Prints per size and thread count the median cost of each and
// the median, lowest and highest of the per-turn ratios B / A, in wall and in process CPU time.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <vector>

#include "core/cpu_clock.hpp"
#include "scene_sizes.hpp"

namespace dembeam::dem::tools {

/// `engine_for(v, k, threads)`: the engine of variant v (0 = A, 1 = B) at kSizes[k], set up for
/// a turn on `threads` threads. Returns 0, or 1 after printing the cause of a failed step.
inline int run_ab_turns(int rounds, const std::function<Engine&(int, std::size_t, int)>& engine_for,
                        const char* a_name, const char* b_name) {
  const std::vector<int>& sizes = kSizes;
  const std::size_t ns = sizes.size();
  std::vector<std::vector<double>> cost[2][2], ratio[2], cpu_ratio[2];
  for (int t = 0; t < 2; ++t) {
    ratio[t].resize(ns), cpu_ratio[t].resize(ns);
    for (int v = 0; v < 2; ++v) cost[v][t].resize(ns);
  }
  for (int round = 0; round < rounds; ++round)
    for (int t = 0; t < 2; ++t)
      for (std::size_t k = 0; k < ns; ++k) {
        double c[2] = {0, 0}, u[2] = {0, 0};
        for (int o = 0; o < 2; ++o) {
          const int v = (o + round + t) % 2;
          Engine& e = engine_for(v, k, t + 1);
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
  for (int t = 0; t < 2; ++t)
    for (std::size_t k = 0; k < ns; ++k) {
      const std::vector<double>& q = ratio[t][k];
      const std::vector<double>& w = cpu_ratio[t][k];
      std::printf("N=%d threads=%d: %s %.1f ns, %s %.1f ns per particle-step, ratio %.3f [%.3f, %.3f], "
                  "CPU-time ratio %.3f [%.3f, %.3f]\n",
                  sizes[k], t + 1, a_name, median(cost[0][t][k]), b_name, median(cost[1][t][k]), median(q),
                  *std::min_element(q.begin(), q.end()), *std::max_element(q.begin(), q.end()), median(w),
                  *std::min_element(w.begin(), w.end()), *std::max_element(w.begin(), w.end()));
    }
  return 0;
}

}  // namespace dembeam::dem::tools
