// The peers' reference benchmark scene (bench/peers/README.md): a shipped dense
// packing in a box of six frictionless walls, LAMMPS gran/hooke/history law (kn = kt = 1e6 N/m,
// γn = 1e4 1/s, μ = 0.25), gravity 9.81 m/s² along −z, dt = 1e-5 s, skin 1 mm.
#pragma once

#include <filesystem>
#include <memory>

#include "dem/engine.hpp"

namespace dembeam::dem {

/// A packing file: "# box xlo xhi ylo yhi zlo zhi" header, then "id x y z radius" lines.
struct PackingFile {
  Eigen::Matrix3Xd x;  ///< centres [m]
  Eigen::VectorXd r;   ///< radii [m]
  std::vector<std::int64_t> id;  ///< ids of the file
  Box box;             ///< the box of the header [m]
};

/// Reads a packing file (plain text; gzip- or xz-compressed when the name ends in .gz or .xz,
/// via a `gzip -dc` / `xz -dc` pipe). Throws UserError (kIo / kBadInput) on a missing or
/// malformed file.
PackingFile read_packing(const std::filesystem::path& file);

/// The shipped packing of N particles in a peers folder (bench/peers):
/// packings/packing_N.txt.gz, or packing_N.txt.xz where gzip would exceed the repository's
/// 2 MiB file limit. Throws UserError (kIo) naming both when neither exists.
std::filesystem::path reference_packing_file(const std::filesystem::path& peers_dir, int n);

/// The reference law and numerics of the scene (README "The reference scene").
ContactSpec reference_contact();
/// dt 1e-5 s, skin 1e-3 m, gravity −9.81 z, no local damping (`single_pair_state`:
/// EngineSpec::single_pair_state).
EngineSpec reference_engine(int threads, bool vector_kernel = true, bool single_pair_state = false);
/// An engine holding the scene, initialized (first build done).
std::unique_ptr<Engine> make_reference_scene(const PackingFile& pack, int threads,
                                             bool vector_kernel = true,
                                             bool single_pair_state = false);

/// Measured result of one run of the scene.
struct SceneRun {
  int n = 0;                     ///< particles
  int threads = 0;               ///< OpenMP threads
  int steps = 0;                 ///< timed steps
  double wall_s = 0;             ///< wall time of the timed steps [s]
  double cpu_s = 0;              ///< process CPU time of the timed steps (all threads) [s]
  double particle_steps_per_s = 0;  ///< N × steps / wall_s
  double ns_per_particle_step = 0;  ///< 1e9 × wall_s / (N × steps) [ns]
  double mean_stress_pair = 0;   ///< virial pressure of grain–grain forces over the box [Pa]
  double mean_stress = 0;        ///< grain–grain + grain–wall [Pa]
  double coordination = 0;       ///< Z = 2C/N after the run
  double kinetic_energy = 0;     ///< [J]
  double phase_s[5] = {0, 0, 0, 0, 0};  ///< timed steps per phase (EngineCounters::phase_s)
  std::int64_t rebuilds = 0;     ///< neighbour builds during warm-up + timed steps
  std::int64_t ahead_steps = 0;  ///< timed steps whose first halves ran inside the sweep
  double pairs_per_particle = 0; ///< listed pairs (each once) / N
  bool ok = true;                ///< no guard fired
  std::string cause;             ///< guard message if !ok
};

/// Runs `warm` untimed then `steps` timed steps (the peers' protocol).
/// `vector_kernel` = false forces the scalar pair kernel (EngineSpec::vector_kernel).
SceneRun run_reference_scene(const PackingFile& pack, int threads, int warm, int steps,
                             bool vector_kernel = true);

}  // namespace dembeam::dem
