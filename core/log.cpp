#include "core/log.hpp"

#include <iostream>
#include <mutex>

namespace dembeam::log {
namespace {
std::mutex g_mutex;
Level g_level = Level::kWarn;
Sink g_sink = [](Level lv, const std::string& msg) {
  std::cerr << (lv == Level::kError ? "error: " : lv == Level::kWarn ? "warning: " : "") << msg
            << '\n';
};
}  // namespace

void set_sink(Sink sink) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_sink = std::move(sink);
}
void set_level(Level max_level) { g_level = max_level; }
Level level() { return g_level; }
void write(Level lv, const std::string& msg) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_sink) g_sink(lv, msg);
}

}  // namespace dembeam::log
