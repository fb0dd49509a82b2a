// Writing files so that what armplan reports written is on the disk: every
// write checked (a full disk fails the write, not a later read), the file
// fsync'ed before it is renamed into place, the folder after the rename.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace armplan {

// Writes `text` to `path` (created or truncated), then fsync: on return the
// bytes are on the disk. Throws std::system_error (errno's code; what() is
// "PATH: REASON").
void write_file_synced(const std::filesystem::path& path, std::string_view text);

// fsync of a folder: a rename or a new file in it survives a crash. Errors
// are ignored (some file systems cannot sync a folder; the data is synced).
void sync_folder(const std::filesystem::path& dir);

// The whole of a file, or nothing if it cannot be opened or read.
std::optional<std::string> read_file_text(const std::filesystem::path& path);

// The whole of an input file the user names (`what`: "scenario file",
// "solution file"): a regular file of at most `max_bytes`, refused unread
// otherwise. Throws InputError "WHAT 'PATH' ..." saying which.
std::string read_input_file(const std::filesystem::path& path, const std::string& what,
                            std::uintmax_t max_bytes);

// An input file that may be absent: its text, or nothing if there is no
// such path; InputError as read_input_file's for anything but a regular file
// of at most `max_bytes`.
std::optional<std::string> read_optional_input(const std::filesystem::path& path,
                                               const std::string& what, std::uintmax_t max_bytes);

// Removes what writers that were killed left in `dir`: each entry whose name
// is `prefix` then a pid of a process that no longer runs (a file or a
// folder). Errors are ignored.
void remove_leftovers_of_dead_writers(const std::filesystem::path& dir, const std::string& prefix);

// Size limits of a bench folder's files when read: its records, and the
// small files beside them (configuration, references, weights, events).
inline constexpr std::uintmax_t kMaxRunsBytes = std::uintmax_t{1} << 30;       // 1 GiB
inline constexpr std::uintmax_t kMaxSideFileBytes = std::uintmax_t{64} << 20;  // 64 MiB

// An advisory lock (flock) on DIR/.armplan.lock, held while the object lives
// (its file descriptor closed on exec: a child process never holds it); the
// holder's pid is written in the file. A second lock on the folder, in this
// process or another, throws InputError at once naming `option`, the folder
// and the holder's pid.
class FolderLock {
 public:
  FolderLock() = default;
  FolderLock(const std::filesystem::path& dir, const std::string& option);
  FolderLock(FolderLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  FolderLock& operator=(FolderLock&& o) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace armplan
