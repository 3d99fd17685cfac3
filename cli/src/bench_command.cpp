// `uamp bench [--suite paper|clutter|full] [--runs N] [--seed S] [--out DIR]`: planner-quality
// benchmarks (uamp/bench/benchmark.h) written as OMPL logs, summaries and plots
// (proto/benchmark_report.h). Every run is a child process, so that a crash of one configuration
// is a crashed run and OMPL's process-global RNG starts from the run's seed.

#include <signal.h>
#include <sys/resource.h>
#include <sys/select.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "command.h"
#include "generated_suite.h"
#include "output_file.h"
#include "rpc_client.h"
#include "task_input.h"
#include "token_file.h"
#include "uamp/bench/benchmark.h"
#include "uamp/bench/suite.h"
#include "uamp/planner/sampling.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/bench_run.h"
#include "uamp/proto/benchmark_report.h"
#include "uamp/proto/paths.h"
#include "uamp/proto/rpc.h"
#include "uamp/server/bench_run.h"
#include "uamp/sim/simulate.h"

namespace uamp::cli {
namespace {

namespace fs = std::filesystem;
using planner::BenchmarkConfiguration;
using planner::BenchmarkProblem;
using planner::BenchmarkResults;
using planner::BenchmarkRun;
using planner::TaskRun;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxMessage = 4000;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M:%S", &tm);
  return buffer;
}

std::string HostName() {
  char buffer[256] = {};
  if (gethostname(buffer, sizeof buffer - 1) != 0) return "unknown";
  return buffer;
}

std::string CpuDescription() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model;
  int count = 0;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      ++count;
      if (model.empty()) model = line.substr(line.find(':') + 2);
    }
  }
  return std::to_string(count) + " × " + (model.empty() ? "unknown CPU" : model);
}

std::string Duration(double s) {
  char buffer[32];
  const int t = static_cast<int>(s);
  std::snprintf(buffer, sizeof buffer, "%dm%02ds", t / 60, t % 60);
  return buffer;
}

// --- one run in a child process -------------------------------------------------------------

