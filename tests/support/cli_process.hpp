// Running the dembeam program from a test: start it as a child process, wait for its exit code,
// compare its CSV outputs without the columns that legitimately differ (timing, work counts).
// Header-only; the including test target defines DEMBEAM_EXE (the program's path).
#pragma once

#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace dembeam::test {

/// Starts `exe` with `args` (stdout and stderr to `log`); `one_thread` sets OMP_NUM_THREADS=1
/// in the child. Returns the child's pid.
inline pid_t spawn_program(const std::string& exe, const std::vector<std::string>& args,
                           const std::filesystem::path& log, bool one_thread = false) {
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "w", stdout);
    (void)f;
    ::dup2(STDOUT_FILENO, STDERR_FILENO);
    std::vector<char*> argv;
    std::string e = exe;
    argv.push_back(e.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (one_thread) ::setenv("OMP_NUM_THREADS", "1", 1);
    ::execv(e.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

/// Waits for `pid`; its exit code, or 128 + the signal that ended it (as a shell reports).
inline int wait_exit(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/// The text of a CSV file with the columns named in `drop` removed (cells re-joined by ",").
inline std::string csv_without(const std::filesystem::path& csv, const std::set<std::string>& drop) {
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
      for (const auto& h : cells) keep.push_back(!drop.count(h));
      header = false;
    }
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

/// Polls every `poll_ms` (up to 10 min: a loaded machine) until `file` exists, then kills `pid`
/// with SIGKILL; fails the test if the run ends first. Returns the killed run's exit code.
inline int sigkill_when_exists(pid_t pid, const std::filesystem::path& file, int poll_ms) {
  bool seen = false;
  for (int i = 0; i < 600000 / poll_ms && !seen; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(poll_ms));
    seen = std::filesystem::exists(file);
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) FAIL("the run ended before it could be killed");
  }
  REQUIRE(seen);
  ::kill(pid, SIGKILL);
  return wait_exit(pid);
}

/// The value after "key": in a JSON text (number or string, as text).
inline std::string json_value(const std::string& text, const std::string& key) {
  const std::size_t at = text.find("\"" + key + "\":");
  if (at == std::string::npos) return "";
  std::size_t b = text.find_first_not_of(" ", at + key.size() + 3);
  if (text[b] == '"') return text.substr(b + 1, text.find('"', b + 1) - b - 1);
  return text.substr(b, text.find_first_of(",\n}", b) - b);
}

}  // namespace dembeam::test
