#include "armplan/optimizers/params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "armplan/core/input_error.hpp"
#include "util/numbers.hpp"

namespace armplan {
namespace {

std::string number_text(double v) {
  std::ostringstream os;
  os.precision(15);
  os << v;
  return os.str();
}

std::string integer_text(double v) {
  std::ostringstream os;
  os.precision(0);
  os << std::fixed << v;
  return os.str();
}

}  // namespace

ParamSpec ParamSpec::integer(std::string name, long long fallback, long long min, long long max,
                             std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::integer;
  s.fallback = fallback;
  s.min = static_cast<double>(min);
  s.max = static_cast<double>(max);
  s.doc = std::move(doc);
  return s;
}

ParamSpec ParamSpec::real(std::string name, double fallback, double min, double max,
                          std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::real;
  s.fallback = fallback;
  s.min = min;
  s.max = max;
  s.doc = std::move(doc);
  return s;
}

ParamSpec ParamSpec::text(std::string name, std::string fallback,
                          std::vector<std::string> choices, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::text;
  s.fallback = std::move(fallback);
  s.choices = std::move(choices);
  s.doc = std::move(doc);
  return s;
}

ParamSpec ParamSpec::prefix(std::string name, std::string doc) {
  ParamSpec s = text(std::move(name), "", {}, std::move(doc));
  if (!s.is_prefix()) throw std::logic_error("a prefix parameter ends in '.': " + s.name);
  return s;
}

std::string ParamSpec::range_text() const {
  switch (type) {
    case ParamType::integer:
      return "a whole number in [" + integer_text(min) + ", " + integer_text(max) + "]";
    case ParamType::real: {
      std::ostringstream os;  // six digits: a range reads better short
      os << "a number in [" << min << ", " << max << "]";
      return os.str();
    }
    case ParamType::text: {
      if (choices.empty()) return "text";
      std::string s = "one of: ";
      for (size_t k = 0; k < choices.size(); ++k) s += (k ? ", " : "") + choices[k];
      return s;
    }
  }
  return "";
}

std::string ParamSpec::default_text() const {
  if (const auto* i = std::get_if<long long>(&fallback)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&fallback)) return number_text(*d);
  return std::get<std::string>(fallback);
}

Params::Params(const std::string& solver, const std::vector<ParamSpec>& specs,
               const std::map<std::string, std::string>& given) {
  for (const ParamSpec& s : specs) {
    if (s.is_prefix()) continue;
    order_.push_back(s.name);
    values_[s.name] = s.fallback;
  }
  for (const auto& [key, value] : given) {
    const ParamSpec* spec = nullptr;
    for (const ParamSpec& s : specs)
      if (s.accepts(key)) spec = &s;
    const std::string what = "solver '" + solver + "': parameter " + key + "=" + value + ": ";
    if (!spec) {
      std::string valid;
      for (const ParamSpec& s : specs) valid += (valid.empty() ? "" : ", ") + s.name + (s.is_prefix() ? "NAME" : "");
      throw InputError(what + "unknown parameter (valid: " + (valid.empty() ? "none" : valid) + ")");
    }
    if (spec->is_prefix()) {
      prefixed_[key] = value;
      given_[key] = value;
      continue;
    }
    auto bad = [&]() { throw InputError(what + "expected " + spec->range_text()); };
    switch (spec->type) {
      case ParamType::integer: {
        const auto v = parse_integer(value);
        if (!v || static_cast<double>(*v) < spec->min || static_cast<double>(*v) > spec->max) bad();
        values_[key] = *v;
        break;
      }
      case ParamType::real: {
        const auto v = parse_real(value);
        if (!v || *v < spec->min || *v > spec->max) bad();
        values_[key] = *v;
        break;
      }
      case ParamType::text: {
        bool ok = spec->choices.empty();
        for (const std::string& c : spec->choices) ok = ok || c == value;
        if (!ok) bad();
        values_[key] = value;
        break;
      }
    }
    given_[key] = value;
  }
}

const Params::Value& Params::at(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw std::logic_error("parameter '" + name + "' is not declared");
  return it->second;
}

long long Params::integer(const std::string& name) const {
  const auto* v = std::get_if<long long>(&at(name));
  if (!v) throw std::logic_error("parameter '" + name + "' is not an integer");
  return *v;
}

double Params::real(const std::string& name) const {
  const auto* v = std::get_if<double>(&at(name));
  if (!v) throw std::logic_error("parameter '" + name + "' is not a real number");
  return *v;
}

const std::string& Params::text(const std::string& name) const {
  const auto* v = std::get_if<std::string>(&at(name));
  if (!v) throw std::logic_error("parameter '" + name + "' is not text");
  return *v;
}

std::vector<std::pair<std::string, std::string>> Params::with_prefix(
    const std::string& prefix) const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [k, v] : prefixed_)
    if (k.rfind(prefix, 0) == 0) out.emplace_back(k.substr(prefix.size()), v);
  return out;
}

std::vector<std::pair<std::string, std::string>> Params::listing() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& name : order_) {
    if (given_.count(name)) {  // the user's own text, to the last digit
      out.emplace_back(name, given_.at(name));
      continue;
    }
    const Value& v = values_.at(name);
    if (const auto* i = std::get_if<long long>(&v)) out.emplace_back(name, std::to_string(*i));
    else if (const auto* d = std::get_if<double>(&v)) out.emplace_back(name, number_text(*d));
    else out.emplace_back(name, std::get<std::string>(v));
  }
  for (const auto& kv : prefixed_) out.push_back(kv);
  return out;
}

std::string describe(const std::vector<ParamSpec>& specs) {
  std::string out;
  for (const ParamSpec& s : specs) {
    out += s.is_prefix() ? s.name + "NAME (" + s.range_text() + ")"
                         : s.name + " (" + s.range_text() + ", default " + s.default_text() + ")";
    out += ": " + s.doc + "\n";
  }
  return out;
}

}  // namespace armplan