bool WriteAll(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = write(fd, p, size);
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

void WriteString(int fd, std::string text) {
  if (text.size() > kMaxMessage) text.resize(kMaxMessage);
  const std::uint32_t size = static_cast<std::uint32_t>(text.size());
  WriteAll(fd, &size, sizeof size);
  WriteAll(fd, text.data(), text.size());
}

std::string* StatusOf(BenchmarkRun* run) { return &run->plan_status; }
std::string* StatusOf(TaskRun* run) { return &run->status; }

// Decodes what a child wrote: numbers, status, message. False when incomplete.
template <typename Run>
bool Decode(const std::string& bytes, Run* run) {
  std::size_t at = 0;
  auto take = [&](void* out, std::size_t size) {
    if (at + size > bytes.size()) return false;
    std::memcpy(out, bytes.data() + at, size);
    at += size;
    return true;
  };
  auto take_string = [&](std::string* out) {
    std::uint32_t size = 0;
    if (!take(&size, sizeof size) || at + size > bytes.size()) return false;
    out->assign(bytes.data() + at, size);
    at += size;
    return true;
  };
  return take(&run->numbers, sizeof run->numbers) && take_string(StatusOf(run)) &&
         take_string(&run->message);
}

using planner::BenchmarkJob;
using Job = BenchmarkJob;

// A run that takes far longer than its budget allows is stuck (its process is killed, the server
// stops waiting): whole tasks plan and then fly tens of seconds in the simulation.
double KillAfter(const BenchmarkResults& results, const Job& job) {
  return job.whole_task ? 300.0 + 100.0 * results.sampling_time_s
                        : 60.0 + 40.0 * results.sampling_time_s;
}

struct Child {
  pid_t pid = -1;
  int fd = -1;
  Job job;
  Clock::time_point started;
  std::string bytes;
};

class Runner {
 public:
  Runner(BenchmarkResults* results, const std::vector<planner::Task>* tasks, int jobs)
      : results_(results), tasks_(tasks), jobs_(jobs) {}

  // Starts `job` in a child (waits for a free slot first).
  void Start(const Job& job) {
    while (static_cast<int>(children_.size()) >= jobs_) Reap(true);
    int fds[2];
    if (pipe(fds) != 0) {
      RecordCrash(job, std::string("pipe failed: ") + std::strerror(errno));
      return;
    }
    std::cout.flush();
    std::cerr.flush();
    const pid_t pid = fork();
    if (pid < 0) {
      close(fds[0]);
      close(fds[1]);
      RecordCrash(job, std::string("fork failed: ") + std::strerror(errno));
      return;
    }
    if (pid == 0) {
      close(fds[0]);
      if (job.whole_task) {
        const TaskRun run = server::RunBenchmarkTaskJob(*results_, *tasks_, job);
        WriteAll(fds[1], &run.numbers, sizeof run.numbers);
        WriteString(fds[1], run.status);
        WriteString(fds[1], run.message);
      } else {
        const BenchmarkRun run = server::RunBenchmarkStepJob(*results_, job);
        WriteAll(fds[1], &run.numbers, sizeof run.numbers);
        WriteString(fds[1], run.plan_status);
        WriteString(fds[1], run.message);
      }
      close(fds[1]);
      _exit(0);
    }
    close(fds[1]);
    children_.push_back(Child{pid, fds[0], job, Clock::now(), {}});
  }

  void Finish() {
    while (!children_.empty()) Reap(true);
  }

  int done() const { return done_; }
  std::function<void(const Job&)> on_done;

 private:
  // A run that did not report: crashed, killed or failed to start.
  void RecordCrash(const Job& job, const std::string& why, double time_s = 0.0) {
    if (job.whole_task) {
      TaskRun run;
      run.numbers.crashed = true;
      run.status = "crash";
      run.message = why;
      RecordTask(job, std::move(run));
      return;
    }
    BenchmarkRun run;
    run.numbers.status = planner::BenchmarkStatus::kCrash;
    run.numbers.time_s = time_s;
    run.plan_status = "crash";
    run.message = why;
    Record(job, std::move(run));
  }

  void Record(const Job& job, BenchmarkRun run) {
    results_->runs[job.problem][job.configuration][job.run] = std::move(run);
    ++done_;
    if (on_done) on_done(job);
  }

  void RecordTask(const Job& job, TaskRun run) {
    results_->task_runs[job.problem][job.configuration][job.run] = std::move(run);
    ++done_;
    if (on_done) on_done(job);
  }

  // Collects finished children (blocking until at least one when `wait`).
  void Reap(bool wait) {
    for (;;) {
      bool any = false;
      for (std::size_t i = 0; i < children_.size();) {
        Child& child = children_[i];
        Drain(&child);
        int status = 0;
        rusage usage{};
        const pid_t r = wait4(child.pid, &status, WNOHANG, &usage);
        if (r == 0) {
          if (Since(child.started) > KillAfter(*results_, child.job)) kill(child.pid, SIGKILL);
          ++i;
          continue;
        }
        Drain(&child);
        close(child.fd);
        const Job job = child.job;
        const std::string bytes = std::move(child.bytes);
        const double t = Since(child.started);
        const double kill_after_s = KillAfter(*results_, job);
        children_.erase(children_.begin() + static_cast<std::ptrdiff_t>(i));
        any = true;
        const double memory_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
        if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
          if (job.whole_task) {
            TaskRun run;
            if (Decode(bytes, &run)) {
              run.numbers.memory_mb = memory_mb;
              RecordTask(job, std::move(run));
              continue;
            }
          } else {
            BenchmarkRun run;
            if (Decode(bytes, &run)) {
              run.numbers.memory_mb = memory_mb;
              Record(job, std::move(run));
              continue;
            }
          }
        }
        if (WIFSIGNALED(status)) {
          RecordCrash(job,
                      WTERMSIG(status) == SIGKILL && t > kill_after_s
                          ? "killed after " + std::to_string(static_cast<int>(t)) + " s"
                          : std::string("crashed: signal ") + std::to_string(WTERMSIG(status)) +
                                " (" + strsignal(WTERMSIG(status)) + ")",
                      t);
        } else {
          RecordCrash(job,
                      "the run's process exited with status " +
                          std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1),
                      t);
        }
      }
      if (any || !wait || children_.empty()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  static void Drain(Child* child) {
    // Non-blocking read of what the child wrote so far (it writes < 64 KiB and then exits).
    char buffer[4096];
    for (;;) {
      fd_set set;
      FD_ZERO(&set);
      FD_SET(child->fd, &set);
      timeval zero{0, 0};
      if (select(child->fd + 1, &set, nullptr, nullptr, &zero) <= 0) return;
      const ssize_t n = read(child->fd, buffer, sizeof buffer);
      if (n <= 0) return;
      child->bytes.append(buffer, static_cast<std::size_t>(n));
    }
  }

  BenchmarkResults* results_;
  const std::vector<planner::Task>* tasks_;
  int jobs_;
  std::vector<Child> children_;
  int done_ = 0;
};

// Runs jobs as `bench.run` requests to a server (or a balancer in front of several): `slots`
// requests in flight, each on a connection and a thread of its own. A run whose connection drops,
// or that is answered "busy" (-32002) or "cancelled" (-32800), is sent again (runs are
// deterministic: a second answer is the answer the first would have been), up to `attempts`
// times with a growing pause; then the whole suite stops with an error naming the run.
class RemoteRunner {
 public:
  RemoteRunner(std::string host, std::string port, std::string token, int slots, int attempts,
               BenchmarkResults* results, const planner::BenchmarkSuiteOptions& options,
               const std::vector<Job>& jobs)
      : host_(std::move(host)),
        port_(std::move(port)),
        token_(std::move(token)),
        slots_(slots),
        attempts_(attempts),
        results_(results),
        options_(options),
        jobs_(jobs) {}

  // Runs the jobs `indices` (into `jobs`); calls on_done (serialised) after recording each run.
  // Returns an empty string, or why a run could not be made.
  std::string Run(const std::vector<int>& indices) {
    indices_ = &indices;
    std::vector<std::thread> threads;
    const int n = std::min<int>(slots_, static_cast<int>(indices.size()));
    for (int t = 0; t < n; ++t) threads.emplace_back([this] { Slot(); });
    for (std::thread& thread : threads) thread.join();
    return error_;
  }

  int done() const { return done_; }
  /// Attempts that were sent again (a dropped connection, a busy or cancelled answer).
  int retried() const { return retried_.load(); }
  std::function<void(const Job&)> on_done;

 private:
  void Slot() {
    RpcConnection connection(host_, port_);
    int id = 0;
    for (;;) {
      const std::size_t next = next_.fetch_add(1);
      if (next >= indices_->size() || failed_.load()) return;
      const int index = (*indices_)[next];
      const Job& job = jobs_[index];
      proto::BenchRunParams params;
      params.suite = options_;
      params.index = index;
      params.name =
          job.whole_task ? results_->task_names[job.problem] : results_->problems[job.problem].name;
      std::string last_error;
      bool recorded = false;
      for (int attempt = 1; attempt <= attempts_ && !recorded && !failed_.load(); ++attempt) {
        if (attempt > 1) {
          // Long enough in all for a balancer to take a dead server out (HAProxy: 2 s).
          std::this_thread::sleep_for(
              std::chrono::milliseconds(std::min(4000, 250 << std::min(attempt - 2, 4))));
        }
        const Clock::time_point started = Clock::now();
        const std::optional<std::string> line = connection.Call(
            proto::BenchRunRequestLine(++id, params, KillAfter(*results_, job), token_),
            &last_error);
        if (!line) {
          ++retried_;
          continue;
        }
        proto::BenchRunAnswer answer;
        try {
          answer = proto::ReadBenchRunAnswer(*line, job.whole_task);
        } catch (const std::invalid_argument& e) {
          Fail("the answer to run " + planner::BenchmarkJobName(*results_, job) +
               " is not a bench.run answer: " + e.what());
          return;
        }
        if (answer.error_code == proto::rpc_error::kBusy ||
            answer.error_code == proto::rpc_error::kCancelled) {
          last_error = "answered " + std::to_string(answer.error_code) + " " + answer.error_message;
          ++retried_;
          continue;
        }
        if (answer.error_code == proto::rpc_error::kTimeout) {
          // The local runner kills a run this slow: the same outcome, a crashed run.
          answer.error_code = 0;
          const std::string why = "timed out on the server after " +
                                  std::to_string(static_cast<int>(Since(started))) + " s";
          answer.run.numbers.status = planner::BenchmarkStatus::kCrash;
          answer.run.numbers.time_s = Since(started);
          answer.run.plan_status = "crash";
          answer.run.message = why;
          answer.task_run.numbers.crashed = true;
          answer.task_run.status = "crash";
          answer.task_run.message = why;
        }
        if (answer.error_code != 0) {
          Fail("the server at " + host_ + ":" + port_ + " refused run " +
               planner::BenchmarkJobName(*results_, job) + ": " + answer.error_message);
          return;
        }
        Record(job, answer);
        recorded = true;
      }
      if (!recorded && !failed_.load()) {
        Fail("run " + planner::BenchmarkJobName(*results_, job) + " failed " +
             std::to_string(attempts_) + " times through " + host_ + ":" + port_ +
             " (last: " + last_error + ")");
        return;
      }
    }
  }

  void Record(const Job& job, const proto::BenchRunAnswer& answer) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (job.whole_task) {
      results_->task_runs[job.problem][job.configuration][job.run] = answer.task_run;
    } else {
      results_->runs[job.problem][job.configuration][job.run] = answer.run;
    }
    ++done_;
    if (on_done) on_done(job);
  }

  void Fail(const std::string& why) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!failed_.exchange(true)) error_ = why;
  }

  std::string host_, port_;
  std::string token_;  // The server's shared secret, or empty.
  int slots_;
  int attempts_;
  BenchmarkResults* results_;
  const planner::BenchmarkSuiteOptions& options_;
  const std::vector<Job>& jobs_;
  const std::vector<int>* indices_ = nullptr;
  std::atomic<std::size_t> next_{0};
  std::atomic<bool> failed_{false};
  std::atomic<int> retried_{0};
  std::mutex mutex_;
  std::string error_;
  int done_ = 0;
};

