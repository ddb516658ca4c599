// Status codes shared by every dembeam library: expected numerical trouble is data, not an
// exception (Ceres Solver::Summary / SUNDIALS return-code convention: 0 ok, >0 recoverable,
// <0 fatal).
#pragma once

#include <string>
#include <string_view>

namespace dembeam {

/// Outcome of a kernel or callback. Maps onto SUNDIALS callback returns: kOk -> 0,
/// kRecoverable -> +1 (trial point outside the model's domain; the caller may cut the step),
/// kFatal -> -1 (stop; the message says why).
enum class Status { kOk = 0, kRecoverable = 1, kFatal = -1 };

inline int to_sundials(Status s) { return static_cast<int>(s); }

inline std::string_view to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kRecoverable: return "recoverable";
    case Status::kFatal: return "fatal";
  }
  return "?";
}

}  // namespace dembeam
