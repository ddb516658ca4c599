// Seed corpus of the checkpoint fuzz target, made by the CURRENT build: a few valid DEM
// engine states of tiny engines (Engine::checkpoint() payloads; the last one also as a saved
// file, Engine::save_checkpoint's core/blob frame) (so no committed binary goes stale when the checkpoint
// format changes). scripts/fuzz.sh runs it before `fuzz.sh checkpoint` when the seed folder is
// empty or older than this build. Usage: make_checkpoint_seeds DIR
//   blob 1: 2 grains between two fixed walls, never initialised (empty lists)
//   blob 2: 8 frictional grains in a box of 6 walls after 20 steps (pair history, reactions)
//   blob 3: 6 grains, gravity, a servo top wall, a kinematic side wall and the pile, PFC
//           ball-modulus law with rolling friction and critical-ratio damping, after 30 steps
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "dem/engine.hpp"

using namespace dembeam::dem;
namespace fs = std::filesystem;

namespace {

void put(const fs::path& dir, const std::string& name, const std::string& blob) {
  std::ofstream f(dir / name, std::ios::binary | std::ios::trunc);
  f.write(blob.data(), static_cast<std::streamsize>(blob.size()));
  if (!f) {
    std::cerr << "make_checkpoint_seeds: cannot write " << (dir / name) << "\n";
    std::exit(1);
  }
  std::cout << (dir / name).string() << " " << blob.size() << " bytes\n";
}

/// n grains of radius r on a cubic lattice of pitch a (slightly overlapping when a < 2r).
void lattice(Engine& e, int n, double a, double r) {
  Eigen::Matrix3Xd x(3, n);
  Eigen::VectorXd rad = Eigen::VectorXd::Constant(n, r);
  const int m = 2;
  for (int k = 0; k < n; ++k)
    x.col(k) << (k % m + 0.5) * a, ((k / m) % m + 0.5) * a, (k / (m * m) + 0.5) * a;
  e.particles().add(x, rad, e.contact().density);
}

bool check(const StepReport& r) {
  if (!r.ok()) std::cerr << "make_checkpoint_seeds: " << r.cause << "\n";
  return r.ok();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_checkpoint_seeds DIR\n";
    return 2;
  }
  const fs::path dir = argv[1];
  fs::create_directories(dir);
  EngineSpec es;
  es.dt = 1e-6;
  es.skin = 5e-4;
  {
    ContactSpec c;
    Engine e(c, es);
    lattice(e, 2, 0.01, 0.005);
    PlaneWall lo;
    lo.name = "zlo";
    e.add_plane(lo);
    put(dir, "uninitialised_2.ckp", e.checkpoint());
  }
  {
    ContactSpec c;
    c.kn = c.kt = 1e5;
    c.friction = 0.3;
    c.gamma_n = 50;
    Engine e(c, es);
    lattice(e, 8, 0.0098, 0.005);
    Box b;
    b.lo = {0, 0, 0};
    b.hi = {0.0196, 0.0196, 0.0196};
    e.add_box_walls(b, 0.2);
    for (int k = 0; k < 8; ++k) e.particles().v.col(k) << 0.01 * (k % 3 - 1), 0.01 * (k % 2), -0.01;
    if (!check(e.initialize()) || !check(e.advance(20))) return 1;
    put(dir, "box_8_frictional.ckp", e.checkpoint());
  }
  {
    ContactSpec c;
    c.stiffness_mode = StiffnessMode::kBallModulus;
    c.youngs_modulus = 1e7;
    c.kt_over_kn = 0.5;
    c.damping_mode = DampingMode::kCriticalRatio;
    c.zeta_n = 0.1;
    c.zeta_t = 0.05;
    c.projection = ShearProjection::kRotate;
    c.no_tension = true;
    c.rolling_friction = 0.05;
    c.friction = 0.5;
    EngineSpec s = es;
    s.gravity[2] = -9.81;
    s.local_damping = 0.7;
    Engine e(c, s);
    lattice(e, 6, 0.0099, 0.005);
    Box b;
    b.lo = {0, 0, 0};
    b.hi = {0.04, 0.04, 0.03};
    e.add_box_walls(b);
    e.planes()[5].motion = WallMotion::kServo;  // zhi
    e.planes()[5].target_stress = 100.0;
    e.planes()[1].motion = WallMotion::kKinematic;  // xhi
    e.planes()[1].velocity = {-0.001, 0, 0};
    e.pile().active = true;
    e.pile().centre = {0.03, 0.03, 0.015};
    e.pile().radius = 0.004;
    e.pile().z_min = 0.0;
    e.pile().z_max = 0.03;
    e.pile().friction = 0.3;
    e.pile().velocity = {-0.002, 0, 0};
    if (!check(e.set_dt(0.1 * e.stable_dt())) || !check(e.initialize()) || !check(e.advance(30))) return 1;
    put(dir, "servo_pile_6.ckp", e.checkpoint());
    e.save_checkpoint(dir / "servo_pile_6_file.bin");
  }
  return 0;
}
