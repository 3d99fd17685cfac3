// `uamp bench [--suite paper|clutter|full] [--runs N] [--seed S] [--out DIR]`: planner-quality
// benchmarks (uamp/bench/benchmark.h) written as OMPL logs, summaries and plots
// (proto/benchmark_report.h). Every run is a child process, so that a crash of one configuration
// is a crashed run and OMPL's process-global RNG starts from the run's seed.

#include <signal.h>
#include <sys/resource.h>
#include <sys/select.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "command.h"
#include "output_file.h"
#include "task_input.h"
#include "uamp/bench/benchmark.h"
#include "uamp/planner/sampling.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/benchmark_report.h"
#include "uamp/proto/paths.h"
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

constexpr const char* kBundledTasks[] = {"cabinet", "drawer", "bulb"};
constexpr int kVariantsPerTask = 2;
constexpr std::size_t kMaxMessage = 4000;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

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


// A bundled task planned whole with `configuration` (and the task's own sampling budget) and
// flown in the closed-loop simulation (noise and delay as the task says, its simulation seeded
// with `seed` as well).
TaskRun RunWholeTask(const planner::Task& task, const BenchmarkConfiguration& configuration,
                     std::uint32_t seed) {
  TaskRun run;
  planner::TaskRunNumbers& n = run.numbers;
  const std::clock_t cpu_start = std::clock();
  try {
    // The task's own sampling budget, as `uamp plan` would use it.
    planner::Task configured = planner::ConfigureTaskRun(task, configuration, seed, 0.0);
    configured.simulation.seed = seed;
    planner::ReseedOmpl(seed);
    const planner::PlanResult plan = planner::PlanTask(configured);
    n.planned = plan.status == planner::PlanStatus::kSuccess;
    n.planning_time_s = plan.planning_time_s;
    n.steps = static_cast<int>(plan.steps.size());
    run.status = planner::PlanStatusName(plan.status);
    if (!n.planned) {
      run.message = plan.message;
    } else {
      n.duration_s = plan.duration_s;
      n.path_length = 0.0;
      for (const planner::StepPlan& step : plan.steps) n.path_length += step.metrics.path_length;
      const sim::SimulationResult sim = sim::Simulate(configured, plan);
      run.status = sim::SimulationStatusName(sim.status);
      n.simulated = sim.status == sim::SimulationStatus::kSuccess ||
                    sim.status == sim::SimulationStatus::kStepFailed;
      n.physical_success = sim.status == sim::SimulationStatus::kSuccess;
      if (!n.physical_success) run.message = sim.message;
      if (n.simulated) {
        n.position_rmse_m = sim.tracking.position_rmse_m;
        n.attitude_rmse_rad = sim.tracking.attitude_rmse_rad;
        n.worst_step_position_rmse_m = 0.0;
        n.worst_step_attitude_rmse_rad = 0.0;
        for (const sim::StepSimulation& step : sim.steps) {
          n.steps_succeeded += step.success ? 1 : 0;
          n.worst_step_position_rmse_m =
              std::max(n.worst_step_position_rmse_m, step.tracking.position_rmse_m);
          n.worst_step_attitude_rmse_rad =
              std::max(n.worst_step_attitude_rmse_rad, step.tracking.attitude_rmse_rad);
        }
        n.real_time_factor = sim.real_time_factor;
      }
    }
  } catch (const std::exception& e) {
    n.crashed = true;
    run.status = "crash";
    run.message = std::string("exception: ") + e.what();
  }
  n.cpu_time_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return run;
}

struct Job {
  bool whole_task = false;  ///< A whole-task closed-loop run (problem = task index) or a step run.
  int problem = 0;
  int configuration = 0;
  int run = 0;
};

struct Child {
  pid_t pid = -1;
  int fd = -1;
  Job job;
  Clock::time_point started;
  std::string bytes;
};

// The seed of whole-task run `run` of task `task`: distinct from every step run's.
std::uint32_t TaskRunSeed(std::uint32_t suite_seed, int task, int run) {
  return planner::RunSeed(suite_seed, 100000 + task, run);
}

class Runner {
 public:
  Runner(BenchmarkResults* results, const std::vector<planner::Task>* tasks, int jobs,
         double kill_after_s)
      : results_(results), tasks_(tasks), jobs_(jobs), kill_after_s_(kill_after_s) {}

