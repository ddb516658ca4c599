// Per-grain contact stiffness (Engine::set_stiffness_factors, ParticleStore::kf): a uniform
// factor is the law's stiffness times it bit for bit, unequal factors give the balls in series
// exactly, and the per-grain path keeps the engine's thread-count, kernel and restart
// invariance.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "core/check.hpp"
#include "dem/engine.hpp"
#include "dem/pair_kernel.hpp"
#include "tests/dem/small_box.hpp"

using namespace dembeam;
using namespace dembeam::dem;

namespace {

/// A small random packing in a box of frictional walls (grains ~5–8 mm, slight overlaps,
/// random velocities), the seed's gravel law (ball series, critical damping, rotated shear
/// spring, no tension).
std::unique_ptr<Engine> box_of(const ContactSpec& c, EngineSpec e, int n, unsigned seed, double L) {
  return dembeam::dem::test::small_box(c, e, n, seed, L, 0.1, 0.04, 0.2);
}

ContactSpec gravel_law(double k) {
  ContactSpec c;
  c.stiffness_mode = StiffnessMode::kBallSeries;
  c.kn = c.kt = k;
  c.friction = 0.25;
  c.damping_mode = DampingMode::kCriticalRatio;
  c.zeta_n = 0.2;
  c.zeta_t = 0.1;
  c.projection = ShearProjection::kRotate;
  c.no_tension = true;
  return c;
}

EngineSpec numerics(int threads, bool vec) {
  EngineSpec e;
  e.dt = 2e-6;
  e.skin = 5e-4;
  e.gravity[2] = -9.81;
  e.threads = threads;
  e.parallel_min = 0;  // the threads are real
  e.vector_kernel = vec;
  return e;
}

/// Positions, velocities, forces and ids bit for bit (the stiffness factors aside).
bool same_motion(const Engine& a, const Engine& b) {
  const ParticleStore& p = a.particles();
  const ParticleStore& q = b.particles();
  return p.x == q.x && p.v == q.v && p.w == q.w && p.f == q.f && p.t == q.t && p.id == q.id;
}

bool same_state(const Engine& a, const Engine& b) { return same_motion(a, b) && a.particles().kf == b.particles().kf; }

/// Factors varying with height, as a body's depth rule gives them (1 to 3, every grain its own).
Eigen::VectorXd height_factors(const Engine& e, double L) {
  const ParticleStore& p = e.particles();
  Eigen::VectorXd c(p.size());
  for (Eigen::Index i = 0; i < p.size(); ++i) c[i] = 1.0 + 2.0 * (L - p.x(2, i)) / L;
  return c;
}

}  // namespace

TEST_CASE("stiffness factors: all equal to c are the law of c times the stiffness, bit for bit, and all 1 the law itself",
          "[dem][stiffness]") {
  const double L = 0.05;
  for (const bool vec : {false, true}) {
    INFO("vector kernel allowed: " << vec);
    // c = 2: the per-grain path (factors not all 1) against the law of 2 k; 2 k/2 = k exactly
    auto a = box_of(gravel_law(1e5), numerics(1, vec), 343, 7, L);
    auto b = box_of(gravel_law(2e5), numerics(1, vec), 343, 7, L);
    a->set_stiffness_factors(Eigen::VectorXd::Constant(a->particles().size(), 2.0));
    REQUIRE(a->initialize().ok());
    REQUIRE(b->initialize().ok());
    CHECK(a->critical_dt() == b->critical_dt());
    REQUIRE(a->advance(600).ok());
    REQUIRE(b->advance(600).ok());
    CHECK(a->counters().rebuilds > 1);
    CHECK(a->monitors().contacts > 300);
    CHECK(a->monitors().wall_contacts > 50);
    CHECK(same_motion(*a, *b));
    CHECK(a->planes()[0].force == b->planes()[0].force);
    // all 1: the law's own run (the uniform body of before)
    auto c1 = box_of(gravel_law(1e5), numerics(1, vec), 343, 7, L);
    auto d1 = box_of(gravel_law(1e5), numerics(1, vec), 343, 7, L);
    c1->set_stiffness_factors(Eigen::VectorXd::Ones(c1->particles().size()));
    REQUIRE(c1->initialize().ok());
    REQUIRE(d1->initialize().ok());
    REQUIRE(c1->advance(600).ok());
    REQUIRE(d1->advance(600).ok());
    CHECK(same_state(*c1, *d1));
  }
}

