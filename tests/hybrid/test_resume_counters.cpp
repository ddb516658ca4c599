// The work counters of a resumed hybrid run (coupling/cells/cell_counters.hpp): resumed from any
// of its checkpoints, or after a stop, a Scheme A or Scheme B run reports the counts of the
// uninterrupted run (cell moves, DEM steps, prefetches, dry solves, per-step moves, coupling
// iterations) and its physics bit for bit; the counters in a re-sealed payload are range-checked
// and checked against what the saved points and iterations imply; a file of the previous format
// version is refused naming the file.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <unistd.h>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "coupling/schemes/scheme_a.hpp"
#include "coupling/schemes/scheme_b.hpp"
#include "dem/cells/cell_common.hpp"
#include "hybrid_fixtures.hpp"
#include "tests/support/scratch.hpp"

using namespace dembeam;
using namespace dembeam::coupling;
using namespace dembeam::coupling::testing;

namespace {

template <class T>
T get_at(const std::string& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}
template <class T>
std::string put_at(std::string b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));
  return b;
}

/// Every number of the answer, for a bit-for-bit comparison.
std::vector<double> physics(const beam::LoadPathResult& r) {
  std::vector<double> d{double(r.complete), double(r.steps.size())};
  for (const beam::StepResult& s : r.steps) {
    for (double v : {s.head_shear_N, s.head_moment_Nm, s.head_deflection_m, s.head_rotation_rad}) d.push_back(v);
    for (const auto* v : {&s.profile.y_m, &s.profile.M_Nm, &s.profile.p_N_m}) d.insert(d.end(), v->begin(), v->end());
  }
  return d;
}
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// ---- Scheme A: the seed pile in 6 steps to 8 kN on three stand-in cells ----------------------

beam::PileAnalysisSpec spec_a() { return seed_pile(20, 6, 8e3); }
std::shared_ptr<CurveSet> set_a() {
  return std::make_shared<CurveSet>(make_cells(spec_a().soil, {0.7, 1.6, 3.0}, StandInCell::Path::kMasing));
}

/// The counts of a Scheme A run and of its set, which a resumed run must reproduce.
void same_counts(const SchemeAResult& r, CurveSet& rs, const SchemeAResult& a, CurveSet& as) {
  CHECK(r.cell_moves == a.cell_moves);
  CHECK(r.lazy_moves == a.lazy_moves);
  CHECK(r.prefetches == a.prefetches);
  CHECK(r.dry_solves == a.dry_solves);
  CHECK(r.step_moves == a.step_moves);
  CHECK(r.step_dry_solves == a.step_dry_solves);
  CHECK(r.analysis.total_iterations == a.analysis.total_iterations);
  CHECK(rs.total_moves() == as.total_moves());
  for (int c = 0; c < as.cells(); ++c) {
    INFO("cell " << c);
    CHECK(rs.cache(c).moves() == as.cache(c).moves());
    CHECK(rs.monitors(c).moves == as.monitors(c).moves);
    CHECK(rs.monitors(c).steps == as.monitors(c).steps);
  }
}

/// Resume a fresh set from `payload` and run to the end.
SchemeAResult resume_a(const std::string& payload, std::shared_ptr<CurveSet>* set_out) {
  auto set = set_a();
  const SchemeAProgress pr = set->load(payload);
  SchemeAOptions o;
  o.resume = &pr;
  SchemeAResult r = run_scheme_a(spec_a(), set, o);
  *set_out = set;
  return r;
}

// ---- Scheme B: a load-unload cycle with IQN-ILS on two stand-in cells -------------------------

beam::PileAnalysisSpec spec_b() {
  auto s = seed_pile(10, 1, 3e3);
  s.loading.head_shear_N = {1.5e3, 3e3, 0.0, -3e3};
  s.loading.head_moment_Nm.assign(4, 0.0);
  return s;
}

SchemeBResult run_b(const std::string& resume, std::vector<std::string>* saves,
                    std::function<bool()> stop = nullptr) {
  const auto spec = spec_b();
  const beam::py::SoilProfile soil = spec.soil;
  SchemeBSpec o;
  o.acceleration.method = Acceleration::kIqnIls;
  o.acceleration.reuse_steps = 1;
  SchemeBCheckpoint ck;
  ck.resume = resume;
  ck.stop = std::move(stop);
  if (saves) ck.save = [saves](const std::string& b) { saves->push_back(b); };
  LocalCellExecutor ex(make_cells(soil, {0.5, 1.5}, StandInCell::Path::kMasing), 1);
  return run_scheme_b(spec, ex, [soil](double z, double D) { return beam::py::make_spring(soil, z, D); }, o, &ck);
}

