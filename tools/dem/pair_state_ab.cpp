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
#include "ab_turns.hpp"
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
  std::printf("rounds=%d%s (medians; ratio single/double per turn: median [lowest, highest])\n", rounds,
              aa ? ", A/A: both double" : "");
  return tools::run_ab_turns(
      rounds,
      [&](int v, std::size_t k, int threads) -> Engine& {
        eng[v][k]->set_threads(threads);
        return *eng[v][k];
      },
      "double", "single");
}