// K/N with 1 <= K <= N; a sentence naming the problem otherwise.
std::string ParseShard(const std::string& text, int* k, int* n) {
  const std::size_t slash = text.find('/');
  auto number = [](const std::string& digits, int* out) {
    if (digits.empty() || digits.size() > 6 ||
        digits.find_first_not_of("0123456789") != std::string::npos) {
      return false;
    }
    *out = std::stoi(digits);
    return true;
  };
  if (slash == std::string::npos || !number(text.substr(0, slash), k) ||
      !number(text.substr(slash + 1), n)) {
    return "--shard '" + text + "': expected K/N, two whole numbers (e.g. 2/3)";
  }
  if (*n < 1) return "--shard '" + text + "': N must be at least 1";
  if (*k < 1 || *k > *n) {
    return "--shard '" + text + "': K must be between 1 and N (" + std::to_string(*n) + ")";
  }
  return "";
}

// The bundled tasks of a suite from `dir` (default: the data folder's examples); nothing when one
// cannot be loaded (said on stderr).
std::optional<std::vector<planner::Task>> LoadBundledTasks(const std::string& dir) {
  const std::string folder = dir.empty() ? proto::DataDir() + "/examples" : dir;
  std::vector<planner::Task> tasks;
  for (const char* name : planner::kBenchmarkTaskNames) {
    const std::string path = folder + "/" + name + ".json";
    std::optional<planner::Task> task = LoadTask(path, std::cerr);
    if (!task) {
      std::cerr << "uamp bench: cannot load the bundled task " << path << "\n";
      return std::nullopt;
    }
    tasks.push_back(std::move(*task));
  }
  return tasks;
}

