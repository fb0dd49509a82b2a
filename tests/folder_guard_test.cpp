// A bench folder nothing corrupts: one writer at a time; report, plot and
// export never write over an input or a file armplan did not write; only
// regular files of a bounded size are read; every output whole or absent
// after a full disk or a kill.
#include <gtest/gtest.h>

#include <sys/mount.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "armplan/bench/bench.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/runner/runner.hpp"
#include "bench/writers.hpp"
#include "bench_util.hpp"
#include "command_util.hpp"
#include "test_util.hpp"
#include "util/files.hpp"

using namespace armplan;
using namespace armplan::testing_util;
namespace fs = std::filesystem;

namespace {

// Every entry below `dir`: a regular file by its bytes, anything else by its
// kind (a FIFO is never opened), a large one by its size; but the lock file, whose content is the pid
// of its last holder.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  if (!fs::exists(fs::symlink_status(dir))) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = e.path().lexically_relative(dir).string();
    if (rel == ".armplan.lock") continue;
    const fs::file_status s = e.symlink_status();
    if (fs::is_symlink(s)) out[rel] = "link to " + fs::read_symlink(e.path()).string();
    else if (fs::is_regular_file(s) && fs::file_size(e.path()) > (1 << 20))
      out[rel] = "a file of " + std::to_string(fs::file_size(e.path())) + " bytes";  // not read
    else if (fs::is_regular_file(s)) out[rel] = slurp(e.path());
    else out[rel] = fs::is_directory(s) ? "folder" : "special";
  }
  return out;
}

// A small bench folder made by the armplan command (two scenarios, two
// solvers, two seeds).
fs::path small_bench(const std::string& name) {
  const fs::path dir = fresh(name);
  const CmdRun r = run_armplan("bench --scenarios paper-free,paper-obstacle --solvers random,ga "
                               "--seeds 2 --budget 300 --jobs 2 --out " + dir.string());
  EXPECT_EQ(r.code, 0) << r.err;
  return dir;
}

// Whether a figure file or a data file is whole: a figure by its format's
// end, any other file equal to the one of an uninterrupted run.
bool whole(const fs::path& file, const std::map<std::string, std::string>& reference,
           const std::string& rel) {
  const std::string text = slurp(file);
  const std::string ext = file.extension().string();
  if (ext == ".svg") return text.rfind("</svg>") != std::string::npos && text.size() > 100;
  if (ext == ".png") return text.size() > 12 && text.compare(text.size() - 8, 4, "IEND") == 0;
  if (ext == ".gif") return !text.empty() && text.back() == '\x3b';
  const auto it = reference.find(rel);
  return it != reference.end() && it->second == text;
}

// The entries two snapshots disagree on (none: the folder is as it was).
std::vector<std::string> changed(const std::map<std::string, std::string>& a,
                                 const std::map<std::string, std::string>& b) {
  std::vector<std::string> out;
  for (const auto& [k, v] : a)
    if (!b.count(k) || b.at(k) != v) out.push_back(k);
  for (const auto& [k, v] : b)
    if (!a.count(k)) out.push_back(k);
  return out;
}
const std::vector<std::string> kNone;

std::vector<std::string> staging_left(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(".armplan-staging-", 0) == 0 || n.find(".tmp-") != std::string::npos) out.push_back(n);
  }
  return out;
}

// A tmpfs of `bytes` mounted at a fresh folder, unmounted at the end; none
// when this process may not mount (not root).
struct Tmpfs {
  fs::path at;
  bool mounted = false;
  Tmpfs(const std::string& name, long bytes) : at(fresh(name)) {
    fs::create_directories(at);
    const std::string opt = "size=" + std::to_string(bytes);
    mounted = ::mount("tmpfs", at.c_str(), "tmpfs", 0, opt.c_str()) == 0;
  }
  ~Tmpfs() {
    if (mounted) ::umount2(at.c_str(), MNT_DETACH);
  }
  long free_bytes() const {
    struct statvfs s {};
    ::statvfs(at.c_str(), &s);
    return static_cast<long>(s.f_bavail * s.f_frsize);
  }
  // Fills the file system but `left` bytes (rounded to its pages).
  void leave(long left) {
    fs::remove(at / "filler");
    const long n = free_bytes() - left;
    if (n <= 0) return;
    std::ofstream f(at / "filler", std::ios::binary);
    const std::string block(1 << 16, 'x');
    for (long done = 0; done < n; done += static_cast<long>(block.size()))
      f.write(block.data(), static_cast<std::streamsize>(std::min<long>(block.size(), n - done)));
  }
};

