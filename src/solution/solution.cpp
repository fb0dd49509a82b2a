#include "armplan/solution/solution.hpp"

#include "armplan/optimizers/hybrid.hpp"

#include "util/files.hpp"
#include "armplan/core/input_error.hpp"
#include "util/numbers.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "bench/json.hpp"
#include "armplan/io/scenario_yaml.hpp"

namespace armplan {

namespace {

// The smooth form's largest constraint at x, by block and sample (1-based).
nlohmann::ordered_json worst_constraint_json(const TrajectoryProblem& problem,
                                             const std::vector<double>& x) {
  const WorstConstraint w = problem.worst_constraint(x.data());
  const ConstraintLayout::Row row = problem.constraint_layout().describe(w.row);
  nlohmann::ordered_json j;
  j["block"] = to_string(row.block);
  if (row.sample >= 0) j["sample"] = row.sample + 1;
  if (row.joint >= 0) j["joint"] = row.joint + 1;
  if (row.obstacle >= 0) {
    j["obstacle"] = row.obstacle + 1;
    j["link"] = row.link + 1;
  }
  j["value"] = number_or_null(w.value);
  return j;
}
}  // namespace

Report evaluate_report(const TrajectoryProblem& problem, const std::vector<double>& x) {
  return {problem.criteria(x.data()), problem.verify(x.data())};
}

nlohmann::ordered_json result_json(const Result& r, bool with_history) {
  nlohmann::ordered_json j;
  j["solver"] = r.solver;
  j["x"] = r.x;
  j["f"] = number_or_null(r.f);
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  j["budget"] = r.budget;
  j["evaluations"] = counts_json(r.evaluations);
  j["calls"] = calls_json(r.calls);
  j["wall_time_s"] = r.wall_time_s;
  j["cpu_time_s"] = r.cpu_time_s;
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (const auto& [k, v] : r.params) params[k] = v;
  j["params"] = params;
  if (with_history) {
    nlohmann::ordered_json h = nlohmann::ordered_json::array();
    for (const HistoryPoint& p : r.history)
      h.push_back({{"evaluations", p.evaluations},
                   {"best", number_or_null(p.best)},
                   {"feasible", p.feasible}});
    j["history"] = h;
  }
  return j;
}

// The hybrid's record (Result::report) as data: its stages, then what it
// found beyond them; Result::message is the same rendered as text.
nlohmann::ordered_json hybrid_json(const HybridRecord& h) {
  nlohmann::ordered_json stages = nlohmann::ordered_json::array();
  for (const StageRecord& s : h.stages)
    stages.push_back({{"stage", to_string(s.stage)},
                      {"runs", s.runs},
                      {"calls", s.calls},
                      {"best", number_or_null(s.best)},
                      {"wall_time_s", s.wall_time_s},
                      {"stopped", to_string(s.stopped)}});
  return {{"stages", stages},
          {"slowed_starts", h.slowed_starts},
          {"accepted_hops", h.accepted_hops},
          {"capped_at", h.capped_at >= 0 ? nlohmann::ordered_json(h.capped_at) : nullptr},
          {"retime_alpha", h.retime_alpha},
          {"shared_rows", h.shared_rows >= 0 ? nlohmann::ordered_json(h.shared_rows) : nullptr}};
}

nlohmann::ordered_json metrics_json(const Criteria& c) {
  return {{"fitness", number_or_null(c.fitness)}, {"f_ot", number_or_null(c.f_ot)},
          {"f_q", number_or_null(c.f_q)},         {"f_c", number_or_null(c.f_c)},
          {"t_T", c.t_T},                         {"f_f", number_or_null(c.f_f)},
          {"collision", c.collision},             {"reachable", c.reachable}};
}

nlohmann::ordered_json verification_json(const Verification& v) {
  return {{"samples", v.samples},
          {"peak_torque_ratio", number_or_null(v.peak_torque_ratio)},
          {"peak_joint", v.peak_joint + 1},
          {"min_clearance", number_or_null(v.min_clearance)},
          {"feasible", v.feasible}};
}

nlohmann::ordered_json solution_json(const TrajectoryProblem& problem, const std::string& scenario_arg,
                             const std::string& solver, std::uint64_t seed, const Result& r) {
  const Report rep = evaluate_report(problem, r.x);
  nlohmann::ordered_json j = result_json(r, true);
  j.erase("f");
  j.erase("solver");
  nlohmann::ordered_json out;
  out["scenario"] = scenario_arg;
  out["solver"] = solver;
  out["seed"] = seed;
  out["genes"] = gene_names(problem.scenario());
  out["x"] = r.x;
  out["metrics"] = metrics_json(rep.criteria);
  out["verification"] = verification_json(rep.verification);
  out["smooth_form"] = {{"worst_constraint", worst_constraint_json(problem, r.x)}};
  out["evaluations"] = j["evaluations"];
  out["calls"] = j["calls"];
  out["status"] = j["status"];
  out["message"] = j["message"];
  out["budget"] = j["budget"];
  out["wall_time_s"] = r.wall_time_s;
  out["cpu_time_s"] = r.cpu_time_s;
  out["params"] = j["params"];
  out["history"] = j["history"];
  if (r.exchange.rounds > 0)
    out["exchange"] = {{"rounds", r.exchange.rounds},
                       {"exact_rounds", r.exchange.exact_rounds},
                       {"rows_added", r.exchange.rows_added},
                       {"passed", r.exchange.passed}};
  if (const auto* h = dynamic_cast<const HybridRecord*>(r.report.get()))
    out["hybrid"] = hybrid_json(*h);
  if (!r.stages.empty()) {
    nlohmann::ordered_json st = nlohmann::ordered_json::array();
    for (const Result& s : r.stages) st.push_back(result_json(s, false));
    out["stages"] = st;
  }
  out["scenario_definition"] = scenario_to_yaml(problem.scenario());
  return out;
}

std::string trajectory_csv(const TrajectoryProblem& problem, const std::vector<double>& x) {
  const int n = problem.layout().joints;
  std::ostringstream os;
  os << "t";
  for (const char* p : {"q", "qd", "qdd", "tau"})
    for (int i = 1; i <= n; ++i) os << ',' << p << i;
  os << ",x,y\n";
  os << std::setprecision(10);
  for (const Sample& s : problem.dense_samples(x.data())) {
    os << s.t;
    for (const auto* v : {&s.q, &s.qd, &s.qdd, &s.tau})
      for (double e : *v) os << ',' << e;
    os << ',' << s.x << ',' << s.y << '\n';
  }
  return os.str();
}

std::string summary_text(const TrajectoryProblem& problem, const Report& rep,
                         const std::vector<double>& x) {
  const Criteria& c = rep.criteria;
  const Verification& v = rep.verification;
  std::ostringstream os;
  os << std::fixed << std::setprecision(4);
  os << "fitness   " << c.fitness << (c.collision ? "  (collision)" : "")
     << (c.reachable ? "" : "  (final posture out of reach)") << "\n";
  os << "criteria  f_ot " << c.f_ot << " Nm, f_q " << c.f_q << " rad, f_c " << c.f_c
     << " m, t_T " << c.t_T << " s\n";
  os << "verified  " << v.samples << " samples: peak |tau|/tau_max " << v.peak_torque_ratio;
  if (v.peak_joint >= 0) os << " (joint " << v.peak_joint + 1 << ")";
  os << ", min clearance ";
  if (std::isfinite(v.min_clearance))
    os << v.min_clearance << " m";
  else
    os << "n/a (no obstacle)";
  os << " -> " << (v.feasible ? "feasible" : "INFEASIBLE") << "\n";
  const WorstConstraint w = problem.worst_constraint(x.data());
  os << "smooth    worst constraint " << w.value << " ("
     << problem.constraint_layout().describe_text(w.row) << ")\n";
  os << "x         [";
  os << std::setprecision(6);
  for (size_t i = 0; i < x.size(); ++i) os << (i ? ", " : "") << x[i];
  os << "]\n";
  return os.str();
}

SolutionFile load_solution(const std::string& path) {
  return parse_solution(read_input_file(path, "solution file", kMaxSolutionBytes), path);
}

SolutionFile parse_solution(const std::string& text, const std::string& path) {
  SolutionFile f;
  try {
    f.json = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw InputError("solution file '" + path + "': not valid JSON (" + e.what() + ")");
  }
  try {
    if (f.json.contains("scenario_definition"))
      f.scenario = parse_scenario_yaml(f.json.at("scenario_definition").get<std::string>(),
                                       path + " (scenario_definition)");
    else
      f.scenario = resolve_scenario(f.json.at("scenario").get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw InputError("solution file '" + path + "': field 'scenario': " + e.what());
  }
  try {
    f.x = f.json.at("x").get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError("solution file '" + path + "': field 'x': " + e.what());
  }
  const int n = layout_of(f.scenario).dimension();
  if (static_cast<int>(f.x.size()) != n)
    throw InputError("solution file '" + path + "': field 'x': expected " + std::to_string(n) +
                     " genes, got " + std::to_string(f.x.size()));
  return f;
}

SolutionCheck check_solution(const TrajectoryProblem& problem, const SolutionFile& file,
                             const std::string& path) {
  SolutionCheck out;
  const std::vector<double>& x = file.x;
  for (const std::string& v : bounds_violations(problem, x)) out.differences.push_back("x: " + v);
  out.report = evaluate_report(problem, x);
  const Criteria& c = out.report.criteria;
  const Verification& v = out.report.verification;
  auto malformed = [&](const std::string& field, const std::string& what) {
    return InputError("solution file '" + path + "': field '" + field + "': " + what);
  };
  auto field = [&](const nlohmann::json& block, const std::string& b, const std::string& k) {
    if (!block.is_object()) throw malformed(b, "expected an object");
    if (!block.contains(k)) throw malformed(b + "." + k, "missing");
    return block.at(k);
  };
  auto number = [&](const nlohmann::json& block, const std::string& b, const std::string& k,
                    double now) {
    const nlohmann::json j = field(block, b, k);
    if (!j.is_null() && !j.is_number()) throw malformed(b + "." + k, "expected a number or null");
    const bool stored_finite = !j.is_null();
    const double s = stored_finite ? j.get<double>() : NAN;
    const bool same = stored_finite ? std::isfinite(now) && std::abs(s - now) <= 1e-9 * std::max(1.0, std::abs(now))
                                    : !std::isfinite(now);
    if (!same)
      out.differences.push_back(b + "." + k + ": stored " + (stored_finite ? exact_text(s) : "null") +
                                ", recomputed " + exact_text(now));
  };
  auto boolean = [&](const nlohmann::json& block, const std::string& b, const std::string& k, bool now) {
    const nlohmann::json j = field(block, b, k);
    if (!j.is_boolean()) throw malformed(b + "." + k, "expected true or false");
    if (j.get<bool>() != now)
      out.differences.push_back(b + "." + k + ": stored " + (now ? "false" : "true") +
                                ", recomputed " + (now ? "true" : "false"));
  };
  auto count = [&](const nlohmann::json& block, const std::string& b, const std::string& k, long now) {
    const nlohmann::json j = field(block, b, k);
    if (!j.is_number_integer()) throw malformed(b + "." + k, "expected a whole number");
    if (j.get<long>() != now)
      out.differences.push_back(b + "." + k + ": stored " + std::to_string(j.get<long>()) +
                                ", recomputed " + std::to_string(now));
  };
  const nlohmann::json& j = file.json;
  if (j.contains("metrics")) {
    out.compared = true;
    const nlohmann::json& m = j.at("metrics");
    number(m, "metrics", "fitness", c.fitness);
    number(m, "metrics", "f_ot", c.f_ot);
    number(m, "metrics", "f_q", c.f_q);
    number(m, "metrics", "f_c", c.f_c);
    number(m, "metrics", "t_T", c.t_T);
    number(m, "metrics", "f_f", c.f_f);
    boolean(m, "metrics", "collision", c.collision);
    boolean(m, "metrics", "reachable", c.reachable);
  }
  if (j.contains("verification")) {
    out.compared = true;
    const nlohmann::json& w = j.at("verification");
    count(w, "verification", "samples", v.samples);
    number(w, "verification", "peak_torque_ratio", v.peak_torque_ratio);
    count(w, "verification", "peak_joint", v.peak_joint + 1);
    number(w, "verification", "min_clearance", v.min_clearance);
    boolean(w, "verification", "feasible", v.feasible);
  }
  return out;
}

OutputDir::OutputDir(const std::filesystem::path& dir) : dir_(dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir.empty()) throw InputError("--out: an output folder is required");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError("--out '" + dir.string() + "': exists and is not a folder");
  if (!fs::exists(dir, ec)) {
    if (!fs::create_directories(dir, ec) || ec)
      throw InputError("--out '" + dir.string() + "': cannot create the folder (" +
                       ec.message() + ")");
    created_ = true;
  }
  const fs::path probe = dir / ".armplan-write-probe";
  {
    std::ofstream f(probe);
    if (!f || !(f << "x") || !(f.flush())) {
      if (created_) fs::remove(dir, ec);
      throw InputError("--out '" + dir.string() + "': the folder is not writable");
    }
  }
  fs::remove(probe, ec);
}

void OutputDir::stage(const std::string& name, const std::string& content) {
  const std::filesystem::path tmp = dir_ / ("." + name + ".tmp");
  try {
    write_file_synced(tmp, content);  // a full disk shows here
  } catch (const std::system_error& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw InputError("--out '" + dir_.string() + "': cannot write " + name + " (" +
                     e.code().message() + ")");
  }
  staged_.push_back(name);
}

void OutputDir::commit() {
  for (const std::string& name : staged_)
    std::filesystem::rename(dir_ / ("." + name + ".tmp"), dir_ / name);
  staged_.clear();
  sync_folder(dir_);
  committed_ = true;
}

OutputDir::~OutputDir() {
  std::error_code ec;
  for (const std::string& name : staged_) std::filesystem::remove(dir_ / ("." + name + ".tmp"), ec);
  if (created_ && !committed_) std::filesystem::remove(dir_, ec);  // only if empty
}

}  // namespace armplan
