#include "core/output_dir.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "core/check.hpp"
#include "core/exit_codes.hpp"

namespace dembeam {
namespace fs = std::filesystem;

namespace {
[[noreturn]] void io_fail(const fs::path& p, const std::string& what, int err) {
  throw UserError("cannot " + what + " '" + p.string() + "': " + std::strerror(err),
                  exit_code::kIo);
}
}  // namespace

void write_file_atomic(const fs::path& file, const std::string& content) {
  fs::path tmp = file;
  tmp += ".tmp";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) io_fail(tmp, "create", errno);
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      io_fail(file, "write", e);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 && errno != EINVAL) {
    int e = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    io_fail(file, "flush", e);
  }
  if (::close(fd) != 0) {
    int e = errno;
    ::unlink(tmp.c_str());
    io_fail(file, "close", e);
  }
  if (::rename(tmp.c_str(), file.c_str()) != 0) {
    int e = errno;
    ::unlink(tmp.c_str());
    io_fail(file, "rename into", e);
  }
}

OutputDir::OutputDir(fs::path path) : path_(std::move(path)) {
  std::error_code ec;
  fs::create_directories(path_, ec);
  if (ec) io_fail(path_, "create output folder", ec.value());
  if (!fs::is_directory(path_)) io_fail(path_, "use as output folder", ENOTDIR);
  if (::access(path_.c_str(), W_OK) != 0) io_fail(path_, "write into output folder", errno);
}

void OutputDir::write(const std::string& name, const std::string& content) const {
  write_file_atomic(path_ / name, content);
}

void OutputDir::append(const std::string& name, const std::string& line) const {
  std::ofstream f(path_ / name, std::ios::app);
  f << line << '\n';
  f.flush();
}

}  // namespace dembeam