// The ends of the disk-use of a command's outputs in the order they were
// written: the page-rounded cumulative sizes.
std::vector<long> fill_levels(const fs::path& dir) {
  std::vector<std::pair<fs::file_time_type, long>> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.push_back({e.last_write_time(), static_cast<long>(e.file_size())});
  std::sort(files.begin(), files.end());
  std::vector<long> levels;
  long used = 0;
  for (const auto& [t, size] : files) {
    levels.push_back(used + 2048);  // this file's first page does not fit
    used += (size + 4095) / 4096 * 4096;
  }
  return levels;
}

}  // namespace

// report, plot and export refuse, before writing anything, an --out that is
// a file of the bench folder, a folder where a file is meant, a file (or a
// file in the way of a folder) armplan did not write; they replace their
// own outputs.
TEST(Outputs, NeverOverAnInputOrAForeignFile) {
  const fs::path b = small_bench("guard");
  const auto before = snapshot(b);
  const std::string figure = "ecdf_" + bench::file_tag("paper-free") + ".dat";
  fs::create_directories(b.parent_path() / "mine");
  const fs::path mine = b.parent_path() / "mine";
  std::ofstream(mine / "notes.html") << "my notes";
  std::ofstream(mine / figure) << "my data";
  std::ofstream(mine / bench::file_tag("ga")) << "a file where export needs a folder";
  const auto mine_before = snapshot(mine);
  for (const std::string& args :
       {"report " + b.string() + " --out " + (b / "runs.jsonl").string(),
        "report " + b.string() + " --out " + (b / "config.json").string(),
        "report " + b.string() + " --out " + (b / "summary.md").string(),
        "report " + b.string() + " --out " + b.string(),
        "report " + b.string() + " --out " + (mine / "notes.html").string(),
        "plot " + b.string() + " --out " + (b / "config.json").string(),
        "plot " + b.string() + " --out " + mine.string(),
        "export " + b.string() + " --out " + (b / "runs.jsonl").string(),
        "export " + b.string() + " --out " + mine.string()}) {
    const CmdRun r = run_armplan(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_EQ(lines(r.err), 1) << args << ": " << r.err;
    EXPECT_EQ(changed(snapshot(b), before), kNone) << args;
    EXPECT_EQ(changed(snapshot(mine), mine_before), kNone) << args;
  }
  // A link in the output folder to an input is not followed, nor replaced.
  const fs::path linked = b.parent_path() / "linked";
  fs::create_directories(linked);
  fs::create_symlink(b / "runs.jsonl", linked / figure);
  EXPECT_EQ(run_armplan("plot " + b.string() + " --out " + linked.string()).code, 2);
  EXPECT_EQ(changed(snapshot(b), before), kNone);
  // Their own outputs they replace: each command twice.
  for (const std::string& args : {"report " + b.string(), "plot " + b.string(), "export " + b.string()})
    for (int k = 0; k < 2; ++k) EXPECT_EQ(run_armplan(args).code, 0) << args << " (run " << k << ")";
  const auto after = snapshot(b);
  for (const auto& [rel, text] : before) EXPECT_EQ(after.at(rel), text) << rel;
}

// Only regular files are read, of a bounded size: a folder, a FIFO, a link
// to /dev/zero or a 1 GiB + 1 byte runs.jsonl is refused at once by every
// reader and by --resume (a FIFO used to block forever, /dev/zero to eat
// the memory); the folder is left as it was.
TEST(Outputs, OnlyRegularFilesAreRead) {
  const fs::path good = small_bench("regular");
  const std::vector<std::pair<std::string, std::string>> kinds = {
      {"folder", "mkdir"}, {"fifo", "mkfifo"}, {"zero", "ln -s /dev/zero"}, {"huge", "truncate -s 1073741825"}};
  for (const auto& [kind, make] : kinds) {
    const fs::path b = good.parent_path() / ("regular-" + kind);
    fs::remove_all(b);
    fs::copy(good, b, fs::copy_options::recursive);
    fs::remove(b / "runs.jsonl");
    ASSERT_EQ(std::system((make + " " + (b / "runs.jsonl").string()).c_str()), 0) << make;
    const auto before = snapshot(b);
    for (const std::string& args :
         {"report " + b.string() + " --out " + (b.parent_path() / "r.html").string(),
          "plot " + b.string() + " --out " + (b.parent_path() / ("fig-" + kind)).string(),
          "export " + b.string() + " --out " + (b.parent_path() / ("ioh-" + kind)).string(),
          "bench --scenarios paper-free,paper-obstacle --solvers random,ga --seeds 2 --budget 300 "
          "--resume --out " + b.string()}) {
      const CmdRun r = run_armplan_in("timeout 60 ", args);
      EXPECT_EQ(r.code, 2) << kind << ": " << args << ": " << r.err;  // 124: it blocked
      EXPECT_EQ(r.out, "") << kind << ": " << args;
      EXPECT_EQ(changed(snapshot(b), before), kNone) << kind << ": " << args;
    }
    EXPECT_FALSE(fs::exists(b.parent_path() / "r.html"));
    EXPECT_FALSE(fs::exists(b.parent_path() / ("fig-" + kind)));
    EXPECT_FALSE(fs::exists(b.parent_path() / ("ioh-" + kind)));
  }
}

// One writer per folder: a second bench on a folder another holds is refused
// at once, naming the holder's pid, and writes nothing; a reader works
// beside it. A second bench on a folder a running bench holds is refused,
// and every run is recorded once.
TEST(BenchFolderLock, OneWriterAtATime) {
  const fs::path b = small_bench("lock");
  const auto before = snapshot(b);
  {
    const FolderLock held(b, "--out");
    const CmdRun r = run_armplan("bench --scenarios paper-free,paper-obstacle --solvers random,ga "
                                 "--seeds 3 --budget 300 --resume --out " + b.string());
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("(pid " + std::to_string(::getpid()) + ")"), std::string::npos) << r.err;
    EXPECT_EQ(changed(snapshot(b), before), kNone);
    bench::Config c = bench_config(b, {"paper-free", "paper-obstacle"}, {"random", "ga"}, 3, 300);
    c.resume = true;
    EXPECT_THROW(run_quietly(c), InputError);
    EXPECT_EQ(changed(snapshot(b), before), kNone);
    EXPECT_EQ(run_armplan("report " + b.string() + " --out " + (b.parent_path() / "beside.html").string()).code, 0);
  }
  // A second bench while the first runs (it has recorded a run and has
  // more to do): refused; the first completes, every run recorded once.
  const fs::path both = fresh("lock-both");
  // (About 3 s of runs whatever the build: a sanitizer's slows them 10x.)
  const std::string budget = std::to_string(static_cast<long>(16200 / time_scale()));
  const std::string args = "bench --scenarios paper-free --solvers ga --seeds 30 --budget " + budget +
                           " --jobs 1 --out " + both.string() + " --resume";
  CmdRun first;
  std::thread t([&] { first = run_armplan(args); });
  while (!fs::exists(both / "runs.jsonl") || bench::read_runs((both / "runs.jsonl").string()).empty())
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const CmdRun second = run_armplan(args);
  const size_t while_running = bench::read_runs((both / "runs.jsonl").string()).size();
  t.join();
  EXPECT_EQ(second.code, 2) << second.err;
  EXPECT_EQ(first.code, 0) << first.err;
  EXPECT_LT(while_running, 30u) << "the first bench ended before the second was refused";
  const auto runs = bench::read_runs((both / "runs.jsonl").string());
  std::set<std::uint64_t> seeds;
  for (const auto& r : runs) seeds.insert(r.seed);
  EXPECT_EQ(runs.size(), 30u);
  EXPECT_EQ(seeds.size(), 30u);
}