// Writes a result file whole or not at all (output_file.h); false, said on stderr, when it cannot.
bool Write(const fs::path& path, const std::string& text) {
  const std::optional<std::string> error = WriteFileAtomically(path.string(), text);
  if (error) std::cerr << "uamp bench: cannot write " << *error << "\n";
  return !error;
}

void WriteProblemLog(const BenchmarkResults& results, int p, const std::string& out) {
  const fs::path path = fs::path(out) / "logs" / proto::BenchmarkLogFileName(results.problems[p]);
  Write(path, proto::OmplBenchmarkLog(results, p));
}

bool MakeFolders(const std::string& out, bool results) {
  std::error_code ec;
  fs::create_directories(fs::path(out), ec);
  if (!ec && results) fs::create_directories(fs::path(out) / "logs", ec);
  if (!ec && results) fs::create_directories(fs::path(out) / "plots", ec);
  if (ec) std::cerr << "uamp bench: cannot create " << out << ": " << ec.message() << "\n";
  return !ec;
}

// The summaries and plots (and, with `logs`, every problem's log) of a finished suite.
bool WriteResults(const BenchmarkResults& results, const std::string& out, bool logs) {
  if (logs) {
    for (int p = 0; p < static_cast<int>(results.problems.size()); ++p) {
      WriteProblemLog(results, p, out);
    }
  }
  bool ok = Write(fs::path(out) / "summary.json", proto::BenchmarkSummaryJson(results)) &&
            Write(fs::path(out) / "summary.md", proto::BenchmarkSummaryMarkdown(results));
  for (const auto& [name, svg] : proto::BenchmarkPlots(results)) {
    ok = Write(fs::path(out) / "plots" / name, svg) && ok;
  }
  return ok;
}

void Progress(int done, int total, double elapsed, const BenchmarkResults& results,
              const Job& job) {
  const std::string what = job.whole_task
                               ? results.task_names[job.problem] + " (whole, closed loop)"
                               : results.problems[job.problem].name;
  const std::string configuration = job.whole_task
                                        ? results.task_configurations[job.configuration].Name()
                                        : results.configurations[job.configuration].Name();
  constexpr int kWidth = 30;
  const int filled = total > 0 ? done * kWidth / total : kWidth;
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  const double eta = done > 0 ? elapsed * (total - done) / done : 0.0;
  std::fprintf(stderr, "\r[%s] %d/%d %s ETA %s  %-28.28s %-28.28s", bar.c_str(), done, total,
               Duration(elapsed).c_str(), Duration(eta).c_str(), what.c_str(),
               configuration.c_str());
  std::fflush(stderr);
}

void PrintSummary(const BenchmarkResults& results) {
  std::printf("%-32s %8s %10s %10s %8s\n", "configuration", "success", "median s", "p90 s",
              "length");
  for (std::size_t c = 0; c < results.configurations.size(); ++c) {
    const planner::BenchmarkStatistics s =
        planner::Summarize(planner::ConfigurationRuns(results, static_cast<int>(c)));
    std::printf("%-32s %7.0f%% %10.3f %10.3f %8.2f\n", results.configurations[c].Name().c_str(),
                100.0 * s.success_rate, s.median_time_s, s.p90_time_s, s.median_length);
  }
  for (const std::string& note : results.notes) std::printf("note: %s\n", note.c_str());
}

