// The bench on the ranks of an MPI job (mpirun -n N armplan bench ...):
// dynamic scheduling from rank 0, which also runs jobs on a thread of its
// own and is the only writer of the bench folder.
//
// Messages (MPI_COMM_WORLD, rank 0 <-> rank r): r sends kReady once, then a
// kResult (or kError) per job; rank 0 answers each with the next kJob or
// kStop. While alive, r sends kBeat every beat period (its main thread only
// talks MPI: MPI_THREAD_FUNNELED; the run goes on a thread of its own), so
// rank 0 can tell a rank that died or hangs from one with a long run.
// A rank given up on that turns out alive at the end (it was stopped and is
// continued, or was only slow) is sent kStop "bye", even mid-run: it answers
// kBye, its last message, and finalizes, so the job ends with MPI_Finalize.
// Records travel as the JSON lines of runs.jsonl: what rank 0 writes is
// byte for byte what a serial bench writes.
#include <mpi.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <signal.h>
#include <unistd.h>

#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "runner/session.hpp"
#include "armplan/optimizers/optimizer.hpp"

namespace armplan::bench {
namespace {

using Clock = std::chrono::steady_clock;
using detail::Job;

enum Tag : int { kReady = 1, kJob = 2, kStop = 3, kResult = 4, kError = 5, kBeat = 6, kBye = 7 };

// Where a rank runs: its host and process, as it said in its kReady.
struct Place {
  int rank = 0;
  std::string host;
  long pid = 0;
};
std::vector<Place> g_lost_ranks;  // given up on: MPI_Finalize could wait for them
bool g_initialized = false;

std::string host_name() {
  char h[256] = {};
  gethostname(h, sizeof h - 1);
  return h;
}

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void init_mpi() {
  if (g_initialized) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  if (provided < MPI_THREAD_FUNNELED) {
    std::cerr << "armplan: error: this MPI library cannot run threads beside MPI calls "
                 "(MPI_THREAD_FUNNELED)\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  // A failed send to a dead rank is an error code here, not the end of the job.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  g_initialized = true;
  // Another library's MPI stubs (MUMPS' sequential build exports
  // MPI_Comm_rank) answering instead of the MPI library would make every
  // rank rank 0, all writing the same folder: checked against the launcher.
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (const std::optional<int> given = launcher_rank(); given && *given != rank) {
    std::cerr << "armplan: error: MPI_Comm_rank says rank " << rank << " but the launcher says "
              << *given << ": another library's MPI stubs are linked before the MPI library (see "
                 "src/app/CMakeLists.txt)\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
}

void send(int to, Tag tag, const std::string& text = {}) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

// The message that MPI_Iprobe found (source and tag in st).
std::string receive(const MPI_Status& st) {
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string text(static_cast<size_t>(n), '\0');
  MPI_Recv(text.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return text;
}

std::optional<MPI_Status> probe(int from) {
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return std::nullopt;
  return st;
}

// Started by mpirun --enable-recovery: the job outlives a rank that dies.
bool recovery() {
  const char* v = std::getenv("OMPI_MCA_orte_enable_recovery");
  return v && std::string(v) == "1";
}

double beat_period(const Config& c) { return std::min(1.0, c.rank_timeout_s / 5); }

// Every rank but 0: runs what rank 0 hands out until told to stop.
int serve(const Config& c) {
  detail::Prepared p;
  auto last_beat = Clock::now();
  auto beat = [&] {
    if (since(last_beat) < beat_period(c)) return;
    send(0, kBeat);
    last_beat = Clock::now();
  };
  send(0, kReady, nlohmann::json{{"host", host_name()}, {"pid", static_cast<long>(getpid())}}.dump());
  while (true) {
    const std::optional<MPI_Status> st = probe(0);
    if (!st) {
      beat();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    const std::string text = receive(*st);
    if (st->MPI_TAG == kStop) {
      if (text == "bye") send(0, kBye);
      if (text == "exit") {
        // A rank was lost under --enable-recovery: MPI_Finalize could wait
        // for it (src/runner/mpi.cpp, end_mpi).
        std::cout.flush();
        std::cerr.flush();
        _exit(0);
      }
      break;
    }
    const nlohmann::json msg = nlohmann::json::parse(text);
    const Job job{msg.at("scenario"), msg.at("solver"), msg.at("seed").get<std::uint64_t>()};
    const long index = msg.at("i").get<long>();
    // The run on a thread of its own; this thread beats meanwhile and
    // wakes the moment the run ends.
    std::string answer;
    bool failed = false, finished = false;
    std::mutex mutex;
    std::condition_variable cv;
    std::thread runner([&] {
      std::string text;
      bool error = false;
      try {
        text = to_json(detail::run_job(c, p, job, detail::isolated(c))).dump();
      } catch (const std::exception& e) {
        text = e.what();
        error = true;
      }
      std::lock_guard<std::mutex> lock(mutex);
      answer = std::move(text);
      failed = error;
      finished = true;
      cv.notify_one();
    });
    {
      std::unique_lock<std::mutex> lock(mutex);
      while (!cv.wait_for(lock, std::chrono::duration<double>(beat_period(c) / 4), [&] { return finished; })) {
        lock.unlock();
        beat();
        if (const std::optional<MPI_Status> stop = probe(0)) {
          // Only a rank given up on hears from rank 0 mid-run ("bye"): its
          // run was re-queued and is done; it is left unfinished.
          const std::string text = receive(*stop);
          if (stop->MPI_TAG == kStop && text == "bye") {
            send(0, kBye);
            MPI_Finalize();
            std::cout.flush();
            std::cerr.flush();
            _exit(0);
          }
        }
        lock.lock();
      }
    }
    runner.join();
    if (failed)
      send(0, kError, nlohmann::json{{"i", index}, {"what", answer}}.dump());
    else
      send(0, kResult, std::to_string(index) + "\n" + answer);
  }
  MPI_Finalize();
  g_initialized = false;
  return kServedRank;
}

// Rank 0's own lane: one job at a time on a thread beside the scheduler.
class LocalLane {
 public:
  LocalLane(const Config& c, detail::Prepared& p) : c_(c), p_(p), thread_([this] { loop(); }) {}
  ~LocalLane() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void start(size_t index, const Job& job) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = job;
      index_ = index;
    }
    cv_.notify_all();
  }
  // A finished job: (index, record); rethrows the run's error.
  std::optional<std::pair<size_t, RunRecord>> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (error_) std::rethrow_exception(error_);
    if (!result_) return std::nullopt;
    std::pair<size_t, RunRecord> r{index_, std::move(*result_)};
    result_.reset();
    return r;
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      cv_.wait(lock, [&] { return quit_ || job_; });
      if (quit_) return;
      const Job job = *job_;
      lock.unlock();
      std::optional<RunRecord> rec;
      std::exception_ptr error;
      try {
        rec = detail::run_job(c_, p_, job, detail::isolated(c_));
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      job_.reset();
      result_ = std::move(rec);
      error_ = error;
    }
  }
  const Config& c_;
  detail::Prepared& p_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<Job> job_;
  size_t index_ = 0;
  std::optional<RunRecord> result_;
  std::exception_ptr error_;
  bool quit_ = false;
  std::thread thread_;  // last: starts when the rest is ready
};

struct Rank {
  enum State { starting, idle, busy, lost } state = starting;
  size_t job = 0;
  bool spoke = false;  // lost: heard from since
  Clock::time_point heard, job_start;
  Place place;
};

// The bench is done: the lost ranks that are alive (a stopped rank of this
// host is continued; a slow one speaks again) are told "bye" once heard from,
// and what they still send is taken up to their kBye (messages of one rank
// arrive in the order sent, so nothing is left behind); they then finalize
// with the others and are no longer lost (g_lost_ranks). A rank silent for
// another rank timeout stays lost (end_mpi). Ending with MPI_Finalize matters:
// Open MPI 4.1's mpirun, after an MPI_Abort with a stopped rank, crashed in
// PMIx_server_finalize (2 of 20 tries here) or hung (1 of ~10).
void revive_lost(std::vector<Rank>& ranks, double rank_timeout_s, std::ostream& progress) {
  const std::string here = host_name();
  std::vector<int> waiting;
  for (size_t r = 1; r < ranks.size(); ++r) {
    Rank& rank = ranks[r];
    if (rank.state != Rank::lost) continue;
    if (rank.place.host == here && rank.place.pid > 0) {
      const auto pid = static_cast<pid_t>(rank.place.pid);
      if (kill(pid, 0) != 0) continue;  // died
      kill(pid, SIGCONT);
    }
    waiting.push_back(static_cast<int>(r));
  }
  std::vector<bool> told(ranks.size(), false), gone(ranks.size(), false);
  const auto t0 = Clock::now();
  size_t left = waiting.size();
  while (left > 0 && since(t0) < rank_timeout_s) {
    while (const std::optional<MPI_Status> st = probe(MPI_ANY_SOURCE)) {
      receive(*st);
      const auto r = static_cast<size_t>(st->MPI_SOURCE);
      Rank& rank = ranks[r];
      if (rank.state != Rank::lost) continue;  // an idle rank's beat
      rank.spoke = true;
      if (st->MPI_TAG == kBye && !gone[r]) {
        gone[r] = true;
        --left;
      }
    }
    for (const int r : waiting) {
      const auto i = static_cast<size_t>(r);
      if (!told[i] && ranks[i].spoke) {
        send(r, kStop, "bye");
        told[i] = true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (const int r : waiting) {
    const auto i = static_cast<size_t>(r);
    if (!gone[i]) continue;
    // Stays Rank::lost (it is not sent another stop); it finalizes.
    std::erase_if(g_lost_ranks, [&](const Place& p) { return p.rank == r; });
    progress << "rank " << r << " (lost) answered again at the end; it ends with the others\n";
  }
}

// Rank 0's state while it schedules: the session, the queue of jobs, the
// ranks and what each was given.
class Leader {
 public:
  Leader(detail::Session& s, int size, std::ostream& progress)
      : s_(s), c_(s.c), size_(size), progress_(progress), losses_(s.jobs.size(), 0),
        ranks_(static_cast<size_t>(size)), t0_(Clock::now()) {
    for (size_t i = 0; i < s.jobs.size(); ++i) queue_.push_back(i);
    for (Rank& r : ranks_) r.heard = t0_;
  }

  std::vector<Rank>& ranks() { return ranks_; }

  // Runs every job on the ranks and on rank 0's own lane `local`; throws
  // on a rank's error or a result of a run it was not given (the caller
  // ends the job then, without waiting for the local lane).
  void schedule(detail::Progress& bar, LocalLane& local) {
    bool local_busy = false;
    while (true) {
      receive_messages(bar);
      if (local_busy) {
        if (auto done = local.take()) {
          s_.append(std::move(done->second));
          local_busy = false;
          bar.finished_one();
        }
      }
      check_silent_ranks();
      hand_out();
      if (!local_busy && !queue_.empty()) {
        local.start(queue_.front(), s_.jobs[queue_.front()]);
        queue_.pop_front();
        local_busy = true;
      }
      if (!busy(local_busy)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

 private:
  std::string job_json(size_t i) const {
    const Job& j = s_.jobs[i];
    return nlohmann::json{{"i", i}, {"scenario", j.scenario}, {"solver", j.solver}, {"seed", j.seed}}.dump();
  }

  // A rank given up on: its run re-queued once (a timeout's run is
  // recorded as such: it would recur), the event written.
  void give_up(int r, const std::string& why, bool timed_out) {
    Rank& rank = ranks_[static_cast<size_t>(r)];
    const bool had_job = rank.state == Rank::busy;
    rank.state = Rank::lost;
    rank.place.rank = r;
    g_lost_ranks.push_back(rank.place);
    nlohmann::ordered_json e = {{"event", "rank lost"}, {"rank", r}, {"why", why},
                                {"after_s", since(t0_)}};
    if (had_job) {
      const size_t i = rank.job;
      const Job& j = s_.jobs[i];
      e["scenario"] = j.scenario;
      e["solver"] = j.solver;
      e["seed"] = j.seed;
      const bool requeue = !timed_out && losses_[i]++ == 0;
      e["requeued"] = requeue;
      if (requeue)
        queue_.push_front(i);
      else
        s_.append(detail::lost_run(j, c_, (timed_out ? "timeout: " : "lost: ") + why, since(rank.job_start)));
    }
    s_.event(e);
    progress_ << "\nrank " << r << " lost: " << why
              << (had_job ? (e["requeued"].get<bool>() ? "; its run is re-queued" : "; its run is recorded as lost")
                          : std::string())
              << "\n";
  }

  void receive_messages(detail::Progress& bar) {
    while (const std::optional<MPI_Status> st = probe(MPI_ANY_SOURCE)) {
      const std::string text = receive(*st);
      Rank& rank = ranks_[static_cast<size_t>(st->MPI_SOURCE)];
      if (rank.state == Rank::lost) {  // a late word of a rank given up on: not used
        rank.spoke = true;
        continue;
      }
      rank.heard = Clock::now();
      switch (st->MPI_TAG) {
        case kReady: {
          const nlohmann::json j = nlohmann::json::parse(text);
          rank.place.host = j.at("host").get<std::string>();
          rank.place.pid = j.at("pid").get<long>();
          rank.state = Rank::idle;
          break;
        }
        case kResult: {
          const size_t nl = text.find('\n');
          const size_t i = std::stoul(text.substr(0, nl));
          if (rank.state != Rank::busy || i != rank.job)
            throw std::runtime_error("rank " + std::to_string(st->MPI_SOURCE) +
                                     " sent a result of a run it was not given");
          s_.append(run_from_json(nlohmann::json::parse(text.substr(nl + 1))));
          rank.state = Rank::idle;
          bar.finished_one();
          break;
        }
        case kError: {
          const nlohmann::json e = nlohmann::json::parse(text);
          const Job& j = s_.jobs[e.at("i").get<size_t>()];
          throw std::runtime_error("rank " + std::to_string(st->MPI_SOURCE) + ", " + j.scenario +
                                   " / " + j.solver + " / seed " + std::to_string(j.seed) + ": " +
                                   e.at("what").get<std::string>());
        }
        default:  // kBeat
          break;
      }
    }
  }

  // Silent or stuck ranks are given up on.
  void check_silent_ranks() {
    for (int r = 1; r < size_; ++r) {
      const Rank& rank = ranks_[static_cast<size_t>(r)];
      if (rank.state == Rank::lost) continue;
      std::ostringstream why;
      why.precision(3);
      if (since(rank.heard) > c_.rank_timeout_s) {
        why << "no word from rank " << r << " for " << since(rank.heard) << " s (--rank-timeout "
            << c_.rank_timeout_s << ")";
        give_up(r, why.str(), false);
      } else if (rank.state == Rank::busy && c_.timeout_s > 0 &&
                 since(rank.job_start) > c_.timeout_s + c_.rank_timeout_s) {
        // Its worker process would have been killed at --timeout: the run
        // is in the rank itself, which cannot be stopped from here.
        why << "its run passed --timeout " << c_.timeout_s << " s by more than --rank-timeout "
            << c_.rank_timeout_s << " s";
        give_up(r, why.str(), true);
      }
    }
  }

  // Work for every idle rank.
  void hand_out() {
    for (int r = 1; r < size_ && !queue_.empty(); ++r) {
      Rank& rank = ranks_[static_cast<size_t>(r)];
      if (rank.state != Rank::idle) continue;
      rank.job = queue_.front();
      queue_.pop_front();
      rank.state = Rank::busy;
      rank.job_start = Clock::now();
      send(r, kJob, job_json(rank.job));
    }
  }

  bool busy(bool local_busy) const {
    bool b = local_busy || !queue_.empty();
    for (int r = 1; r < size_; ++r)
      b = b || ranks_[static_cast<size_t>(r)].state == Rank::busy ||
          ranks_[static_cast<size_t>(r)].state == Rank::starting;
    return b;
  }

  detail::Session& s_;
  const Config& c_;
  const int size_;
  std::ostream& progress_;
  std::deque<size_t> queue_;
  std::vector<int> losses_;
  std::vector<Rank> ranks_;
  const Clock::time_point t0_;
};

// Rank 0: the scheduler and the only writer.
int lead(const Config& config, int size, std::ostream& progress) {
  std::unique_ptr<detail::Session> session;
  try {
    if (config.jobs > 1)
      throw InputError("--jobs " + std::to_string(config.jobs) +
                       ": under mpirun each rank runs one run at a time; start one rank per core "
                       "(mpirun -n N)");
    session = detail::open_session(config, progress);
  } catch (...) {
    // Nothing has run: every rank is told to stop, the error is this bench's.
    for (int r = 1; r < size; ++r) send(r, kStop);
    MPI_Finalize();
    g_initialized = false;
    throw;
  }
  detail::Session& s = *session;
  Leader leader(s, size, progress);
  {
    detail::Progress bar(progress, s.jobs.size());
    LocalLane local(s.c, s.p);
    try {
      leader.schedule(bar, local);
    } catch (const std::exception& e) {
      // Runs are in flight here and on other ranks: the job ends now (the
      // local lane is not waited for); what finished is in runs.jsonl.
      std::cerr << "\narmplan: error: " << e.what() << "\narmplan: " << s.done.size()
                << " runs are in " << s.runs_file << "; --resume continues the bench\n"
                << std::flush;
      MPI_Abort(MPI_COMM_WORLD, 1);
    }
  }
  std::vector<Rank>& ranks = leader.ranks();
  revive_lost(ranks, s.c.rank_timeout_s, progress);
  for (int r = 1; r < size; ++r)
    if (ranks[static_cast<size_t>(r)].state == Rank::idle)
      send(r, kStop, !g_lost_ranks.empty() && recovery() ? "exit" : "finalize");
  return detail::close_session(s, progress);
}
}  // namespace

int run_mpi(const Config& config, std::ostream& progress) {
  init_mpi();
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (rank != 0) return serve(config);
  return lead(config, size, progress);
}

int end_mpi(int status) {
  if (!g_initialized) return status;
  std::cout.flush();
  std::cerr.flush();
  if (!g_lost_ranks.empty()) {
    const std::string here = host_name();
    if (!recovery()) {
      // Open MPI ends the job on MPI_Abort, a hung rank with it: with
      // SIGTERM, which a stopped process (SIGSTOP, a suspended job) takes
      // only once continued, so a stopped rank of this host is continued
      // (without, mpirun waited for it in 2 of 11 tries here).
      for (const Place& p : g_lost_ranks)
        if (p.host == here && p.pid > 0) kill(static_cast<pid_t>(p.pid), SIGCONT);
      std::cerr << "armplan: " << g_lost_ranks.size()
                << " ranks were lost; the MPI job is ended with MPI_Abort (a lost rank may never "
                   "reach MPI_Finalize)\n"
                << std::flush;
      MPI_Abort(MPI_COMM_WORLD, status);
    }
    // mpirun --enable-recovery: MPI_Abort does not end the job, and
    // MPI_Finalize can wait for a dead rank (Open MPI 4.1: it did in about
    // half of the tries here). The live ranks were told to exit; a lost rank
    // of this host is killed (it died, or hangs); one elsewhere cannot be.
    for (const Place& p : g_lost_ranks) {
      if (p.host == here && p.pid > 0) {
        kill(static_cast<pid_t>(p.pid), SIGKILL);
      } else {
        std::cerr << "armplan: lost rank " << p.rank << " runs on " << (p.host.empty() ? "?" : p.host)
                  << ", not here: if it hangs rather than died, mpirun waits for it (kill it)\n";
      }
    }
    std::cerr << "armplan: " << g_lost_ranks.size()
              << " ranks were lost; the ranks exit without MPI_Finalize (under --enable-recovery "
                 "mpirun then exits 0 whatever this status, " << status
              << ": summary.json's lost_runs and events say what was lost)\n"
              << std::flush;
    _exit(status);
  }
  MPI_Finalize();
  g_initialized = false;
  return status;
}

}  // namespace armplan::bench
