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

}  // namespace armplan