// A full disk at each output in turn: plot (figures on the full disk),
// report (its scratch figures in TMPDIR on the full disk) and export exit
// non-zero or write everything; no file is left cut short or empty, no
// temporary is left.
TEST(Outputs, AFullDiskAtEachOutputLeavesNoPartialFile) {
  const fs::path b = small_bench("full");
  Tmpfs disk("full-disk", 8 << 20);
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a tmpfs here (not root)";
  struct Case {
    std::string name, prefix, args;
    fs::path out;
  };
  const fs::path scratch = disk.at / "tmp";
  const std::vector<Case> cases = {
      {"plot", "", "plot " + b.string() + " --out " + (disk.at / "out").string(), disk.at / "out"},
      {"export", "", "export " + b.string() + " --out " + (disk.at / "out").string(), disk.at / "out"},
      {"report", "TMPDIR=" + scratch.string() + " ",
       "report " + b.string() + " --out " + (disk.at / "out" / "r.html").string(), disk.at / "out"}};
  for (const Case& k : cases) {
    fs::create_directories(scratch);
    if (k.name == "report") fs::create_directories(k.out);
    const CmdRun ref = run_armplan_in(k.prefix, k.args);
    ASSERT_EQ(ref.code, 0) << k.name << ": " << ref.err;
    const auto reference = snapshot(k.out);
    std::vector<long> levels = fill_levels(k.out);
    if (k.name == "report") levels = {0, 4096, 16384, 40000, 65536, 100000, 150000, 200000, 300000};
    fs::remove_all(k.out);
    int failures = 0;
    for (const long level : levels) {
      if (k.name == "report") fs::create_directories(k.out);
      disk.leave(level);
      const CmdRun r = run_armplan_in(k.prefix, k.args);
      failures += r.code != 0;
      if (r.code != 0) {
        EXPECT_EQ(lines(r.err), 1) << k.name << " at " << level << ": " << r.err;
      }
      for (const auto& [rel, text] : snapshot(k.out)) {
        if (text == "folder") continue;
        EXPECT_TRUE(whole(k.out / rel, reference, rel) || rel == ".armplan-manifest" ||
                    (k.name == "report" && text.size() > 100 && text.rfind("</html>\n") == text.size() - 8))
            << k.name << " at " << level << " free bytes: " << rel << " is cut short ("
            << text.size() << " bytes)";
      }
      if (r.code == 0) {
        for (const auto& [rel, text] : reference)
          EXPECT_TRUE(fs::exists(k.out / rel)) << k.name << " exit 0 without " << rel;
      }
      if (fs::exists(k.out)) {
        EXPECT_EQ(staging_left(k.out), std::vector<std::string>{}) << k.name;
      }
      EXPECT_EQ(staging_left(scratch), std::vector<std::string>{}) << k.name;
      fs::remove(disk.at / "filler");
      fs::remove_all(k.out);
    }
    EXPECT_GT(failures, 0) << k.name << ": the disk never filled";
    fs::remove_all(scratch);
  }
}

