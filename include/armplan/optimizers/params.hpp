// Declared, typed solver parameters. Each solver lists its parameters (name,
// type, default, allowed range or choices, one line of doc); values given as
// KEY=VALUE text are checked against that declaration before any run, and a
// solver reads them back typed. An unknown key, a value of the wrong type or
// out of range is an InputError naming the solver, the key and the value.
//
// A declaration whose name ends in '.' is a prefix: it takes every key that
// starts with it (e.g. Ipopt's "option." passes option.NAME=VALUE to Ipopt,
// which the solver checks itself).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace armplan {

enum class ParamType { integer, real, text };

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::real;
  std::variant<long long, double, std::string> fallback;  // the default
  double min = 0, max = 0;             // integer and real: the allowed closed range
  std::vector<std::string> choices;    // text: allowed values (empty: any)
  std::string doc;

  static ParamSpec integer(std::string name, long long fallback, long long min, long long max,
                           std::string doc);
  static ParamSpec real(std::string name, double fallback, double min, double max,
                        std::string doc);
  static ParamSpec text(std::string name, std::string fallback,
                        std::vector<std::string> choices, std::string doc);
  static ParamSpec prefix(std::string name, std::string doc);  // name ends in '.'
  bool is_prefix() const { return !name.empty() && name.back() == '.'; }
  bool accepts(const std::string& key) const {
    return is_prefix() ? key.size() > name.size() && key.rfind(name, 0) == 0 : key == name;
  }
  std::string range_text() const;  // "integer in [2, 1000000]", "one of: a, b", ...
  std::string default_text() const;
};

// One solver's parameter values: every declared parameter, given or default.
class Params {
 public:
  Params() = default;
  // Checks `given` against `specs`; throws InputError naming `solver`, the
  // key and the value on an unknown key or a bad value.
  Params(const std::string& solver, const std::vector<ParamSpec>& specs,
         const std::map<std::string, std::string>& given);

  long long integer(const std::string& name) const;
  double real(const std::string& name) const;
  const std::string& text(const std::string& name) const;
  bool given(const std::string& name) const { return given_.count(name) > 0; }
  // Keys taken by the prefix declaration `prefix` ("option."), with their values.
  std::vector<std::pair<std::string, std::string>> with_prefix(const std::string& prefix) const;
  // Every value as text, declared order, prefixed keys last (for records).
  std::vector<std::pair<std::string, std::string>> listing() const;

 private:
  using Value = std::variant<long long, double, std::string>;
  const Value& at(const std::string& name) const;
  std::vector<std::string> order_;
  std::map<std::string, Value> values_;
  std::map<std::string, std::string> given_, prefixed_;
};

// One line per parameter: "name (range, default D): doc".
std::string describe(const std::vector<ParamSpec>& specs);

}  // namespace armplan
