// dem_state_hash: FNV-1a-64 hashes of x, v, w, F, T of the peers' reference scene after a
// number of steps — the check that a kernel rewrite keeps the trajectory bit for bit.
// Build the old and the new engine, run both, compare the lines:
//   build/tools/dem/dem_state_hash 20000 300 2 1     # N, steps, threads, vector kernel 0/1
// (a fifth argument 1: the single-precision pair state, EngineSpec::single_pair_state; a
// sixth: the pair-kernel variant bits, Engine::set_kernel_variant)
// The row kernels and every pair kernel since, 20000 / 300 steps, scalar and
// AVX-512, 1 and 2 threads: x a5be491bec8acbd1 v 776a85ddd3d69777 w 23d56497f21a8cca
// f 88e00e9aca568e47 t 9810106e8ac3491f, all six runs.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dem/engine.hpp"
#include "dem/reference_scene.hpp"

namespace {

unsigned long long fnv(const double* d, std::size_t n) {
  unsigned long long x = 1469598103934665603ull;
  const unsigned char* c = reinterpret_cast<const unsigned char*>(d);
  for (std::size_t k = 0; k < n * sizeof(double); ++k) {
    x ^= c[k];
    x *= 1099511628211ull;
  }
  return x;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5 || argc > 7) {
    std::fprintf(stderr, "usage: dem_state_hash N STEPS THREADS VECTOR(0|1) [SINGLE(0|1) [KERNEL_VARIANT]]\n");
    return 2;
  }
  using namespace dembeam::dem;
  const PackingFile pack = read_packing(reference_packing_file(DEMBEAM_PEERS_DIR, std::atoi(argv[1])));
  auto e = make_reference_scene(pack, std::atoi(argv[3]), std::atoi(argv[4]) != 0,
                                argc >= 6 && std::atoi(argv[5]) != 0);
  if (argc == 7) e->set_kernel_variant(std::atoi(argv[6]));
  const StepReport r = e->advance(std::atoi(argv[2]));
  if (!r.ok()) {
    std::fprintf(stderr, "%s\n", r.cause.c_str());
    return 1;
  }
  const ParticleStore& p = e->particles();
  std::printf("x %016llx v %016llx w %016llx f %016llx t %016llx rebuilds %lld\n",
              fnv(p.x.data(), static_cast<std::size_t>(p.x.size())),
              fnv(p.v.data(), static_cast<std::size_t>(p.v.size())),
              fnv(p.w.data(), static_cast<std::size_t>(p.w.size())),
              fnv(p.f.data(), static_cast<std::size_t>(p.f.size())),
              fnv(p.t.data(), static_cast<std::size_t>(p.t.size())),
              static_cast<long long>(e->counters().rebuilds));
  return 0;
}
