// Faults end cleanly, as the user meets them through the dembeam program: each fault
// below is triggered for real and the test asserts the exit code (README "Exit codes"), that the
// message names where it happened (key, load step, file) and the quantity, what is kept on disk
// (the last good state), and that summary.json never says "complete".
//   bad input (nothing runs): non-finite numbers, zero / negative stiffness, a DEM time step
//     above critical                                                               -> exit 2
//   overlapping initial particles beyond the tolerance (py-cell from a damaged packing) -> exit 5
//   beam Newton divergence; coupling divergence (Scheme B, no relaxation)            -> exit 4
//   DEM checkpoint on --resume truncated / corrupted / of another format version;
//   output folder holding another run; full disk (RLIMIT_FSIZE); unwritable folder  -> exit 3
#include <catch2/catch.hpp>


#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>
#include "tests/support/scratch.hpp"

namespace fs = std::filesystem;

namespace {

struct Run {
  int code;
  std::string out;  // stdout + stderr
};

/// Runs dembeam with `args`; `in_child` runs in the child before exec (limits, user).
Run run_dembeam(const std::vector<std::string>& args, const std::function<void()>& in_child = {}) {
  const fs::path log = dembeam::test::scratch_path("faults.log");
  std::fflush(nullptr);  // or the child would write our buffered output a second time
  pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (!std::freopen(log.c_str(), "w", stdout)) ::_exit(126);
    ::dup2(STDOUT_FILENO, STDERR_FILENO);
    if (in_child) in_child();
    std::vector<std::string> copy = args;
    std::string exe = DEMBEAM_EXE;
    std::vector<char*> argv{exe.data()};
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::setenv("OMP_NUM_THREADS", "1", 1);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  std::ifstream in(log);
  std::ostringstream ss;
  ss << in.rdbuf();
  fs::remove(log);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st), ss.str()};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << s;
}

fs::path scratch(const std::string& name) {
  fs::path d = dembeam::test::scratch_path("faults_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// `text` with the first occurrence of `from` replaced (which must exist).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// Data rows of a CSV file, each split at commas (header excluded).
std::vector<std::vector<std::string>> csv_rows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(p));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

/// The value after "key": in a JSON text (number or string, as text).
std::string json_value(const std::string& text, const std::string& key) {
  const std::size_t at = text.find("\"" + key + "\":");
  if (at == std::string::npos) return "";
  std::size_t b = text.find_first_not_of(" ", at + key.size() + 3);
  if (text[b] == '"') return text.substr(b + 1, text.find('"', b + 1) - b - 1);
  return text.substr(b, text.find_first_of(",\n}", b) - b);
}

/// The saved-object frame (core/blob.hpp): magic | u32 kind | u32 version | u64 case hash |
/// u64 payload bytes | payload | u64 FNV-1a-64 of header and payload. The tests edit a payload
/// and re-seal it as a user with a hex editor and the format description could.
constexpr std::size_t kFrameHead = 32;
void reseal_frame(std::string& b) {
  const std::uint64_t len = b.size() - kFrameHead - 8;
  std::memcpy(b.data() + 24, &len, 8);
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < kFrameHead + len; ++i) h = (h ^ static_cast<unsigned char>(b[i])) * 1099511628211ull;
  std::memcpy(b.data() + kFrameHead + len, &h, 8);
}

const fs::path kSrc = DEMBEAM_SOURCE_DIR;
const std::string kPile = slurp(kSrc / "cases" / "seed_pile_126" / "case.toml");
const std::string kCell = slurp(kSrc / "cases" / "py_cell_small" / "case.toml");
const std::string kQuiet = "\n[output]\nplots = false\ncritical_length = false\n";

/// cases/py_cell_small cut to one depth and two samples with a checkpoint after each (~3 s).
std::string tiny_cell() {
  std::string t = replaced(kCell, "depths_m = [1.0, 3.0]", "depths_m = [1.0]");
  t = replaced(t, "y_max_m = 0.04", "y_max_m = 0.002");
  t = replaced(t, "checkpoint_every = 10", "checkpoint_every = 1");
  t = replaced(t, "k_window_m = 0.004", "k_window_m = 0.002");
  t = replaced(t, "pu_band_m = 0.004", "pu_band_m = 0.001");
  return t + "\n[output]\nplots = false\nvtk = false\n";
}

}  // namespace

// ---- bad input: refused at load, before any step, nothing written (exit 2) ------------------