class BenchCommand : public Command {
 public:
  CLI::App* Define(CLI::App& app) override {
    CLI::App* sub =
        app.add_subcommand("bench", "Planner-quality benchmarks (OMPL logs, summary, plots)");
    sub->add_option("--suite", options_.suite,
                    "paper: every step of the bundled tasks; clutter: free "
                    "flights through walls and pillars; full: both plus "
                    "randomised task variants; generated: --tasks N generated tasks "
                    "(uamp generate) planned and flown")
        ->check(CLI::IsMember({"paper", "clutter", "full", "generated"}))
        ->capture_default_str();
    sub->add_option("--runs", options_.runs, "Runs per configuration and problem")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    sub->add_option("--seed", options_.seed, "Seed of the problems and the runs")
        ->capture_default_str();
    sub->add_option("--out", out_, "Output folder")->capture_default_str();
    sub->add_option("--time", options_.sampling_time_s, "OMPL time budget per sampled segment [s]")
        ->check(CLI::Range(0.01, 60.0))
        ->capture_default_str();
    sub->add_option("--jobs", jobs_,
                    "Runs at once: each in its own process, or with --endpoint requests in "
                    "flight (each on a connection of its own)")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    factor_options_ = {
        sub->add_option("--samplers", options_.samplers, "Comma-separated samplers")
            ->capture_default_str(),
        sub->add_option("--refinements", options_.refinements, "Comma-separated: simplifier, nlopt")
            ->capture_default_str(),
        sub->add_option("--models", options_.models, "Comma-separated: vkc, decoupled")
            ->capture_default_str()};
    sub->add_option("--max-problems", options_.max_problems,
                    "Keep only the first N problems (0: all)")
        ->check(CLI::Range(0, 100000));
    tasks_option_ = sub->add_option("--tasks", tasks_dir_,
                                    "Folder of the bundled tasks (default: <data>/examples); "
                                    "with --suite generated: the number of tasks (default 200)");
    sub->add_option("--task-runs", options_.task_runs,
                    "Whole-task closed-loop runs per bundled task and configuration (paper and "
                    "full suites; default: as --runs; 0: none)")
        ->check(CLI::Range(0, 1000));
    sub->add_option("--endpoint", endpoint_,
                    "HOST:PORT of a uamp server (or of a balancer in front of several, "
                    "scripts/cluster.sh) that makes the runs (method bench.run); --jobs requests "
                    "in flight. The servers plan their own bundled tasks (--tasks is refused)");
    sub->add_option("--attempts", attempts_,
                    "With --endpoint: attempts per run (a dropped connection or a busy or "
                    "cancelled answer is retried) before the suite stops with an error")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    sub->add_option("--token-file", token_file_,
                    "With --endpoint: the file of the servers' shared secret (uamp serve "
                    "--token-file), sent with every request");
    sub->add_option("--shard", shard_,
                    "K/N: make only the runs whose index i (0-based, in the order of a whole run) "
                    "has i mod N = K-1, and write them to OUT/shard.json; `uamp bench merge` "
                    "combines the N shard folders");
    sub->footer(
        "The paper suite runs every sampler with the simplifier and NLopt after RRTConnect and\n"
        "BIT* (14 configurations); --samplers/--refinements/--models run their cross product.\n"
        "The paper and full suites then plan each bundled task whole and fly it in the "
        "closed-loop\n"
        "simulation (RRTConnect with the simplifier and with NLopt, every model, the task's own\n"
        "sampling budget), --task-runs\n"
        "times: planning success, physical success, tracking RMSE.\n"
        "Writes DIR/logs/<problem>.log (OMPL benchmark logs: ompl_benchmark_statistics\n"
        "DIR/logs/*.log -d DIR/bench.db makes a Planner Arena database), DIR/summary.json,\n"
        "DIR/summary.md and DIR/plots/*.svg; with --shard only DIR/shard.json. A run made with\n"
        "--endpoint or merged from shards writes the same files as a local run, apart from the\n"
        "timings (and the host, CPU, date and memory fields).\n"
        "Exits 0 when the suite ran (whatever the runs' outcomes), 2 on bad input, an\n"
        "unreachable endpoint or a run that failed every attempt.");

    merge_ = sub->add_subcommand("merge",
                                 "Combine the folders of `uamp bench --shard K/N` (all N of one "
                                 "suite) into the results of the whole suite");
    merge_->add_option("DIR", merge_dirs_, "Shard folders (each with a shard.json)")->required();
    merge_->add_option("--out", merge_out_, "Output folder")->required();
    merge_->add_option("--tasks", merge_tasks_dir_,
                       "Folder of the bundled tasks the shards used (default: <data>/examples)");
    merge_->footer(
        "Refuses (exit 2) shards of different suites (options, seeds, configurations), of\n"
        "different splits, a missing or repeated shard, or shards whose problems differ from the\n"
        "suite this uamp builds. Writes what an unsharded `uamp bench` writes.");
    return sub;
  }

