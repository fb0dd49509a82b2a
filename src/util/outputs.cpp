#include "util/outputs.hpp"

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>
#include <system_error>

#include "armplan/core/input_error.hpp"
#include "util/files.hpp"

namespace armplan {
namespace fs = std::filesystem;

namespace {

constexpr const char* kManifest = ".armplan-manifest";
constexpr const char* kStagingPrefix = ".armplan-staging-";

fs::path absolute_lexical(const fs::path& p) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(p, ec);
  return ec ? fs::absolute(p).lexically_normal() : a;
}

// The files the manifest lists ("COMMAND\tPATH" lines).
std::set<std::string> manifest_files(const fs::path& dir) {
  std::set<std::string> out;
  std::optional<std::string> text;
  try {
    text = read_optional_input(dir / kManifest, "manifest", kMaxSideFileBytes);
  } catch (const InputError&) {
    return out;  // not a file: lists nothing, so nothing is overwritten
  }
  if (!text) return out;
  std::istringstream in(*text);
  std::string line;
  while (std::getline(in, line)) {
    const size_t tab = line.find('\t');
    if (tab != std::string::npos) out.insert(line.substr(tab + 1));
  }
  return out;
}

void sync_file(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), p.string());
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw std::system_error(err, std::generic_category(), p.string());
}

bool ends_with(const std::string& s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

fs::path ProtectedPaths::match(const fs::path& p) const {
  const fs::path a = absolute_lexical(p);
  for (const fs::path& q : paths_) {
    std::error_code ec;
    if (absolute_lexical(q) == a || (fs::exists(p, ec) && fs::exists(q, ec) && fs::equivalent(p, q, ec)))
      return q;
  }
  return {};
}

std::string ProtectedPaths::refusal(const fs::path& p) const {
  const fs::path in = match(p);
  if (in.empty()) return "";
  std::string s = "would replace ";
  s.append(in.filename().string()).append(" of ").append(owner_);
  return s;
}

StagedOutputs::StagedOutputs(fs::path dir, std::string option, std::string command,
                             ProtectedPaths inputs)
    : dir_(std::move(dir)), option_(std::move(option)), command_(std::move(command)),
      inputs_(std::move(inputs)) {
  const std::string name = option_ + " '" + dir_.string() + "'";
  if (const std::string no = inputs_.refusal(dir_); !no.empty())
    throw InputError(name + ": " + no + "; choose another " + option_);
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir_, ec)) && !fs::is_directory(dir_, ec))
    throw InputError(name + ": exists and is not a folder");
  if (!fs::exists(dir_, ec)) {
    fs::create_directories(dir_, ec);
    if (ec) throw InputError(name + ": cannot create the folder (" + ec.message() + ")");
    created_ = true;
  }
  remove_leftovers_of_dead_writers(dir_, kStagingPrefix);
  std::string tmpl = (dir_ / (kStagingPrefix + std::to_string(::getpid()) + "-XXXXXX")).string();
  if (!::mkdtemp(tmpl.data())) {
    const std::string why = std::strerror(errno);
    if (created_) fs::remove(dir_, ec);
    throw InputError(name + ": cannot write in the folder (" + why + ")");
  }
  staging_ = tmpl;
}

StagedOutputs::~StagedOutputs() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (created_ && !committed_) fs::remove(dir_, ec);  // only if empty
}

void StagedOutputs::write(const std::string& rel, std::string_view text) {
  const fs::path p = staging_ / rel;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  try {
    write_file_synced(p, text);  // a full disk shows here
  } catch (const std::system_error& e) {
    fs::remove(p, ec);
    throw InputError(option_ + " '" + dir_.string() + "': cannot write " + rel + " (" +
                     e.code().message() + ")");
  }
  staged_.push_back(rel);
}

void StagedOutputs::scratch(const std::string& rel, std::string_view text) {
  write(rel, text);
  staged_.pop_back();
}

void StagedOutputs::adopt(const std::string& rel) {
  const fs::path p = staging_ / rel;
  check_rendered(p, (dir_ / rel).string());
  try {
    sync_file(p);
  } catch (const std::system_error& e) {
    throw InputError(option_ + " '" + dir_.string() + "': cannot write " + rel + " (" +
                     e.code().message() + ")");
  }
  staged_.push_back(rel);
}

