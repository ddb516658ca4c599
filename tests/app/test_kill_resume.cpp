// A run killed with SIGKILL part-way and continued with --resume ends with output identical to
// an uninterrupted run (same thread count): every number of the p–y curves and of the summary
// table, timing columns (wall_s) excepted.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kCase = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "py_cell_small" / "case.toml";

/// Start dembeam with `args`; returns its pid (stdout/stderr to `log`).
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "w", stdout);
    (void)f;
    ::dup2(STDOUT_FILENO, STDERR_FILENO);
    std::vector<char*> argv;
    std::string exe = DEMBEAM_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::setenv("OMP_NUM_THREADS", "1", 1);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/// CSV text without its wall_s column(s).
std::string without_timing(const fs::path& csv) {
  std::ifstream in(csv);
  REQUIRE(in);
  std::string line, out;
  std::vector<bool> keep;
  bool header = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (header) {
      for (const auto& h : cells) keep.push_back(h != "wall_s");
      header = false;
    }
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

}  // namespace

TEST_CASE("a py-cell run killed with SIGKILL resumes to the uninterrupted result", "[cli][resume]") {
  fs::path root = fs::temp_directory_path() / ("dembeam_test_kill_resume_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path full = root / "full", killed = root / "killed";

  // 1. Uninterrupted reference.
  pid_t ref = spawn({"py-cell", kCase.string(), "-o", full.string(), "-q", "--no-plots"},
                    root / "full.log");
  REQUIRE(wait_exit(ref) == 0);

  // 2. The same run, killed as soon as its first mid-push checkpoint exists.
  pid_t pid = spawn({"py-cell", kCase.string(), "-o", killed.string(), "-q", "--no-plots"},
                    root / "killed.log");
  const fs::path ckpt = killed / "depth_1m" / "checkpoint.bin";
  bool seen = false;
  for (int i = 0; i < 6000 && !seen; ++i) {  // up to 10 min on a loaded machine
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    seen = fs::exists(ckpt);
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) FAIL("the run ended before it could be killed");
  }
  REQUIRE(seen);
  ::kill(pid, SIGKILL);
  CHECK(wait_exit(pid) == 128 + SIGKILL);
  {
    std::ifstream s(killed / "summary.json");
    std::stringstream ss;
    ss << s.rdbuf();
    CHECK(ss.str().find("\"complete\"") == std::string::npos);  // never presented as complete
  }

  // 3. Resume and compare.
  pid_t res = spawn({"py-cell", kCase.string(), "--resume", killed.string(), "-q", "--no-plots"},
                    root / "resume.log");
  REQUIRE(wait_exit(res) == 0);
  for (const char* f : {"depth_1m/curve.csv", "depth_3m/curve.csv", "summary.csv"}) {
    INFO(f);
    CHECK(without_timing(killed / f) == without_timing(full / f));
  }
  fs::remove_all(root);
}