  void set_kill_after(double seconds) { kill_after_s_ = seconds; }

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
        const TaskRun run = RunWholeTask(
            (*tasks_)[job.problem], results_->task_configurations[job.configuration],
            TaskRunSeed(results_->seed, job.problem, job.run));
        WriteAll(fds[1], &run.numbers, sizeof run.numbers);
        WriteString(fds[1], run.status);
        WriteString(fds[1], run.message);
      } else {
        const BenchmarkProblem& problem = results_->problems[job.problem];
        const BenchmarkRun run = planner::RunBenchmark(
            problem, results_->configurations[job.configuration],
            planner::RunSeed(results_->seed, job.problem, job.run), results_->sampling_time_s);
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
          if (Since(child.started) > kill_after_s_) kill(child.pid, SIGKILL);
          ++i;
          continue;
        }
        Drain(&child);
        close(child.fd);
        const Job job = child.job;
        const std::string bytes = std::move(child.bytes);
        const double t = Since(child.started);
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
                      WTERMSIG(status) == SIGKILL && t > kill_after_s_
                          ? "killed after " + std::to_string(static_cast<int>(t)) + " s"
                          : std::string("crashed: signal ") + std::to_string(WTERMSIG(status)) +
                                " (" + strsignal(WTERMSIG(status)) + ")",
                      t);
        } else {
          RecordCrash(job, "the run's process exited with status " +
                               std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1), t);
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
  double kill_after_s_;
  std::vector<Child> children_;
  int done_ = 0;
};

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

class BenchCommand : public Command {
 public:
  CLI::App* Define(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand("bench", "Planner-quality benchmarks (OMPL logs, summary, plots)");
    sub->add_option("--suite", suite_, "paper: every step of the bundled tasks; clutter: free "
                                       "flights through walls and pillars; full: both plus "
                                       "randomised task variants")
        ->check(CLI::IsMember({"paper", "clutter", "full"}))
        ->capture_default_str();
    sub->add_option("--runs", runs_, "Runs per configuration and problem")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    sub->add_option("--seed", seed_, "Seed of the problems and the runs")->capture_default_str();
    sub->add_option("--out", out_, "Output folder")->capture_default_str();
    sub->add_option("--time", time_s_, "OMPL time budget per sampled segment [s]")
        ->check(CLI::Range(0.01, 60.0))
        ->capture_default_str();
    sub->add_option("--jobs", jobs_, "Runs at once (each in its own process)")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    factor_options_ = {
        sub->add_option("--samplers", samplers_, "Comma-separated samplers")->capture_default_str(),
        sub->add_option("--refinements", refinements_, "Comma-separated: simplifier, nlopt")
            ->capture_default_str(),
        sub->add_option("--models", models_, "Comma-separated: vkc, decoupled")
            ->capture_default_str()};
    sub->add_option("--max-problems", max_problems_, "Keep only the first N problems (0: all)")
        ->check(CLI::Range(0, 100000));
    sub->add_option("--tasks", tasks_dir_, "Folder of the bundled tasks (default: <data>/examples)");
    sub->add_option("--task-runs", task_runs_,
                    "Whole-task closed-loop runs per bundled task and configuration (paper and "
                    "full suites; default: as --runs; 0: none)")
        ->check(CLI::Range(0, 1000));
    sub->footer(
        "The paper suite runs every sampler with the simplifier and NLopt after RRTConnect and\n"
        "BIT* (14 configurations); --samplers/--refinements/--models run their cross product.\n"
        "The paper and full suites then plan each bundled task whole and fly it in the closed-loop\n"
        "simulation (RRTConnect with the simplifier and with NLopt, every model, the task's own\n"
        "sampling budget), --task-runs\n"
        "times: planning success, physical success, tracking RMSE.\n"
        "Writes DIR/logs/<problem>.log (OMPL benchmark logs: ompl_benchmark_statistics\n"
        "DIR/logs/*.log -d DIR/bench.db makes a Planner Arena database), DIR/summary.json,\n"
        "DIR/summary.md and DIR/plots/*.svg. Exits 0 when the suite ran (whatever the runs'\n"
        "outcomes), 2 on bad input.");
    return sub;
  }