// A kill at any moment of plot or report leaves every visible file whole
// (the new one or none); the next run leaves no temporary behind.
TEST(Outputs, AKilledPlotOrReportLeavesNoPartialFile) {
  const fs::path b = small_bench("kill");
  const fs::path ref = b.parent_path() / "kill-ref";
  ASSERT_EQ(run_armplan("plot " + b.string() + " --out " + ref.string()).code, 0);
  const auto reference = snapshot(ref);
  for (const std::string cmd : {"plot", "report"}) {
    const fs::path out = b.parent_path() / ("kill-" + std::string(cmd));
    const std::string target = cmd == std::string("plot") ? out.string() : (out / "r.html").string();
    // Kills at 1/8 ... 7/8 of the time an uninterrupted run takes here.
    fs::create_directories(out);
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(run_armplan(std::string(cmd) + " " + b.string() + " --out " + target).code, 0);
    const double full_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    for (int eighth = 1; eighth < 8; ++eighth) {
      const int ms = static_cast<int>(full_ms * eighth / 8);
      fs::remove_all(out);
      fs::create_directories(out);
      const pid_t pid = fork();
      if (pid == 0) {
        execl(ARMPLAN_EXE, ARMPLAN_EXE, cmd.c_str(), b.c_str(), "--out", target.c_str(), (char*)nullptr);
        _exit(127);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(ms));
      ::kill(pid, SIGKILL);
      int st = 0;
      ::waitpid(pid, &st, 0);
      for (const auto& [rel, text] : snapshot(out)) {
        if (text == "folder" || rel.find(".armplan-staging-") != std::string::npos ||
            rel.find(".tmp-") != std::string::npos || rel == ".armplan-manifest")
          continue;  // hidden: a kill's leftovers, removed by the next run
        if (cmd == std::string("report"))
          EXPECT_EQ(text.rfind("</html>\n"), text.size() - 8) << "killed after " << ms << " ms";
        else
          EXPECT_TRUE(whole(out / rel, reference, rel)) << rel << ", killed after " << ms << " ms";
      }
      // The next run completes and leaves nothing hidden behind.
      ASSERT_EQ(run_armplan(std::string(cmd) + " " + b.string() + " --out " + target).code, 0);
      EXPECT_EQ(staging_left(out), std::vector<std::string>{}) << cmd << " after " << ms << " ms";
    }
  }
}

