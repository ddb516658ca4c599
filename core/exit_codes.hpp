// Process exit codes of the dembeam program (documented in README.md, "Exit codes").
#pragma once

namespace dembeam::exit_code {
inline constexpr int kOk = 0;              ///< finished; results complete
inline constexpr int kInternal = 1;        ///< internal error (a bug): please report
inline constexpr int kBadInput = 2;        ///< case file or command line invalid; nothing written
inline constexpr int kIo = 3;              ///< output folder unwritable, disk full, bad checkpoint
inline constexpr int kNotConverged = 4;    ///< solver did not converge; results up to last good step
inline constexpr int kNumericalFault = 5;  ///< NaN/Inf, time step above critical, blow-up
inline constexpr int kInterrupted = 6;     ///< stopped by a signal; checkpoint kept for --resume
}  // namespace dembeam::exit_code
