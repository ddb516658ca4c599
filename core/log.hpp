// Levelled logging for the libraries (MercuryDPM logger / mfem::out): the libraries never
// print directly; the CLI decides where the lines go (terminal, run log, nowhere).
#pragma once

#include <functional>
#include <sstream>
#include <string>

namespace dembeam::log {

enum class Level { kError = 0, kWarn = 1, kInfo = 2, kDebug = 3 };

/// Where log lines go. Default: stderr for warnings and errors, nothing else.
using Sink = std::function<void(Level, const std::string&)>;
void set_sink(Sink sink);
void set_level(Level max_level);
Level level();
void write(Level lv, const std::string& msg);

}  // namespace dembeam::log

#define DB_LOG(lv, msg)                                                            \
  do {                                                                             \
    if (static_cast<int>(lv) <= static_cast<int>(::dembeam::log::level())) {       \
      std::ostringstream db_log_os_;                                               \
      db_log_os_ << msg;                                                           \
      ::dembeam::log::write(lv, db_log_os_.str());                                 \
    }                                                                              \
  } while (0)
#define DB_INFO(msg) DB_LOG(::dembeam::log::Level::kInfo, msg)
#define DB_WARN(msg) DB_LOG(::dembeam::log::Level::kWarn, msg)
#define DB_DEBUG(msg) DB_LOG(::dembeam::log::Level::kDebug, msg)