TEST_CASE("stiffness factors: two grains of unequal factors touch as their balls in series, a grain and a wall as its ball and a wall ball",
          "[dem][stiffness]") {
  // at rest (no damping force), no gravity: the force of the initial state is k_c δ exactly
  const double k = 1e5, R = 0.005, delta = 1e-5;
  ContactSpec law = gravel_law(k);
  EngineSpec es = numerics(1, true);
  es.gravity[2] = 0.0;
  es.spatial_sort = false;
  Engine e(law, es);
  Eigen::Matrix3Xd x(3, 3);
  x.col(0) << 0.02, 0.02, 0.02;
  x.col(1) << 0.02 + 2 * R - delta, 0.02, 0.02;   // touches grain 0 by delta
  x.col(2) << 0.05, 0.02, R - delta;               // touches the floor by delta
  e.particles().add(x, Eigen::VectorXd::Constant(3, R), law.density);
  PlaneWall floor;
  floor.name = "floor";
  e.add_plane(floor);
  Eigen::VectorXd c(3);
  c << 1.0, 3.0, 2.5;
  e.set_stiffness_factors(c);
  REQUIRE(e.initialize().ok());
  const ParticleStore& p = e.particles();
  // balls c_0 k and c_1 k in series: k c_0 c_1 / (c_0 + c_1) = 0.75 k
  const double k01 = k * c[0] * c[1] / (c[0] + c[1]);
  CHECK(p.f(0, 0) == Approx(-k01 * delta).epsilon(1e-9));
  CHECK(p.f(0, 1) == -p.f(0, 0));
  // grain 2 (c = 2.5) on the floor: its ball in series with a wall ball of its stiffness, c k / 2
  CHECK(p.f(2, 2) == Approx(0.5 * c[2] * k * delta).epsilon(1e-9));
  CHECK(-e.planes()[0].force[2] == Approx(0.5 * c[2] * k * delta).epsilon(1e-9));
  // the time step follows the stiffest ball: sqrt(m_min / (c_max k))
  CHECK(e.critical_dt() == std::sqrt(p.m.minCoeff() / (k * 3.0)));
  // the elastic energy is the contacts' own: ½ k_c δ² for each
  CHECK(e.monitors().elastic_energy ==
        Approx(0.5 * k01 * delta * delta + 0.5 * 0.5 * c[2] * k * delta * delta).epsilon(1e-6));
  // bad factors: one message naming the slot and the value, the engine unchanged
  Eigen::VectorXd bad = c;
  bad[1] = 0.0;
  CHECK_THROWS_AS(e.set_stiffness_factors(bad), UserError);
  CHECK_THROWS_AS(e.set_stiffness_factors(Eigen::VectorXd::Ones(2)), UserError);
  CHECK(e.particles().kf == c);
}

TEST_CASE("stiffness factors: bit-identical on 1 and 2 threads, on both kernels, and across a checkpoint",
          "[dem][stiffness][determinism]") {
  const double L = 0.06;
  auto run = [&](int threads, bool vec, std::string* mid) {
    auto eng = box_of(gravel_law(1e5), numerics(threads, vec), 512, 11, L);
    eng->set_stiffness_factors(height_factors(*eng, L));
    REQUIRE(eng->initialize().ok());
    REQUIRE(eng->set_dt(0.2 * eng->critical_dt()).ok());
    REQUIRE(eng->advance(400).ok());
    if (mid) *mid = eng->checkpoint();
    REQUIRE(eng->advance(400).ok());
    return eng;
  };
  std::string blob;
  auto a = run(1, false, &blob);
  auto b = run(2, false, nullptr);
  auto v1 = run(1, true, nullptr);
  auto v2 = run(2, true, nullptr);
  CHECK(a->counters().rebuilds > 1);
  CHECK(a->monitors().contacts > 400);
  CHECK(same_state(*a, *b));
  CHECK(same_state(*a, *v1));
  CHECK(same_state(*a, *v2));
  // the factors differ from the uniform law's run: the path is really taken
  auto u = box_of(gravel_law(1e5), numerics(1, false), 512, 11, L);
  REQUIRE(u->initialize().ok());
  REQUIRE(u->set_dt(a->dt()).ok());
  REQUIRE(u->advance(800).ok());
  CHECK_FALSE(same_motion(*a, *u));
  // restored half-way (the factors are in the state), continued on 2 threads
  Engine r(ContactSpec{}, EngineSpec{});
  r.restore(blob);
  r.set_threads(2);
  REQUIRE(r.advance(400).ok());
  CHECK(same_state(*a, r));
}