TEST_CASE("non-finite input numbers are refused with file, line, key and value - exit 2", "[cli][faults]") {
  fs::path d = scratch("nonfinite");
  std::string t = replaced(kPile, "youngs_modulus_Pa = 2.1e11", "youngs_modulus_Pa = nan");
  t = replaced(t, "max_head_shear_N = 10.0e3", "max_head_shear_N = inf");
  spit(d / "case.toml", t);
  Run r = run_dembeam({"run", (d / "case.toml").string(), "-o", (d / "out").string(), "-q"});
  CHECK(r.code == 2);
  CHECK(contains(r.out, "2 problems"));
  CHECK(contains(r.out, "case.toml:15: key 'pile.sections[0].youngs_modulus_Pa' = nan: must be a number, not NaN"));
  CHECK(contains(r.out, "key 'loading.max_head_shear_N' = inf: must be finite"));
  CHECK_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST_CASE("zero or negative stiffness is refused with key, value and rule - exit 2", "[cli][faults]") {
  fs::path d = scratch("stiffness");
  spit(d / "zero.toml", replaced(kPile, "youngs_modulus_Pa = 2.1e11", "youngs_modulus_Pa = 0.0"));
  Run z = run_dembeam({"run", (d / "zero.toml").string(), "-o", (d / "out").string(), "-q"});
  CHECK(z.code == 2);
  CHECK(contains(z.out, "key 'pile.sections[0].youngs_modulus_Pa' = 0.0: must be > 0"));
  // negative bending stiffness of the pile, negative soil modulus
  std::string t = replaced(kPile, "youngs_modulus_Pa = 2.1e11", "bending_stiffness_Nm2 = -1.0e7");
  t = replaced(t, "wall_thickness_m = 0.010", "");
  t = replaced(t, "model = \"gravel_fitted\"", "model = \"linear\"\nmodulus_N_m2 = -1.0e6");
  t = replaced(t, "gravel = \"126\"", "");
  t = replaced(t, "K_anchor_kN_m3 = 2.5", "");
  spit(d / "neg.toml", t);
  Run n = run_dembeam({"run", (d / "neg.toml").string(), "-o", (d / "out").string(), "-q"});
  CHECK(n.code == 2);
  CHECK(contains(n.out, "key 'pile.sections[0].bending_stiffness_Nm2' = -10000000.0: must be > 0"));
  CHECK(contains(n.out, "key 'soil.layers[0].modulus_N_m2' = -1000000.0: must be >= 0"));
  CHECK_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST_CASE("a DEM time step above critical is refused at load - exit 2", "[cli][faults]") {
  // dt = dt_factor x dt_safety x sqrt(m_min/k_max): dt_factor > 1 is above the stable step.
  // (The engine's own refusal, at initialize() and set_dt(), is tested in tests/dem and
  // tests/hybrid: "a time step above the stable one is refused with a message".)
  fs::path d = scratch("dt");
  spit(d / "cell.toml", replaced(kCell, "[numerics]", "[numerics]\ndt_factor = 1.5"));
  Run r = run_dembeam({"py-cell", (d / "cell.toml").string(), "-o", (d / "out").string(), "-q", "--no-plots"});
  CHECK(r.code == 2);
  CHECK(contains(r.out, "key 'numerics.dt_factor' = 1.5"));
  CHECK_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

// ---- numerical faults of a run (exit 5) ------------------------------------------------------

TEST_CASE("overlapping initial particles beyond the tolerance: particles, overlap and step named, exit 5",
          "[cli][faults]") {
  // A real packing (from a tiny py-cell run) with grain 1 moved to half a radius from grain 0:
  // their overlap is ~1.5 radii. Before the engine's check (EngineSpec::initial_overlap_tolerance)
  // such a cell ran to "complete" with exit 0.
  fs::path d = scratch("overlap");
  spit(d / "cell.toml", tiny_cell());
  Run first = run_dembeam({"py-cell", (d / "cell.toml").string(), "-o", (d / "good").string(), "-q"});
  INFO(first.out);
  REQUIRE(first.code == 0);
  std::string pk = slurp(d / "good" / "packing.bin");
  // core/blob frame | "DBCELLPACK1" | i64 n | n x (x, y, z, r) ...; re-sealed after the edit
  const std::size_t x0 = kFrameHead + 11 + 8;
  REQUIRE(pk.compare(kFrameHead, 11, "DBCELLPACK1") == 0);
  double g0[4], g1[4];
  std::memcpy(g0, pk.data() + x0, 32);
  std::memcpy(g1, pk.data() + x0 + 32, 32);
  g1[0] = g0[0] + 0.5 * g0[3], g1[1] = g0[1], g1[2] = g0[2];
  std::memcpy(pk.data() + x0 + 32, g1, 24);
  reseal_frame(pk);
  const fs::path out = d / "bad";
  fs::create_directories(out);
  fs::copy_file(d / "good" / "resolved_case.toml", out / "resolved_case.toml");
  spit(out / "packing.bin", pk);  // the run reads the packing it finds in its folder
  Run r = run_dembeam({"py-cell", (d / "cell.toml").string(), "-o", out.string(), "-q"});
  INFO(r.out);
  CHECK(r.code == 5);
  CHECK(contains(r.out, "initial overlap"));
  CHECK((contains(r.out, "particles 0 and 1") || contains(r.out, "particles 1 and 0")));  // ids
  CHECK(contains(r.out, "step 0"));
  CHECK(contains(r.out, "smaller radius"));
  CHECK(json_value(slurp(out / "summary.json"), "status") == "incomplete");
  CHECK(slurp(out / "packing.bin") == pk);  // the input state is kept as it was
  CHECK_FALSE(fs::exists(out / "depth_1m" / "curve.csv"));
  fs::remove_all(d);
}

TEST_CASE("a py-cell pushed far above its inertial-number bound: the samples and the curve are flagged",
          "[cli][faults][cells]") {
  // velocity_m_s = 1 m/s is ~250x the speed of inertial_number_max = 1e-3 at 1 m in this cell
  // (v = I D sqrt(p/rho_s)/d_mean ~ 4 mm/s): each push ends far above 10x the bound
  fs::path d = scratch("fast_push");
  spit(d / "cell.toml", replaced(tiny_cell(), "checkpoint_every = 1", "checkpoint_every = 1\nvelocity_m_s = 1.0"));
  Run r = run_dembeam({"py-cell", (d / "cell.toml").string(), "-o", (d / "out").string(), "-q"});
  INFO(r.out);
  CHECK(r.code == 0);  // the curve is complete; flagged, not refused
  const std::string s = slurp(d / "out" / "summary.json");
  INFO(s);
  CHECK(json_value(s, "inertial_bound_exceeded") == "true");
  CHECK(json_value(s, "inertial_flagged_samples") == "2");
  CHECK(contains(slurp(d / "out" / "run.log"), "pushed too fast"));
  // the same cell at the bound's own speed: nothing flagged
  spit(d / "slow.toml", tiny_cell());
  Run slow = run_dembeam({"py-cell", (d / "slow.toml").string(), "-o", (d / "slow").string(), "-q"});
  REQUIRE(slow.code == 0);
  CHECK(json_value(slurp(d / "slow" / "summary.json"), "inertial_bound_exceeded") == "false");
  fs::remove_all(d);
}

// ---- the solver or the coupling does not converge (exit 4) ----------------------------------

TEST_CASE("beam Newton divergence: step and residual named, converged steps written, exit 4", "[cli][faults]") {
  // 3 kN a step on the seed pile: 15 kN converge (0.35 m at the head), 18 kN is beyond what
  // Newton reaches with 3 cut-backs (the springs are near their capacity).
  fs::path d = scratch("newton");
  std::string t = replaced(kPile, "max_head_shear_N = 10.0e3", "max_head_shear_N = 3.0e4");
  t = replaced(t, "steps = 20", "steps = 10") + "\n[solver]\nmax_cutbacks = 3\n" + kQuiet;
  spit(d / "case.toml", t);
  Run r = run_dembeam({"run", (d / "case.toml").string(), "-o", (d / "out").string(), "-q"});
  INFO(r.out);
  CHECK(r.code == 4);
  const std::string s = slurp(d / "out" / "summary.json");
  CHECK(json_value(s, "status") == "incomplete");
  CHECK(json_value(s, "exit_code") == "4");
  const int failed = std::atoi(json_value(s, "failed_step").c_str());
  REQUIRE(failed >= 2);
  const std::string reason = json_value(s, "status_reason");
  CHECK(contains(reason, "load step " + std::to_string(failed) + " of 10"));
  CHECK(contains(reason, "did not converge"));
  CHECK(contains(reason, "scaled residual"));
  CHECK(contains(r.out, "load step " + std::to_string(failed) + " of 10"));
  // the last good state: every converged step (0 .. failed-1) in head.csv, the last one at
  // (failed-1) x 3 kN, as the summary says
  const auto rows = csv_rows(d / "out" / "head.csv");
  REQUIRE(static_cast<int>(rows.size()) == failed);
  CHECK(std::atoi(rows.back()[0].c_str()) == failed - 1);
  CHECK(std::atof(rows.back()[2].c_str()) == Approx(3.0e3 * (failed - 1)).epsilon(1e-12));
  CHECK(std::atof(json_value(s, "last_converged_head_shear_N").c_str()) == Approx(3.0e3 * (failed - 1)));
  CHECK(std::atoi(json_value(s, "steps_converged").c_str()) == failed - 1);
  fs::remove_all(d);
}

TEST_CASE("coupling divergence (Scheme B without relaxation): step named, residual recorded, exit 4",
          "[cli][faults]") {
  // Stand-in cells at every spring station, interface stiffness 0.3 x the cells' tangent and no
  // relaxation: the plain fixed point amplifies the interface error (tests/hybrid/test_scheme_b:
  // "Without relaxation a soft interface diverges"). Step 1 (zero load) converges at once.
  fs::path d = scratch("coupling");
  std::string t = replaced(kPile, "[case]", "[case]\nkind = \"hybrid\"");
  t = replaced(t, "elements = 100", "elements = 12");
  t = replaced(t, "max_head_shear_N = 10.0e3", "head_shear_N = [0.0, 6000.0]");
  t = replaced(t, "steps = 20", "");
  t += "\n[hybrid]\nscheme = \"partitioned\"\nplacement = \"every_station\"\ncells = \"stand_in\"\n"
       "stand_in_path = \"elastic\"\nacceleration = \"none\"\ninterface_stiffness_factor = 0.3\n"
       "max_iterations = 40\nmax_cutbacks = 0\ntol_displacement = 1e-9\n" + kQuiet;
  spit(d / "case.toml", t);
  Run r = run_dembeam({"run", (d / "case.toml").string(), "-o", (d / "out").string(), "-q"});
  INFO(r.out);
  CHECK(r.code == 4);
  const std::string s = slurp(d / "out" / "summary.json");
  CHECK(json_value(s, "status") == "incomplete");
  CHECK(json_value(s, "exit_code") == "4");
  CHECK(contains(s, "coupled load step 2 did not converge"));
  CHECK(contains(r.out, "coupled load step 2 did not converge"));
  // the message names the residual, and both summaries carry it as their reason
  CHECK(contains(r.out, "displacement residual "));
  CHECK(contains(r.out, "(tolerance 1e-09)"));
  for (const char* f : {"summary.json", "hybrid_summary.json"}) {
    const std::string reason = json_value(slurp(d / "out" / f), "status_reason");
    INFO(f << ": " << reason);
    CHECK(contains(reason, "coupled load step 2 did not converge"));
    CHECK(contains(reason, "displacement residual "));
    CHECK_FALSE(contains(reason, "running"));
  }
  // the quantity: coupling_steps.csv holds step 2 unconverged after 40 iterations with its
  // displacement residual far above the tolerance (1e-9)
  const auto steps = csv_rows(d / "out" / "coupling_steps.csv");
  REQUIRE(steps.size() == 2);
  CHECK(steps[0][1] == "1");
  CHECK(steps[1][0] == "2");
  CHECK(steps[1][1] == "0");
  CHECK(steps[1][2] == "40");
  CHECK(std::atof(steps[1][5].c_str()) > 1e3 * 1e-9);
  // the last good state: steps 0 and 1 in head.csv
  const auto head = csv_rows(d / "out" / "head.csv");
  REQUIRE(head.size() == 2);
  CHECK(head.back()[0] == "1");
  fs::remove_all(d);
}

// ---- checkpoints and output folders (exit 3) ------------------------------------------------

TEST_CASE("a truncated, corrupted or wrong-version DEM checkpoint is refused on --resume - exit 3",
          "[cli][faults][resume]") {
  // A tiny py-cell run (one depth, two samples, a checkpoint after each), then --resume with its
  // checkpoint damaged three ways. Each refusal names the file and the fault; the summary says
  // incomplete; the damaged file is left for the user (never silently replaced).
  fs::path d = scratch("checkpoint");
  spit(d / "cell.toml", tiny_cell());
  const fs::path out = d / "out";
  Run first = run_dembeam({"py-cell", (d / "cell.toml").string(), "-o", out.string(), "-q"});
  INFO(first.out);
  REQUIRE(first.code == 0);
  const fs::path ck = out / "depth_1m" / "checkpoint.bin";
  const std::string good = slurp(ck);
  REQUIRE(good.compare(0, 8, std::string("DEMBEAM\x1a", 8)) == 0);  // the core/blob frame
  // one frame: the engine state inside is a payload (no inner frame, old or new)
  REQUIRE(good.find("DBDEMCKP") == std::string::npos);
  REQUIRE(good.find(std::string("DEMBEAM\x1a", 8), 8) == std::string::npos);
  REQUIRE(good.size() > 1000);
  // a resume of the intact checkpoint is fine (the run was complete: nothing is redone)
  Run again = run_dembeam({"py-cell", (d / "cell.toml").string(), "--resume", out.string(), "-q"});
  CHECK(again.code == 0);

  std::uint32_t version = 0;
  std::memcpy(&version, good.data() + 12, 4);
  std::string wrong = good;
  const std::uint32_t other = version + 1000;
  std::memcpy(wrong.data() + 12, &other, 4);
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x5a;  // a byte inside the payload (a curve row or the engine state)
  // the frame of before (version 1: an engine state framed inside), intact behind its checksum
  std::string old_format = good;
  const std::uint32_t one = 1;
  std::memcpy(old_format.data() + 12, &one, 4);
  {  // its checksum made good again: core/blob's FNV-1a-64 of everything before the trailer
    std::uint64_t h = 14695981039346656037ull;
    for (std::size_t i = 0; i + 8 < old_format.size(); ++i)
      h = (h ^ static_cast<unsigned char>(old_format[i])) * 1099511628211ull;
    std::memcpy(old_format.data() + old_format.size() - 8, &h, 8);
  }
  struct Damage {
    const char* what;
    std::string blob;
    std::string message;
  };
  const std::vector<Damage> cases = {
      {"truncated", good.substr(0, good.size() / 2), "truncated"},
      {"corrupted", flipped, "checksum mismatch"},
      {"newer version", wrong, "format version " + std::to_string(other) + " is newer than this build"},
      {"0 bytes", "", "empty file (0 bytes)"},
      {"trailing garbage", good + "xyz", "trailing garbage: 3 bytes"},
      {"format of before", old_format, "format version 1 is older than this build reads (" + std::to_string(version) + ")"},
  };
  for (const Damage& dm : cases) {
    INFO(dm.what);
    spit(ck, dm.blob);
    Run r = run_dembeam({"py-cell", (d / "cell.toml").string(), "--resume", out.string(), "-q"});
    INFO(r.out);
    CHECK(r.code == 3);
    CHECK(contains(r.out, dm.message));
    CHECK(contains(r.out, ck.string()));
    CHECK(json_value(slurp(out / "summary.json"), "status") == "incomplete");
    CHECK(slurp(ck) == dm.blob);
  }
  fs::remove_all(d);
}

TEST_CASE("an output folder holding another run is refused (py-cell, run) - exit 3", "[cli][faults]") {
  fs::path d = scratch("other_run");
  fs::create_directories(d / "out");
  spit(d / "out" / "resolved_case.toml", "# another case\n[case]\nname = \"x\"\n");
  spit(d / "out" / "summary.json", "{\"status\": \"complete\"}");
  Run c = run_dembeam({"py-cell", (kSrc / "cases" / "py_cell_small" / "case.toml").string(), "-o",
                   (d / "out").string(), "-q"});
  CHECK(c.code == 3);
  CHECK(contains(c.out, "holds another run"));
  spit(d / "case.toml", kPile + kQuiet);
  Run p = run_dembeam({"run", (d / "case.toml").string(), "-o", (d / "out").string(), "-q"});
  CHECK(p.code == 3);
  CHECK(contains(p.out, "holds another run"));
  // the other run's files are untouched
  CHECK(slurp(d / "out" / "summary.json") == "{\"status\": \"complete\"}");
  CHECK(slurp(d / "out" / "resolved_case.toml") == "# another case\n[case]\nname = \"x\"\n");
  fs::remove_all(d);
}

TEST_CASE("a full disk (file-size limit) ends with the file named, exit 3, summary incomplete",
          "[cli][faults]") {
  // RLIMIT_FSIZE of 16 KiB: the resolved case and the first summary fit, the p-y tables do not
  // (write() fails with EFBIG; SIGXFSZ is ignored by the program).
  fs::path d = scratch("disk_full");
  spit(d / "case.toml", kPile + kQuiet);
  const rlim_t limit = 16 * 1024;
  Run r = run_dembeam({"run", (d / "case.toml").string(), "-o", (d / "out").string(), "-q"}, [limit] {
    rlimit rl{limit, limit};
    ::setrlimit(RLIMIT_FSIZE, &rl);
  });
  INFO(r.out);
  CHECK(r.code == 3);
  CHECK(contains(r.out, "cannot write '" + (d / "out").string()));  // the file is named
  CHECK(contains(r.out, std::strerror(EFBIG)));
  const std::string s = slurp(d / "out" / "summary.json");
  REQUIRE_FALSE(s.empty());
  CHECK(json_value(s, "status") == "incomplete");
  // the reason is the write error, not the "running" placeholder
  const std::string reason = json_value(s, "status_reason");
  INFO(reason);
  CHECK(contains(reason, "cannot write '" + (d / "out").string()));
  CHECK_FALSE(contains(reason, "running"));
  CHECK(json_value(s, "exit_code") == "3");
  // no half-written file is left under a final name: every file there is within the limit and
  // no temporary is left behind
  for (const auto& e : fs::recursive_directory_iterator(d / "out")) {
    if (!e.is_regular_file()) continue;
    INFO(e.path());
    CHECK(e.file_size() <= limit);
    CHECK(e.path().extension() != ".tmp");
  }
  fs::remove_all(d);
}

TEST_CASE("an unwritable output folder is refused with the folder named - exit 3", "[cli][faults]") {
  // As root, permissions do not stop writes: the child drops to user/group nobody (65534).
  fs::path d = scratch("unwritable");
  ::chmod(d.c_str(), 0755);
  spit(d / "case.toml", kPile + kQuiet);
  ::chmod((d / "case.toml").c_str(), 0644);
  fs::create_directories(d / "ro");
  ::chmod((d / "ro").c_str(), 0555);
  const bool root = ::geteuid() == 0;
  auto as_user = [root] {
    if (root && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(125);
  };
  for (const fs::path& o : {d / "ro", d / "ro" / "sub"}) {
    INFO(o);
    Run r = run_dembeam({"run", (d / "case.toml").string(), "-o", o.string(), "-q"}, as_user);
    INFO(r.out);
    REQUIRE(r.code != 125);
    CHECK(r.code == 3);
    CHECK(contains(r.out, o.string()));
    CHECK(contains(r.out, std::strerror(EACCES)));
    CHECK(fs::is_empty(d / "ro"));
  }
  ::chmod((d / "ro").c_str(), 0755);
  fs::remove_all(d);
}

TEST_CASE("run-folder guards: a case name leaving results/, -o with --resume, a changed cell case on --resume",
          "[cli][faults][folders]") {
  fs::path d = scratch("folders");
  // ".." made the default folder results/.. = the current directory (files overwritten there)
  spit(d / "dots.toml", replaced(kPile, "name = \"seed_pile_126\"", "name = \"..\"") + kQuiet);
  Run n = run_dembeam({"check", (d / "dots.toml").string()});
  CHECK(n.code == 2);
  CHECK(contains(n.out, "must not start with '.'"));
  // -o with --resume was silently ignored
  spit(d / "case.toml", kPile + kQuiet);
  Run first = run_dembeam({"run", (d / "case.toml").string(), "-o", (d / "a").string(), "-q"});
  REQUIRE(first.code == 0);
  Run both = run_dembeam({"run", (d / "case.toml").string(), "--resume", (d / "a").string(), "-o", (d / "b").string(), "-q"});
  CHECK(both.code == 2);
  CHECK(contains(both.out, "give only --resume"));
  CHECK_FALSE(fs::exists(d / "b"));
  // a hybrid resumed after its cell case changed (friction 0.25 -> 0.6 kept the old numbers)
  const fs::path hy = kSrc / "cases" / "hybrid_small" / "monotonic.toml";
  Run chk = run_dembeam({"check", hy.string()});
  REQUIRE(chk.code == 0);
  const fs::path h = d / "hybrid";
  fs::create_directories(h);
  spit(h / "resolved_case.toml", chk.out);
  spit(h / "resolved_cell_case.toml", "# the cell case as it was\n");
  Run res = run_dembeam({"run", hy.string(), "--resume", h.string(), "-q"});
  INFO(res.out);
  CHECK(res.code == 2);
  CHECK(contains(res.out, "changed since the run started"));
  CHECK(slurp(h / "resolved_cell_case.toml") == "# the cell case as it was\n");
  fs::remove_all(d);
}
