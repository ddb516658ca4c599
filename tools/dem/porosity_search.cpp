// Measurement (not a test): the porosity search of a pile-segment cell, every trial printed —
// the full-size search (PorosityControl::coarse_fraction = 0) against the coarse-seeded one, on
// the seed paper's cell geometry (tools/dem/seed_cell_demo.cpp's: 1.2 + 0.5 m × 1.4 m × 0.2 m
// around a 0.25 m pile, gravel 126) with its lateral extents and grain sizes scaled.
//   dem_porosity_search [--multiplier s=1] [--lateral L=1] [--porosity n=0.41] [--seeds 1,2,3]
//                       [--coarse F[,F2...]=0,0.15] [--threads t=1] [--criterion equilibrium|energy]
// --lateral scales front, side and behind (the pile and the height kept). For each seed, each
// coarse fraction F (0 = the full-size search) in turn in one process: the grains, every coarse
// and full-size trial (x, porosity, steps), the porosity kept, the DEM steps, the wall and CPU
// seconds of the packing.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "core/cpu_clock.hpp"
#include "dem/cells/pile_segment_cell.hpp"

namespace {
std::vector<double> list(const char* s) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) v.push_back(std::atof(tok.c_str()));
  return v;
}
double cpu_s() { return dembeam::process_cpu_s(); }
}  // namespace

int main(int argc, char** argv) {
  using namespace dembeam::dem;
  double multiplier = 1, lateral = 1, porosity = 0.41;
  std::vector<double> seeds{1, 2, 3}, coarse{0, 0.15};
  int threads = 1;
  bool equilibrium = true;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--multiplier") multiplier = std::atof(v);
    else if (k == "--lateral") lateral = std::atof(v);
    else if (k == "--porosity") porosity = std::atof(v);
    else if (k == "--seeds") seeds = list(v);
    else if (k == "--coarse") coarse = list(v);
    else if (k == "--threads") threads = std::atoi(v);
    else if (k == "--criterion") equilibrium = std::strcmp(v, "energy") != 0;
    else { std::fprintf(stderr, "unknown option %s\n", k.c_str()); return 2; }
  }
  PileCellSpec spec;
  spec.grain_multiplier = multiplier;
  spec.front_m *= lateral;
  spec.side_m *= lateral;
  spec.behind_m *= lateral;
  spec.porosity = porosity;
  spec.threads = threads;
  if (equilibrium) spec.consolidation.criterion = ConsolidationCriterion::kEquilibrium;
  std::printf("cell: multiplier %g, lateral %g (front %g, side %g, behind %g m), target %g, tolerance %g, %s, %d threads\n",
              multiplier, lateral, spec.front_m, spec.side_m, spec.behind_m, porosity,
              spec.packing.control.tolerance, equilibrium ? "equilibrium" : "energy", threads);
  for (double sd : seeds) {
    for (double f : coarse) {
      PileCellSpec s = spec;
      s.packing.control.coarse_fraction = f;
      const double c0 = cpu_s();
      const auto t0 = std::chrono::steady_clock::now();
      const CellPacking pk = PileSegmentCell::make_packing(s, static_cast<std::uint64_t>(sd));
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double cpu = cpu_s() - c0;
      std::int64_t coarse_steps = 0, full_steps = 0;
      if (!pk.control.coarse_trials.empty())
        std::printf("  seed %g coarse %g: %s\n", sd, f, pk.control.message.c_str());
      for (const PorosityTrial& t : pk.control.coarse_trials) {
        std::printf("  seed %g coarse %g: coarse trial x %+.4f -> n %.5f (coarse cell's own %.5f; %lld steps)\n", sd,
                    f, t.parameter, t.porosity, t.measured_porosity, static_cast<long long>(t.steps));
        coarse_steps += t.steps;
      }
      for (const PorosityTrial& t : pk.control.trials) {
        std::printf("  seed %g coarse %g: full   trial x %+.4f -> n %.5f (%lld steps)\n", sd, f, t.parameter,
                    t.porosity, static_cast<long long>(t.steps));
        full_steps += t.steps;
      }
      std::printf("seed %g coarse %g: grains %ld, porosity %.5f reached %d, full trials %zu, coarse trials %zu, "
                  "steps %lld (full trials %lld, coarse %lld), wall %.1f s, cpu %.1f s\n",
                  sd, f, static_cast<long>(pk.r.size()), pk.porosity, pk.control.reached ? 1 : 0,
                  pk.control.trials.size(), pk.control.coarse_trials.size(), static_cast<long long>(pk.steps),
                  static_cast<long long>(full_steps), static_cast<long long>(coarse_steps), wall, cpu);
      std::fflush(stdout);
    }
  }
  return 0;
}
