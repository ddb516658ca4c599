// The DEM engine state reader against damaged content (what the fuzz target
// tests/fuzz/fuzz_checkpoint.cpp does at random, here systematically and in every CI run, under
// ASan + UBSan there). The state is one core/blob payload with no frame of its own, so damage
// reaches the parser as it is (inside a saved object it would sit behind that object's valid
// checksum): every byte of a real state is overwritten with 0x02 and 0xFF (invalid bool and enum
// bytes, negative sizes), and every 8-byte window that holds a count-like value with absurd
// counts (2^31, 2^61, 2^63 + 1, 2^64 − 1: sizes whose byte count overflows). restore() must
// either accept the state (and then write one that restores again) or throw UserError — never
// another exception, a huge allocation, an out-of-bounds read or undefined behaviour. The payload
// layout is not assumed, so the test follows format changes by itself.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "dem/engine.hpp"

using namespace dembeam;
using namespace dembeam::dem;

namespace {

/// A small engine with every part of the state in use: two grains in contact (pair history),
/// a servo and a kinematic plane wall, the pile, after a few steps.
std::unique_ptr<Engine> sample_engine() {
  ContactSpec c;
  c.kn = c.kt = 1e5;
  c.friction = 0.3;
  c.no_tension = true;
  c.rolling_friction = 0.05;
  EngineSpec s;
  s.dt = 1e-6;
  s.skin = 5e-4;
  s.gravity[2] = -9.81;
  auto owner = std::make_unique<Engine>(c, s);
  Engine& e = *owner;
  Eigen::Matrix3Xd x(3, 2);
  x.col(0) << 0.01, 0.01, 0.005;
  x.col(1) << 0.0199, 0.01, 0.005;
  e.particles().add(x, Eigen::VectorXd::Constant(2, 0.005), c.density);
  PlaneWall floor;
  floor.name = "floor";
  floor.motion = WallMotion::kKinematic;
  floor.velocity = {0, 0, 1e-3};
  e.add_plane(floor);
  PlaneWall top;
  top.name = "top";
  top.point = {0, 0, 0.0101};
  top.normal = {0, 0, -1};
  top.motion = WallMotion::kServo;
  top.target_stress = 100.0;
  top.area = 4e-4;
  e.add_plane(top);
  e.pile().active = true;
  e.pile().centre = {0.0150, 0.0153, 0.005};
  e.pile().radius = 0.0005;
  e.pile().z_min = 0.0;
  e.pile().z_max = 0.01;
  e.set_stiffness_factors((Eigen::VectorXd(2) << 1.0, 1.5).finished());
  REQUIRE(e.initialize().ok());
  REQUIRE(e.advance(10).ok());
  return owner;
}

std::string sample_checkpoint() { return sample_engine()->checkpoint(); }

enum class Outcome { kAccepted, kRefused, kOther };

Outcome try_restore(const std::string& blob, std::string* what) {
  const ContactSpec c;
  const EngineSpec s;
  Engine e(c, s);
  try {
    e.restore(blob);
  } catch (const UserError&) {
    return Outcome::kRefused;
  } catch (const std::exception& ex) {
    *what = ex.what();
    return Outcome::kOther;
  }
  Engine again(c, s);
  try {
    again.restore(e.checkpoint());
  } catch (const std::exception& ex) {
    *what = std::string("accepted blob does not round-trip: ") + ex.what();
    return Outcome::kOther;
  }
  return Outcome::kAccepted;
}

}  // namespace

TEST_CASE("checkpoint reader: damaged payload behind a valid checksum is refused or accepted, never a crash",
          "[dem][checkpoint]") {
  const std::string good = sample_checkpoint();
  REQUIRE(good.size() > 64);
  {
    std::string what;
    REQUIRE(try_restore(good, &what) == Outcome::kAccepted);
  }
  const std::size_t len = good.size();
  std::vector<std::string> failures;
  long refused = 0, accepted = 0;
  auto probe = [&](const std::string& b, const std::string& label) {
    std::string what;
    switch (try_restore(b, &what)) {
      case Outcome::kAccepted: ++accepted; break;
      case Outcome::kRefused: ++refused; break;
      case Outcome::kOther:
        if (failures.size() < 10) failures.push_back(label + ": " + what);
        break;
    }
  };
  for (std::size_t i = 0; i < len; ++i) {
    for (unsigned char v : {0x02, 0xFF}) {
      std::string b = good;
      b[i] = static_cast<char>(v);
      probe(b, "byte " + std::to_string(i) + " = " + std::to_string(v));
    }
  }
  // absurd values in every 8-byte window that holds a count-like value (a small non-negative
  // integer: sizes, rows, columns; also zero doubles)
  const std::uint64_t counts[] = {1ull << 31, 1ull << 61, (1ull << 63) + 1, ~0ull};
  long windows = 0;
  for (std::size_t i = 0; i + 8 <= len; ++i) {
    std::uint64_t was = 0;
    std::memcpy(&was, good.data() + i, 8);
    if (was >= (1ull << 32)) continue;
    ++windows;
    for (std::uint64_t v : counts) {
      std::string b = good;
      std::memcpy(b.data() + i, &v, 8);
      probe(b, "u64 at " + std::to_string(i) + " = " + std::to_string(v));
    }
  }
  std::string list;
  for (const std::string& f : failures) list += "\n  " + f;
  INFO("payload " << len << " bytes, " << windows << " count-like windows; refused " << refused
                  << ", accepted " << accepted
                  << "; first failures:" << list);
  CHECK(failures.empty());
  // the damage is seen: most of it is refused (a count, size or trailing-data check fires)
  CHECK(refused > 0);
}

TEST_CASE("checkpoint bytes are pinned: the layout of a small engine's checkpoint is unchanged",
          "[dem][checkpoint]") {
  // The state of sample_engine() (every part of the state in use), its wall-time counters (the
  // only bytes that differ between equal runs) set to zero, has this size and FNV-1a-64. The
  // engine's arithmetic is deterministic (no FMA contraction in dem/, the linear law, no libm
  // call), so a change of either number is a change of the format: bump kEngineStateVersion and
  // the version of every saved object holding an engine state with it, and pin the new bytes.
  // (Layout 11 is layout 10 with the grains' stiffness factors after 1/I: 16 bytes of matrix
  // header and 8 per grain more.)
  const auto eng = sample_engine();
  std::string b = eng->checkpoint();
  const EngineCounters& k = eng->counters();
  std::string counters(24, '\0');
  std::memcpy(counters.data(), &k.steps, 8);
  std::memcpy(counters.data() + 8, &k.rebuilds, 8);
  std::memcpy(counters.data() + 16, &k.listed_pairs, 8);
  const std::size_t at = b.find(counters);
  REQUIRE(at != std::string::npos);
  REQUIRE(b.find(counters, at + 1) == std::string::npos);  // found once: the counters
  std::memset(b.data() + at + 24, 0, sizeof k.phase_s);
  CHECK(b.size() == 2171u + 16u + 2u * 8u);
  CHECK(blob::fnv1a64(b) == 0x538e923c3a2731b3ull);
}
