// Wall and CPU time of the process since a mark (all threads' CPU: on a shared machine the CPU
// time of a phase does not depend on the other users, its wall time does).
#pragma once

#include <chrono>
#include <ctime>

namespace dembeam {

/// CPU time of the whole process (every thread), from CLOCK_PROCESS_CPUTIME_ID [s].
inline double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// A mark in wall and process CPU time.
struct CpuWallMark {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  double cpu = process_cpu_s();
  double wall_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count(); }
  double cpu_s() const { return process_cpu_s() - cpu; }
};

}  // namespace dembeam