  int Run() override {
    if (merge_->parsed()) return Merge();
    if (options_.suite == "generated") return Generated();
    const Clock::time_point start = Clock::now();
    for (const CLI::Option* option : factor_options_)
      options_.explicit_factors |= option->count() > 0;
    int shard = 1, shards = 1;
    if (!shard_.empty()) {
      const std::string problem = ParseShard(shard_, &shard, &shards);
      if (!problem.empty()) return BadInput(problem);
    }
    std::string host, port;
    if (!endpoint_.empty()) {
      if (!ParseEndpoint(endpoint_, &host, &port)) {
        return BadInput("--endpoint '" + endpoint_ + "': expected HOST:PORT");
      }
      if (tasks_option_->count() > 0) {
        return BadInput(
            "--tasks cannot be used with --endpoint: the servers plan their own "
            "bundled tasks");
      }
      if (!token_file_.empty()) {
        std::string error;
        if (!ReadTokenFile(token_file_, &token_, &error)) {
          return BadInput("--token-file " + token_file_ + ": " + error);
        }
      }
      // Fail fast, before planning the tasks, when nobody answers or the token is refused.
      RpcConnection connection(host, port);
      std::string error;
      const std::optional<std::string> info =
          connection.Call(proto::RequestLineWithoutParams("server.info", 0, token_), &error);
      if (!info) return BadInput("cannot reach a uamp server at " + endpoint_ + ": " + error);
      if (info->find("\"code\":-32004") != std::string::npos) {
        return BadInput("the server at " + endpoint_ + " refuses the token: " +
                        (token_.empty() ? "it needs one (--token-file)" : "it is not its token"));
      }
      if (info->find("\"protocol_version\"") == std::string::npos) {
        return BadInput("the answer of " + endpoint_ +
                        " to server.info is not a uamp server's: " + info->substr(0, 200));
      }
    }

    BenchmarkResults results;
    results.host = HostName();
    results.cpu = CpuDescription();
    results.date = UtcNow();
    std::optional<std::vector<planner::Task>> tasks = LoadBundledTasks(tasks_dir_);
    if (!tasks) return kExitBadInput;
    tasks_ = std::move(*tasks);
    std::cout << "uamp bench: planning the tasks once for the steps' start states\n";
    const std::string problem = planner::MakeBenchmarkSuite(options_, &tasks_, &results);
    if (!problem.empty()) return BadInput(problem);
    const std::vector<Job> jobs = planner::BenchmarkJobs(results);
    std::vector<int> selected;
    for (int i = 0; i < static_cast<int>(jobs.size()); ++i) {
      if (i % shards == shard - 1) selected.push_back(i);
    }
    const bool sharded = !shard_.empty();
    if (!MakeFolders(out_, !sharded)) return kExitBadInput;

    const int problems = static_cast<int>(results.problems.size());
    const int task_runs =
        results.task_runs.empty() ? 0 : static_cast<int>(results.task_runs[0][0].size());
    const int whole = static_cast<int>(jobs.size()) -
                      problems * static_cast<int>(results.configurations.size()) * options_.runs;
    const int total = static_cast<int>(selected.size());
    std::cout << "uamp bench: " << problems << " problems × " << results.configurations.size()
              << " configurations × " << options_.runs << " runs";
    if (whole > 0) {
      std::cout << " + " << results.task_names.size() << " whole tasks × "
                << results.task_configurations.size() << " configurations × " << task_runs
                << " closed-loop runs";
    }
    std::cout << " = " << jobs.size() << " runs";
    if (sharded) std::cout << "; shard " << shard << "/" << shards << ": " << total << " of them";
    if (!endpoint_.empty()) std::cout << ", made by " << endpoint_;
    std::cout << "\n";

    const bool terminal = isatty(STDERR_FILENO) != 0;
    const Clock::time_point runs_start = Clock::now();
    std::vector<int> remaining(problems, 0);
    std::vector<Clock::time_point> problem_start(problems, Clock::now());
    std::vector<bool> started(problems, false);
    for (int i : selected) {
      if (!jobs[i].whole_task) ++remaining[jobs[i].problem];
    }
    int done = 0;
    auto on_done = [&](const Job& job) {
      ++done;
      if (!job.whole_task && --remaining[job.problem] == 0) {
        results.problem_time_s[job.problem] = Since(problem_start[job.problem]);
        if (!sharded) WriteProblemLog(results, job.problem, out_);
      }
      if (terminal) Progress(done, total, Since(runs_start), results, job);
    };
    if (endpoint_.empty()) {
      Runner runner(&results, &tasks_, jobs_);
      runner.on_done = on_done;
      for (int i : selected) {
        const Job& job = jobs[i];
        if (!job.whole_task && !started[job.problem]) {
          started[job.problem] = true;
          problem_start[job.problem] = Clock::now();
        }
        runner.Start(job);
      }
      runner.Finish();
    } else {
      // Every problem starts at once: its runs are spread over the fleet.
      RemoteRunner runner(host, port, token_, jobs_, attempts_, &results, options_, jobs);
      runner.on_done = on_done;
      const std::string error = runner.Run(selected);
      if (terminal) std::fprintf(stderr, "\n");
      if (!error.empty()) return BadInput(error + "; nothing was written");
      if (runner.retried() > 0) {
        std::cout << "uamp bench: " << runner.retried()
                  << " attempts were sent again (a dropped connection, or a busy or cancelled "
                     "answer)\n";
      }
    }
    if (terminal && endpoint_.empty()) std::fprintf(stderr, "\n");
    results.total_time_s = Since(start);

    if (sharded) {
      proto::BenchmarkShard out;
      out.suite = options_;
      out.shard = shard;
      out.shards = shards;
      out.jobs = static_cast<int>(jobs.size());
      for (const planner::BenchmarkProblem& p : results.problems) out.problems.push_back(p.name);
      out.host = results.host;
      out.cpu = results.cpu;
      out.date = results.date;
      out.total_time_s = results.total_time_s;
      out.problem_time_s = results.problem_time_s;
      for (int i : selected) {
        const Job& job = jobs[i];
        proto::BenchmarkShard::Entry entry;
        entry.index = i;
        if (job.whole_task) {
          entry.task_run = results.task_runs[job.problem][job.configuration][job.run];
        } else {
          entry.run = results.runs[job.problem][job.configuration][job.run];
        }
        out.entries.push_back(std::move(entry));
      }
      if (!Write(fs::path(out_) / "shard.json", proto::BenchmarkShardJson(out, jobs))) {
        return kExitBadInput;
      }
      std::cout << "shard " << shard << "/" << shards << " (" << total << " runs) in " << out_
                << "/shard.json (" << Duration(results.total_time_s)
                << "); `uamp bench merge` combines the shards\n";
      return kExitSuccess;
    }
    if (!WriteResults(results, out_, false)) return kExitBadInput;
    PrintSummary(results);
    std::cout << "results in " << out_ << " (" << Duration(results.total_time_s) << ")\n";
    return kExitSuccess;
  }