void same_counts(const SchemeBResult& r, const SchemeBResult& full) {
  CHECK(r.total_iterations == full.total_iterations);
  REQUIRE(r.reports.size() == full.reports.size());
  for (std::size_t k = 0; k < r.reports.size(); ++k) {
    CHECK(r.reports[k].iterations == full.reports[k].iterations);
    CHECK(r.reports[k].beam_iterations == full.reports[k].beam_iterations);
  }
  REQUIRE(r.cell_monitors.size() == full.cell_monitors.size());
  for (std::size_t c = 0; c < r.cell_monitors.size(); ++c) {
    INFO("cell " << c);
    CHECK(r.cell_monitors[c].moves == full.cell_monitors[c].moves);
    CHECK(r.cell_monitors[c].steps == full.cell_monitors[c].steps);
  }
}

}  // namespace

TEST_CASE("a Scheme A run resumed from any checkpoint, or after a stop, counts the uninterrupted run's work",
          "[hybrid][scheme_a][resume]") {
  auto set = set_a();
  std::vector<std::string> saves;
  SchemeAOptions ao;
  ao.on_extend = [&](const SchemeAProgress& p) { saves.push_back(set->save(p)); };
  const SchemeAResult a = run_scheme_a(spec_a(), set, ao);
  REQUIRE(a.analysis.complete);
  REQUIRE(saves.size() >= 4);
  REQUIRE(a.prefetches == static_cast<int>(saves.size()));
  REQUIRE(a.dry_solves > a.prefetches);  // the rounds that found nothing new count too
  REQUIRE(a.cell_moves > 0);
  saves.push_back(set->save(a.progress));  // the checkpoint of the finished run
  for (std::size_t k = 0; k < saves.size(); ++k) {
    INFO("resumed from checkpoint " << k + 1 << " of " << saves.size());
    std::shared_ptr<CurveSet> rs;
    const SchemeAResult r = resume_a(saves[k], &rs);
    REQUIRE(r.analysis.complete);
    CHECK(same_bits(physics(r.analysis), physics(a.analysis)));
    same_counts(r, *rs, a, *set);
  }
  // the first checkpoint leaves work to do: a resume from it moves cells
  {
    auto rs = set_a();
    rs->load(saves.front());
    CHECK(rs->total_moves() < set->total_moves());
  }
  // stopped after its second extension (as by SIGINT): the set saved with the run's progress
  for (int stop_after : {1, 2, 3}) {
    INFO("stopped after extension " << stop_after);
    auto cut = set_a();
    int extensions = 0;
    SchemeAOptions so;
    so.on_extend = [&](const SchemeAProgress&) { ++extensions; };
    so.analysis.stop_requested = [&] { return extensions >= stop_after; };
    const SchemeAResult s = run_scheme_a(spec_a(), cut, so);
    REQUIRE(s.analysis.interrupted);
    CHECK(s.progress.prefetches == stop_after);
    std::shared_ptr<CurveSet> rs;
    const SchemeAResult r = resume_a(cut->save(s.progress), &rs);
    REQUIRE(r.analysis.complete);
    CHECK(same_bits(physics(r.analysis), physics(a.analysis)));
    same_counts(r, *rs, a, *set);
  }
}

