// What `armplan` writes and prints: solution.json, trajectory.csv and the
// summary, and their reading back for `armplan verify`.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "armplan/optimizers/optimizer.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

namespace armplan {

struct Report {
  Criteria criteria;
  Verification verification;
};
Report evaluate_report(const TrajectoryProblem& problem, const std::vector<double>& x);

nlohmann::ordered_json result_json(const Result& r, bool with_history);
// solution.json's "metrics" and "verification" blocks (the Python module's
// Problem.criteria and Problem.verify give the same keys).
nlohmann::ordered_json metrics_json(const Criteria& c);
nlohmann::ordered_json verification_json(const Verification& v);
nlohmann::ordered_json solution_json(const TrajectoryProblem& problem, const std::string& scenario_arg,
                             const std::string& solver, std::uint64_t seed, const Result& r);
std::string trajectory_csv(const TrajectoryProblem& problem, const std::vector<double>& x);
std::string summary_text(const TrajectoryProblem& problem, const Report& rep,
                         const std::vector<double>& x);

// A solution.json read back: the file, its scenario (the stored definition,
// else the named scenario) and its genes, checked against that scenario's
// dimension. Throws InputError naming the file and the field.
struct SolutionFile {
  nlohmann::json json;
  Scenario scenario;
  std::vector<double> x;
};
SolutionFile load_solution(const std::string& path);
// The same from the file's text (`path` names it in messages); what the
// solution fuzzer (tests/fuzz) drives.
SolutionFile parse_solution(const std::string& text, const std::string& path);
inline constexpr size_t kMaxSolutionBytes = 16 << 20;  // a solution file: 16 MiB

// `armplan verify`: the file's claims against a fresh evaluation. Genes in
// bounds; every field of the metrics and verification blocks that the file
// has recomputed and compared (numbers to a relative 1e-9, null only with a
// non-finite value, booleans and counts exactly). A block that is there
// must be whole and well typed, else InputError naming the field.
struct SolutionCheck {
  Report report;
  std::vector<std::string> differences;  // "metrics.f_q: stored 1.2, recomputed 1.3"
  bool compared = false;                 // the file had metrics or verification
};
SolutionCheck check_solution(const TrajectoryProblem& problem, const SolutionFile& file,
                             const std::string& path);

// An output folder that is checked before any work: created if missing (and
// removed again if nothing was committed), probed for writing. Files are
// staged as hidden temporaries and renamed into place together by commit(),
// so a failed run leaves no partial output.
class OutputDir {
 public:
  explicit OutputDir(const std::filesystem::path& dir);  // throws InputError
  ~OutputDir();
  void stage(const std::string& name, const std::string& content);
  void commit();
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
  bool created_ = false, committed_ = false;
  std::vector<std::string> staged_;
};

}  // namespace armplan
