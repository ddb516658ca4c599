// Rate-limited warnings of the p–y library (see py_common.hpp).
#include "beam/py/py_common.hpp"

#include <map>
#include <mutex>

#include "core/log.hpp"

namespace dembeam::beam::py {

namespace {
std::mutex g_mutex;
std::map<std::string, int> g_counts;
}  // namespace

void reset_warning_limits() {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_counts.clear();
}

void warn_limited(const char* key, const std::string& message, int limit) {
  int n = 0;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    n = ++g_counts[key];
  }
  if (n < limit) {
    DB_WARN("p-y: " << message);
  } else if (n == limit) {
    DB_WARN("p-y: " << message << " (further '" << key << "' warnings suppressed)");
  }
}

}  // namespace dembeam::beam::py
