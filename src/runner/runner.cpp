// The bench runner: the session (validation, resume, the job list, cost
// weights, outputs: src/runner/session.hpp), worker processes, and the thread pool
// with its scheduler that runs a session in one process. Under mpirun the
// ranks of src/runner/mpi.cpp run the session instead.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <cmath>
#include <functional>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "armplan/solvers/solvers.hpp"
#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/bench/references.hpp"
#include "runner/session.hpp"
#include "bench/folder.hpp"
#include "bench/writers.hpp"
#include "armplan/optimizers/chain.hpp"
#include "optimizers/parallel.hpp"
#include "util/files.hpp"
#include "util/names.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "util/numbers.hpp"
#include "util/rng.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace armplan::bench {
namespace fs = std::filesystem;
namespace {

std::string key(const std::string& scenario, const std::string& solver, std::uint64_t seed) {
  return scenario + "\x1f" + solver + "\x1f" + std::to_string(seed);
}

std::string hms(double s) {
  const long t = static_cast<long>(s + 0.5);
  std::ostringstream os;
  os << t / 3600 << ":" << std::setw(2) << std::setfill('0') << (t / 60) % 60 << ":"
     << std::setw(2) << std::setfill('0') << t % 60;
  return os.str();
}

RunRecord execute(const std::string& scenario_name, const Scenario& scenario,
                  const std::string& solver_spec, const Optimizer& solver, std::uint64_t seed,
                  const Config& c) {
  const TrajectoryProblem problem(scenario);
  RunOptions o;
  o.seed = seed;
  o.budget = c.budget;
  o.threads = 1;
  o.polish_top = c.polish_top;
  o.stop = c.stop;
  const Result r = solver.minimize(problem, o);
  RunRecord rec;
  rec.scenario = scenario_name;
  rec.solver = solver_spec;
  rec.seed = seed;
  rec.budget = c.budget;
  rec.x = r.x;
  const Criteria k = problem.criteria(r.x.data());
  const Verification v = problem.verify(r.x.data());
  rec.fitness = k.fitness;
  rec.f_ot = k.f_ot;
  rec.f_q = k.f_q;
  rec.f_c = k.f_c;
  rec.t_T = k.t_T;
  rec.collision = k.collision;
  rec.feasible = v.feasible && std::isfinite(k.fitness);
  rec.peak_torque_ratio = v.peak_torque_ratio;
  rec.min_clearance = v.min_clearance;
  rec.counts = r.evaluations;
  rec.calls = r.calls;
  rec.evaluations = r.calls.total();
  rec.wall_time_s = r.wall_time_s;
  rec.cpu_time_s = r.cpu_time_s;
  rec.status = to_string(r.status);
  rec.history = r.history;
  rec.definition = definition_fingerprint(scenario);
  return rec;
}

// Hands out jobs so that at most one job of a solver that is not thread-safe
// runs at a time; a worker never waits while a job it may start is pending.
class Scheduler {
 public:
  explicit Scheduler(std::vector<bool> exclusive) : exclusive_(std::move(exclusive)), taken_(exclusive_.size()) {}
  // The next job to run, or none when every job is taken or an error stopped
  // the bench. Exclusive jobs first, whenever none is running: they can use
  // one core only, so their lane is kept busy from the start while the other
  // workers take the thread-safe jobs (else the exclusive jobs left at the end
  // run one at a time on an otherwise idle machine).
  std::optional<size_t> take() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      if (stopped_) return std::nullopt;
      bool pending = false;
      std::optional<size_t> safe;
      for (size_t i = first_; i < exclusive_.size(); ++i) {
        if (taken_[i]) continue;
        pending = true;
        if (exclusive_[i] && !exclusive_busy_) return take_job(i);
        if (!exclusive_[i] && !safe) safe = i;
        if (safe && exclusive_busy_) break;
      }
      if (safe) return take_job(*safe);
      if (!pending) return std::nullopt;
      cv_.wait(lock);  // only exclusive jobs are left and one is running
    }
  }
  void done(size_t i) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (exclusive_[i]) exclusive_busy_ = false;
    cv_.notify_all();
  }
  void stop() {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
    cv_.notify_all();
  }

 private:
  size_t take_job(size_t i) {  // with the lock held
    taken_[i] = true;
    if (exclusive_[i]) exclusive_busy_ = true;
    while (first_ < taken_.size() && taken_[first_]) ++first_;
    return i;
  }
  std::vector<bool> exclusive_;
  std::vector<bool> taken_;
  size_t first_ = 0;
  bool exclusive_busy_ = false, stopped_ = false;
  std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace

