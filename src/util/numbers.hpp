// The one strict number parser of armplan: the command line, scenario files
// and solver parameters all read numbers through these two functions.
//  - The whole text must be the number: no surrounding space, no trailing
//    characters; an optional leading '+' is accepted.
//  - parse_real: decimal or scientific notation ("1.5", "-2e-3"), finite only
//    (no "inf", "nan", no overflow to infinity, no hexadecimal).
//  - parse_integer: decimal digits only, within long long (no wrap-around);
//    "1e3" and "1.0" are not integers.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace armplan {

std::optional<double> parse_real(std::string_view text);
std::optional<long long> parse_integer(std::string_view text);

// A double as text that parse_real reads back to the same value (17
// significant digits), for messages and files that must be exact.
std::string exact_text(double v);

}  // namespace armplan
