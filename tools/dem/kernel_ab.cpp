// dem_kernel_ab: the in-process A/B of two pair-kernel variants (Engine::set_kernel_variant)
// that give the same bits, on the peers' reference scene at 20k, 50k and 100k grains, on 1 and
// 2 threads. One engine per size: the variants share its trajectory. In every round each size
// and thread count runs a turn of each variant (about 2e6 particle-steps after 2 untimed
// steps, the order alternating by round). Prints per size and thread count the median cost of
// each and the median, lowest and highest of the per-turn ratios B / A, in wall time and in
// process CPU time (on one thread the CPU time leaves out the time the process waited for a
// core; on two it counts the barrier waits). A
// measurement, not a test:
//   build/tools/dem/dem_kernel_ab 10 0 1     # ROUNDS, variant A, variant B
//   build/tools/dem/dem_kernel_ab 10 0 0     # A/A: the tool's own spread
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/cpu_clock.hpp"
#include "scene_sizes.hpp"

int main(int argc, char** argv) {
  if (argc != 4 || std::atoi(argv[1]) < 1) {
    std::fprintf(stderr, "usage: dem_kernel_ab ROUNDS A B\n");
    return 2;
  }
  using namespace dembeam::dem;
  const int rounds = std::atoi(argv[1]);
  const int var[2] = {std::atoi(argv[2]), std::atoi(argv[3])};
  const std::vector<int>& sizes = tools::kSizes;
  const auto engines = tools::warmed_engines(1);
  if (engines.empty()) return 1;
  const std::size_t ns = sizes.size();
  std::vector<double> cost[2][2][3], ratio[2][3], cpu_ratio[2][3];
  for (int round = 0; round < rounds; ++round)
    for (int t = 0; t < 2; ++t)
      for (std::size_t k = 0; k < ns; ++k) {
        double c[2] = {0, 0}, u[2] = {0, 0};
        for (int o = 0; o < 2; ++o) {
          const int v = (o + round + t) % 2;
          Engine& e = *engines[k];
          e.set_threads(t + 1);
          e.set_kernel_variant(var[v]);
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
  std::printf("rounds=%d, A = variant %d, B = variant %d (medians; ratio B/A per turn: median [lowest, highest])\n",
              rounds, var[0], var[1]);
  for (int t = 0; t < 2; ++t)
    for (std::size_t k = 0; k < ns; ++k) {
      const std::vector<double>& q = ratio[t][k];
      const std::vector<double>& w = cpu_ratio[t][k];
      std::printf("N=%d threads=%d: A %.1f ns, B %.1f ns per particle-step, ratio %.3f [%.3f, %.3f], "
                  "CPU-time ratio %.3f [%.3f, %.3f]\n",
                  sizes[k], t + 1, tools::median(cost[0][t][k]), tools::median(cost[1][t][k]), tools::median(q),
                  *std::min_element(q.begin(), q.end()), *std::max_element(q.begin(), q.end()), tools::median(w),
                  *std::min_element(w.begin(), w.end()), *std::max_element(w.begin(), w.end()));
    }
  return 0;
}
