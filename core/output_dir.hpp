// The output folder of a run. Files are written atomically (temporary name, flush, fsync,
// rename), so a crash or a full disk never leaves a half-written file under the final name.
#pragma once

#include <filesystem>
#include <string>

namespace dembeam {

class OutputDir {
 public:
  /// Uses (and creates, with parents) folder `path`. Throws UserError (exit code kIo) with a
  /// clear message when it cannot be created or written.
  explicit OutputDir(std::filesystem::path path);
  const std::filesystem::path& path() const { return path_; }
  /// Write `content` to path()/name atomically. Throws UserError (kIo) on failure (disk full,
  /// unwritable), leaving no partial file under `name`.
  void write(const std::string& name, const std::string& content) const;
  /// Append a line to path()/name (logs); best effort, flushed.
  void append(const std::string& name, const std::string& line) const;

 private:
  std::filesystem::path path_;
};

/// Atomic write of a whole file (see OutputDir::write). Throws UserError (kIo).
void write_file_atomic(const std::filesystem::path& file, const std::string& content);

}  // namespace dembeam
