// Invalid user input (a scenario field, a command-line value, a solver
// parameter, a file). The message names the field and the offending value.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace armplan {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Whether a text is well-formed UTF-8 (what JSON output needs): no stray
// continuation byte, no overlong form, no surrogate, nothing past U+10FFFF.
inline bool valid_utf8(std::string_view s) {
  auto in = [&](size_t i, unsigned lo, unsigned hi) {
    return i < s.size() && static_cast<unsigned char>(s[i]) >= lo &&
           static_cast<unsigned char>(s[i]) <= hi;
  };
  for (size_t i = 0; i < s.size();) {
    const unsigned c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      i += 1;
    } else if (c >= 0xc2 && c <= 0xdf && in(i + 1, 0x80, 0xbf)) {
      i += 2;
    } else if (c >= 0xe0 && c <= 0xef &&
               in(i + 1, c == 0xe0 ? 0xa0 : 0x80, c == 0xed ? 0x9f : 0xbf) && in(i + 2, 0x80, 0xbf)) {
      i += 3;
    } else if (c >= 0xf0 && c <= 0xf4 &&
               in(i + 1, c == 0xf0 ? 0x90 : 0x80, c == 0xf4 ? 0x8f : 0xbf) && in(i + 2, 0x80, 0xbf) &&
               in(i + 3, 0x80, 0xbf)) {
      i += 4;
    } else {
      return false;
    }
  }
  return true;
}

// A value as an error line quotes it: in single quotes, control bytes and
// backslashes escaped (\n, \t, \xHH; every byte >= 0x80 too when the value
// is not UTF-8, so that the line is), at most `max` bytes of it, and when
// longer "... (N bytes)" after the quote, so that a 10 MB value or a raw
// escape sequence cannot flood or drive the terminal.
inline std::string quote_value(std::string_view v, size_t max = 80) {
  std::string out = "'";
  const bool utf8 = valid_utf8(v);
  for (size_t i = 0; i < v.size() && i < max; ++i) {
    const unsigned char c = static_cast<unsigned char>(v[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\\') {
      out += "\\\\";
    } else if (c < 0x20 || c == 0x7f || (c >= 0x80 && !utf8)) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else {
      out += static_cast<char>(c);
    }
  }
  out += "'";
  if (v.size() > max) out += "... (" + std::to_string(v.size()) + " bytes)";
  return out;
}

}  // namespace armplan
