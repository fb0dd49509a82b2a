#include "util/numbers.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

namespace armplan {
namespace {

// Drops one leading '+' when a digit or '.' follows (from_chars takes no '+').
std::string_view unplus(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && (s[1] == '.' || (s[1] >= '0' && s[1] <= '9')))
    s.remove_prefix(1);
  return s;
}

}  // namespace

std::optional<double> parse_real(std::string_view text) {
  const std::string_view s = unplus(text);
  if (s.empty()) return std::nullopt;
  // from_chars accepts "inf", "nan" and "infinity"; only digits, '.', signs
  // and exponents are numbers here.
  for (char c : s)
    if (!((c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E'))
      return std::nullopt;
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v,
                                         std::chars_format::general);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long long> parse_integer(std::string_view text) {
  const std::string_view s = unplus(text);
  if (s.empty()) return std::nullopt;
  long long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v, 10);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

std::string exact_text(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace armplan
