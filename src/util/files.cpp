#include "util/files.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "armplan/core/input_error.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

namespace armplan {

void write_file_synced(const std::filesystem::path& path, std::string_view text) {
  auto fail = [&](int err) {
    throw std::system_error(err, std::generic_category(), path.string());
  };
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(errno);
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      fail(err);
    }
    done += static_cast<size_t>(n);
  }
  // EINVAL: a file that cannot be synced (a pipe, /dev/null): nothing to keep.
  if (::fsync(fd) != 0 && errno != EINVAL) {
    const int err = errno;
    ::close(fd);
    fail(err);
  }
  if (::close(fd) != 0) fail(errno);
}

void sync_folder(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

std::optional<std::string> read_file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return ss.str();
}

std::string read_input_file(const std::filesystem::path& path, const std::string& what,
                            std::uintmax_t max_bytes) {
  const std::string name = what + " '" + path.string() + "'";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(name + " does not exist or is not a file" +
                     (ec && ec != std::errc::no_such_file_or_directory ? " (" + ec.message() + ")" : ""));
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(name + " cannot be read (" + ec.message() + ")");
  if (size > max_bytes)
    throw InputError(name + ": larger than " + std::to_string(max_bytes) + " bytes");
  std::optional<std::string> text = read_file_text(path);
  if (!text) throw InputError(name + " cannot be read");
  return std::move(*text);
}

std::optional<std::string> read_optional_input(const std::filesystem::path& path,
                                               const std::string& what, std::uintmax_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return std::nullopt;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  const std::string name = what + " '" + path.string() + "'";
  if (st.type() != std::filesystem::file_type::regular) {
    const char* kind = st.type() == std::filesystem::file_type::directory ? "a folder"
                       : st.type() == std::filesystem::file_type::fifo    ? "a FIFO"
                       : st.type() == std::filesystem::file_type::character ||
                               st.type() == std::filesystem::file_type::block
                           ? "a device"
                       : st.type() == std::filesystem::file_type::not_found ? "a broken link"
                                                                            : "not a regular file";
    throw InputError(name + " is " + kind + ", not a regular file");
  }
  return read_input_file(path, what, max_bytes);
}

void remove_leftovers_of_dead_writers(const std::filesystem::path& dir, const std::string& prefix) {
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir.empty() ? "." : dir, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code rm;
      std::filesystem::remove_all(it->path(), rm);
    }
  }
}

FolderLock::FolderLock(const std::filesystem::path& dir, const std::string& option) {
  const std::filesystem::path path = dir / ".armplan.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0) {
    const int err = errno;
    if (err == EACCES || err == EROFS || err == EPERM)
      throw InputError(option + " '" + dir.string() + "': the folder is not writable");
    throw InputError(option + " '" + dir.string() + "': cannot create its lock file (" +
                     std::strerror(err) + ")");
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char buf[32] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    fd_ = -1;
    std::string pid = n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string();
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    throw InputError(option + " '" + dir.string() + "': another armplan bench" +
                     (pid.empty() ? std::string() : " (pid " + pid + ")") +
                     " is writing this folder; wait for it to end, or choose another " + option);
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
    // The lock holds without the pid; a second writer is refused all the same.
  }
}

FolderLock& FolderLock::operator=(FolderLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace armplan