  int Run() override {
    const Clock::time_point start = Clock::now();
    BenchmarkResults results;
    results.suite = suite_;
    results.seed = seed_;
    results.runs_per_configuration = runs_;
    results.sampling_time_s = time_s_;
    results.host = HostName();
    results.cpu = CpuDescription();
    results.date = UtcNow();
    results.command = "uamp bench --suite " + suite_ + " --runs " + std::to_string(runs_) +
                      " --seed " + std::to_string(seed_) + " --time " + std::to_string(time_s_) +
                      " --jobs " + std::to_string(jobs_) +
                      (max_problems_ > 0 ? " --max-problems " + std::to_string(max_problems_) : "") +
                      (task_runs_ >= 0 ? " --task-runs " + std::to_string(task_runs_) : "");
    if (!MakeConfigurations(&results) || !MakeProblems(&results)) return kExitBadInput;

    std::error_code ec;
    fs::create_directories(fs::path(out_) / "logs", ec);
    fs::create_directories(fs::path(out_) / "plots", ec);
    if (ec) {
      std::cerr << "uamp bench: cannot create " << out_ << ": " << ec.message() << "\n";
      return kExitBadInput;
    }

    const int problems = static_cast<int>(results.problems.size());
    const int configurations = static_cast<int>(results.configurations.size());
    results.runs.assign(problems, std::vector<std::vector<BenchmarkRun>>(
                                      configurations, std::vector<BenchmarkRun>(runs_)));
    results.problem_time_s.assign(problems, 0.0);
    const int task_runs = suite_ == "clutter" ? 0 : (task_runs_ >= 0 ? task_runs_ : runs_);
    if (task_runs > 0) MakeTaskConfigurations(&results, task_runs);
    const int whole = static_cast<int>(results.task_names.size() * results.task_configurations.size()) *
                      task_runs;
    const int total = problems * configurations * runs_ + whole;
    std::cout << "uamp bench: " << problems << " problems × " << configurations
              << " configurations × " << runs_ << " runs";
    if (whole > 0) {
      std::cout << " + " << results.task_names.size() << " whole tasks × "
                << results.task_configurations.size() << " configurations × " << task_runs
                << " closed-loop runs";
    }
    std::cout << " = " << total << " runs\n";

    const bool terminal = isatty(STDERR_FILENO) != 0;
    // A run that takes far longer than its budget allows is stuck: its process is killed.
    Runner runner(&results, &tasks_, jobs_, 60.0 + 40.0 * time_s_);
    const Clock::time_point runs_start = Clock::now();
    std::vector<int> remaining(problems, configurations * runs_);
    std::vector<Clock::time_point> problem_start(problems, Clock::now());
    runner.on_done = [&](const Job& job) {
      if (job.whole_task) {
        if (terminal) Progress(runner.done(), total, Since(runs_start), results, job);
        return;
      }
      if (--remaining[job.problem] == 0) {
        results.problem_time_s[job.problem] = Since(problem_start[job.problem]);
        WriteProblemLog(results, job.problem);
      }
      if (terminal) Progress(runner.done(), total, Since(runs_start), results, job);
    };
    for (int p = 0; p < problems; ++p) {
      problem_start[p] = Clock::now();
      for (int r = 0; r < runs_; ++r) {
        for (int c = 0; c < configurations; ++c) runner.Start(Job{false, p, c, r});
      }
    }
    // Whole tasks: planning plus simulation (tens of seconds of flight) per run.
    runner.set_kill_after(300.0 + 100.0 * time_s_);
    for (int t = 0; t < static_cast<int>(results.task_names.size()); ++t) {
      for (int r = 0; r < task_runs; ++r) {
        for (int c = 0; c < static_cast<int>(results.task_configurations.size()); ++c) {
          runner.Start(Job{true, t, c, r});
        }
      }
    }
    runner.Finish();
    if (terminal) std::fprintf(stderr, "\n");
    results.total_time_s = Since(start);

    bool ok = Write(fs::path(out_) / "summary.json", proto::BenchmarkSummaryJson(results)) &&
              Write(fs::path(out_) / "summary.md", proto::BenchmarkSummaryMarkdown(results));
    for (const auto& [name, svg] : proto::BenchmarkPlots(results)) {
      ok = Write(fs::path(out_) / "plots" / name, svg) && ok;
    }
    if (!ok) return kExitBadInput;
    PrintSummary(results);
    std::cout << "results in " << out_ << " (" << Duration(results.total_time_s) << ")\n";
    return kExitSuccess;
  }

