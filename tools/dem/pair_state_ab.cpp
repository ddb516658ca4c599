// dem_pair_state_ab: the in-process A/B of the single-precision pair state
// (EngineSpec::single_pair_state) against the default double one, on the peers' reference
// scene at 20k, 50k and 100k grains, on 1 and 2 threads. Two engines per size (the layouts
// differ, so they cannot share one engine); in every round each size and thread count runs a
// turn of each (about 2e6 particle-steps after 2 untimed steps, the order alternating by
// round), so the two variants are timed seconds apart on the same scene. Prints per size and
// thread count the median cost of each and the median, lowest and highest of the per-turn
// ratios single / double, in wall time and in process CPU time (on one thread the CPU time
// leaves out the time the process waited for a core; on two it counts the barrier waits). A
// measurement, not a test:
//   build/tools/dem/dem_pair_state_ab 10      # ROUNDS
//   build/tools/dem/dem_pair_state_ab 10 aa   # the same with both engines double (A/A: the
//                                             # tool's own spread)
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
    std::fprintf(stderr, "usage: dem_pair_state_ab ROUNDS [aa]\n");
    return 2;
  }
  using namespace dembeam::dem;
  const int rounds = std::atoi(argv[1]);
  const std::vector<int>& sizes = tools::kSizes;
  const std::size_t ns = sizes.size();
  std::vector<std::unique_ptr<Engine>> eng[2];  // [0] double, [1] single
  for (int n : sizes) {
    const PackingFile pack = read_packing(reference_packing_file(DEMBEAM_PEERS_DIR, n));
    for (int v = 0; v < 2; ++v) {
      eng[v].push_back(make_reference_scene(pack, 1, true, v == 1 && !aa));
      if (const StepReport r = eng[v].back()->advance(100); !r.ok()) {
        std::fprintf(stderr, "N=%d: %s\n", n, r.cause.c_str());
        return 1;
      }
    }
  }
  // cost[v][t][k]: ns per particle-step of variant v on t+1 threads at size k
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
  std::printf("rounds=%d%s (medians; ratio single/double per turn: median [lowest, highest])\n", rounds,
              aa ? ", A/A: both double" : "");
  for (int t = 0; t < 2; ++t)
    for (std::size_t k = 0; k < ns; ++k) {
      const std::vector<double>& q = ratio[t][k];
      const std::vector<double>& w = cpu_ratio[t][k];
      std::printf("N=%d threads=%d: double %.1f ns, single %.1f ns per particle-step, ratio %.3f [%.3f, %.3f], "
                  "CPU-time ratio %.3f [%.3f, %.3f]\n",
                  sizes[k], t + 1, tools::median(cost[0][t][k]), tools::median(cost[1][t][k]),
                  tools::median(q), *std::min_element(q.begin(), q.end()), *std::max_element(q.begin(), q.end()),
                  tools::median(w), *std::min_element(w.begin(), w.end()), *std::max_element(w.begin(), w.end()));
    }
  return 0;
}
