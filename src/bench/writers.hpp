// Formatting and file helpers of the bench's writers (src/bench/writers.cpp),
// shared with its runner.
#pragma once

#include <filesystem>
#include <string>

namespace armplan::bench {

// Fixed-point text; "-" for NaN, "inf"/"-inf" for infinities.
std::string fmt(double v, int precision);
// A file-name-safe tag of a text, unique by construction: its first 60
// characters with letters, digits and '-' kept and the rest '_', then '-'
// and 8 hex digits of a hash of the whole text ("col a" and "col_a" differ).
std::string file_tag(const std::string& text);
// A CSV field of a text (RFC 4180): in double quotes, a quote doubled; a
// comma, a newline or any byte inside stays the field's.
std::string csv_text(const std::string& text);
// Writes through a temporary (hidden, beside the file), fsync'ed, renamed
// into place, then the folder synced: the file is the old one or the new
// one, whole. Throws std::runtime_error naming the file.
void write_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace armplan::bench