 private:
  bool MakeConfigurations(BenchmarkResults* results) {
    const std::vector<std::string> samplers = Split(samplers_);
    const std::vector<std::string> refinements = Split(refinements_);
    const std::vector<std::string> models = Split(models_);
    for (const std::string& s : samplers) {
      if (!planner::IsSamplerName(s)) {
        std::cerr << "uamp bench: unknown sampler '" << s << "'\n";
        return false;
      }
    }
    for (const std::string& r : refinements) {
      if (r != "simplifier" && r != "nlopt") {
        std::cerr << "uamp bench: unknown refinement '" << r << "' (simplifier, nlopt)\n";
        return false;
      }
    }
    for (const std::string& m : models) {
      if (m != "vkc" && m != "decoupled") {
        std::cerr << "uamp bench: unknown model '" << m << "' (vkc, decoupled)\n";
        return false;
      }
    }
    if (samplers.empty() || refinements.empty() || models.empty()) {
      std::cerr << "uamp bench: no configuration to run\n";
      return false;
    }
    bool explicit_factors = false;
    for (const CLI::Option* option : factor_options_) explicit_factors |= option->count() > 0;
    if (suite_ == "paper" && !explicit_factors) {
      // The paper suite's documented subset, so that --runs 20 fits in 30 minutes on 2 cores:
      // every sampler with OMPL's simplifier, NLopt after RRTConnect and BIT* only, both models.
      for (const std::string& model : models) {
        for (const std::string& sampler : samplers) {
          results->configurations.push_back({sampler, "simplifier", model});
          if (sampler == "RRTConnect" || sampler == "BITstar") {
            results->configurations.push_back({sampler, "nlopt", model});
          }
        }
      }
      return true;
    }
    results->configurations = planner::BenchmarkConfigurations(samplers, refinements, models);
    return true;
  }

  // RRTConnect with the simplifier and with NLopt, for every model asked for.
  void MakeTaskConfigurations(BenchmarkResults* results, int task_runs) const {
    for (const std::string& model : Split(models_)) {
      for (const char* refinement : {"simplifier", "nlopt"}) {
        results->task_configurations.push_back({"RRTConnect", refinement, model});
      }
    }
    for (const planner::Task& task : tasks_) results->task_names.push_back(task.name);
    results->task_runs.assign(
        tasks_.size(), std::vector<std::vector<TaskRun>>(results->task_configurations.size(),
                                                         std::vector<TaskRun>(task_runs)));
  }

  bool MakeProblems(BenchmarkResults* results) {
    const std::string dir = tasks_dir_.empty() ? proto::DataDir() + "/examples" : tasks_dir_;
    std::vector<planner::Task>& tasks = tasks_;
    for (const char* name : kBundledTasks) {
      const std::string path = dir + "/" + name + ".json";
      std::optional<planner::Task> task = LoadTask(path, std::cerr);
      if (!task) {
        std::cerr << "uamp bench: cannot load the bundled task " << path << "\n";
        return false;
      }
      task->planner.seed = seed_;
      tasks.push_back(std::move(*task));
    }
    std::cout << "uamp bench: planning the tasks once for the steps' start states\n";
    auto add = [&](const planner::Task& task, const std::string& name, const std::string& family) {
      if (Full(*results)) return;
      std::string note;
      for (BenchmarkProblem& p : planner::StepProblems(task, name, family, &note)) {
        results->problems.push_back(std::move(p));
      }
      if (!note.empty()) results->notes.push_back(note);
    };
    if (suite_ == "paper" || suite_ == "full") {
      for (const planner::Task& task : tasks) add(task, task.name, "task");
    }
    if (suite_ == "full") {
      for (std::size_t t = 0; t < tasks.size(); ++t) {
        for (int v = 0; v < kVariantsPerTask; ++v) {
          std::string description;
          planner::Task variant = planner::PerturbTask(
              tasks[t], planner::RunSeed(seed_, 1000 + static_cast<int>(t), v), {}, &description);
          const std::string name = tasks[t].name + "~" + std::to_string(v);
          const std::size_t first = results->problems.size();
          add(variant, name, "variant");
          for (std::size_t p = first; p < results->problems.size(); ++p) {
            results->problems[p].description += ": " + description;
          }
        }
      }
    }
    if (suite_ == "clutter" || suite_ == "full") AddClutter(tasks.front().robot, results);
    if (max_problems_ > 0 && static_cast<int>(results->problems.size()) > max_problems_) {
      results->problems.resize(max_problems_);
    }
    if (results->problems.empty()) {
      std::cerr << "uamp bench: the suite has no problems\n";
      return false;
    }
    return true;
  }

  // With --max-problems, the suite stops growing (and planning tasks) once it has enough.
  bool Full(const BenchmarkResults& results) const {
    return max_problems_ > 0 && static_cast<int>(results.problems.size()) >= max_problems_;
  }

