// Engine-level invariants: energy conservation without damping, thread-count and restart
// invariance, the time-step refusal, the blow-up guard, checkpoint corruption, validation.
#include <string>
#include <unistd.h>
#include <catch2/catch.hpp>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <vector>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "dem/engine.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/reference_scene.hpp"
#include "tests/dem/small_box.hpp"
#include "tests/support/scratch.hpp"

using namespace dembeam;
using namespace dembeam::dem;
namespace fs = std::filesystem;

namespace {

using dembeam::dem::test::small_box;

double total_energy(const Engine& e) {
  const Monitors m = e.monitors();
  return m.kinetic_energy + m.rotational_energy + m.elastic_energy;
}

ContactSpec frictional(double mu) {
  ContactSpec c;
  c.kn = 1e5;
  c.kt = 1e5;
  c.friction = mu;
  return c;
}

EngineSpec base(double dt) {
  EngineSpec e;
  e.dt = dt;
  e.skin = 5e-4;
  return e;
}

bool same_state(const Engine& a, const Engine& b) {
  const ParticleStore& p = a.particles();
  const ParticleStore& q = b.particles();
  return p.x == q.x && p.v == q.v && p.w == q.w && p.f == q.f && p.t == q.t && p.id == q.id;
}

}  // namespace

TEST_CASE("undamped packing conserves total energy (drift < 1e-4 over 1e5 steps)", "[dem][energy]") {
  // frictionless, no dashpot: kinetic + rotational + elastic energy is the invariant of the
  // velocity-Verlet scheme up to O(dt²) errors at contact events; dt = 0.01 sqrt(m_min/k)
  // (at 0.02 the worst drift over 20 seeds spread 5e-5 .. 2.2e-4, half and full lists alike;
  // at 0.01, 2e-5 .. 5e-5 over 5 seeds: the O(dt²) error, 4x smaller)
  ContactSpec c = frictional(0.0);
  auto eng = small_box(c, base(1e-5), 216, 7);
  REQUIRE(eng->initialize().ok());
  const double dtc = eng->critical_dt();
  REQUIRE(eng->set_dt(0.01 * dtc).ok());
  const double e0 = total_energy(*eng);
  double worst = 0;
  for (int chunk = 0; chunk < 100; ++chunk) {
    REQUIRE(eng->advance(1000).ok());
    worst = std::max(worst, std::fabs(total_energy(*eng) / e0 - 1));
  }
  INFO("E0 = " << e0 << " J, worst relative drift " << worst << ", rebuilds " << eng->counters().rebuilds);
  CHECK(eng->counters().rebuilds > 1);  // neighbour rebuilds happened during the run
  CHECK(worst < 1e-4);
}

TEST_CASE("two spheres with a loaded tangential spring conserve energy", "[dem][energy]") {
  ContactSpec c = frictional(1e3);
  EngineSpec e = base(1e-6);
  e.spatial_sort = false;
  Engine eng(c, e);
  Eigen::Matrix3Xd x(3, 2);
  const double r = 5e-3;
  x.col(0) << 0, 0, 0;
  x.col(1) << 2 * r - 2e-4, 0, 0;
  eng.particles().add(x, Eigen::Vector2d(r, r), 2600.0);
  eng.particles().v.col(1) << 0, 0.01, 0.003;
  eng.particles().w.col(0) << 0.5, 1.0, -2.0;
  REQUIRE(eng.initialize().ok());
  const double e0 = total_energy(eng);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    REQUIRE(eng.advance(100).ok());
    worst = std::max(worst, std::fabs(total_energy(eng) / e0 - 1));
  }
  INFO("worst " << worst << " E0 " << e0);
  CHECK(worst < 1e-4);
}

TEST_CASE("energy with friction: tangential springs never create energy", "[dem][energy]") {
  // f large (never slides). The incremental spring loses energy only where the model says so:
  // the normal component removed by the projection when a contact rotates, and the spring
  // energy of contacts that open. So E(t) must never exceed E0 (beyond round-off), its loss
  // must be bounded, and the spring energy must be present in the elastic energy.
  ContactSpec c = frictional(1e3);
  EngineSpec es = base(1e-5);
  es.initial_overlap_tolerance = 0.5;  // deliberate initial overlaps up to 0.4 of a radius
  auto eng = small_box(c, es, 125, 11, 0.06, 0.001, 0.2);
  REQUIRE(eng->initialize().ok());
  REQUIRE(eng->set_dt(0.02 * eng->critical_dt()).ok());
  const double e0 = total_energy(*eng);
  double emax = e0, emin = e0;
  for (int chunk = 0; chunk < 30; ++chunk) {
    REQUIRE(eng->advance(1000).ok());
    const double e = total_energy(*eng);
    emax = std::max(emax, e);
    emin = std::min(emin, e);
  }
  INFO("E0 " << e0 << " max " << emax << " min " << emin);
  CHECK(emax / e0 - 1 < 1e-4);
  CHECK(emin / e0 > 0.8);
}

