// Scratch files of a test process: one folder, <system temp>/dembeam_test_<pid>, made on first
// use and removed with everything in it when the process exits normally, so a green suite
// leaves nothing behind. A test that crashes or is killed leaves its folder for a post-mortem;
// DEMBEAM_KEEP_TEST_FILES=1 keeps it always. Forked children must leave by _exit (they all do),
// or they would remove their parent's folder.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace dembeam::test {

/// This process's scratch folder (created on the first call).
inline const std::filesystem::path& scratch_root() {
  struct Root {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("dembeam_test_" + std::to_string(::getpid()));
    Root() { std::filesystem::create_directories(path); }
    Root(const Root&) = delete;
    Root& operator=(const Root&) = delete;
    ~Root() {
      const char* keep = std::getenv("DEMBEAM_KEEP_TEST_FILES");
      if (keep != nullptr && std::string(keep) == "1") return;
      std::error_code ec;  // nothing to report from an exiting process
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Root root;
  return root.path;
}

/// A path `name` inside the scratch folder (not created: the caller makes the file or folder).
inline std::filesystem::path scratch_path(const std::string& name) { return scratch_root() / name; }

}  // namespace dembeam::test
