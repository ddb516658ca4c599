// Rate-limited warnings of the p–y library (see py_common.hpp).
#include "beam/py/py_common.hpp"

#include <map>
#include <mutex>

#include "core/log.hpp"

namespace dembeam::beam::py {

void warn_limited(const char* key, const std::string& message, int limit) {
  static std::mutex mutex;
  static std::map<std::string, int> counts;
  int n = 0;
  {
    std::lock_guard<std::mutex> lock(mutex);
    n = ++counts[key];
  }
  if (n < limit) {
    DB_WARN("p-y: " << message);
  } else if (n == limit) {
    DB_WARN("p-y: " << message << " (further '" << key << "' warnings suppressed)");
  }
}

}  // namespace dembeam::beam::py