TEST_CASE("thread-count invariance: bit-identical for 1, 2 and 5 threads", "[dem][determinism]") {
  ContactSpec c = frictional(0.3);
  c.gamma_n = 50;
  EngineSpec e = base(2e-5);
  e.gravity[2] = -9.81;
  auto run = [&](int threads) {
    EngineSpec es = e;
    es.threads = threads;
    es.parallel_min = 0;  // really run the 1000 grains on 2 threads
    auto eng = small_box(c, es, 1000, 3, 0.12);
    REQUIRE(eng->initialize().ok());
    REQUIRE(eng->advance(1500).ok());
    return eng;
  };
  auto a = run(1), b = run(2), a2 = run(1), b2 = run(2);
  // 5 threads on 4 blocks of rows: one thread has no rows, and the pairs of a row reach back
  // over several threads' rows (compute_pairs: the export rows before the barrier)
  auto c5 = run(5);
  CHECK(a->counters().rebuilds > 1);
  CHECK(same_state(*a, *a2));  // same thread count: bit-identical
  CHECK(same_state(*b, *b2));
  CHECK(same_state(*a, *b));   // across thread counts: bit-identical too (no reduction order)
  CHECK(same_state(*a, *c5));
  CHECK(a->planes()[4].force == b->planes()[4].force);
}

TEST_CASE("advance(n) equals n calls of step() bit for bit on 1 to 3 threads", "[dem][determinism]") {
  // advance() runs each step's first halves inside the sweep (compute_pairs `ahead`; here
  // from any size on) when the step before has bounded every displacement below the half
  // skin; otherwise integrate_first decides the rebuild exactly. It also writes the pair
  // results of all but its last step to rings. step() always takes the plain path. Rattling
  // grains, local damping, gravity and a servo wall (which moves, and so forces rebuilds)
  // exercise both paths and their switches; both kernels, and the scalar one with rolling
  // resistance (whose moments are found by pair, not by result line); on 2 and 3 threads the
  // export rows' first halves before the barrier.
  for (int run = 0; run < 5; ++run) {
    const int variant = run < 3 ? run : 1, threads = run < 3 ? 1 : run - 1;
    const bool vec = variant == 1;
    ContactSpec c = frictional(0.3);
    c.gamma_n = 50;
    if (variant == 2) c.rolling_friction = 0.1;
    EngineSpec e = base(2e-5);
    e.gravity[2] = -9.81;
    e.local_damping = 0.3;
    e.vector_kernel = vec;
    e.threads = threads;
    e.parallel_min = 0;
    auto make = [&] {
      auto eng = small_box(c, e, 1000, 11, 0.12, 0.5, 0.04);
      eng->set_ahead_min_rows(0);
      PlaneWall& top = eng->planes()[5];
      top.motion = WallMotion::kServo;
      top.target_stress = 2e3;
      top.area = 0.12 * 0.12;
      top.servo_max_velocity = 0.05;
      return eng;
    };
    auto a = make(), b = make();
    REQUIRE(a->initialize().ok());
    REQUIRE(b->initialize().ok());
    REQUIRE(a->advance(1500).ok());
    for (int k = 0; k < 1500; ++k) REQUIRE(b->step().ok());
    INFO((vec ? "AVX-512" : "scalar") << " kernel" << (variant == 2 ? " with rolling resistance" : "") << ", "
                                       << threads << " thread(s): " << a->counters().ahead_steps << " steps ahead, "
                                       << a->counters().rebuilds << " builds");
    CHECK(a->counters().rebuilds > 3);
    CHECK(a->counters().rebuilds == b->counters().rebuilds);
    CHECK(a->counters().ahead_steps > 500);     // the fast path was taken ...
    CHECK(a->counters().ahead_steps < 1500 - 3);  // ... and left before every rebuild
    CHECK(b->counters().ahead_steps == 0);
    CHECK(same_state(*a, *b));
    CHECK(a->planes()[5].point == b->planes()[5].point);
    CHECK(a->planes()[5].force == b->planes()[5].force);
  }
}

