// runs.jsonl and config.json: written and read by the same code.
#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>
#include <sstream>

#include "armplan/bench/bench.hpp"
#include "bench/json.hpp"
#include "util/files.hpp"
#include "util/names.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "armplan/suite/suite.hpp"

namespace armplan {

nlohmann::ordered_json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json counts_json(const EvalCounts& c) {
  return {{"fitness", c.fitness},
          {"objective", c.objective},
          {"gradient", c.gradient},
          {"constraints", c.constraints},
          {"jacobian", c.jacobian}};
}

namespace strict {

void bad(const std::string& name, const std::string& what) {
  throw std::runtime_error(name + ": " + what);
}
const nlohmann::json& member(const nlohmann::json& j, const std::string& name) {
  if (!j.is_object()) bad(name, "not in an object");
  const auto it = j.find(name.substr(name.rfind('.') + 1));
  if (it == j.end()) bad(name, "missing");
  return *it;
}
long whole(const nlohmann::json& j, const std::string& name, long lo, long hi) {
  if (!j.is_number_integer()) bad(name, "not a whole number");
  // An unsigned value is >= 0: checked against both bounds as one.
  const bool out = j.is_number_unsigned()
                       ? j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi) ||
                             (lo > 0 && j.get<std::uint64_t>() < static_cast<std::uint64_t>(lo))
                       : j.get<long>() < lo || j.get<long>() > hi;
  if (out)
    bad(name, "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return j.get<long>();
}
std::uint64_t seed(const nlohmann::json& j, const std::string& name) {
  if (!j.is_number_unsigned()) bad(name, "not a whole number >= 0");
  return j.get<std::uint64_t>();
}
double finite(const nlohmann::json& j, const std::string& name, double lo) {
  if (!j.is_number()) bad(name, "not a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) bad(name, "not a finite number");
  if (v < lo) bad(name, "out of range");
  return v;
}
double finite_or(const nlohmann::json& j, const std::string& name, double null_value) {
  return j.is_null() ? null_value : finite(j, name);
}
bool flag(const nlohmann::json& j, const std::string& name) {
  if (!j.is_boolean()) bad(name, "not true or false");
  return j.get<bool>();
}
std::string text(const nlohmann::json& j, const std::string& name) {
  if (!j.is_string()) bad(name, "not a string");
  return j.get<std::string>();
}
std::vector<std::string> texts(const nlohmann::json& j, const std::string& name) {
  if (!j.is_array()) bad(name, "not a list");
  std::vector<std::string> out;
  for (size_t i = 0; i < j.size(); ++i) out.push_back(text(j[i], name + "[" + std::to_string(i) + "]"));
  return out;
}
std::vector<double> finites(const nlohmann::json& j, const std::string& name) {
  if (!j.is_array()) bad(name, "not a list");
  std::vector<double> out;
  for (size_t i = 0; i < j.size(); ++i) out.push_back(finite(j[i], name + "[" + std::to_string(i) + "]"));
  return out;
}

nlohmann::json parse_unique(const std::string& text) {
  std::vector<std::set<std::string>> keys;  // of each open object
  return nlohmann::json::parse(
      text, [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
        using E = nlohmann::json::parse_event_t;
        if (event == E::object_start) keys.emplace_back();
        if (event == E::object_end && !keys.empty()) keys.pop_back();
        if (event == E::key && !keys.empty() && !keys.back().insert(parsed.get<std::string>()).second)
          throw std::runtime_error("key " + quote_value(parsed.get<std::string>()) +
                                   " appears twice in one object");
        return true;
      });
}

}  // namespace strict

using namespace strict;

EvalCounts counts_from_json(const nlohmann::json& j) {
  auto n = [&](const char* k) { return whole(member(j, std::string("counts.") + k), std::string("counts.") + k); };
  return {n("fitness"), n("objective"), n("gradient"), n("constraints"), n("jacobian")};
}

nlohmann::ordered_json calls_json(const CallCounts& c) {
  return {{"fitness", c.fitness},
          {"penalized", c.penalized},
          {"smooth_value", c.smooth_value},
          {"smooth_derivatives", c.smooth_derivatives},
          {"total", c.total()}};
}

CallCounts calls_from_json(const nlohmann::json& j) {
  auto n = [&](const char* k) { return whole(member(j, std::string("calls.") + k), std::string("calls.") + k); };
  return {n("fitness"), n("penalized"), n("smooth_value"), n("smooth_derivatives")};
}

namespace bench {

nlohmann::ordered_json to_json(const RunRecord& r) {
  // [evaluations, best, feasible, fitness calls, smooth-value calls,
  //  smooth-derivative calls, CPU seconds], each up to that call
  nlohmann::ordered_json h = nlohmann::ordered_json::array();
  for (const HistoryPoint& p : r.history)
    h.push_back({p.evaluations, number_or_null(p.best), p.feasible,
                 p.calls.fitness + p.calls.penalized, p.calls.smooth_value,
                 p.calls.smooth_derivatives, p.cpu_seconds});
  return {{"scenario", r.scenario},
          {"solver", r.solver},
          {"seed", r.seed},
          {"budget", r.budget},
          {"fitness", number_or_null(r.fitness)},
          {"f_ot", number_or_null(r.f_ot)},
          {"f_q", number_or_null(r.f_q)},
          {"f_c", number_or_null(r.f_c)},
          {"t_T", number_or_null(r.t_T)},
          {"collision", r.collision},
          {"feasible", r.feasible},
          {"peak_torque_ratio", number_or_null(r.peak_torque_ratio)},
          {"min_clearance", number_or_null(r.min_clearance)},
          {"counts", counts_json(r.counts)},
          {"calls", calls_json(r.calls)},
          {"evaluations", r.evaluations},
          {"wall_time_s", r.wall_time_s},
          {"cpu_time_s", r.cpu_time_s},
          {"definition", r.definition},
          {"status", r.status},
          {"verdict", verdict(r)},
          {"history", h},
          {"x", r.x}};
}

RunRecord run_from_json(const nlohmann::json& j) {
  auto at = [&](const char* k) -> const nlohmann::json& { return member(j, k); };
  RunRecord r;
  r.scenario = text(at("scenario"), "scenario");
  r.solver = text(at("solver"), "solver");
  // Whole numbers only: nlohmann would truncate 1.5 to 1.
  r.seed = seed(at("seed"), "seed");
  r.budget = whole(at("budget"), "budget");
  r.fitness = finite_or(at("fitness"), "fitness", HUGE_VAL);
  r.f_ot = finite_or(at("f_ot"), "f_ot", HUGE_VAL);
  r.f_q = finite_or(at("f_q"), "f_q", HUGE_VAL);
  r.f_c = finite_or(at("f_c"), "f_c", HUGE_VAL);
  r.t_T = finite_or(at("t_T"), "t_T", HUGE_VAL);
  r.collision = flag(at("collision"), "collision");
  r.feasible = flag(at("feasible"), "feasible");
  r.peak_torque_ratio = finite_or(at("peak_torque_ratio"), "peak_torque_ratio", HUGE_VAL);
  r.min_clearance = finite_or(at("min_clearance"), "min_clearance", HUGE_VAL);
  r.counts = counts_from_json(at("counts"));
  if (j.contains("calls")) r.calls = calls_from_json(at("calls"));
  r.evaluations = whole(at("evaluations"), "evaluations");
  r.wall_time_s = finite(at("wall_time_s"), "wall_time_s", 0);
  r.cpu_time_s = j.contains("cpu_time_s") ? finite(at("cpu_time_s"), "cpu_time_s", 0) : 0.0;
  r.status = text(at("status"), "status");
  if (j.contains("definition")) {
    r.definition = text(at("definition"), "definition");
    if (!r.definition.empty() &&
        (r.definition.size() != 16 ||
         r.definition.find_first_not_of("0123456789abcdef") != std::string::npos))
      bad("definition", "not a fingerprint of 16 hex digits");
  }
  const nlohmann::json& history = at("history");
  if (!history.is_array()) bad("history", "not a list");
  long last = 0;
  for (size_t i = 0; i < history.size(); ++i) {
    const nlohmann::json& h = history[i];
    const std::string name = "history[" + std::to_string(i) + "]";
    // [evaluations, best] (early records) or the 6 or 7 fields to_json writes.
    if (!h.is_array() || !(h.size() == 2 || h.size() == 6 || h.size() == 7))
      bad(name, "not a list of 2, 6 or 7 values");
    HistoryPoint p;
    p.evaluations = whole(h[0], name + "[0]");
    if (p.evaluations < last) bad(name + "[0]", "calls go back");
    last = p.evaluations;
    p.best = finite_or(h[1], name + "[1]", HUGE_VAL);
    if (h.size() >= 6) {
      p.feasible = flag(h[2], name + "[2]");
      p.calls.fitness = whole(h[3], name + "[3]");
      p.calls.smooth_value = whole(h[4], name + "[4]");
      p.calls.smooth_derivatives = whole(h[5], name + "[5]");
    }
    // Records written before the CPU stamp have no time axis (nor has a
    // call whose stamp is null).
    p.cpu_seconds = h.size() >= 7 ? finite_or(h[6], name + "[6]", NAN) : NAN;
    if (p.cpu_seconds < 0) bad(name + "[6]", "out of range");
    r.history.push_back(p);
  }
  if (j.contains("x")) r.x = finites(at("x"), "x");
  return r;
}

std::vector<RunRecord> read_runs(const std::string& path, int* dropped) {
  if (dropped) *dropped = 0;
  const std::optional<std::string> text = read_optional_input(path, "runs file", kMaxRunsBytes);
  return text ? parse_runs(*text, path, dropped) : std::vector<RunRecord>{};
}

std::vector<RunRecord> parse_runs(const std::string& text, const std::string& path, int* dropped) {
  std::vector<RunRecord> runs;
  if (dropped) *dropped = 0;
  // A kill can cut the last line short: then it has no newline. A last line
  // that has one is a whole record, and an error like any other if invalid.
  const bool cut = !text.empty() && text.back() != '\n';
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> lines;
  std::vector<long> numbers;  // each kept line's number in the file
  for (long n = 1; std::getline(in, line); ++n)
    if (!line.empty()) {
      lines.push_back(line);
      numbers.push_back(n);
    }
  for (size_t i = 0; i < lines.size(); ++i) {
    try {
      runs.push_back(run_from_json(nlohmann::json::parse(lines[i])));
      runs.back().line = numbers[i];
    } catch (const std::exception& e) {
      if (i + 1 == lines.size() && cut) {  // the line a kill cut short
        if (dropped) ++*dropped;
        continue;
      }
      throw InputError(path + ": line " + std::to_string(numbers[i]) + " is not a run record (" +
                       e.what() + ")");
    }
  }
  return runs;
}

std::string definition_fingerprint(const Scenario& s) { return fingerprint(scenario_to_yaml(s)); }

const char* verdict(const RunRecord& r) {
  if (is_lost(r)) return "lost";
  if (r.feasible) return "verified";
  return std::isfinite(r.fitness) ? "unverified" : "infeasible";
}

bool is_lost(const RunRecord& r) {
  for (const char* s : {"crashed", "timeout", "lost"})
    if (r.status.rfind(s, 0) == 0) return true;
  return false;
}

nlohmann::ordered_json config_json(const Config& c) {
  return {{"budget", c.budget}, {"polish_top", c.polish_top}, {"scenarios", c.scenarios},
          {"solvers", c.solvers}, {"seeds", c.seeds}};
}

Config read_config(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "config.json").string();
  const std::optional<std::string> text =
      read_optional_input(path, "bench configuration", kMaxSideFileBytes);
  if (!text) throw InputError("bench folder '" + dir + "': no config.json");
  Config c = parse_config(*text, path);
  c.out = dir;
  return c;
}

Config parse_config(const std::string& text, const std::string& path) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    auto at = [&](const char* k) -> const nlohmann::json& { return member(j, k); };
    Config c;
    c.budget = whole(at("budget"), "budget");
    c.polish_top = static_cast<int>(whole(at("polish_top"), "polish_top", 1, 1'000'000));
    c.scenarios = texts(at("scenarios"), "scenarios");
    c.solvers = texts(at("solvers"), "solvers");
    c.seeds = static_cast<int>(whole(at("seeds"), "seeds", 1, 1'000'000));
    for (const auto* names : {&c.scenarios, &c.solvers})
      if (const std::string twice = first_duplicate(*names); !twice.empty())
        bad(names == &c.scenarios ? "scenarios" : "solvers", quote_value(twice) + " is listed twice");
    return c;
  } catch (const std::exception& e) {
    throw InputError(path + ": not a bench configuration (" + e.what() + ")");
  }
}

std::vector<std::string> default_suite() {
  return {"ga",          "ga>ipopt",         "random",           "ipopt",
          "nlopt:GN_ISRES", "nlopt:GN_DIRECT_L", "nlopt:GN_CRS2_LM", "nlopt:GN_MLSL_LDS",
          "nlopt:LN_SBPLX", "nlopt:LD_SLSQP",  "ceres:lbfgs",      "pagmo:cmaes",
          "pagmo:de",    "pagmo:sade",       "pagmo:pso",        "pagmo:xnes",
          "pagmo:gaco",  "pagmo:sga",        "ga>nlopt:LD_SLSQP", "ga>ceres:lbfgs",
          "pagmo:cmaes>ipopt"};
}

}  // namespace bench
}  // namespace armplan
