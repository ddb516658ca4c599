#include "core/plot_script.hpp"

#include <cstdlib>

#include "core/log.hpp"

namespace dembeam {
namespace fs = std::filesystem;

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

fs::path find_script(const std::string& name) {
  std::error_code ec;
  const std::string src_dir = DEMBEAM_SOURCE_DIR;
  if (!src_dir.empty()) {
    const fs::path src = fs::path(src_dir) / "scripts" / name;
    if (fs::exists(src, ec)) return src;
  }
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (const fs::path& p : {exe.parent_path() / name, exe.parent_path() / "scripts" / name})
      if (fs::exists(p, ec)) return p;
  return {};
}

std::string find_python_with_matplotlib() {
  for (const char* cand : {"python3", "/usr/bin/python3"}) {
    const std::string probe = std::string(cand) + " -c 'import matplotlib' >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return cand;
  }
  return {};
}

bool run_plot_script(const std::string& name, const fs::path& dir, const std::string& extra_args) {
  const fs::path script = find_script(name);
  if (script.empty()) {
    DB_WARN("plots skipped: scripts/" << name << " not found");
    return false;
  }
  const std::string python = find_python_with_matplotlib();
  if (python.empty()) {
    DB_WARN("plots skipped: no python3 with matplotlib found (tried python3, /usr/bin/python3)");
    return false;
  }
  const fs::path log = dir / (fs::path(name).stem().string() + ".log");
  const std::string cmd = python + " " + shell_quote(script.string()) + " " +
                          shell_quote(dir.string()) + (extra_args.empty() ? "" : " " + extra_args) +
                          " > " + shell_quote(log.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) DB_WARN("plot script " << name << " failed (exit " << rc << "); see " << log.string());
  return rc == 0;
}

}  // namespace dembeam