TEST_CASE("advance(n, observer) shows at every step what a step() loop shows", "[dem][determinism]") {
  // The cells' push: a pile moved at a set velocity through the grains (its motion forces
  // rebuilds), a servo top wall, and a quantity read from the walls after every step. The
  // observer runs where a caller of step() would read: after the guards and the servo update.
  // Every sample must be equal, on 1 and 2 threads, with the first halves inside the sweep.
  for (int threads : {1, 2}) {
    ContactSpec c = frictional(0.3);
    c.gamma_n = 50;
    EngineSpec e = base(2e-5);
    e.local_damping = 0.3;
    e.threads = threads;
    e.parallel_min = 0;
    auto make = [&] {
      auto eng = small_box(c, e, 1000, 11, 0.12, 0.5, 0.04);
      eng->set_ahead_min_rows(0);
      PlaneWall& top = eng->planes()[5];
      top.motion = WallMotion::kServo;
      top.target_stress = 2e3;
      top.area = 0.12 * 0.12;
      top.servo_max_velocity = 0.05;
      CylinderWall& pile = eng->pile();  // between the lattice columns, no initial overlap
      pile.active = true;
      pile.radius = 0.002;
      pile.centre = {0.06, 0.06, 0.06};
      pile.friction = 0.3;
      return eng;
    };
    struct Sample {
      double t, fx, fy, fz, cx, top, ftop;
      bool operator==(const Sample&) const = default;
    };
    auto sample = [](const Engine& g) {
      return Sample{g.time(), g.pile().force[0], g.pile().force[1], g.pile().force[2], g.pile().centre[0],
                    g.planes()[5].point[2], g.planes()[5].force[2]};
    };
    auto a = make(), b = make();
    REQUIRE(a->initialize().ok());
    REQUIRE(b->initialize().ok());
    a->pile().velocity = b->pile().velocity = {0.2, 0.0, 0.0};
    std::vector<Sample> sa, sb;
    REQUIRE(a->advance(1500, [&](const Engine& g) { sa.push_back(sample(g)); }).ok());
    for (int k = 0; k < 1500; ++k) {
      REQUIRE(b->step().ok());
      sb.push_back(sample(*b));
    }
    INFO(threads << " thread(s): " << a->counters().ahead_steps << " steps ahead, " << a->counters().rebuilds
                 << " builds, pile contacts " << a->pile().n_contacts);
    CHECK(a->counters().rebuilds > 3);
    CHECK(a->counters().ahead_steps > 500);
    CHECK(a->pile().n_contacts > 0);  // the pile pushes grains: its force is a real sample
    REQUIRE(sa.size() == 1500);
    CHECK(sa == sb);
    CHECK(same_state(*a, *b));
    // pair results are an earlier step's inside advance(): refused from an observer
    CHECK_THROWS_AS(a->advance(2, [](const Engine& g) { (void)g.monitors(); }), InternalError);
    CHECK_THROWS_AS(a->advance(2, [](const Engine& g) { (void)g.checkpoint(); }), InternalError);
  }
}