TEST_CASE("a Scheme B run resumed from any checkpoint, or after a stop inside a step, counts the uninterrupted "
          "run's work",
          "[hybrid][scheme_b][resume]") {
  std::vector<std::string> saves;
  const SchemeBResult full = run_b("", &saves);
  REQUIRE(full.complete);
  REQUIRE(saves.size() == 4);
  REQUIRE(full.cell_monitors.size() == 2);
  CHECK(full.cell_monitors[0].moves > static_cast<long>(full.steps.size()));  // several iterations a step
  for (std::size_t k = 0; k < saves.size(); ++k) {
    INFO("resumed after load step " << k + 1);
    const SchemeBResult r = run_b(saves[k], nullptr);
    REQUIRE(r.complete);
    CHECK(same_bits(physics(r), physics(full)));
    CHECK(r.cell_p == full.cell_p);
    same_counts(r, full);
  }
  // stopped between two coupling iterations of load step 3: the step's work so far is lost with
  // the process and redone after the resume from the checkpoint of step 2
  // (polled before the step, then before every iteration: the third poll is before iteration 2)
  REQUIRE(full.reports[2].iterations >= 2);
  int polls = 0;
  std::vector<std::string> cut_saves;
  const SchemeBResult cut = run_b("", &cut_saves, [&] { return cut_saves.size() == 2 && ++polls >= 3; });
  REQUIRE(cut.interrupted);
  REQUIRE(cut_saves.size() == 2);
  CHECK(cut.message.find("stopped inside coupled load step 3") != std::string::npos);
  const SchemeBResult r = run_b(cut_saves.back(), nullptr);
  REQUIRE(r.complete);
  CHECK(same_bits(physics(r), physics(full)));
  same_counts(r, full);
}

