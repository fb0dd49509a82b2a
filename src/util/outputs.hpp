// What the readers of a bench folder or a solution write (plot, export,
// report): never over an input, never over a file armplan did not write,
// every file whole or not at all.
//
// A folder of outputs (StagedOutputs) is made in a hidden staging folder
// inside it (the same file system), each file written and fsync'ed there;
// files another program renders there (gnuplot's figures) are checked whole
// before they count. commit() checks every target first (not an input, not a
// folder, not a file armplan did not write: the folder's manifest,
// .armplan-manifest, lists those it did), then renames each into place and
// records them in the manifest. A failure or a kill at any moment leaves
// every visible file whole (the old one or the new one); a staging folder a
// kill left behind is removed by the next writer.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace armplan {

// Paths an output must never be (inputs of the command), compared as files:
// the same path, a link to it or another name of it.
// `owner` names where they belong in messages ("the bench folder").
class ProtectedPaths {
 public:
  ProtectedPaths() = default;
  ProtectedPaths(std::vector<std::filesystem::path> paths, std::string owner)
      : paths_(std::move(paths)), owner_(std::move(owner)) {}
  void add(const std::filesystem::path& p) { paths_.push_back(p); }
  void owner(std::string o) { owner_ = std::move(o); }
  // The protected path `p` is, or empty.
  std::filesystem::path match(const std::filesystem::path& p) const;
  // "would replace runs.jsonl of the bench folder" when `p` is protected,
  // else empty.
  std::string refusal(const std::filesystem::path& p) const;

 private:
  std::vector<std::filesystem::path> paths_;
  std::string owner_ = "the input";
};

class StagedOutputs {
 public:
  // `dir`: the output folder (created if missing, removed again if nothing
  // is committed); `option`: how the user named it ("--out"), for messages;
  // `command`: "armplan plot", in the manifest and in messages. Throws
  // InputError when `dir` is an input or not a folder.
  StagedOutputs(std::filesystem::path dir, std::string option, std::string command,
                ProtectedPaths inputs = {});
  ~StagedOutputs();
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  // Where files are made (the working folder of a renderer).
  const std::filesystem::path& staging() const { return staging_; }
  // A file `rel` (a path inside the folder) with `text`, written and synced
  // in the staging folder; InputError naming the file when it cannot be.
  void write(const std::string& rel, std::string_view text);
  // A helper file in the staging folder (a renderer's input): written, never
  // committed.
  void scratch(const std::string& rel, std::string_view text);
  // A file `rel` that another program made in the staging folder, counted
  // once checked whole (check_rendered) and synced.
  void adopt(const std::string& rel);
  // Every staged file into place (see above); returns their paths.
  std::vector<std::string> commit();

 private:
  void check_target(const std::string& rel, const std::set<std::string>& ours) const;
  std::filesystem::path dir_, staging_;
  std::string option_, command_;
  ProtectedPaths inputs_;
  std::vector<std::string> staged_;
  bool created_ = false, committed_ = false;
};

// A figure file a renderer wrote, checked whole by its format's end (an SVG
// ends with </svg>, a PNG with its IEND chunk, a GIF with its trailer byte):
// a full disk leaves a renderer's output cut short, and some say nothing.
// An SVG is also made well-formed XML where gnuplot leaves "]]>" in a text.
// InputError naming the file otherwise.
void check_rendered(const std::filesystem::path& file, const std::string& shown_as);

// One output file (the report's HTML): refused before any work if it is an
// input, a folder, or an existing file without `marker` in its first 4 KiB
// (one armplan did not write); InputError naming `option` and the path.
void check_output_file(const std::filesystem::path& path, const std::string& option,
                       const std::string& marker, const ProtectedPaths& inputs);

}  // namespace armplan