TEST_CASE("engines initialized and run inside an outer parallel region equal serial ones", "[dem][determinism]") {
  // The hybrid builds its cells on several threads: initialize() is then called inside the
  // caller's OpenMP region, and its neighbour build must bind to a team of its own (it crashed
  // when its orphaned worksharing bound to the caller's team). Two engines per outer thread,
  // each later stepped; every one equals the same engine built and run serially.
  ContactSpec c = frictional(0.3);
  c.gamma_n = 50;
  EngineSpec e = base(2e-5);
  e.gravity[2] = -9.81;
  e.parallel_min = 0;
  e.threads = 2;
  auto make = [&] { return small_box(c, e, 1000, 3, 0.12); };
  auto serial = make();
  REQUIRE(serial->initialize().ok());
  REQUIRE(serial->advance(300).ok());
  constexpr int kEngines = 4;
  std::vector<std::unique_ptr<Engine>> eng(kEngines);
  std::vector<int> ok(kEngines, 0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(2)
  for (int k = 0; k < kEngines; ++k) {
    eng[static_cast<std::size_t>(k)] = make();
    ok[static_cast<std::size_t>(k)] = eng[static_cast<std::size_t>(k)]->initialize().ok() &&
                                      eng[static_cast<std::size_t>(k)]->advance(300).ok();
  }
  for (int k = 0; k < kEngines; ++k) {
    INFO("engine " << k);
    REQUIRE(ok[static_cast<std::size_t>(k)] == 1);
    CHECK(eng[static_cast<std::size_t>(k)]->counters().listed_pairs == serial->counters().listed_pairs);
    CHECK(same_state(*serial, *eng[static_cast<std::size_t>(k)]));
  }
}

TEST_CASE("scalar and AVX-512 pair kernels give identical bits on every law option", "[dem][determinism]") {
  if (!avx512_available()) {
    WARN("this CPU has no AVX-512: only the scalar kernel runs here");
    return;
  }
  // frictional, sliding, damped; each option of the full law in turn (rolling resistance is
  // scalar-only, the dispatcher falls back)
  struct Variant {
    const char* name;
    void (*set)(ContactSpec&);
  };
  const Variant variants[] = {
      {"LAMMPS hooke/history", [](ContactSpec& c) { c.gamma_n = 50; c.gamma_t = 20; }},
      {"ball modulus (per pair)", [](ContactSpec& c) {
         c.stiffness_mode = StiffnessMode::kBallModulus; c.youngs_modulus = 2e6; c.kt_over_kn = 0.7; }},
      {"critical damping", [](ContactSpec& c) {
         c.damping_mode = DampingMode::kCriticalRatio; c.zeta_n = 0.3; c.zeta_t = 0.1; }},
      {"rotate + no tension", [](ContactSpec& c) {
         c.projection = ShearProjection::kRotate; c.no_tension = true; c.gamma_n = 80; }},
      {"frictionless", [](ContactSpec& c) { c.friction = 0.0; }},
  };
  for (const Variant& v : variants) {
    ContactSpec c = frictional(0.3);
    v.set(c);
    auto run = [&](bool vec, int variant_bits) {
      EngineSpec es = base(1e-5);
      es.gravity[2] = -9.81;
      es.vector_kernel = vec;
      es.threads = 1;
      auto eng = small_box(c, es, 343, 5, 0.07, 0.3, 0.1);
      eng->set_kernel_variant(variant_bits);
      REQUIRE(eng->initialize().ok());
      REQUIRE(eng->set_dt(0.2 * eng->critical_dt()).ok());
      REQUIRE(eng->advance(800).ok());
      return eng;
    };
    // (also the AVX-512 kernels' older forms kept for in-process A/B timing)
    auto s = run(false, 0), a = run(true, 0), o = run(true, kVariantTableGather | kVariantNoSlideBranch);
    INFO(v.name);
    CHECK(s->counters().rebuilds > 1);
    CHECK(s->monitors().contacts > 300);
    CHECK(same_state(*s, *a));
    CHECK(same_state(*s, *o));
  }
}

TEST_CASE("rolling resistance switched on mid-run: checkpointed, and it brakes the spins", "[dem][contact]") {
  // the per-pair rolling moments are sized when the law changes (set_contact), not only at a
  // neighbour build; a checkpoint taken after the switch (and, for the elastic-plastic model,
  // one taken later, with loaded rolling springs) restores and continues bit for bit. The
  // constant torque dissipates at every turning contact; the rolling spring only when it slips.
  for (RollingModel model : {RollingModel::kConstantTorque, RollingModel::kElasticPlastic}) {
  const bool spring = model == RollingModel::kElasticPlastic;
  ContactSpec c = frictional(0.3);
  c.gamma_n = 50;
  EngineSpec es = base(1e-5);
  es.gravity[2] = -9.81;
  auto free_spin = small_box(c, es, 216, 3, 0.06, 0.3, 0.1);
  auto braked = small_box(c, es, 216, 3, 0.06, 0.3, 0.1);
  REQUIRE(free_spin->initialize().ok());
  REQUIRE(braked->initialize().ok());
  REQUIRE(free_spin->advance(200).ok());
  REQUIRE(braked->advance(200).ok());
  REQUIRE(same_state(*free_spin, *braked));
  ContactSpec cr = c;
  cr.rolling_friction = 0.2;
  cr.rolling_model = model;
  braked->set_contact(cr);
  const std::string blob = braked->checkpoint();
  REQUIRE(free_spin->advance(400).ok());
  REQUIRE(braked->advance(200).ok());
  const std::string loaded = braked->checkpoint();
  REQUIRE(braked->advance(200).ok());
  const double wf = free_spin->particles().w.colwise().norm().mean();
  const double wb = braked->particles().w.colwise().norm().mean();
  INFO((spring ? "elastic-plastic" : "constant torque") << ": mean spin free " << wf << ", braked " << wb);
  CHECK(wb < (spring ? 1.0 : 0.9) * wf);
  Engine restored(ContactSpec{}, EngineSpec{});
  restored.restore(blob);
  REQUIRE(restored.advance(400).ok());
  CHECK(same_state(restored, *braked));
  Engine restored_late(ContactSpec{}, EngineSpec{});
  restored_late.restore(loaded);
  REQUIRE(restored_late.advance(200).ok());
  CHECK(same_state(restored_late, *braked));
  }
}

TEST_CASE("a pair's forces on its two grains are exact negatives (Newton's third law bit for bit)", "[dem][contact]") {
  // one frictional, damped, spinning pair: the force on 0 is minus the force on 1 exactly,
  // for both kernels, over many steps of loading and sliding
  for (bool vec : {false, true}) {
    ContactSpec c = frictional(0.2);
    c.gamma_n = 30;
    c.gamma_t = 10;
    EngineSpec e = base(1e-6);
    e.spatial_sort = false;
    e.vector_kernel = vec;
    Engine eng(c, e);
    Eigen::Matrix3Xd x(3, 2);
    x.col(0) << 0, 0, 0;
    x.col(1) << 4e-3 + 5e-3 - 1e-4, 1e-4, -2e-4;
    eng.particles().add(x, Eigen::Vector2d(4e-3, 5e-3), 2600.0);
    eng.particles().v.col(1) << -0.01, 0.05, 0.02;
    eng.particles().w.col(0) << 3.0, -1.0, 2.0;
    REQUIRE(eng.initialize().ok());
    int touching = 0;
    for (int k = 0; k < 300; ++k) {  // contact duration ≈ π sqrt(m*/k) ≈ 210 steps
      REQUIRE(eng.advance(1).ok());
      const ParticleStore& p = eng.particles();
      if (p.f.col(0).squaredNorm() > 0) ++touching;
      CHECK(p.f.col(0) == -p.f.col(1));
    }
    CHECK(touching > 100);
  }
}

TEST_CASE("restart invariance: checkpoint half-way, restore, continue bit-identically", "[dem][checkpoint]") {
  ContactSpec c = frictional(0.3);
  c.gamma_n = 50;
  EngineSpec e = base(2e-5);
  e.gravity[2] = -9.81;
  e.parallel_min = 0;  // the threads below are real
  e.threads = 1;
  auto ref = small_box(c, e, 500, 5, 0.1);
  ref->planes()[5].motion = WallMotion::kServo;  // servo state is part of the checkpoint
  ref->planes()[5].target_stress = 2e3;
  REQUIRE(ref->initialize().ok());
  REQUIRE(ref->advance(600).ok());
  const std::string blob = ref->checkpoint();
  REQUIRE(ref->advance(600).ok());

  Engine restored(ContactSpec{}, EngineSpec{});
  restored.restore(blob);
  REQUIRE(restored.advance(600).ok());
  CHECK(same_state(*ref, restored));
  CHECK(restored.planes()[5].point == ref->planes()[5].point);
  CHECK(restored.counters().steps == ref->counters().steps);
  // restored, then run on 2 threads: the pair-result rings are laid out for the new team
  // (after one step that writes res_) and the run still equals the 1-thread one
  Engine restored2(ContactSpec{}, EngineSpec{});
  restored2.restore(blob);
  restored2.set_threads(2);
  REQUIRE(restored2.advance(600).ok());
  CHECK(same_state(*ref, restored2));

  // also through a file
  const auto file = dembeam::test::scratch_path("ckpt.bin");
  ref->save_checkpoint(file);
  Engine from_file(ContactSpec{}, EngineSpec{});
  from_file.load_checkpoint(file);
  CHECK(same_state(*ref, from_file));
  std::filesystem::remove(file);
}

TEST_CASE("restores inside a caller's parallel region: each thread its own engine, as serially",
          "[dem][checkpoint]") {
  // The hybrid restores its cells on several threads at once. Engines of different sizes, restored
  // by the threads of one team (one thread two of them, so the threads meet the engine's internal
  // worksharing a different number of times), must continue exactly like serial restores.
  ContactSpec c = frictional(0.3);
  EngineSpec e = base(2e-5);
  e.gravity[2] = -9.81;
  e.threads = 1;
  std::vector<std::string> blobs;
  std::vector<std::unique_ptr<Engine>> refs;
  for (int k = 0; k < 3; ++k) {
    auto ref = small_box(c, e, 150 + 90 * k, 11 + static_cast<unsigned>(k), 0.06);
    REQUIRE(ref->initialize().ok());
    REQUIRE(ref->advance(200).ok());
    blobs.push_back(ref->checkpoint());
    REQUIRE(ref->advance(300).ok());
    refs.push_back(std::move(ref));
  }
  std::vector<std::unique_ptr<Engine>> restored(3);
  for (auto& r : restored) r = std::make_unique<Engine>(ContactSpec{}, EngineSpec{});
  int team = 0;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    team = omp_get_num_threads();
    if (omp_get_thread_num() == 0) {
      restored[0]->restore(blobs[0]);
      restored[2]->restore(blobs[2]);
    } else {
      restored[1]->restore(blobs[1]);
    }
  }
  for (int k = 0; k < 3; ++k) {
    REQUIRE(restored[k]->advance(300).ok());
    CHECK(same_state(*refs[k], *restored[k]));
  }
  if (team < 2) WARN("OpenMP gave a team of " << team << ": the concurrent part was not exercised");
}