void StagedOutputs::check_target(const std::string& rel, const std::set<std::string>& ours) const {
  const fs::path target = dir_ / rel;
  const std::string name = option_ + " '" + dir_.string() + "': " + rel;
  if (const std::string no = inputs_.refusal(target); !no.empty())
    throw InputError(name + ": " + no + "; choose another " + option_);
  std::error_code ec;
  // Each folder on the way a real folder (not a file, not a link elsewhere).
  fs::path within;
  const fs::path parent = fs::path(rel).parent_path();
  for (const fs::path& part : parent) {
    within /= part;
    const fs::file_status s = fs::symlink_status(dir_ / within, ec);
    if (fs::exists(s) && !fs::is_directory(s))
      throw InputError(option_ + " '" + dir_.string() + "': " + within.string() +
                       " is in the way (a folder is meant there)");
  }
  const fs::file_status st = fs::symlink_status(target, ec);
  if (!fs::exists(st)) return;
  if (fs::is_directory(st)) throw InputError(name + " is a folder where a file is meant");
  if (!ours.count(rel))
    throw InputError(name + " exists and was not written by armplan (not in its " + kManifest +
                     "); move it away or choose another " + option_);
}

std::vector<std::string> StagedOutputs::commit() {
  const std::set<std::string> ours = manifest_files(dir_);
  for (const std::string& rel : staged_) check_target(rel, ours);  // before any file moves
  std::set<std::string> listed = ours;
  std::ostringstream manifest;
  for (const std::string& rel : staged_) listed.insert(rel);
  for (const std::string& rel : listed) manifest << command_ << "\t" << rel << "\n";
  // The manifest first: a kill between the renames leaves files it lists.
  write_file_synced(staging_ / kManifest, manifest.str());
  std::error_code ec;
  fs::rename(staging_ / kManifest, dir_ / kManifest, ec);
  if (ec) throw InputError(option_ + " '" + dir_.string() + "': cannot write " + kManifest + " (" + ec.message() + ")");
  std::set<fs::path> folders = {dir_};
  for (const std::string& rel : staged_) {
    const fs::path target = dir_ / rel;
    fs::create_directories(target.parent_path(), ec);
    fs::rename(staging_ / rel, target, ec);
    if (ec)
      throw InputError(option_ + " '" + dir_.string() + "': cannot write " + rel + " (" +
                       ec.message() + ")");
    folders.insert(target.parent_path());
  }
  for (const fs::path& f : folders) sync_folder(f);
  committed_ = true;
  std::vector<std::string> out = std::move(staged_);
  staged_.clear();
  return out;
}

void check_rendered(const fs::path& file, const std::string& shown_as) {
  std::optional<std::string> text;
  try {
    text = read_optional_input(file, "figure", std::uintmax_t{1} << 30);
  } catch (const InputError&) {
    text.reset();
  }
  if (!text) throw InputError("gnuplot did not write " + shown_as);
  const std::string ext = file.extension().string();
  std::string_view tail(*text);
  while (!tail.empty() && (tail.back() == '\n' || tail.back() == ' ')) tail.remove_suffix(1);
  const bool whole =
      ext == ".svg"   ? ends_with(std::string(tail), "</svg>")
      : ext == ".png" ? ends_with(*text, std::string("IEND\xae\x42\x60\x82", 8))
      : ext == ".gif" ? !text->empty() && text->back() == '\x3b'
                      : !text->empty();
  if (!whole)
    throw InputError("gnuplot wrote " + shown_as + " cut short (" + std::to_string(text->size()) +
                     " bytes; is its disk full?)");
  if (ext == ".svg" && text->find("<![CDATA[") == std::string::npos &&
      text->find("]]>") != std::string::npos) {
    // gnuplot escapes < and & in texts but not '>': "]]>" is not allowed in
    // XML character data.
    std::string fixed = *text;
    for (size_t at = fixed.find("]]>"); at != std::string::npos; at = fixed.find("]]>", at + 6))
      fixed.replace(at, 3, "]]&gt;");
    try {
      write_file_synced(file, fixed);
    } catch (const std::system_error& e) {
      throw InputError("cannot write " + shown_as + " (" + e.code().message() + ")");
    }
  }
}

void check_output_file(const fs::path& path, const std::string& option, const std::string& marker,
                       const ProtectedPaths& inputs) {
  const std::string name = option + " '" + path.string() + "'";
  if (const std::string no = inputs.refusal(path); !no.empty())
    throw InputError(name + ": " + no + "; choose another " + option);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (!fs::exists(st)) {
    if (path.has_parent_path() && !fs::is_directory(path.parent_path(), ec))
      throw InputError(name + ": its folder does not exist");
    return;
  }
  if (fs::is_directory(fs::status(path, ec)))
    throw InputError(name + ": is a folder where a file is meant");
  if (!fs::is_regular_file(st))
    throw InputError(name + ": exists and is not a regular file");
  std::string head(4096, '\0');
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  ssize_t n = fd >= 0 ? ::read(fd, head.data(), head.size()) : -1;
  if (fd >= 0) ::close(fd);
  head.resize(n > 0 ? static_cast<size_t>(n) : 0);
  if (head.find(marker) == std::string::npos)
    throw InputError(name + ": exists and was not written by armplan; move it away or choose "
                     "another " + option);
}

}  // namespace armplan