  void AddClutter(const planner::RobotSpec& robot, BenchmarkResults* results) {
    std::vector<planner::Task> flights;
    flights.push_back(planner::FreeFlightTask(robot, planner::WindowScene(), {-1.5, -0.5, 1.0},
                                              {1.5, -0.5, 1.0}, "window"));
    flights.push_back(planner::FreeFlightTask(robot, planner::GroveScene(), {-1.5, 0.0, 1.0},
                                              {1.5, 0.0, 1.0}, "grove"));
    std::vector<std::string> descriptions = {
        "a wall at x = 0 with a 0.9 m window centred at y = 1.0, z = 1.05; from (−1.5, −0.5, 1) "
        "to (1.5, −0.5, 1)",
        "7 pillars (r = 0.1 m) in staggered rows; from (−1.5, 0, 1) to (1.5, 0, 1)"};
    // Randomised: a window anywhere in the wall, and groves of 7 pillars at least 0.75 m apart.
    for (int k = 0; k < 2; ++k) {
      std::mt19937 rng(planner::RunSeed(seed_, 2000, k));
      std::uniform_real_distribution<double> u(0.0, 1.0);
      const double wy = -1.0 + 2.0 * u(rng);
      const double wz = 0.9 + 0.5 * u(rng);
      const double y0 = -1.0 + 2.0 * u(rng);
      const double y1 = -1.0 + 2.0 * u(rng);
      flights.push_back(planner::FreeFlightTask(robot, planner::WindowScene(wy, wz), {-1.5, y0, 1.0},
                                                {1.5, y1, 1.0}, "window~" + std::to_string(k)));
      char text[200];
      std::snprintf(text, sizeof text,
                    "random window centred at y = %.3f, z = %.3f; from (−1.5, %.3f, 1) to (1.5, "
                    "%.3f, 1)",
                    wy, wz, y0, y1);
      descriptions.push_back(text);
      std::vector<Eigen::Vector2d> pillars;
      for (int attempt = 0; attempt < 1000 && pillars.size() < 7; ++attempt) {
        const Eigen::Vector2d p(-0.8 + 1.6 * u(rng), -1.0 + 2.0 * u(rng));
        bool clear = true;
        for (const Eigen::Vector2d& q : pillars) clear = clear && (p - q).norm() >= 0.75;
        if (clear) pillars.push_back(p);
      }
      flights.push_back(planner::FreeFlightTask(robot, planner::PillarGrove(pillars),
                                                {-1.5, 0.0, 1.0}, {1.5, 0.0, 1.0},
                                                "grove~" + std::to_string(k)));
      std::string where = "random grove of " + std::to_string(pillars.size()) + " pillars at";
      for (const Eigen::Vector2d& p : pillars) {
        std::snprintf(text, sizeof text, " (%.2f, %.2f)", p.x(), p.y());
        where += text;
      }
      descriptions.push_back(where + "; from (−1.5, 0, 1) to (1.5, 0, 1)");
    }
    for (std::size_t i = 0; i < flights.size() && !Full(*results); ++i) {
      flights[i].planner.seed = seed_;
      std::string note;
      std::vector<BenchmarkProblem> problems =
          planner::StepProblems(flights[i], "clutter", "clutter", &note);
      if (!note.empty()) results->notes.push_back(note);
      for (BenchmarkProblem& p : problems) {
        p.name = "clutter/" + flights[i].name;
        p.description = descriptions[i];
        results->problems.push_back(std::move(p));
      }
    }
  }

  void WriteProblemLog(const BenchmarkResults& results, int p) const {
    const fs::path path = fs::path(out_) / "logs" / proto::BenchmarkLogFileName(results.problems[p]);
    Write(path, proto::OmplBenchmarkLog(results, p));
  }

  // Writes a result file whole or not at all (output_file.h); false, said on stderr, when it cannot.
  static bool Write(const fs::path& path, const std::string& text) {
    const std::optional<std::string> error = WriteFileAtomically(path.string(), text);
    if (error) std::cerr << "uamp bench: cannot write " << *error << "\n";
    return !error;
  }

  static void Progress(int done, int total, double elapsed, const BenchmarkResults& results,
                       const Job& job) {
    const std::string what =
        job.whole_task ? results.task_names[job.problem] + " (whole, closed loop)"
                       : results.problems[job.problem].name;
    const std::string configuration =
        job.whole_task ? results.task_configurations[job.configuration].Name()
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

  static void PrintSummary(const BenchmarkResults& results) {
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

  std::vector<CLI::Option*> factor_options_;
  std::string suite_ = "paper";
  int runs_ = 20;
  std::uint32_t seed_ = 1;
  std::string out_ = "bench_results";
  double time_s_ = 0.5;
  int jobs_ = 1;
  std::string samplers_ = "RRTConnect,RRTstar,BITstar,PRM,KPIECE1";
  std::string refinements_ = "simplifier,nlopt";
  std::string models_ = "vkc,decoupled";
  int max_problems_ = 0;
  int task_runs_ = -1;
  std::string tasks_dir_;
  std::vector<planner::Task> tasks_;  ///< The bundled tasks, as loaded.
};

}  // namespace

UAMP_REGISTER_COMMAND(BenchCommand, 500)

}  // namespace uamp::cli