TEST_CASE("work counters in a re-sealed hybrid state are range-checked and checked against the saved work",
          "[hybrid][resume]") {
  SECTION("Scheme A") {
    auto set = std::make_shared<CurveSet>(make_cells(gravel_126(), {0.5, 1.5}, StandInCell::Path::kMasing));
    const auto spec = seed_pile(10, 3, 3e3);
    const SchemeAResult a = run_scheme_a(spec, set);
    REQUIRE(a.analysis.complete);
    const std::string good = set->save(a.progress);
    auto fresh = [] {
      return std::make_shared<CurveSet>(make_cells(gravel_126(), {0.5, 1.5}, StandInCell::Path::kMasing));
    };
    REQUIRE_NOTHROW(fresh()->load(good));
    // cell 0: tag, cell count, blob length, depth, n, (y, p) x n, request, curve moves, the
    // cell's moves, steps, work_s, state
    dem::BlobReader rd{good};
    (void)rd.str(), (void)rd.i64(), (void)rd.i64();
    const std::size_t c0 = rd.pos;
    const auto n = get_at<std::int64_t>(good, c0 + 8);
    const std::size_t curve_moves = c0 + 16 + 16 * static_cast<std::size_t>(n) + 8;
    const std::size_t cell_moves = curve_moves + 8, steps = curve_moves + 16, work = curve_moves + 24;
    const auto cm = get_at<std::int64_t>(good, curve_moves);
    REQUIRE(cm >= n - 1);
    REQUIRE(get_at<std::int64_t>(good, cell_moves) == set->monitors(0).moves);
    // the progress at the end: position (2), counts (4), steps, (moves, dry solves) per step
    const std::size_t prog = good.size() - 8 * (6 + 1 + 2 * 3);
    REQUIRE(get_at<std::int64_t>(good, prog + 48) == 3);
    REQUIRE(get_at<std::int64_t>(good, prog + 16) == a.cell_moves);
    const auto refused = [&](const std::string& b, const char* why) {
      INFO(why);
      try {
        auto s = fresh();
        const SchemeAProgress pr = s->load(b, "ck.bin");
        SchemeAOptions o;
        o.resume = &pr;
        (void)run_scheme_a(spec, s, o);
        FAIL("accepted");
      } catch (const UserError& e) {
        CHECK(e.exit_code() == exit_code::kIo);
      }
    };
    refused(put_at<std::int64_t>(good, cell_moves, -1), "a negative move count");
    refused(put_at<std::int64_t>(good, cell_moves, std::int64_t{1} << 31), "a move count of 2^31");
    refused(put_at<std::int64_t>(good, cell_moves, cm + 1), "more cell moves than its curve's");
    refused(put_at<std::int64_t>(good, curve_moves, n - 2), "fewer curve moves than points after the first");
    refused(put_at<std::int64_t>(good, steps, -3), "a negative step count");
    refused(put_at<std::int64_t>(good, steps, std::int64_t{1} << 53), "a step count of 2^53");
    refused(put_at<double>(good, work, -1.0), "a negative work time");
    refused(put_at<double>(good, work, -0.0), "a work time of -0");
    refused(put_at<double>(good, work, std::nan("")), "a non-finite work time");
    refused(put_at<std::int64_t>(good, prog + 16, -1), "a negative run move count");
    refused(put_at<std::int64_t>(good, prog + 16, set->total_moves() + 1), "more run moves than all curves'");
    refused(put_at<std::int64_t>(good, prog + 24, a.cell_moves + 1), "more lazy moves than moves");
    refused(put_at<std::int64_t>(good, prog + 32, a.dry_solves + 1), "more prefetches than dry solves");
    refused(put_at<std::int64_t>(good, prog + 40, a.dry_solves + 1), "dry solves not the sum over steps");
    refused(put_at<std::int64_t>(good, prog + 56, std::int64_t{-1}), "a negative per-step count");
    refused(put_at<std::int64_t>(good, prog, 5), "a prefetch position beyond the load steps");
    refused(put_at<std::int64_t>(good, prog + 48, 4) + std::string(16, '\0'),
            "counts of 4 load steps for a case of 3");
    refused(put_at<std::int64_t>(good, prog + 48, std::int64_t{1} << 40), "a step count beyond the payload");
    // within its bounds a counter is data: loaded and reported
    auto s = fresh();
    s->load(put_at<std::int64_t>(good, cell_moves, cm));
    CHECK(s->monitors(0).moves == cm);
  }
  SECTION("Scheme B") {
    std::vector<std::string> saves;
    const SchemeBResult full = run_b("", &saves);
    REQUIRE(full.complete);
    const std::string good = saves[1];
    // the end: total iterations, two wall times, per cell (moves, steps, work_s)
    const std::size_t c0 = good.size() - 2 * 24, total = c0 - 24;
    const auto iterations = get_at<std::int64_t>(good, total);
    REQUIRE(iterations == full.reports[0].iterations + full.reports[1].iterations);
    REQUIRE(get_at<std::int64_t>(good, c0) > 0);
    REQUIRE(get_at<std::int64_t>(good, c0) <= iterations);
    const auto refused = [&](const std::string& b, const char* why) {
      INFO(why);
      CHECK_THROWS_AS(run_b(b, nullptr), UserError);
    };
    refused(put_at<std::int64_t>(good, c0, -1), "a negative move count");
    refused(put_at<std::int64_t>(good, c0 + 24, std::int64_t{1} << 31), "a move count of 2^31");
    refused(put_at<std::int64_t>(good, c0, iterations + 1), "more moves than coupling iterations");
    refused(put_at<std::int64_t>(good, c0 + 8, -1), "a negative step count");
    refused(put_at<double>(good, c0 + 16, std::numeric_limits<double>::infinity()), "an infinite work time");
    refused(good.substr(0, good.size() - 8), "a counter cut off");
    // within its bounds: data, carried into the resumed run's counts
    const SchemeBResult r = run_b(put_at<std::int64_t>(good, c0, iterations), nullptr);
    REQUIRE(r.complete);
    CHECK(r.cell_monitors[0].moves == full.cell_monitors[0].moves + (iterations - get_at<std::int64_t>(good, c0)));
  }
}

TEST_CASE("a hybrid checkpoint of the format before the work counters is refused naming the file",
          "[hybrid][resume]") {
  const std::filesystem::path f =
      dembeam::test::scratch_path("old_ckpt.bin");
  for (auto [kind, now] : {std::pair{blob::Kind::kCurveSet, kCurveSetFormat},
                           std::pair{blob::Kind::kSchemeBState, kSchemeBStateFormat}}) {
    REQUIRE(now == 4);  // 2: the work counters; 3: the DEM engine states without a frame of their own;
                        // 4: the grains' stiffness factors in them
    for (std::uint32_t old = 1; old < now; ++old) {
      blob::write_file(f, {kind, old, 7}, "payload of the old format");
      try {
        (void)blob::read_file(f, {kind, now, 7});
        FAIL("accepted");
      } catch (const UserError& e) {
        const std::string m = e.what();
        INFO(m);
        CHECK(e.exit_code() == exit_code::kIo);
        CHECK(m.find(f.string()) != std::string::npos);
        CHECK(m.find("format version " + std::to_string(old) + " is older than this build reads (4)") !=
              std::string::npos);
      }
    }
  }
  std::filesystem::remove(f);
}
