// Invariant checks. DB_CHECK is always on and throws dembeam::InternalError with the failed
// expression and streamed context (MFEM_VERIFY); DB_ASSERT is debug-only. Neither is for user
// input (that is validated once at load time, see core/toml_reader.hpp) nor for expected
// numerical failure (returned as data: Status / solve reports).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace dembeam {

/// A broken program invariant (a bug), never a user error.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// A user-facing error with a complete message (bad input, unwritable folder, ...). The CLI
/// prints what() and exits with exit_code().
class UserError : public std::runtime_error {
 public:
  UserError(const std::string& msg, int exit_code) : std::runtime_error(msg), code_(exit_code) {}
  int exit_code() const { return code_; }

 private:
  int code_;
};

}  // namespace dembeam

#define DB_CHECK(cond, msg)                                                              \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::ostringstream db_check_os_;                                                   \
      db_check_os_ << __FILE__ << ":" << __LINE__ << ": check failed: " #cond ": " << msg; \
      throw ::dembeam::InternalError(db_check_os_.str());                                \
    }                                                                                    \
  } while (0)

#ifdef NDEBUG
#define DB_ASSERT(cond) ((void)0)
#else
#define DB_ASSERT(cond) DB_CHECK(cond, "assertion")
#endif
