#include "core/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace dembeam {
namespace {
bool g_quiet = false;
std::string hms(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--";
  long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%02ld:%02ld", t / 60, t % 60);
  return buf;
}
}  // namespace

void Progress::set_quiet_default(bool q) { g_quiet = q; }
bool Progress::quiet_default() { return g_quiet; }

Progress::Progress(std::string what, long total, bool quiet, double period_s)
    : what_(std::move(what)),
      total_(total > 0 ? total : 1),
      quiet_(quiet || g_quiet),
      tty_(::isatty(STDERR_FILENO) == 1),
      period_s_(period_s),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() {
  if (!finished_ && tty_ && !quiet_ && last_print_s_ > -1e300) std::fputc('\n', stderr);
}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(long done, const std::string& detail) {
  if (quiet_) return;
  double t = elapsed_s();
  double min_gap = tty_ ? 0.2 : period_s_;
  if (t - last_print_s_ < min_gap) return;
  last_print_s_ = t;
  double eta = done > 0 ? t * static_cast<double>(total_ - done) / static_cast<double>(done) : -1;
  if (tty_)
    std::fprintf(stderr, "\r\033[K%s %ld/%ld  elapsed %s  eta %s  %s", what_.c_str(), done, total_,
                 hms(t).c_str(), hms(eta).c_str(), detail.c_str());
  else
    std::fprintf(stderr, "[%s] %s %ld/%ld eta %s %s\n", hms(t).c_str(), what_.c_str(), done,
                 total_, hms(eta).c_str(), detail.c_str());
  std::fflush(stderr);
}

void Progress::finish(const std::string& detail) {
  if (finished_) return;
  finished_ = true;
  if (quiet_) return;
  std::fprintf(stderr, "%s%s %ld/%ld done in %s  %s\n", tty_ ? "\r\033[K" : "", what_.c_str(),
               total_, total_, hms(elapsed_s()).c_str(), detail.c_str());
  std::fflush(stderr);
}

}  // namespace dembeam
