// What the hybrid's saved states check beyond their frame: a payload changed behind a valid
// checksum (as tests/fuzz re-seals it) is refused with a UserError wherever the case fixes the
// field (the curve grid, a cell's last point against its state, the load path of the sub-step
// records, the report structure, the accelerator's size, trailing bytes), and never allocates
// from a damaged count. The saved data itself (measured p, the cells' states) is not checkable
// (tests/fuzz/README.md); the inputs below include the fuzzers' findings.
#include <catch2/catch.hpp>

#include <cstring>

#include "core/check.hpp"
#include "coupling/schemes/interface_acceleration.hpp"
#include "coupling/schemes/scheme_a.hpp"
#include "coupling/schemes/scheme_b.hpp"
#include "dem/cells/cell_common.hpp"
#include "hybrid_fixtures.hpp"

using namespace dembeam;
using namespace dembeam::coupling;
using namespace dembeam::coupling::testing;

namespace {

std::shared_ptr<CurveSet> small_set() {
  return std::make_shared<CurveSet>(make_cells(gravel_126(), {0.5, 1.5}, StandInCell::Path::kMasing));
}

double get_at(const std::string& b, std::size_t at) {
  double v;
  std::memcpy(&v, b.data() + at, 8);
  return v;
}
void put_at(std::string& b, std::size_t at, double v) { std::memcpy(b.data() + at, &v, 8); }

/// The payload of the first cell inside a curve-set payload: offset of its first field.
std::size_t first_cell(const std::string& set_blob) {
  dem::BlobReader r{set_blob};
  (void)r.str();
  (void)r.i64();
  (void)r.i64();  // the first cell's blob length
  return r.pos;
}

beam::PileAnalysisSpec cycle() {
  auto s = seed_pile(10, 1, 3e3);
  s.loading.head_shear_N = {1.5e3, 3e3, 0.0, -3e3};
  s.loading.head_moment_Nm.assign(4, 0.0);
  return s;
}

SchemeBResult run_b(const std::string& resume, std::vector<std::string>* saves) {
  const auto spec = cycle();
  const beam::py::SoilProfile soil = spec.soil;
  SchemeBSpec o;
  o.acceleration.method = Acceleration::kIqnIls;
  o.acceleration.reuse_steps = 1;
  SchemeBCheckpoint ck;
  ck.resume = resume;
  if (saves) ck.save = [saves](const std::string& b) { saves->push_back(b); };
  LocalCellExecutor ex(make_cells(soil, {0.5, 1.5}, StandInCell::Path::kMasing), 1);
  return run_scheme_b(spec, ex, [soil](double z, double D) { return beam::py::make_spring(soil, z, D); }, o, &ck);
}

}  // namespace

TEST_CASE("a Scheme A curve set changed where the case fixes it is refused", "[hybrid][scheme_a][resume]") {
  auto set = small_set();
  const auto spec = seed_pile(10, 3, 3e3);
  REQUIRE(run_scheme_a(spec, set).analysis.complete);
  const std::string good = set->save();
  small_set()->load(good);  // the genuine blob loads
  const std::size_t c0 = first_cell(good);
  // layout of a cell: depth, n, (y, p) × n, largest request, the curve's moves, the cell's
  // counters (moves, steps, work_s), cell state
  std::int64_t n;
  std::memcpy(&n, good.data() + c0 + 8, 8);
  REQUIRE(n >= 3);
  REQUIRE(static_cast<std::size_t>(n) == set->cache(0).y_points().size());
  REQUIRE(set->cache(0).cell().y_m() == set->cache(0).y_points().back());
  REQUIRE(set->cache(0).cell().p_N_m() == set->cache(0).p_points().back());
  const std::size_t pt = c0 + 16;  // (y0, p0)
  auto refused = [&](std::string b, const char* why) {
    INFO(why);
    CHECK_THROWS_AS(small_set()->load(b), UserError);
  };
  std::string b = good;
  put_at(b, pt + 16, get_at(b, pt + 16) * 1.001);  // y1 off its grid point
  refused(b, "y off the grid");
  b = good;
  put_at(b, pt + 16 * (n - 1) + 8, get_at(b, pt + 16 * (n - 1) + 8) + 1.0);  // the last p, not the cell's
  refused(b, "last p against the cell's state");
  b = good;
  put_at(b, pt + 8, 1.0);  // p at y = 0
  refused(b, "the origin");
  b = good;
  put_at(b, pt + 16 * 2 + 8, std::nan(""));
  refused(b, "a non-finite p");
  refused(good + std::string(1, '\0'), "a trailing byte");
  // a stand-in state of another size: a UserError, not an internal error
  b = good;
  const std::size_t st = pt + 16 * n + 8 + 32;  // length of the cell state string
  std::int64_t len;
  std::memcpy(&len, b.data() + st, 8);
  REQUIRE(len == 56);
  b.erase(st + 8 + 48, 8);
  len = 48;
  std::memcpy(b.data() + st, &len, 8);
  std::int64_t outer;
  std::memcpy(&outer, b.data() + c0 - 8, 8);
  outer -= 8;
  std::memcpy(b.data() + c0 - 8, &outer, 8);
  refused(b, "a short stand-in state");
  // An interior p is the cell's measurement: not checkable, and loaded as it is.
  b = good;
  put_at(b, pt + 16 * 1 + 8, get_at(b, pt + 16 * 1 + 8) + 1.0);
  auto s2 = small_set();
  s2->load(b);
  CHECK(s2->cache(0).p_points()[1] == get_at(b, pt + 16 + 8));
}