namespace {

using detail::Job;
using detail::Prepared;

Prepared validate(const Config& c) {
  if (c.seeds < 1) throw InputError("--seeds: must be >= 1, got " + std::to_string(c.seeds));
  if (c.budget < 0) throw InputError("--budget: must be >= 1, got " + std::to_string(c.budget));
  if (c.scenarios.empty()) throw InputError("--scenarios: none given");
  if (c.solvers.empty()) throw InputError("--solvers: none given");
  if (c.out.empty()) throw InputError("--out: an output folder is required");
  if (c.update_references && c.references.empty())
    throw InputError("--update-references: name the file with --references");
  if (const std::string twice = first_duplicate(c.scenarios); !twice.empty())
    throw InputError("scenario " + quote_value(twice) +
                     " is named twice (--scenarios, --problem-suite): name it once");
  if (const std::string twice = first_duplicate(c.solvers); !twice.empty())
    throw InputError("solver " + quote_value(twice) +
                     " is named twice (--solvers, --solver-set): name it once");
  Prepared p;
  std::map<std::string, std::string> instances;  // definition but its name -> first name
  for (const std::string& s : c.scenarios) {
    Scenario scenario = resolve_scenario(s);
    Scenario unnamed = scenario;
    unnamed.name.clear();
    unnamed.description.clear();
    const auto [it, fresh] = instances.emplace(scenario_to_yaml(unnamed), s);
    if (!fresh)
      throw InputError("scenarios " + quote_value(it->second) + " and " + quote_value(s) +
                       " are one instance (the same definition under two names): name it once");
    p.scenarios.emplace(s, std::move(scenario));
  }
  for (const std::string& s : c.solvers) p.solvers[s] = make_solver(default_registry(), s);
  // Every solver on every problem (a backend's own limits) before any run.
  for (const auto& [name, scenario] : p.scenarios) {
    const TrajectoryProblem problem(scenario);
    for (const auto& [spec, solver] : p.solvers) solver->check_problem(problem);
  }
  for (const auto& [name, v] : c.refs)
    if (name != "*" && !p.scenarios.count(name))
      throw InputError("--ref: scenario '" + name + "' is not among --scenarios");
  return p;
}

// Creates the folder, or checks that its runs may be resumed; returns the
// runs already done (a record cut by a kill dropped and the file repaired).
// config.json holds the scenarios' canonical definitions, so that a resume
// on a changed definition can name the fields that changed.
// The folder is locked (FolderLock) before its runs are read: one writer at a
// time, a second one refused at once.
std::vector<RunRecord> open_folder(const Config& c, const Prepared& p, std::ostream& progress,
                                   FolderLock& lock) {
  const fs::path dir = c.out;
  const fs::path runs_path = dir / "runs.jsonl", config_path = dir / "config.json";
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError("--out '" + c.out + "': exists and is not a folder");
  if (!fs::exists(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) throw InputError("--out '" + c.out + "': cannot create the folder (" + ec.message() + ")");
  }
  lock = FolderLock(dir, "--out");  // before anything in it is read
  const nlohmann::json config = nlohmann::json::parse(config_json(c).dump());
  nlohmann::json definitions = nlohmann::json::object();
  for (const auto& [name, scenario] : p.scenarios) definitions[name] = scenario_to_yaml(scenario);
  std::vector<RunRecord> done;
  if (fs::exists(runs_path)) {
    int dropped = 0;
    done = read_runs(runs_path.string(), &dropped);
    nlohmann::json old;
    if (const std::optional<std::string> text =
            read_optional_input(config_path, "bench configuration", kMaxSideFileBytes)) {
      try {
        old = nlohmann::json::parse(*text);
      } catch (const std::exception& e) {
        // Runs whose configuration cannot be read cannot be checked.
        throw InputError(config_path.string() + ": not valid JSON (" + e.what() +
                         "); its runs cannot be checked against this bench");
      }
    }
    if (!c.resume)
      throw InputError("--out '" + c.out + "' already holds " + std::to_string(done.size()) +
                       " runs" + (old == config ? " of this configuration" : " of another configuration") +
                       "; pass --resume to continue them, or choose another --out");
    // Every run of a scenario made on the definition it has now.
    for (const RunRecord& r : done) {
      const auto it = p.scenarios.find(r.scenario);
      if (it == p.scenarios.end() || is_lost(r)) continue;
      if (r.definition.empty())
        throw InputError("--resume: " + runs_path.string() + ": line " + std::to_string(r.line) +
                         " was written by an earlier armplan (no scenario fingerprint, a history "
                         "not verified on the dense grid): its runs cannot be continued; choose "
                         "another --out");
      if (r.definition == definition_fingerprint(it->second)) continue;
      std::string changes;
      if (old.is_object() && old.contains("definitions") && old["definitions"].contains(r.scenario) &&
          old["definitions"][r.scenario].is_string())
        for (const std::string& d : definition_changes(old["definitions"][r.scenario].get<std::string>(),
                                                       scenario_to_yaml(it->second)))
          changes += (changes.empty() ? "" : "; ") + d;
      throw InputError("--resume: '" + c.out + "' holds runs of scenario " + quote_value(r.scenario) +
                       " made on another definition of it (" +
                       (changes.empty() ? "fingerprint " + r.definition + ", now " +
                                              definition_fingerprint(it->second)
                                        : changes) +
                       "); resume on the definition they were made on, or choose another --out");
    }
    if (!old.is_null() && (old.value("budget", -1L) != c.budget ||
                           old.value("polish_top", 1) != c.polish_top))
      throw InputError("--resume: '" + c.out + "' holds runs with budget " +
                       std::to_string(old.value("budget", -1L)) + " and polish_top " +
                       std::to_string(old.value("polish_top", 1)) + ", not " +
                       std::to_string(c.budget) + " and " + std::to_string(c.polish_top));
    // The first record of a (scenario, solver, seed, budget) wins; the others
    // are reported and left out.
    // A lost run (its worker killed, its rank lost) is left out, to be run
    // again.
    std::set<std::string> seen;
    std::vector<RunRecord> unique;
    int duplicates = 0, retried = 0;
    for (RunRecord& r : done) {
      if (is_lost(r))
        ++retried;
      else if (seen.insert(key(r.scenario, r.solver, r.seed) + "\x1f" + std::to_string(r.budget)).second)
        unique.push_back(std::move(r));
      else
        ++duplicates;
    }
    done = std::move(unique);
    recheck_runs(select(c, done), runs_path.string(), &p.scenarios);  // the runs it goes on with
    bool final_newline = true;
    {
      std::ifstream in(runs_path, std::ios::binary | std::ios::ate);
      if (in.tellg() > 0) {
        in.seekg(-1, std::ios::end);
        final_newline = in.get() == '\n';
      }
    }
    if (dropped > 0 || duplicates > 0 || retried > 0 || !final_newline) {
      // Rewritten so that appends stay well formed and each run is there once.
      std::ostringstream all;
      for (const RunRecord& r : done) all << to_json(r).dump() << "\n";
      write_atomic(runs_path, all.str());
      if (dropped > 0) progress << "dropped 1 incomplete record (a run killed while being written)\n";
      if (retried > 0)
        progress << "running again " << retried
                 << " runs lost before (crashed, timed out or lost with their rank)\n";
      if (duplicates > 0)
        progress << "left out " << duplicates
                 << " duplicate records (the first record of each run is kept)\n";
    }
  } else {
    std::ofstream probe(runs_path, std::ios::app);
    if (!probe) throw InputError("--out '" + c.out + "': the folder is not writable");
  }
  nlohmann::json written = config;
  written["definitions"] = definitions;
  write_atomic(config_path, written.dump(2) + "\n");
  return done;
}

// The planned runs without a record of a result (none, or one of a lost run).
std::vector<Job> pending(const Config& c, const std::vector<RunRecord>& done) {
  std::set<std::string> have;
  for (const RunRecord& r : done)
    if (r.budget == c.budget && !is_lost(r)) have.insert(key(r.scenario, r.solver, r.seed));
  std::vector<Job> jobs;
  for (const std::string& s : c.scenarios)
    for (const std::string& v : c.solvers)
      for (int seed = 1; seed <= c.seeds; ++seed)
        if (!have.count(key(s, v, seed))) jobs.push_back({s, v, static_cast<std::uint64_t>(seed)});
  return jobs;
}

// Per-call time of each kind on one instance, relative to a paper-fitness
// call: 20 points uniform in the bounds whose final posture is reachable (an
// unreachable one ends the fitness early and would flatter it). One untimed
// pass of every kind first (the first calls of a bench touch cold code and
// data), then 15 rounds, each timing the three kinds one after the other
// over the 20 points, and each kind's fastest round taken (the least
// disturbed by the shared machine). Interleaved, a disturbance or a clock
// change that lasts a while falls on every kind alike instead of on one
// kind's rounds only, so it does not move the ratios.
CostWeights measure_cost(const Scenario& scenario) {
  const TrajectoryProblem p(scenario);
  Rng rng(7);
  std::vector<std::vector<double>> xs;
  for (int attempt = 0; attempt < 100000 && xs.size() < 20; ++attempt) {
    std::vector<double> x(p.dimension());
    for (int i = 0; i < p.dimension(); ++i) x[i] = rng.uniform(p.lower()[i], p.upper()[i]);
    if (p.plan(x.data()).reachable) xs.push_back(std::move(x));
  }
  if (xs.empty()) return {};
  const int m = p.num_constraints(), n = p.dimension();
  std::vector<double> g(n), c(m), J(static_cast<size_t>(m) * n);
  double f = 0;
  const std::function<void(const std::vector<double>&)> kinds[3] = {
      [&](const std::vector<double>& x) { f += p.fitness(x.data()); },
      [&](const std::vector<double>& x) { p.smooth(x.data(), &f, nullptr, c.data(), nullptr); },
      [&](const std::vector<double>& x) { p.smooth(x.data(), &f, g.data(), c.data(), J.data()); }};
  for (const auto& call : kinds)
    for (const auto& x : xs) call(x);
  double fastest[3] = {INFINITY, INFINITY, INFINITY};
  for (int round = 0; round < 15; ++round)
    for (int k = 0; k < 3; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      for (const auto& x : xs) kinds[k](x);
      fastest[k] = std::min(
          fastest[k], std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  return {fastest[1] / fastest[0], fastest[2] / fastest[0]};
}

// The weights of every scenario: those in DIR/cost_weights.json (a resumed
// bench keeps them), the others measured now; the file is rewritten.
std::map<std::string, CostWeights> cost_weights(const Config& c, const Prepared& p) {
  const fs::path path = fs::path(c.out) / "cost_weights.json";
  std::map<std::string, CostWeights> all = load_cost_weights(path);
  std::map<std::string, CostWeights> out;
  for (const std::string& s : c.scenarios)
    out[s] = all.count(s) ? all.at(s) : (all[s] = measure_cost(p.scenarios.at(s)));
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [s, w] : all)
    j[s] = {{"smooth_value", w.smooth_value}, {"smooth_derivatives", w.smooth_derivatives}};
  write_atomic(path, j.dump(2) + "\n");
  return out;
}

}  // namespace

RunRecord execute_job(const Config& c, const std::string& scenario, const std::string& solver,
                      std::uint64_t seed) {
  const Scenario s = resolve_scenario(scenario);
  const std::unique_ptr<Optimizer> o = make_solver(default_registry(), solver);
  return execute(scenario, s, solver, *o, seed, c);
}

namespace detail {

const Scenario& Prepared::scenario(const std::string& name) {
  auto it = scenarios.find(name);
  if (it == scenarios.end()) it = scenarios.emplace(name, resolve_scenario(name)).first;
  return it->second;
}

const Optimizer& Prepared::solver(const std::string& spec) {
  auto it = solvers.find(spec);
  if (it == solvers.end()) it = solvers.emplace(spec, make_solver(default_registry(), spec)).first;
  return *it->second;
}

bool isolated(const Config& c) { return !c.worker.empty() && (c.isolate || c.timeout_s > 0); }

RunRecord run_job(const Config& c, Prepared& p, const Job& j, bool in_worker) {
  if (in_worker) return execute_in_worker(c, j);
  return execute(j.scenario, p.scenario(j.scenario), j.solver, p.solver(j.solver), j.seed, c);
}

RunRecord lost_run(const Job& j, const Config& c, const std::string& status, double wall) {
  RunRecord r;
  r.scenario = j.scenario;
  r.solver = j.solver;
  r.seed = j.seed;
  r.budget = c.budget;
  r.fitness = r.f_ot = r.f_q = r.f_c = r.t_T = NAN;
  r.peak_torque_ratio = r.min_clearance = NAN;
  r.wall_time_s = wall;
  r.status = status;
  return r;
}

void Session::append(RunRecord r) {
  if (is_lost(r)) ++lost;
  out << to_json(r).dump() << "\n" << std::flush;
  if (!out) throw std::runtime_error(runs_file + ": a record could not be written (disk full?)");
  done.push_back(std::move(r));
}

void Session::event(const nlohmann::ordered_json& e) {
  const fs::path path = fs::path(c.out) / "events.jsonl";
  std::ofstream f(path, std::ios::app);
  f << e.dump() << "\n" << std::flush;
  if (!f) throw std::runtime_error(path.string() + ": an event could not be written (disk full?)");
}

std::unique_ptr<Session> open_session(const Config& config, std::ostream& progress) {
  auto s = std::make_unique<Session>();
  s->c = config;
  Config& c = s->c;
  if (!c.references.empty()) {
    s->refs = load_references(c.references, c.update_references);  // checked before any run
    for (const auto& [id, r] : s->refs) c.reference_values[id] = r.fitness;
  }
  s->p = validate(c);
  s->done = open_folder(c, s->p, progress, s->lock);
  // runs.jsonl writable before anything else is written or said.
  s->runs_file = (fs::path(c.out) / "runs.jsonl").string();
  s->out.open(s->runs_file, std::ios::app);
  if (!s->out) throw InputError(s->runs_file + ": cannot be opened for appending");
  c.weights = cost_weights(c, s->p);
  s->jobs = pending(c, s->done);
  const size_t all = static_cast<size_t>(c.seeds) * c.scenarios.size() * c.solvers.size();
  if (s->jobs.size() < all) progress << "resuming: " << all - s->jobs.size() << " runs already done\n";
  return s;
}

int close_session(Session& s, std::ostream& progress) {
  Config& c = s.c;
  if (c.update_references) {
    const int changed = improve_references(s.refs, select(c, s.done));
    save_references(c.references, s.refs);
    for (const auto& [id, r] : s.refs) c.reference_values[id] = r.fitness;
    progress << "references: " << changed << " of " << c.scenarios.size()
             << " instances improved or added in " << c.references << "\n";
  }
  if (!c.references.empty()) {
    // The references this bench's tables use, kept with its runs.
    References used;
    for (const std::string& name : c.scenarios)
      if (s.refs.count(name)) used[name] = s.refs.at(name);
    save_references((fs::path(c.out) / "references.json").string(), used);
  }
  write_outputs(c, s.done);
  // Every planned run without a record of a result: this session's lost
  // runs, and any other the folder lacks.
  const int missing = static_cast<int>(pending(c, s.done).size());
  if (missing > 0)
    progress << missing << " runs have no result (crashed, timed out, or lost with their rank; "
                           "status in runs.jsonl; --resume runs them again)\n";
  return missing;
}

Progress::Progress(std::ostream& os, size_t total)
    : os_(os), total_(total), t0_(std::chrono::steady_clock::now()) {
  show();
}

void Progress::finished_one() {
  ++finished_;
  show();
}

Progress::~Progress() { os_ << "\n"; }

void Progress::show() {
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const double rem = finished_ > 0 ? el / finished_ * (total_ - finished_) : 0;
  const int width = 30;
  const int filled = total_ ? static_cast<int>(width * finished_ / total_) : width;
  os_ << "\rbench [" << std::string(filled, '=') << std::string(width - filled, ' ') << "] "
      << finished_ << "/" << total_ << " runs, elapsed " << hms(el) << ", remaining ~"
      << (finished_ ? hms(rem) : std::string("?")) << std::flush;
}

}  // namespace detail

std::optional<int> launcher_rank() {
  for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"})
    if (const char* e = std::getenv(v)) return std::atoi(e);
  return std::nullopt;
}

int run(const Config& config, std::ostream& progress) {
  if (mpi_launched()) return run_mpi(config, progress);
  const std::unique_ptr<detail::Session> session = detail::open_session(config, progress);
  detail::Session& s = *session;
  const Config& c = s.c;
  const std::vector<Job>& jobs = s.jobs;
  const int n = std::max(1, std::min<int>(c.jobs > 0 ? c.jobs : hardware_threads(),
                                          static_cast<int>(std::max<size_t>(1, jobs.size()))));
  // In a worker process: every run with --isolate or --timeout (only a
  // process can be stopped); else, when runs go in parallel, those of
  // solvers that are not thread-safe (Ipopt's MUMPS), so that they need not
  // wait for each other.
  std::vector<bool> exclusive, in_worker;
  for (const Job& j : jobs) {
    const Optimizer& o = s.p.solver(j.solver);
    const bool unsafe = o.thread_safety() == ThreadSafety::none;
    // A solver that lives in this process only (a Python callable) runs here.
    const bool w = o.portable() && (detail::isolated(c) || (!c.worker.empty() && unsafe && n > 1));
    in_worker.push_back(w);
    exclusive.push_back(unsafe && !w);
  }
  Scheduler scheduler(exclusive);
  std::mutex mutex;
  std::exception_ptr error;
  {
    detail::Progress bar(progress, jobs.size());
    auto worker = [&]() {
      while (const std::optional<size_t> i = scheduler.take()) {
        if (c.stop && c.stop->load()) {
          scheduler.stop();
          break;
        }
        try {
          RunRecord rec = detail::run_job(c, s.p, jobs[*i], in_worker[*i]);
          scheduler.done(*i);
          if (c.stop && c.stop->load()) {  // cut short by the stop: not a result
            scheduler.stop();
            break;
          }
          std::lock_guard<std::mutex> lock(mutex);
          s.append(std::move(rec));
          bar.finished_one();
        } catch (...) {
          scheduler.stop();
          std::lock_guard<std::mutex> lock(mutex);
          if (!error) error = std::current_exception();
        }
      }
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < n; ++k) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
  if (c.stop && c.stop->load())
    throw std::runtime_error("the bench was stopped: its " + std::to_string(s.done.size()) +
                             " completed runs are in " + s.runs_file + " (--resume goes on)");
  return detail::close_session(s, progress);
}

}  // namespace armplan::bench
