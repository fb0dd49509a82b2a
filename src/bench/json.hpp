// JSON spellings shared by everything armplan writes (runs.jsonl,
// summary.json, solution.json): a non-finite number is null; counts by kind.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "armplan/core/evaluation_log.hpp"
#include "armplan/core/problem.hpp"

namespace armplan {

nlohmann::ordered_json number_or_null(double v);
nlohmann::ordered_json counts_json(const EvalCounts& c);
EvalCounts counts_from_json(const nlohmann::json& j);
nlohmann::ordered_json calls_json(const CallCounts& c);
CallCounts calls_from_json(const nlohmann::json& j);

// Strict readers of JSON fields (records, configurations, references): a
// wrong type or a value out of range throws std::runtime_error "NAME: what"
// (the callers add the file). No silent truncation (1.5 as a count), no
// float-to-int overflow (1e300 as a count), no negative count.
namespace strict {
[[noreturn]] void bad(const std::string& name, const std::string& what);
// j[last part of name after '.']; j must be an object.
const nlohmann::json& member(const nlohmann::json& j, const std::string& name);
long whole(const nlohmann::json& j, const std::string& name, long lo = 0,
           long hi = std::numeric_limits<long>::max());
std::uint64_t seed(const nlohmann::json& j, const std::string& name);
double finite(const nlohmann::json& j, const std::string& name,
              double lo = -std::numeric_limits<double>::infinity());
// Reads back what number_or_null wrote: null is `null_value`.
double finite_or(const nlohmann::json& j, const std::string& name, double null_value);
bool flag(const nlohmann::json& j, const std::string& name);
std::string text(const nlohmann::json& j, const std::string& name);
std::vector<std::string> texts(const nlohmann::json& j, const std::string& name);
std::vector<double> finites(const nlohmann::json& j, const std::string& name);
// Parses JSON text whose objects must not repeat a key (the plain parser
// keeps the last one silently): throws std::runtime_error "key 'K' appears
// twice in one object" or the parser's own error.
nlohmann::json parse_unique(const std::string& text);
}  // namespace strict

}  // namespace armplan