TEST_CASE("a checkpoint taken before initialize() restores and then runs like the original", "[dem][checkpoint]") {
  // no neighbour list yet: nothing per pair to restore or derive
  ContactSpec c = frictional(0.3);
  EngineSpec e = base(2e-5);
  e.gravity[2] = -9.81;
  auto ref = small_box(c, e, 125, 9, 0.05, 0.2);
  const std::string blob = ref->checkpoint();
  Engine restored(ContactSpec{}, EngineSpec{});
  restored.restore(blob);
  REQUIRE(ref->initialize().ok());
  REQUIRE(restored.initialize().ok());
  REQUIRE(ref->advance(300).ok());
  REQUIRE(restored.advance(300).ok());
  CHECK(same_state(*ref, restored));
}

TEST_CASE("a saved engine state is one core/blob frame: damage, another version and the unframed layout of before are refused naming the file",
          "[dem][checkpoint]") {
  auto eng = small_box(frictional(0.3), base(2e-5), 64, 1);
  REQUIRE(eng->initialize().ok());
  REQUIRE(eng->advance(10).ok());
  const std::string payload = eng->checkpoint();
  const fs::path file = dembeam::test::scratch_path("engine_frame.bin");
  eng->save_checkpoint(file);
  std::string good;
  {
    std::ifstream in(file, std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // one frame around the payload, nothing framed inside it
  REQUIRE(good.size() == blob::kHeaderBytes + payload.size() + blob::kTrailerBytes);
  CHECK(good.compare(0, 8, std::string(blob::kMagic, 8)) == 0);
  CHECK(good.substr(blob::kHeaderBytes, payload.size()) == payload);
  CHECK(payload.find("DBDEMCKP") == std::string::npos);
  CHECK(payload.find(std::string(blob::kMagic, 8)) == std::string::npos);
  std::uint32_t kind = 0, version = 0;
  std::memcpy(&kind, good.data() + 8, 4);
  std::memcpy(&version, good.data() + 12, 4);
  CHECK(kind == static_cast<std::uint32_t>(blob::Kind::kDemEngineState));
  CHECK(version == kEngineStateVersion);
  Engine other(ContactSpec{}, EngineSpec{});
  auto message = [&](const std::string& b) {
    { std::ofstream(file, std::ios::binary | std::ios::trunc) << b; }
    try {
      other.load_checkpoint(file);
    } catch (const UserError& e) {
      CHECK(e.exit_code() == 3);
      const std::string m = e.what();
      CHECK(m.find(file.string()) != std::string::npos);
      return m;
    }
    return std::string("no error");
  };
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  CHECK_THAT(message(flipped), Catch::Contains("checksum mismatch"));
  CHECK_THAT(message(good.substr(0, good.size() - 100)), Catch::Contains("truncated"));
  std::string newer = good;
  newer[12] = 99;  // a version this build does not read
  CHECK_THAT(message(newer), Catch::Contains("version 99 is newer"));
  // layout 9 wrote its own frame: "DBDEMCKP" | u32 9 | u64 bytes | payload | u64 FNV-1a
  std::string old = "DBDEMCKP";
  const std::uint32_t v9 = 9;
  const std::uint64_t len = payload.size(), h = blob::fnv1a64(payload);
  old.append(reinterpret_cast<const char*>(&v9), 4).append(reinterpret_cast<const char*>(&len), 8);
  old += payload;
  old.append(reinterpret_cast<const char*>(&h), 8);
  CHECK_THAT(message(old), Catch::Contains("bad magic"));
  CHECK_THAT(message("hello world, this is not a checkpoint"), Catch::Contains("bad magic"));
  CHECK(message(good) == "no error");
  CHECK(same_state(*eng, other));
  // an unframed payload that does not parse is refused too, never misread
  CHECK_THROWS_AS(other.restore(payload.substr(0, payload.size() - 100)), UserError);
  fs::remove(file);
}

TEST_CASE("a time step above the stable one is refused with a message", "[dem][guard]") {
  auto eng = small_box(frictional(0.3), base(1.0), 27, 2);  // 1 s: absurd
  const StepReport r = eng->initialize();
  CHECK_FALSE(r.ok());
  CHECK_THAT(r.cause, Catch::Contains("refused") && Catch::Contains("stable limit"));
  auto ok = small_box(frictional(0.3), base(1e-5), 27, 2);
  REQUIRE(ok->initialize().ok());
  CHECK_FALSE(ok->set_dt(ok->stable_dt() * 1.01).ok());
  CHECK(ok->set_dt(ok->stable_dt() * 0.99).ok());
}

TEST_CASE("the blow-up guard stops the run with step, particle and cause", "[dem][guard]") {
  auto eng = small_box(frictional(0.3), base(1e-5), 27, 2);
  REQUIRE(eng->initialize().ok());
  REQUIRE(eng->advance(5).ok());
  eng->particles().v(0, 13) = 1e4;  // a particle shot at 10 km/s: moves 0.1 m per step
  const std::int64_t id = eng->particles().id[13];
  const StepReport r = eng->advance(100);
  CHECK_FALSE(r.ok());
  CHECK(r.particle == id);
  CHECK(r.step == 6);
  CHECK_THAT(r.cause, Catch::Contains("blow-up"));

  auto nan = small_box(frictional(0.3), base(1e-5), 27, 2);
  REQUIRE(nan->initialize().ok());
  nan->particles().v(2, 4) = std::nan("");
  const StepReport rn = nan->step();
  CHECK_FALSE(rn.ok());
  CHECK(rn.particle == nan->particles().id[4]);
  CHECK_THAT(rn.cause, Catch::Contains("non-finite"));
}

TEST_CASE("a guard that fires inside advance() leaves the state step() leaves, without stale pair forces", "[dem][guard]") {
  // a huge gravity: the free grains pass the blow-up limit (0.25 r_min per step) after a few
  // steps of one advance(). The state and the report equal those of single steps; the pair
  // results of the failed step went to the rings (nobody was to read them), so res_ would
  // hold an older step's: monitors() must not present those as the failed state's stress.
  EngineSpec e = base(1e-5);
  e.gravity[2] = -3e6;
  auto a = small_box(frictional(0.3), e, 27, 2);
  auto b = small_box(frictional(0.3), e, 27, 2);
  REQUIRE(a->initialize().ok());
  REQUIRE(b->initialize().ok());
  const StepReport ra = a->advance(100);
  StepReport rb;
  for (int k = 0; k < 100 && rb.ok(); ++k) rb = b->step();
  REQUIRE_FALSE(ra.ok());
  REQUIRE_FALSE(rb.ok());
  CHECK(ra.step > 2);  // not the first step of the advance()
  CHECK(ra.step == rb.step);
  CHECK(ra.cause == rb.cause);
  CHECK(same_state(*a, *b));
  CHECK(std::isfinite(b->monitors().mean_stress_pair));
  CHECK(std::isnan(a->monitors().mean_stress_pair));
}

TEST_CASE("invalid configuration lists every problem (key, value, rule)", "[dem][spec]") {
  ContactSpec c;
  c.kn = -1;
  c.friction = -0.1;
  EngineSpec e;
  e.dt = 0;
  e.local_damping = 1.5;
  std::vector<Problem> p = c.validate();
  CHECK(p.size() == 2);
  p = e.validate();
  CHECK(p.size() == 2);
  try {
    Engine eng(c, e);
    FAIL("no throw");
  } catch (const UserError& err) {
    CHECK_THAT(std::string(err.what()), Catch::Contains("contact.kn = -1") &&
                                        Catch::Contains("engine.local_damping = 1.5"));
  }
}

TEST_CASE("named gravels and stress-dependent stiffness (seed Table 1, Eq 2)", "[dem][spec]") {
  const GravelSpec g = named_gravel("126");
  CHECK(g.stiffness_at(50e3) == 4.0e5);
  CHECK(g.stiffness_at(100e3) == 1.0e6);
  CHECK(g.stiffness_at(200e3) == Approx(1.0e6 * std::pow(2.0, 1.33)));
  const GravelSpec h = named_gravel("532");
  CHECK(h.stiffness_at(200e3) == 2.2e6);
  CHECK(h.friction == 0.24);
  CHECK_THROWS_AS(named_gravel("999"), UserError);
  const ContactSpec c = g.contact_at(100e3);
  CHECK(c.validate().empty());
  CHECK(resolve_law(c, false, 0).kn == 0.5e6);  // two balls in series (PFC)
}

TEST_CASE("reference scene: packing file and the LAMMPS virial pressure", "[dem][bench]") {
  // the scene ships with the repository (bench/peers), so a missing file is a failure
  const PackingFile pk =
      read_packing(reference_packing_file(std::filesystem::path(DEMBEAM_SOURCE_DIR) / "bench" / "peers", 20000));
  CHECK(pk.r.size() == 20000);
  auto eng = make_reference_scene(pk, 0);
  const Monitors m = eng->monitors(pk.box.volume());
  // README table: Z = 5.685, virial pressure after the preparation about 98 kPa
  CHECK(m.coordination == Approx(5.685).epsilon(2e-3));
  CHECK(m.mean_stress_pair == Approx(98e3).epsilon(0.03));
}

TEST_CASE("reference scene: every shipped packing is found and read (gzip and xz)", "[dem][bench]") {
  const std::filesystem::path dir = std::filesystem::path(DEMBEAM_SOURCE_DIR) / "bench" / "peers";
  // box sides of bench/peers/README.md (packing_tool.py stats)
  const std::pair<int, double> sizes[] = {{20000, 0.367223}, {50000, 0.497270}, {100000, 0.625868}};
  for (const auto& [n, side] : sizes) {
    const PackingFile pk = read_packing(reference_packing_file(dir, n));
    REQUIRE(pk.r.size() == static_cast<Eigen::Index>(n));
    CHECK(pk.id.front() == 1);
    CHECK(pk.id.back() == n);
    CHECK(pk.box.hi.x() - pk.box.lo.x() == Approx(side).epsilon(2e-6));
    CHECK(pk.r.minCoeff() >= 6.25e-3 - 1e-12);  // uniform in [6.25, 8] mm
    CHECK(pk.r.maxCoeff() <= 8.0e-3 + 1e-12);
  }
  CHECK(reference_packing_file(dir, 100000).extension() == ".xz");
  CHECK_THROWS_AS(reference_packing_file(dir, 12345), UserError);
}

#include "dem/vtk_output.hpp"

TEST_CASE("ParaView output: particles and contact lines with normal force", "[dem][vtk]") {
  auto eng = small_box(frictional(0.3), base(2e-5), 64, 1);
  REQUIRE(eng->initialize().ok());
  const std::string p = vtu_particles(*eng);
  const std::string c = vtu_contacts(*eng);
  CHECK_THAT(p, Catch::Contains("NumberOfPoints=\"64\"") && Catch::Contains("Name=\"stress\"") &&
                    Catch::Contains("Name=\"radius\"") && Catch::Contains("Name=\"force\""));
  const int nc = eng->monitors().contacts;
  CHECK_THAT(c, Catch::Contains("NumberOfCells=\"" + std::to_string(nc) + "\"") &&
                    Catch::Contains("normal_force"));
  const auto dir = dembeam::test::scratch_path("vtk_test");
  {
    OutputDir out(dir);
    VtkSeries series(out, "cell", 5);
    for (int k = 0; k < 10; ++k) {
      REQUIRE(eng->step().ok());
      series.maybe_write(*eng);
    }
    CHECK(series.count() == 2);
  }
  CHECK(std::filesystem::exists(dir / "cell.pvd"));
  CHECK(std::filesystem::exists(dir / "cell_contacts_00000010.vtu"));
  std::filesystem::remove_all(dir);
}

namespace {

/// A loaded packing for the single-precision pair state: 1000 frictional, damped grains with
/// initial overlaps under gravity and a servo top wall at 5 kPa, after 3000 steps in double.
std::string loaded_packing_blob() {
  ContactSpec c = frictional(0.3);
  c.gamma_n = 50;
  EngineSpec e = base(2e-5);
  e.gravity[2] = -9.81;
  e.local_damping = 0.7;
  e.threads = 1;
  auto eng = small_box(c, e, 1000, 7, 0.12, 0.2, 0.06);
  PlaneWall& top = eng->planes()[5];
  top.motion = WallMotion::kServo;
  top.target_stress = 5e3;
  top.area = 0.12 * 0.12;
  top.servo_max_velocity = 0.05;
  REQUIRE(eng->initialize().ok());
  REQUIRE(eng->advance(3000).ok());
  return eng->checkpoint();
}

struct LoadedState {
  double mean_stress = 0, max_overlap = 0, mean_overlap = 0;
  Eigen::Matrix3Xd x;
};

LoadedState loaded_state(const Engine& e) {
  LoadedState s;
  s.mean_stress = e.monitors().mean_stress_pair;
  std::vector<std::int32_t> ci, cj;
  std::vector<double> fn;
  e.contacts(&ci, &cj, &fn);
  const ParticleStore& p = e.particles();
  for (std::size_t k = 0; k < ci.size(); ++k) {
    const double d = p.r[ci[k]] + p.r[cj[k]] - (p.x.col(ci[k]) - p.x.col(cj[k])).norm();
    s.max_overlap = std::max(s.max_overlap, d);
    s.mean_overlap += d / static_cast<double>(ci.size());
  }
  s.x = p.x;
  return s;
}

}  // namespace

TEST_CASE("single-precision pair state: costs less accuracy than halving the time step", "[dem][numerics]") {
  // From one loaded packing (1000 frictional grains at about 120 kPa, after 3000 steps), 1000
  // more steps four ways: the double state (the reference), the single-precision state, the
  // double state with every coordinate one ulp up, and the double state at dt/2 (2000 steps).
  // The single state's difference from the reference must stay below the integrator's own
  // (dt/2), on the mean pair stress, the largest and the mean overlap and the positions. The
  // one-ulp run shows how far the packing's own chaos carries the smallest perturbation
  // (measured: 4e-7 of the stress, 2e-7 m of a position; single 4e-6, 5e-5 m; dt/2 5e-4,
  // 6e-5 m).
  const std::string blob = loaded_packing_blob();
  const int n = 1000;
  auto cont = [&](bool single, int mode) {  // mode 0 plain, 1 every coordinate one ulp up, 2 dt/2
    EngineSpec s = base(2e-5);
    s.single_pair_state = single;
    Engine eng(ContactSpec{}, s);
    eng.restore(blob);
    if (mode == 1)
      for (Eigen::Index k = 0; k < eng.particles().x.size(); ++k)
        eng.particles().x.data()[k] = std::nextafter(eng.particles().x.data()[k], 1.0);
    if (mode == 2) REQUIRE(eng.set_dt(0.5 * eng.dt()).ok());
    REQUIRE(eng.advance(mode == 2 ? 2 * n : n).ok());
    return loaded_state(eng);
  };
  const LoadedState ref = cont(false, 0), ulp = cont(false, 1), half = cont(false, 2), sp = cont(true, 0);
  REQUIRE(ref.mean_stress > 5e4);  // loaded: far above the 5 kPa of the top wall
  auto diff = [&](const LoadedState& s) {
    return std::vector<double>{std::fabs(s.mean_stress / ref.mean_stress - 1), std::fabs(s.max_overlap / ref.max_overlap - 1),
                               std::fabs(s.mean_overlap / ref.mean_overlap - 1), (s.x - ref.x).cwiseAbs().maxCoeff()};
  };
  const std::vector<double> du = diff(ulp), dh = diff(half), ds = diff(sp);
  const char* what[] = {"mean pair stress", "max overlap", "mean overlap", "max |dx| [m]"};
  for (int k = 0; k < 4; ++k) {
    INFO(what[k] << ": single " << ds[k] << ", one ulp " << du[k] << ", dt/2 " << dh[k]);
    CHECK(ds[k] > 0.0);      // the option is on: another trajectory
    CHECK(ds[k] < dh[k]);
  }
}

TEST_CASE("single-precision pair state: bits independent of threads, kernel, advance() and restart", "[dem][determinism]") {
  // The float history and the rounded results (32-byte lines in the rings, double lines in
  // res_) keep every invariance of the double state: 1 and 2 threads, scalar and AVX-512,
  // advance(n) and n step() calls, and a checkpoint restored half-way. Rebuilds carry the
  // float history over.
  ContactSpec c = frictional(0.3);
  c.gamma_n = 50;
  EngineSpec e = base(2e-5);
  e.gravity[2] = -9.81;
  e.local_damping = 0.3;
  e.parallel_min = 0;
  e.single_pair_state = true;
  auto make = [&](int threads, bool vec) {
    EngineSpec es = e;
    es.threads = threads;
    es.vector_kernel = vec;
    auto eng = small_box(c, es, 512, 11, 0.096, 0.5, 0.04);
    eng->set_ahead_min_rows(0);
    REQUIRE(eng->initialize().ok());
    return eng;
  };
  auto a = make(1, true), b = make(2, true), s = make(1, false), k = make(1, true);
  REQUIRE(a->advance(400).ok());
  const std::string blob = a->checkpoint();
  REQUIRE(a->advance(400).ok());
  REQUIRE(b->advance(800).ok());
  REQUIRE(s->advance(800).ok());
  for (int q = 0; q < 800; ++q) REQUIRE(k->step().ok());
  Engine r(ContactSpec{}, e);
  r.restore(blob);
  r.set_threads(2);
  REQUIRE(r.advance(400).ok());
  INFO(a->counters().rebuilds << " builds, " << a->counters().ahead_steps << " steps ahead");
  CHECK(a->counters().rebuilds > 2);
  CHECK(a->counters().ahead_steps > 200);
  CHECK(same_state(*a, *b));
  CHECK(same_state(*a, *s));
  CHECK(same_state(*a, *k));
  CHECK(same_state(*a, r));
  // and it is another trajectory than the double state's
  EngineSpec ed = e;
  ed.single_pair_state = false;
  ed.threads = 1;
  auto d = small_box(c, ed, 512, 11, 0.096, 0.5, 0.04);
  REQUIRE(d->initialize().ok());
  REQUIRE(d->advance(800).ok());
  CHECK_FALSE(same_state(*a, *d));
}
