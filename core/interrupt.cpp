#include "core/interrupt.hpp"

#include <csignal>

namespace dembeam {
namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }
}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGXFSZ, SIG_IGN);
}

bool interrupt_requested() { return g_signal != 0; }
int interrupt_signal() { return static_cast<int>(g_signal); }
std::string interrupt_reason() {
  const int sig = interrupt_signal();
  return sig == SIGINT    ? "interrupted by SIGINT"
         : sig == SIGTERM ? "interrupted by SIGTERM"
                          : "interrupted by signal " + std::to_string(sig);
}
void set_interrupt_requested(bool on) { g_signal = on ? SIGINT : 0; }

}  // namespace dembeam
