// Progress display for long runs: on a terminal one self-overwriting line (elapsed, estimate to
// finish, current item); otherwise a plain log line at most every `period_s` seconds; nothing
// when quiet. Writes to stderr.
#pragma once

#include <chrono>
#include <string>

namespace dembeam {

class Progress {
 public:
  /// `what`: label ("load step", "DEM step"); `total`: number of items (>0).
  Progress(std::string what, long total, bool quiet, double period_s = 10.0);
  ~Progress();
  /// `done` items finished so far; `detail`: short text (current load, residual, ...).
  void update(long done, const std::string& detail = {});
  /// Final line (newline on a terminal).
  void finish(const std::string& detail = {});
  /// Seconds since construction.
  double elapsed_s() const;
  /// Global switch set by the CLI's -q.
  static void set_quiet_default(bool q);
  static bool quiet_default();

 private:
  std::string what_;
  long total_;
  bool quiet_;
  bool tty_;
  bool finished_ = false;
  double period_s_;
  std::chrono::steady_clock::time_point start_;
  double last_print_s_ = -1e300;
};

}  // namespace dembeam