 private:
  static int BadInput(const std::string& why) {
    std::cerr << "uamp bench: " << why << "\n";
    return kExitBadInput;
  }

  // --suite generated: the generated tasks planned and flown (generated_suite.h).
  int Generated() {
    if (!endpoint_.empty() || !shard_.empty()) {
      return BadInput("--suite generated runs locally (no --endpoint or --shard)");
    }
    GeneratedSuiteOptions options;
    options.seed = options_.seed;
    options.jobs = jobs_;
    options.out = out_;
    if (tasks_option_->count() > 0) {
      try {
        std::size_t used = 0;
        options.tasks = std::stoi(tasks_dir_, &used);
        if (used != tasks_dir_.size() || options.tasks < 1 || options.tasks > 100000) throw 0;
      } catch (...) {
        return BadInput("--tasks '" + tasks_dir_ +
                        "': with --suite generated, the number of tasks (1 ... 100000)");
      }
    }
    return RunGeneratedSuite(options);
  }

  int Merge() {
    std::vector<proto::BenchmarkShard> shards;
    for (const std::string& dir : merge_dirs_) {
      const fs::path path = fs::path(dir) / "shard.json";
      std::ifstream in(path, std::ios::binary);
      if (!in) {
        return BadInput(dir + " has no shard.json (not a folder of `uamp bench --shard K/N`)");
      }
      std::stringstream text;
      text << in.rdbuf();
      try {
        shards.push_back(proto::ReadBenchmarkShard(text.str()));
      } catch (const std::invalid_argument& e) {
        return BadInput(path.string() + ": " + e.what());
      }
    }
    const proto::BenchmarkShard& first = shards.front();
    const std::string suite = proto::BenchmarkSuiteOptionsJson(first.suite);
    std::vector<int> given(first.shards + 1, -1);
    for (std::size_t i = 0; i < shards.size(); ++i) {
      const proto::BenchmarkShard& s = shards[i];
      if (proto::BenchmarkSuiteOptionsJson(s.suite) != suite) {
        return BadInput(merge_dirs_[i] + " and " + merge_dirs_[0] +
                        " are shards of different suites ('" +
                        planner::BenchmarkSuiteCommand(s.suite) + "' and '" +
                        planner::BenchmarkSuiteCommand(first.suite) + "')");
      }
      if (s.shards != first.shards) {
        return BadInput(merge_dirs_[i] + " is shard " + std::to_string(s.shard) + "/" +
                        std::to_string(s.shards) + " but " + merge_dirs_[0] + " is shard " +
                        std::to_string(first.shard) + "/" + std::to_string(first.shards) +
                        ": shards of different splits");
      }
      if (s.shard < 1 || s.shard > s.shards) {
        return BadInput(merge_dirs_[i] + ": shard " + std::to_string(s.shard) + "/" +
                        std::to_string(s.shards) + " is out of range");
      }
      if (given[s.shard] >= 0) {
        return BadInput("shard " + std::to_string(s.shard) + "/" + std::to_string(s.shards) +
                        " is given twice: " + merge_dirs_[given[s.shard]] + " and " +
                        merge_dirs_[i]);
      }
      given[s.shard] = static_cast<int>(i);
    }
    for (int k = 1; k <= first.shards; ++k) {
      if (given[k] < 0) {
        return BadInput("shard " + std::to_string(k) + "/" + std::to_string(first.shards) +
                        " is missing");
      }
    }

    BenchmarkResults results;
    std::optional<std::vector<planner::Task>> tasks = LoadBundledTasks(merge_tasks_dir_);
    if (!tasks) return kExitBadInput;
    std::cout << "uamp bench merge: planning the tasks once for the steps' start states\n";
    const std::string problem = planner::MakeBenchmarkSuite(first.suite, &*tasks, &results);
    if (!problem.empty()) return BadInput(problem);
    const std::vector<Job> jobs = planner::BenchmarkJobs(results);
    std::vector<std::string> names;
    for (const planner::BenchmarkProblem& p : results.problems) names.push_back(p.name);
    const int n = first.shards;
    for (std::size_t i = 0; i < shards.size(); ++i) {
      const proto::BenchmarkShard& s = shards[i];
      if (s.problems != names || s.jobs != static_cast<int>(jobs.size())) {
        return BadInput(merge_dirs_[i] +
                        ": its problems differ from the suite this uamp builds "
                        "from the same options (another version of uamp, or other bundled "
                        "tasks: --tasks)");
      }
      std::size_t expected = 0;
      for (int index = s.shard - 1; index < static_cast<int>(jobs.size()); index += n) ++expected;
      int previous = -1;
      for (const proto::BenchmarkShard::Entry& e : s.entries) {
        if (e.index <= previous || e.index >= static_cast<int>(jobs.size()) ||
            e.index % n != s.shard - 1) {
          return BadInput(merge_dirs_[i] + ": run " + std::to_string(e.index) +
                          " does not belong to shard " + std::to_string(s.shard) + "/" +
                          std::to_string(n) + " or is repeated");
        }
        previous = e.index;
        const Job& job = jobs[e.index];
        if (job.whole_task) {
          results.task_runs[job.problem][job.configuration][job.run] = e.task_run;
        } else {
          results.runs[job.problem][job.configuration][job.run] = e.run;
        }
      }
      if (s.entries.size() != expected) {
        return BadInput(merge_dirs_[i] + ": shard " + std::to_string(s.shard) + "/" +
                        std::to_string(n) + " has " + std::to_string(s.entries.size()) +
                        " runs, not " + std::to_string(expected) + " (an unfinished shard?)");
      }
      for (std::size_t p = 0; p < s.problem_time_s.size() && p < results.problem_time_s.size();
           ++p) {
        results.problem_time_s[p] += s.problem_time_s[p];
      }
      results.total_time_s += s.total_time_s;
    }
    // Where and when: the first shard's.
    const proto::BenchmarkShard& one = shards[given[1]];
    results.host = one.host;
    results.cpu = one.cpu;
    results.date = one.date;
    if (!MakeFolders(merge_out_, true) || !WriteResults(results, merge_out_, true)) {
      return kExitBadInput;
    }
    PrintSummary(results);
    std::cout << "merged " << shards.size() << " shards (" << jobs.size() << " runs) into "
              << merge_out_ << "\n";
    return kExitSuccess;
  }

  std::vector<CLI::Option*> factor_options_;
  CLI::Option* tasks_option_ = nullptr;
  planner::BenchmarkSuiteOptions options_;
  std::string out_ = "bench_results";
  int jobs_ = 1;
  std::string tasks_dir_;
  std::string endpoint_;
  std::string token_file_;
  std::string token_;
  int attempts_ = 8;
  std::string shard_;
  std::vector<planner::Task> tasks_;  ///< The bundled tasks, as loaded.
  CLI::App* merge_ = nullptr;
  std::vector<std::string> merge_dirs_;
  std::string merge_out_;
  std::string merge_tasks_dir_;
};

}  // namespace

UAMP_REGISTER_COMMAND(BenchCommand, 500)

}  // namespace uamp::cli
