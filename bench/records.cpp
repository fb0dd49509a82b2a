// runs.jsonl and config.json: written and read by the same code.
#include <filesystem>
#include <fstream>

#include "bench/bench.hpp"
#include "bench/json.hpp"
#include "problem/input_error.hpp"

namespace armplan {

nlohmann::ordered_json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

double number_or(const nlohmann::json& j, double null_value) {
  return j.is_null() ? null_value : j.get<double>();
}

nlohmann::ordered_json counts_json(const EvalCounts& c) {
  return {{"fitness", c.fitness},
          {"objective", c.objective},
          {"gradient", c.gradient},
          {"constraints", c.constraints},
          {"jacobian", c.jacobian}};
}

EvalCounts counts_from_json(const nlohmann::json& j) {
  return {j.at("fitness").get<long>(), j.at("objective").get<long>(),
          j.at("gradient").get<long>(), j.at("constraints").get<long>(),
          j.at("jacobian").get<long>()};
}

nlohmann::ordered_json calls_json(const CallCounts& c) {
  return {{"fitness", c.fitness},
          {"penalized", c.penalized},
          {"smooth_value", c.smooth_value},
          {"smooth_derivatives", c.smooth_derivatives},
          {"total", c.total()}};
}

CallCounts calls_from_json(const nlohmann::json& j) {
  return {j.at("fitness").get<long>(), j.at("penalized").get<long>(),
          j.at("smooth_value").get<long>(), j.at("smooth_derivatives").get<long>()};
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
          {"status", r.status},
          {"history", h},
          {"x", r.x}};
}

RunRecord run_from_json(const nlohmann::json& j) {
  RunRecord r;
  r.scenario = j.at("scenario").get<std::string>();
  r.solver = j.at("solver").get<std::string>();
  // Whole numbers only: nlohmann would truncate 1.5 to 1.
  if (!j.at("seed").is_number_unsigned()) throw std::runtime_error("seed: not a whole number >= 0");
  if (!j.at("budget").is_number_integer()) throw std::runtime_error("budget: not a whole number");
  if (!j.at("evaluations").is_number_integer())
    throw std::runtime_error("evaluations: not a whole number");
  r.seed = j.at("seed").get<std::uint64_t>();
  r.budget = j.at("budget").get<long>();
  r.fitness = number_or(j.at("fitness"));
  r.f_ot = number_or(j.at("f_ot"));
  r.f_q = number_or(j.at("f_q"));
  r.f_c = number_or(j.at("f_c"));
  r.t_T = number_or(j.at("t_T"));
  r.collision = j.at("collision").get<bool>();
  r.feasible = j.at("feasible").get<bool>();
  r.peak_torque_ratio = number_or(j.at("peak_torque_ratio"));
  r.min_clearance = number_or(j.at("min_clearance"));
  r.counts = counts_from_json(j.at("counts"));
  if (j.contains("calls")) r.calls = calls_from_json(j.at("calls"));
  r.evaluations = j.at("evaluations").get<long>();
  r.wall_time_s = j.at("wall_time_s").get<double>();
  r.cpu_time_s = j.value("cpu_time_s", 0.0);
  r.status = j.at("status").get<std::string>();
  for (const auto& h : j.at("history")) {
    HistoryPoint p;
    p.evaluations = h.at(0).get<long>();
    p.best = number_or(h.at(1));
    if (h.size() >= 6) {
      p.feasible = h.at(2).get<bool>();
      p.calls.fitness = h.at(3).get<long>();
      p.calls.smooth_value = h.at(4).get<long>();
      p.calls.smooth_derivatives = h.at(5).get<long>();
    }
    // Records written before the CPU stamp have no time axis.
    p.cpu_seconds = h.size() >= 7 ? h.at(6).get<double>() : NAN;
    r.history.push_back(p);
  }
  if (j.contains("x")) r.x = j.at("x").get<std::vector<double>>();
  return r;
}

std::vector<RunRecord> read_runs(const std::string& path, int* dropped) {
  std::vector<RunRecord> runs;
  if (dropped) *dropped = 0;
  std::ifstream in(path);
  if (!in) return runs;
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line))
    if (!line.empty()) lines.push_back(line);
  for (size_t i = 0; i < lines.size(); ++i) {
    try {
      runs.push_back(run_from_json(nlohmann::json::parse(lines[i])));
    } catch (const std::exception& e) {
      if (i + 1 == lines.size()) {  // the line a kill cut short
        if (dropped) ++*dropped;
        continue;
      }
      throw InputError(path + ": line " + std::to_string(i + 1) + " is not a run record (" +
                       e.what() + ")");
    }
  }
  return runs;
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
  std::ifstream in(path);
  if (!in) throw InputError("bench folder '" + dir + "': no readable config.json");
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    Config c;
    c.out = dir;
    c.budget = j.at("budget").get<long>();
    c.polish_top = j.at("polish_top").get<int>();
    c.scenarios = j.at("scenarios").get<std::vector<std::string>>();
    c.solvers = j.at("solvers").get<std::vector<std::string>>();
    c.seeds = j.at("seeds").get<int>();
    c.out = dir;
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
