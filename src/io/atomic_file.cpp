#include "auger/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "auger/core/error.hpp"

namespace auger::io {

namespace fs = std::filesystem;

namespace {
std::string errno_text() { return std::strerror(errno); }
}  // namespace

void write_file_atomic(const fs::path& path, std::string_view content) {
  std::error_code ec;
  if (path.has_parent_path()) {
    fs::create_directories(path.parent_path(), ec);
    if (ec)
      throw IoError("cannot create directory '" + path.parent_path().string() + "': " + ec.message() +
                    " (fix: choose an output location you can write to)");
  }
  std::random_device rd;
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(rd());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw IoError("cannot write '" + path.string() + "': " + errno_text() +
                  " (fix: check the directory exists and is writable)");
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = errno_text();
      ::close(fd);
      ::unlink(tmp.c_str());
      throw IoError("cannot write '" + path.string() + "': " + why +
                    " (fix: free disk space or choose another location; the previous file, if any, is unchanged)");
    }
    written += static_cast<std::size_t>(n);
  }
  // fsync before rename: after a power loss the new name must not point at data that never reached the disk.
  // The descriptor is closed whether or not fsync succeeded (a failed fsync must not leak it).
  const bool synced = ::fsync(fd) == 0;
  const std::string sync_error = synced ? std::string() : errno_text();
  const bool closed = ::close(fd) == 0;
  if (!synced || !closed) {
    const std::string why = synced ? errno_text() : sync_error;
    ::unlink(tmp.c_str());
    throw IoError("cannot flush '" + path.string() + "': " + why +
                  " (fix: free disk space or choose another location; the previous file, if any, is unchanged)");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = errno_text();
    ::unlink(tmp.c_str());
    throw IoError("cannot move the finished file into place at '" + path.string() + "': " + why +
                  " (fix: check that the target is not a directory and that the location is writable)");
  }
  // Make the rename itself durable (best effort: some file systems cannot fsync a directory).
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    (void)::fsync(dir_fd);
    ::close(dir_fd);
  }
}

std::string read_file(const fs::path& path, std::size_t max_bytes) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw IoError("file '" + path.string() + "' does not exist (fix: check the path)");
  if (fs::is_directory(path, ec))
    throw IoError("'" + path.string() + "' is a directory, not a file (fix: name the file inside it)");
  const auto size = fs::file_size(path, ec);
  if (!ec && size > max_bytes)
    throw InputError(path.string(), "file is " + std::to_string(size) + " bytes, over the limit of " +
                                        std::to_string(max_bytes) + " bytes",
                     "split the file or check that it is the file you meant");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open '" + path.string() + "' for reading: " + errno_text());
  std::string data;
  data.resize(static_cast<std::size_t>(ec ? 0 : size));
  if (!data.empty()) in.read(data.data(), static_cast<std::streamsize>(data.size()));
  if (ec) {  // size unknown (pipe, special file): read with a bound
    std::ostringstream ss;
    char buf[65536];
    std::size_t total = 0;
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
      total += static_cast<std::size_t>(in.gcount());
      if (total > max_bytes)
        throw InputError(path.string(), "input is over the limit of " + std::to_string(max_bytes) + " bytes");
      ss.write(buf, in.gcount());
    }
    data = ss.str();
  }
  return data;
}

void ensure_writable_directory(const fs::path& dir, std::uintmax_t min_free_bytes) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw IoError("cannot create output directory '" + dir.string() + "': " + ec.message() +
                  " (fix: choose a location you can write to with --out)");
  if (!fs::is_directory(dir, ec))
    throw IoError("output location '" + dir.string() + "' exists and is not a directory (fix: choose a directory with --out)");
  // Probe by creating a file: access(W_OK) says yes to root in a read-only directory and knows nothing of
  // read-only mounts.
  std::random_device rd;
  const fs::path probe = dir / (".auger-write-probe." + std::to_string(::getpid()) + "." + std::to_string(rd()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    throw IoError("output directory '" + dir.string() + "' is not writable: " + errno_text() +
                  " (fix: choose another directory with --out)");
  ::close(fd);
  ::unlink(probe.c_str());
  if (min_free_bytes > 0) {
    const fs::space_info space = fs::space(dir, ec);
    if (!ec && space.available < min_free_bytes)
      throw IoError("output directory '" + dir.string() + "' has " + std::to_string(space.available) +
                    " bytes free, the run needs about " + std::to_string(min_free_bytes) +
                    " (fix: free disk space or choose another directory with --out)");
  }
}

}  // namespace auger::io
