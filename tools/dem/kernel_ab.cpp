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
#include "ab_turns.hpp"
#include "scene_sizes.hpp"

int main(int argc, char** argv) {
  if (argc != 4 || std::atoi(argv[1]) < 1) {
    std::fprintf(stderr, "usage: dem_kernel_ab ROUNDS A B\n");
    return 2;
  }
  using namespace dembeam::dem;
  const int rounds = std::atoi(argv[1]);
  const int var[2] = {std::atoi(argv[2]), std::atoi(argv[3])};
  const auto engines = tools::warmed_engines(1);
  if (engines.empty()) return 1;
  std::printf("rounds=%d, A = variant %d, B = variant %d (medians; ratio B/A per turn: median [lowest, highest])\n",
              rounds, var[0], var[1]);
  return tools::run_ab_turns(
      rounds,
      [&](int v, std::size_t k, int threads) -> Engine& {
        Engine& e = *engines[k];
        e.set_threads(threads);
        e.set_kernel_variant(var[v]);
        return e;
      },
      "A", "B");
}