TEST_CASE("a Scheme B state changed where the case fixes it is refused", "[hybrid][scheme_b][resume]") {
  std::vector<std::string> saves;
  const SchemeBResult full = run_b("", &saves);
  REQUIRE(full.complete);
  REQUIRE(saves.size() == 4);
  const std::string good = saves[1];  // after step 2
  {
    const SchemeBResult r = run_b(good, nullptr);
    REQUIRE(r.complete);
    CHECK(r.steps.back().head_deflection_m == full.steps.back().head_deflection_m);
  }
  // layout: tag, first step, cells, DOFs, records, then per record: step, load (4), u, x, p
  dem::BlobReader r{good};
  (void)r.str();
  (void)r.i64(), (void)r.i64(), (void)r.i64(), (void)r.i64();
  const std::size_t rec0 = r.pos;
  auto refused = [&](const std::string& b, const char* why) {
    INFO(why);
    CHECK_THROWS_AS(run_b(b, nullptr), UserError);
  };
  std::string b = good;
  put_at(b, rec0 + 8, get_at(b, rec0 + 8) * 1.5);  // the first sub-step's head shear
  refused(b, "a load off the load path");
  b = good;
  std::int64_t step = 2;
  std::memcpy(b.data() + rec0, &step, 8);  // the first record said to be of step 2
  refused(b, "records out of step");
  b = good;
  step = 1 + (std::int64_t{96} << 40);  // step 1 in its low 32 bits (a fuzzer's finding: it was truncated to 1)
  std::memcpy(b.data() + rec0, &step, 8);
  refused(b, "a step number beyond int");
  b = good;
  std::int64_t big = 100000000;
  std::memcpy(b.data() + rec0 + 8 + 32, &big, 8);  // the u count of the first record
  refused(b, "a count beyond the payload (no allocation of 800 MB)");
  refused(good + "x", "a trailing byte");
}

TEST_CASE("the interface accelerator's state must have the interface's size", "[hybrid][scheme_b][resume]") {
  AccelerationSpec s;
  s.method = Acceleration::kIqnIls;
  InterfaceAccelerator a(s);
  a.begin_step();
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(3, 0.1), hx = Eigen::VectorXd::LinSpaced(3, 0.2, 0.4);
  (void)a.next(x, hx);
  (void)a.next(a.next(x, hx), hx * 0.9);
  const std::string blob = a.save();
  InterfaceAccelerator b(s);
  b.load(blob, 3);
  CHECK(b.save() == blob);
  CHECK_THROWS_AS(b.load(blob, 2), UserError);
  CHECK_THROWS_AS(b.load(blob + "z", 3), UserError);
}

TEST_CASE("a secant-column step tag outside int is refused, not truncated into range", "[hybrid][scheme_b][resume]") {
  AccelerationSpec s;
  s.method = Acceleration::kIqnIls;
  InterfaceAccelerator a(s);
  a.begin_step();
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(3, 0.1), hx = Eigen::VectorXd::LinSpaced(3, 0.2, 0.4);
  (void)a.next(a.next(x, hx), hx * 0.9);  // one secant column, tagged with step 1
  const std::string good = a.save();
  // The payload ends with the last column's tag, then the step, used and dropped counters.
  const std::size_t tag_at = good.size() - 4 * 8;
  std::int64_t tag = 0, step = 0;
  std::memcpy(&tag, good.data() + tag_at, 8);
  std::memcpy(&step, good.data() + tag_at + 8, 8);
  REQUIRE(tag == 1);
  REQUIRE(step == 1);
  InterfaceAccelerator b(s);
  auto with_tag = [&](std::int64_t t) {
    std::string m = good;
    std::memcpy(m.data() + tag_at, &t, 8);
    return m;
  };
  b.load(with_tag(1), 3);  // the unchanged state loads
  CHECK(b.save() == good);
  // 1 + 96 x 2^40 keeps 1 in its low 32 bits: a cast before the check read it as step 1.
  CHECK_THROWS_WITH(b.load(with_tag(1 + (std::int64_t{96} << 40)), 3), Catch::Contains("step tag"));
  CHECK_THROWS_WITH(b.load(with_tag(std::int64_t{1} << 31), 3), Catch::Contains("step tag"));
  CHECK_THROWS_WITH(b.load(with_tag(-1), 3), Catch::Contains("step tag"));
  CHECK_THROWS_WITH(b.load(with_tag(2), 3), Catch::Contains("a later step"));
}