// Readers are strict: a config.json with seeds 0 or a solver listed twice,
// and a runs.jsonl whose last record is complete (it ends with a newline)
// but invalid, are errors; only a last line a kill cut short (no newline)
// is dropped as an incomplete run. An unsigned value is held to its lower
// bound.
TEST(BenchRecords, StrictConfigAndLastRecord) {
  const std::string config =
      R"({"budget": 200, "polish_top": 1, "scenarios": ["paper-free"], "solvers": ["random"], "seeds": SEEDS})";
  auto with = [&](const std::string& seeds) {
    std::string s = config;
    s.replace(s.find("SEEDS"), 5, seeds);
    return s;
  };
  EXPECT_EQ(bench::parse_config(with("1"), "c").seeds, 1);
  EXPECT_EQ(bench::parse_config(with("1000000"), "c").seeds, 1000000);
  EXPECT_THROW(bench::parse_config(with("0"), "c"), InputError);
  EXPECT_THROW(bench::parse_config(with("1000001"), "c"), InputError);
  std::string twice = with("1");
  twice.replace(twice.find(R"(["random"])"), 10, R"(["random", "random"])");
  EXPECT_THROW(bench::parse_config(twice, "c"), InputError);

  const fs::path b = fresh("strict");
  bench::Config c = bench_config(b, {"paper-free"}, {"random"}, 2, 200);
  run_quietly(c);
  const std::string runs = slurp(b / "runs.jsonl");
  const std::string first = runs.substr(0, runs.find('\n') + 1);
  std::string bad = runs.substr(runs.find('\n') + 1);
  bad.insert(bad.find("\"seed\":") + 7, "-");  // the second record's seed negative
  int dropped = -1;
  EXPECT_THROW(bench::parse_runs(first + bad, "r", &dropped), InputError);  // complete: an error
  const auto cut = bench::parse_runs(first + bad.substr(0, bad.size() - 1), "r", &dropped);
  EXPECT_EQ(cut.size(), 1u);  // cut short: dropped
  EXPECT_EQ(dropped, 1);
  const auto half = bench::parse_runs(first + runs.substr(first.size(), 40), "r", &dropped);
  EXPECT_EQ(half.size(), 1u);
  EXPECT_EQ(dropped, 1);
  // --resume on the complete invalid record refuses and leaves it.
  std::ofstream(b / "runs.jsonl", std::ios::trunc) << first << bad;
  c.resume = true;
  EXPECT_THROW(run_quietly(c), InputError);
  EXPECT_EQ(slurp(b / "runs.jsonl"), first + bad);
}

// Duplicates are errors before any work: a scenario or a solver named twice,
// or one instance under two names (a scenario and the suite's instance).
TEST(BenchConfig, DuplicatesAreRefused) {
  const fs::path b = fresh("dupes");
  for (const auto& [scenarios, solvers] :
       std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>>{
           {{"paper-free", "paper-free"}, {"random"}},
           {{"paper-free", "paper/free"}, {"random"}},
           {{"paper-obstacle", "obstacles/k1/1", "paper/obstacle"}, {"random"}},
           {{"paper-free"}, {"random", "ga", "random"}}}) {
    const bench::Config c = bench_config(b, scenarios, solvers, 1, 100);
    EXPECT_THROW(run_quietly(c), InputError) << scenarios.size() << " " << solvers.size();
    EXPECT_FALSE(fs::exists(b));
  }
}
