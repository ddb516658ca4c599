// Running the project's matplotlib scripts (scripts/*.py) on a run folder. Plots are best
// effort: a missing script, python3 or matplotlib gives a warning, never a failed run.
#pragma once

#include <filesystem>
#include <string>

namespace dembeam {

/// scripts/NAME in the source tree, else next to the executable (or its scripts/); empty if
/// neither exists.
std::filesystem::path find_script(const std::string& name);

/// The first of `python3` (PATH) and /usr/bin/python3 that can import matplotlib (a pyenv or
/// venv python3 earlier on PATH often lacks it); empty if none.
std::string find_python_with_matplotlib();

/// POSIX shell single-quoting.
std::string shell_quote(const std::string& s);

/// Run `python3 scripts/NAME DIR ARGS... > DIR/LOG 2>&1`. Returns true when the script ran and
/// exited 0; otherwise logs a warning saying why and returns false.
bool run_plot_script(const std::string& name, const std::filesystem::path& dir,
                     const std::string& extra_args = {});

}  // namespace dembeam
