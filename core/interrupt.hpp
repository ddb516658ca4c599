// Cooperative interruption: the CLI installs handlers for SIGINT and SIGTERM that only set a
// flag; long loops (load steps, DEM chunks, coupling iterations) poll it between units of work,
// write their checkpoint and return with exit code kInterrupted. SIGXFSZ (file-size limit) is
// ignored so that a full disk or a size limit shows up as a write error (EFBIG/ENOSPC) with a
// clear message instead of killing the process.
#pragma once

#include <string>

namespace dembeam {

/// Install the handlers (idempotent). Called by main().
void install_interrupt_handlers();
/// True once SIGINT or SIGTERM was received.
bool interrupt_requested();
/// The signal number received (0 if none).
int interrupt_signal();
/// "interrupted by SIGINT" / "interrupted by SIGTERM" (the summary's status_reason).
std::string interrupt_reason();
/// For tests: set or clear the flag by hand.
void set_interrupt_requested(bool on);

}  // namespace dembeam
