#include "dem/reference_scene.hpp"

#include <cstdio>
#include <sstream>

#include "core/check.hpp"
#include "core/cpu_clock.hpp"
#include "core/exit_codes.hpp"

namespace dembeam::dem {

std::filesystem::path reference_packing_file(const std::filesystem::path& peers_dir, int n) {
  const std::filesystem::path stem = peers_dir / "packings" / ("packing_" + std::to_string(n) + ".txt");
  for (const char* ext : {".gz", ".xz"}) {
    std::filesystem::path f = stem;
    f += ext;
    if (std::filesystem::exists(f)) return f;
  }
  throw UserError("no shipped packing for N = " + std::to_string(n) + ": neither " + stem.string() +
                      ".gz nor " + stem.string() + ".xz exists",
                  exit_code::kIo);
}

PackingFile read_packing(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file))
    throw UserError("packing file not found: " + file.string(), exit_code::kIo);
  const std::string ext = file.extension().string();
  const char* unpack = ext == ".gz" ? "gzip -dc '" : ext == ".xz" ? "xz -dc '" : nullptr;
  const bool piped = unpack != nullptr;
  FILE* fp = piped ? popen((unpack + file.string() + "'").c_str(), "r")
                   : std::fopen(file.string().c_str(), "r");
  if (!fp) throw UserError("cannot open packing file " + file.string(), exit_code::kIo);
  PackingFile pk;
  std::vector<double> xs, rs;
  char line[512];
  bool have_box = false;
  while (std::fgets(line, sizeof line, fp)) {
    if (line[0] == '#') {
      double b[6];
      if (std::sscanf(line, "# box %lf %lf %lf %lf %lf %lf", &b[0], &b[1], &b[2], &b[3], &b[4], &b[5]) == 6) {
        pk.box.lo = {b[0], b[2], b[4]};
        pk.box.hi = {b[1], b[3], b[5]};
        have_box = true;
      }
      continue;
    }
    long long id;
    double x, y, z, r;
    if (std::sscanf(line, "%lld %lf %lf %lf %lf", &id, &x, &y, &z, &r) == 5) {
      xs.insert(xs.end(), {x, y, z});
      rs.push_back(r);
      pk.id.push_back(id);
    }
  }
  const int rc = piped ? pclose(fp) : std::fclose(fp);
  if (rc != 0 || rs.empty() || !have_box)
    throw UserError("malformed packing file " + file.string() +
                        " (needs '# box ...' and 'id x y z radius' lines)", exit_code::kBadInput);
  pk.x = Eigen::Map<Eigen::Matrix3Xd>(xs.data(), 3, static_cast<Eigen::Index>(rs.size()));
  pk.r = Eigen::Map<Eigen::VectorXd>(rs.data(), static_cast<Eigen::Index>(rs.size()));
  return pk;
}

ContactSpec reference_contact() {
  ContactSpec c;  // pair_style gran/hooke/history 1e6 1e6 1e4 0.0 0.25 0
  c.stiffness_mode = StiffnessMode::kContact;
  c.kn = 1.0e6;
  c.kt = 1.0e6;
  c.damping_mode = DampingMode::kGammaMeff;
  c.gamma_n = 1.0e4;
  c.gamma_t = 0.0;
  c.friction = 0.25;
  c.projection = ShearProjection::kPlain;
  c.no_tension = false;
  c.density = 2600.0;
  return c;
}

EngineSpec reference_engine(int threads, bool vector_kernel, bool single_pair_state) {
  EngineSpec e;
  e.dt = 1.0e-5;
  e.skin = 1.0e-3;
  e.gravity[2] = -9.81;
  e.local_damping = 0.0;
  e.threads = threads;
  e.vector_kernel = vector_kernel;
  e.single_pair_state = single_pair_state;
  return e;
}

std::unique_ptr<Engine> make_reference_scene(const PackingFile& pack, int threads,
                                             bool vector_kernel, bool single_pair_state) {
  auto eng = std::make_unique<Engine>(reference_contact(),
                                      reference_engine(threads, vector_kernel, single_pair_state));
  eng->particles().add(pack.x, pack.r, 2600.0);
  for (std::size_t k = 0; k < pack.id.size(); ++k) eng->particles().id[k] = pack.id[k];
  eng->add_box_walls(pack.box, 0.0);  // fix wall/gran ... 0.0 (frictionless)
  StepReport r = eng->initialize();
  if (!r.ok()) throw UserError("reference scene: " + r.cause, exit_code::kNumericalFault);
  return eng;
}

SceneRun run_reference_scene(const PackingFile& pack, int threads, int warm, int steps,
                             bool vector_kernel) {
  auto eng = make_reference_scene(pack, threads, vector_kernel);
  SceneRun out;
  out.n = static_cast<int>(pack.r.size());
  out.threads = effective_threads(threads);
  out.steps = steps;
  StepReport r = eng->advance(warm);
  const EngineCounters before = eng->counters();
  const CpuWallMark mark;
  if (r.ok()) r = eng->advance(steps);
  out.wall_s = mark.wall_s();
  out.cpu_s = mark.cpu_s();
  out.particle_steps_per_s = static_cast<double>(out.n) * steps / out.wall_s;
  out.ns_per_particle_step = 1e9 * out.wall_s / (static_cast<double>(out.n) * steps);
  out.ok = r.ok();
  out.cause = r.cause;
  const Monitors m = eng->monitors(pack.box.volume());
  out.mean_stress_pair = m.mean_stress_pair;
  out.mean_stress = m.mean_stress;
  out.coordination = m.coordination;
  out.kinetic_energy = m.kinetic_energy;
  out.rebuilds = eng->counters().rebuilds;
  out.ahead_steps = eng->counters().ahead_steps - before.ahead_steps;
  for (int k = 0; k < 5; ++k) out.phase_s[k] = eng->counters().phase_s[k] - before.phase_s[k];
  out.pairs_per_particle = static_cast<double>(eng->counters().listed_pairs) / out.n;
  return out;
}

}  // namespace dembeam::dem
