// A bench folder's records and their analysis: solvers x scenarios x seeds,
// each run reproducible from (scenario, solver, seed), appended to
// runs.jsonl as they finish (armplan/runner/runner.hpp runs them), then
// aggregated the way COCO/BBOB reports do. Nothing here runs a solver.
//
// Measurement is the problem's own (include/armplan/core/evaluation_log.hpp): every call
// of the problem is logged at the moment it is made, by kind; evaluations =
// calls of any kind (a smooth-form call with the gradient and the constraint
// Jacobian counts one as well: benchmarks/README.md gives what such a call costs
// relative to a paper-fitness call); the history is the best-so-far paper
// fitness at the exact call of each improvement; smooth-form points are
// scored uncounted, outside the run's time.
//
// Solvers that declare ThreadSafety::none (Ipopt and the chains that use it)
// run in worker processes when runs go in parallel (Config::worker), else
// one at a time: a worker takes the next job it may start, so the others go
// on with thread-safe jobs meanwhile. Under mpirun the ranks of an MPI job
// share the runs instead of threads (src/runner/mpi.cpp, docs/scale-out.md).
//
// The parts: records (runs.jsonl and config.json, read and written by the
// same code: src/bench/records.cpp), aggregates (pure functions from runs to
// tables and curves: src/bench/aggregate.cpp), writers (summary.md/.csv/.json,
// runs.csv, ecdf.csv, convergence.csv: src/bench/writers.cpp) and the runner
// (src/runner/runner.cpp). Post-processing (armplan plot) reads runs.jsonl through
// read_runs and aggregates with the same functions, never its own CSVs.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <atomic>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "armplan/bench/stats.hpp"
#include "armplan/core/evaluation_log.hpp"
#include "armplan/core/problem.hpp"
#include "armplan/trajectory/scenario.hpp"

namespace armplan::bench {

// ---- records ---------------------------------------------------------------

struct RunRecord {
  std::string scenario, solver;
  std::uint64_t seed = 0;
  long budget = 0;  // 0: each solver's default
  double fitness = 0, f_ot = 0, f_q = 0, f_c = 0, t_T = 0;
  bool collision = false, feasible = false;
  double peak_torque_ratio = 0, min_clearance = 0;
  EvalCounts counts;      // the problem's own counters
  CallCounts calls;       // the evaluation log's calls by kind
  long evaluations = 0;   // calls of any kind
  double wall_time_s = 0, cpu_time_s = 0;
  // The fingerprint of the scenario's canonical definition the run was made
  // on (definition_fingerprint); empty in records written before it.
  std::string definition;
  std::string status;                 // how the solver stopped (Status)
  std::vector<HistoryPoint> history;  // verified best-so-far at each improvement's call
  std::vector<double> x;
  long line = 0;  // its line in the runs.jsonl it was read from (not written)
};
// FNV-1a of a scenario's canonical definition (scenario_to_yaml), 16 hex
// digits: what a run record is keyed by.
std::string definition_fingerprint(const Scenario& s);
// The verdict on a record's answer, apart from how its solver stopped:
// "verified" (passes the dense verification), "unverified" (a finite
// fitness that fails it), "infeasible" (no finite fitness), "lost" (no
// answer: is_lost).
const char* verdict(const RunRecord& r);
nlohmann::ordered_json to_json(const RunRecord& r);
RunRecord run_from_json(const nlohmann::json& j);  // throws on a malformed record
// Whether a record is of a run lost with its worker process or its MPI rank:
// status "crashed: ...", "timeout: ..." or "lost: ..." (no result).
bool is_lost(const RunRecord& r);

// Reads a runs.jsonl file; a truncated last line (a killed bench) is dropped
// and reported through `dropped`.
std::vector<RunRecord> read_runs(const std::string& path, int* dropped = nullptr);
// The same from the file's text (`path` names it in messages); what the
// runs fuzzer (tests/fuzz) drives.
std::vector<RunRecord> parse_runs(const std::string& text, const std::string& path,
                                  int* dropped = nullptr);

// The cost of a smooth-form call (values; with gradient and Jacobian)
// relative to a paper-fitness call on one instance, measured at bench start
// (src/runner/runner.cpp) and kept in DIR/cost_weights.json, so that a resumed
// bench uses the same weights.
struct CostWeights {
  double smooth_value = 1, smooth_derivatives = 1;
};
// Fitness-equivalent evaluations: fitness calls + the weighted smooth calls.
double fitness_equivalent(const CallCounts& calls, const CostWeights& w);

struct Config {
  std::vector<std::string> scenarios = {"paper-free", "paper-obstacle"};
  std::vector<std::string> solvers;
  int seeds = 15;
  long budget = 16200;  // problem calls per run; 0: each solver's default budget
  std::string out;
  bool resume = false;
  int jobs = 0;  // 0: all cores
  int polish_top = 1;
  std::map<std::string, double> refs;  // --ref: per scenario; "*" for all
  // --references FILE (include/armplan/bench/references.hpp): f_ref per scenario from the
  // file, checked on load; with update_references, improved by this bench's
  // verified runs and written back.
  std::string references;
  bool update_references = false;
  std::map<std::string, double> reference_values;  // filled by run() from the file
  std::map<std::string, CostWeights> weights;       // filled by run(): per scenario
  // Worker processes (src/runner/runner.cpp): `worker` is the armplan executable
  // (its hidden `bench-worker` command runs one job); when set and more than
  // one job runs at a time, the runs of solvers that are not thread-safe run
  // in worker processes, in parallel; with `isolate` or a `timeout_s` (> 0),
  // every run does. A worker that dies of a signal, or outlives `timeout_s`,
  // loses its run only: recorded with status "crashed" or "timeout". A
  // solver that is not Optimizer::portable (a Python callable) always runs
  // in this process (without isolation or timeout).
  std::string worker;
  bool isolate = false;
  double timeout_s = 0;
  // Under mpirun (src/runner/mpi.cpp): a rank whose run has sent no heartbeat
  // for this long is lost; its run is re-queued once.
  double rank_timeout_s = 60;
  // When set and true: no further run starts, the runs under way end at
  // their next problem call and are not recorded (RunOptions::stop); run()
  // then throws std::runtime_error, writing no summary. Python's
  // armplan.bench sets it on Ctrl-C. Not under mpirun.
  const std::atomic<bool>* stop = nullptr;
};
// What config.json holds (the configuration a resume must match).
nlohmann::ordered_json config_json(const Config& c);
// The configuration of a bench folder (config.json); throws InputError.
Config read_config(const std::string& dir);
// The same from config.json's text (`path` names it in messages).
Config parse_config(const std::string& text, const std::string& path);
// cost_weights.json's text: {scenario: {smooth_value, smooth_derivatives}},
// every weight a positive finite number; InputError naming the entry.
std::map<std::string, CostWeights> parse_cost_weights(const std::string& text,
                                                      const std::string& path);
// The same with what its tables were made with, so that post-processing
// (plot, report, export) shows the bench's numbers: the cost weights
// (DIR/cost_weights.json) and the references it used (DIR/references.json,
// re-checked on load).
Config read_bench(const std::string& dir);

// A bench folder opened for post-processing: read_bench's configuration and
// its runs (select of runs.jsonl). InputError when DIR is not a bench folder.
struct BenchFolder {
  Config config;
  std::vector<RunRecord> runs;
};
BenchFolder open_bench(const std::string& dir);

// What every reader of runs.jsonl does before it shows or uses a record
// (report, plot, export, --resume, --update-references): each record's
// scenario rebuilt (and its definition's fingerprint compared, where the
// record has one), its x of the scenario's genes and within its bounds, its
// fitness re-evaluated from x (1e-9 relative); the best answer of each
// (scenario, solver), the one the tables present, verified on the dense
// grid again. A record that disagrees is an InputError naming `path` and
// its line. `scenarios`: definitions already resolved (by name), if any.
void recheck_runs(const std::vector<RunRecord>& runs, const std::string& path,
                  const std::map<std::string, Scenario>* scenarios = nullptr);

// The solvers of `--suite default`.
std::vector<std::string> default_suite();

// ---- aggregates (pure) -----------------------------------------------------

// Targets are f_ref (1 + eps) for each eps of the ladder (summary.json and
// summary.csv carry all of them); summary.md shows kShownEps.
inline const std::vector<double> kTargetEps = {1, 0.3, 0.1, 0.03, 0.01, 0.003, 0.001};
inline const std::vector<double> kShownEps = {0.1, 0.01, 0.001};

// Linear-interpolation quantile (q in [0, 1]); NaN for no values.
double quantile(std::vector<double> v, double q);
inline double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

// The cost axes: evaluations (calls of any kind), fitness-equivalent
// evaluations (fitness_equivalent of the calls by kind) and CPU seconds (the
// run's CPU time when the call returned, HistoryPoint::cpu_seconds).
enum class Axis { evaluations, fitness_equivalent, cpu_seconds };
inline constexpr Axis kAxes[] = {Axis::evaluations, Axis::fitness_equivalent, Axis::cpu_seconds};
const char* to_string(Axis a);

// A run's cost to reach `target` on an axis: at the first call whose
// best-so-far reached it; none if never, or if the run's final point failed
// verification. NaN on the CPU axis for records without time stamps.
std::optional<double> runtime(const RunRecord& r, double target, Axis axis,
                              const CostWeights& w = {});
// A run's whole cost on an axis.
double run_cost(const RunRecord& r, Axis axis, const CostWeights& w = {});

struct SolverSummary {
  std::string scenario, solver;
  int runs = 0, feasible = 0;
  // Paper fitness over the feasible runs (NaN when none).
  double best = 0, median = 0, mean = 0, worst = 0, stddev = 0;
  std::vector<int> successes;  // per target
  // aRT per target on each axis (index: static_cast<int>(Axis)); +inf
  // without a success; with bootstrap 95% intervals (COCO's bootstrapped ERT).
  std::vector<double> aRT[3];
  std::vector<Interval95> aRT_ci[3];
  const std::vector<double>& aRT_on(Axis a) const { return aRT[static_cast<int>(a)]; }
  const std::vector<Interval95>& aRT_ci_on(Axis a) const { return aRT_ci[static_cast<int>(a)]; }
  double median_time_s = 0;
  // Over all runs, an infeasible run's fitness taken as +inf (ranked last):
  double median_all = NAN;     // median final fitness
  Interval95 median_ci{NAN, NAN};  // its bootstrap 95% interval
  // Significance within the scenario (summarize_scenario): the best solver
  // (lowest median_all) and the Holm-adjusted two-sided rank-sum p of each
  // other solver against it; not_worse: p >= 0.05 (the best is not_worse).
  bool is_best = false, not_worse = false;
  double p_vs_best = NAN;
};

// One scenario's runs of one solver. aRT (COCO): the evaluations of all runs
// (to the target for the successful ones, all of them for the others) over
// the number of successes. stddev is the sample standard deviation. The
// intervals: 1000 bootstrap resamples of the runs, seeded by `seed`.
SolverSummary summarize(const std::vector<RunRecord>& runs, double f_ref,
                        const std::vector<double>& eps = kTargetEps, std::uint64_t seed = 1,
                        const CostWeights& weights = {});
// Final fitness of a run for ranking: +inf when it failed verification.
double ranked_fitness(const RunRecord& r);
// Best fitness of the feasible runs (the default f_ref); +inf when none.
double reference(const std::vector<RunRecord>& runs);

// The runs of a configuration (its scenarios, solvers, seeds and budget), in
// its order; and those of one scenario and one solver.
std::vector<RunRecord> select(const Config& c, const std::vector<RunRecord>& all);
std::vector<RunRecord> of(const std::vector<RunRecord>& runs, const std::string& scenario,
                          const std::string& solver = "");

// A pairwise comparison within a scenario: two-sided rank-sum of the final
// fitness (infeasible last), raw and Holm-adjusted over all pairs.
struct PairTest {
  std::string a, b;
  double u = 0, p = NAN, p_holm = NAN;
};

struct ScenarioSummary {
  std::string scenario;
  double f_ref = 0;
  std::string ref_from;                // "the best feasible run", "--ref" or "references"
  std::vector<SolverSummary> solvers;  // by median, infeasible-only last; marks set
  std::vector<PairTest> pairs;         // every pair of solvers with runs (summary.json)
};
ScenarioSummary summarize_scenario(const Config& c, const std::string& scenario,
                                   const std::vector<RunRecord>& runs);

// Runtime ECDF over 16 targets f_ref (1 + 10^(k/5)), k = -15..0, and the
// quartiles of the best-so-far over the seeds, on a log grid of evaluations.
struct Curves {
  std::vector<long> grid;
  struct Series {
    std::string solver;
    std::vector<double> ecdf, q25, median, q75;  // one value per grid point
  };
  std::vector<Series> series;  // solvers with runs, in the given order
};
Curves curves(const std::vector<RunRecord>& scenario_runs,
              const std::vector<std::string>& solvers, double f_ref);

// Medians of t_T, f_q and f_c over the feasible runs, per solver with any.
struct CriteriaMedians {
  std::string solver;
  double t_T = 0, f_q = 0, f_c = 0;
};
std::vector<CriteriaMedians> criteria_medians(const std::vector<RunRecord>& scenario_runs,
                                              const std::vector<std::string>& solvers);

// Across the scenarios of a bench (COCO's aggregations). A scenario's family:
// the family of a suite id ("obstacles/k2/3" -> "obstacles"), else the
// scenario itself; its dimension: the genes of its runs.
std::string family_of(const std::string& scenario);

// Runtime ECDF of (run, target) pairs aggregated over the scenarios of
// `group` (a family, or "all"), the 16 targets of each scenario's f_ref, on
// each cost axis, per solver, on a log grid of budgets up to the largest run
// (from 1 on the count axes, from 1e-5 of the largest on the CPU axis).
struct AggregatedEcdf {
  std::string group;
  Axis axis = Axis::evaluations;
  std::vector<double> grid;
  std::vector<std::pair<std::string, std::vector<double>>> fractions;  // per solver
};
std::vector<AggregatedEcdf> aggregated_ecdfs(const Config& c, const std::vector<RunRecord>& runs,
                                             const std::vector<ScenarioSummary>& summaries);

// Mean rank of each solver over the scenarios (ranked by median final
// fitness over all runs, infeasible last; ties share the mean rank), with a
// 95% bootstrap interval over resampled scenarios.
struct Rank {
  std::string solver;
  double mean_rank = 0;
  Interval95 ci;
  int scenarios = 0;
};
std::vector<Rank> ranking(const std::vector<ScenarioSummary>& summaries, std::uint64_t seed = 1);

// Who wins overall and by how much (the results' headline): the solver of
// the lowest mean rank against the runner-up, with 95% bootstrap intervals
// over resampled scenarios of the mean-rank gap (runner-up's - winner's) and
// of the median over scenarios of the ratio of their median final fitness
// (runner-up / winner; infeasible = +inf: both inf count 1); and on how many
// scenarios the winner is the best solver, or not significantly worse.
struct Headline {
  // By mean rank; `tie` when the rank gap's 95% interval does not lie above
  // 0: no winner is named then.
  std::string winner, runner_up;
  bool tie = false;
  double rank_gap = NAN, fitness_ratio = NAN;
  Interval95 rank_gap_ci{NAN, NAN}, fitness_ratio_ci{NAN, NAN};
  int scenarios = 0, best = 0, not_worse = 0;
};
Headline headline(const std::vector<ScenarioSummary>& summaries, std::uint64_t seed = 1);

// aRT to the 1% target against the dimension, per solver (COCO's scaling
// figure): runs of every scenario of a dimension pooled; on each axis.
struct ScalingPoint {
  int dimension = 0;
  std::string solver;
  int runs = 0, successes = 0;
  double aRT[3] = {0, 0, 0};
  double aRT_on(Axis a) const { return aRT[static_cast<int>(a)]; }
};
std::vector<ScalingPoint> scaling(const Config& c, const std::vector<RunRecord>& runs,
                                  const std::vector<ScenarioSummary>& summaries, double eps = 0.01);

// ---- outputs ---------------------------------------------------------------

// Aggregates and outputs from the runs already in config.out/runs.jsonl.
void write_outputs(const Config& config, const std::vector<RunRecord>& runs);

}  // namespace armplan::bench
