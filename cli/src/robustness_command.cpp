// `uamp robustness TASK [--plan PLAN] --trials N --jobs J [--params FILE] [--param POINTER=DIST
// ...]
// [--seed S] [--out DIR] [--trial K]`: Monte-Carlo closed-loop simulations of one fixed plan, each
// trial with simulation options drawn from distributions (proto/robustness.h).

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"
#include "output_file.h"
#include "progress.h"
#include "sim_summary.h"
#include "task_input.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/robustness.h"
#include "uamp/proto/sim_json.h"
#include "uamp/proto/task.h"
#include "uamp/sim/simulate.h"

namespace uamp::cli {
namespace {

constexpr const char* kName = "uamp robustness";

std::optional<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A word for a POSIX shell: as is when it is plain, else in single quotes.
std::string ShellWord(const std::string& word) {
  const bool plain =
      !word.empty() && word.find_first_not_of(
                           "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                           "_-./=:,+@%") == std::string::npos;
  if (plain) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// The problems of an input file or option, one per line: "pointer: message", a problem with the
// whole file as "<path>: message".
void PrintProblems(const std::string& path, const std::vector<proto::Problem>& problems) {
  for (const proto::Problem& p : problems) {
    std::cerr << (p.pointer.empty() ? path + ": " + p.message : proto::FormatProblem(p)) << "\n";
  }
}

// Writes everything or fails.
bool WriteAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

std::string DurationText(double s) {
  if (!std::isfinite(s) || s < 0.0) return "?";
  const int total = static_cast<int>(std::lround(s));
  return total >= 60 ? std::to_string(total / 60) + " min " + std::to_string(total % 60) + " s"
                     : std::to_string(total) + " s";
}

class RobustnessCommand : public Command {
 public:
  CLI::App* Define(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        "robustness",
        "Monte-Carlo closed-loop simulations of one plan under sampled simulation options");
    sub->add_option("TASK", task_path_, "Task document (JSON, format uamp.task/1)")->required();
    sub->add_option(
        "--plan", plan_path_,
        "Plan of that task (uamp.plan/1); default: plan the task once (written to DIR/plan.json)");
    sub->add_option("--trials", trials_, "Number of trials (simulations)")
        ->capture_default_str()
        ->check(CLI::Range(1, proto::kMaxRobustnessTrials));
    sub->add_option("--jobs", jobs_,
                    "Worker processes simulating trials at once (the results do not depend on it)")
        ->capture_default_str()
        ->check(CLI::Range(1, 256));
    sub->add_option(
        "--params", params_path_,
        "Parameter document (uamp.robustness-params/1): distributions of simulation options "
        "by JSON Pointer into the task document");
    sub->add_option(
        "--param", param_options_,
        "POINTER=DIST: one more parameter, e.g. /simulation/delay_s='{\"uniform\": [0.01, "
        "0.03]}' or /simulation/noise=false (a JSON value that is not a distribution object is "
        "a fixed value); repeatable, after --params, replacing one of the same pointer");
    sub->add_option("--seed", seed_,
                    "Seed of the run: every trial's seeds derive from it and the trial's index")
        ->capture_default_str();
    sub->add_option("--out", out_dir_,
                    "Folder for robustness.json, robustness.md, the SVG plots and plan.json "
                    "(created if needed)")
        ->capture_default_str();
    sub->add_option(
           "--trial", trial_,
           "Re-run trial K alone (0-based, of the run that --trials, --seed and the parameters "
           "define): writes DIR/trial-K.task.json, DIR/trial-K.sim.json and DIR/trial-K.json")
        ->check(CLI::NonNegativeNumber);
    sub->add_flag(
        "--no-timing", no_timing_,
        "Leave the wall-clock \"timing\" out of robustness.json (and of trial-K.sim.json), so that "
        "the same inputs give an identical file");
    sub->footer(
        "Each trial simulates the fixed plan with the task document's simulation options, its "
        "seed\n"
        "(/simulation/seed) derived from --seed and the trial's index, and every parameter's "
        "value\n"
        "drawn and written at its pointer; with no parameters only the sensor noise's seed "
        "varies.\n"
        "Parameter documents: proto/README.md, \"Robustness\". Exits 0 when the files were "
        "written,\n"
        "1 when the plan failed or a trial's worker process died (the files are still written),\n"
        "2 on bad input (a task, plan or parameter with a problem, a sampled value the task "
        "rejects,\na plan that does not fit the task).");
    return sub;
  }

  int Run() override {
    std::optional<planner::Task> task = LoadTask(task_path_, std::cerr);
    if (!task) return kExitBadInput;
    if (trial_ && *trial_ >= trials_) {
      std::cerr << kName << ": --trial " << *trial_ << " is not one of the " << trials_
                << " trials (0 … " << trials_ - 1 << ")\n";
      return kExitBadInput;
    }
    const std::optional<proto::RobustnessParams> params = LoadParams();
    if (!params) return kExitBadInput;

    // The task document as written, and its canonical form for the members it leaves out.
    const std::optional<std::string> task_text = ReadFile(task_path_);
    const proto::JsonParseResult document =
        proto::ParseJsonText(task_text.value_or(""), proto::kMaxTaskDepth);
    const proto::JsonParseResult canonical = proto::ParseJsonText(proto::TaskToJson(*task));
    if (!document.ok() || !canonical.ok()) {
      std::cerr << task_path_ << ": cannot read the task again\n";
      return kExitBadInput;
    }

    // Every trial's task, validated before anything runs.
    proto::TaskContext context = proto::TaskFileContext(task_path_);
    context.load_model = proto::CachingModelLoader(context.data_dir);
    const int first = trial_ ? *trial_ : 0;
    const int last = trial_ ? *trial_ + 1 : trials_;
    std::vector<proto::TrialDocument> documents;
    std::vector<planner::Task> tasks;
    int bad_trials = 0;
    for (int k = first; k < last; ++k) {
      proto::TrialDocument trial =
          proto::MakeTrialDocument(*document.value, *canonical.value, *params, seed_, k);
      std::vector<proto::Problem> problems = trial.problems;
      std::optional<planner::Task> trial_task;
      if (problems.empty()) {
        proto::TaskParseResult parsed = proto::ParseTask(trial.task_json, context);
        problems = proto::TrialProblems(trial, *params, parsed.problems);
        trial_task = std::move(parsed.task);
      }
      if (!problems.empty()) {
        if (bad_trials++ == 0) PrintProblems(params_path_, problems);
        continue;
      }
      documents.push_back(std::move(trial));
      tasks.push_back(std::move(*trial_task));
    }
    if (bad_trials > 0) {
      if (bad_trials > 1) {
        std::cerr << kName << ": " << bad_trials
                  << " of the trials have problems (the first one's above)\n";
      }
      return kExitBadInput;
    }

    if (!CreateOutputFolder(out_dir_, kName, std::cerr)) return kExitBadInput;
    std::string plan_path = plan_path_;
    if (plan_path.empty()) {
      plan_path = (std::filesystem::path(out_dir_) / "plan.json").string();
      if (!PlanOnce(*task, plan_path)) return kExitBadInput;
    }
    // The trials simulate the plan as read from its file, so that a re-run with --plan gives the
    // same.
    const std::optional<planner::PlanResult> plan = LoadPlan(plan_path, std::cerr);
    if (!plan) return kExitBadInput;

    rerun_command_ = RerunCommand(plan_path);
    if (trial_) return RunOneTrial(tasks[0], documents[0], *plan);

    const auto start = std::chrono::steady_clock::now();
    const std::vector<proto::TrialOutcome> outcomes = RunTrials(tasks, documents, *plan);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // A plan that does not fit the task is bad input, as for `uamp simulate`.
    for (const proto::TrialOutcome& t : outcomes) {
      if (t.failure == "invalid") {
        std::cerr << kName << ": trial " << t.trial << ": " << t.status << ": " << t.message
                  << "\n";
        return kExitBadInput;
      }
    }

    proto::RobustnessRun run;
    run.task_name = task->name;
    run.seed = seed_;
    run.trials = trials_;
    run.params = *params;
    run.plan_status = planner::PlanStatusName(plan->status);
    for (const planner::StepPlan& step : plan->steps) run.step_actions.push_back(step.action);
    run.rerun_command = rerun_command_;
    run.wall_s = wall_s;
    run.jobs = jobs_;
    run.include_timing = !no_timing_;
    const std::filesystem::path dir(out_dir_);
    if (!WriteTextFile((dir / "robustness.json").string(), proto::RobustnessToJson(run, outcomes),
                       kName) ||
        !WriteTextFile((dir / "robustness.md").string(), proto::RobustnessMarkdown(run, outcomes),
                       kName)) {
      return kExitBadInput;
    }
    for (const auto& [name, svg] : proto::RobustnessPlots(run, outcomes)) {
      if (!WriteTextFile((dir / name).string(), svg, kName)) return kExitBadInput;
    }
    bool crashed = false;
    int successes = 0;
    for (const proto::TrialOutcome& t : outcomes) {
      successes += t.success() ? 1 : 0;
      crashed = crashed || t.status == "crashed";
    }
    const std::pair<double, double> wilson = proto::WilsonInterval95(successes, trials_);
    char line[256];
    std::snprintf(line, sizeof(line),
                  "success %d/%d = %.1f %% (Wilson 95 %%: %.1f – %.1f %%), %.1f s wall, %d job%s\n",
                  successes, trials_, 100.0 * successes / trials_, 100.0 * wilson.first,
                  100.0 * wilson.second, wall_s, jobs_, jobs_ == 1 ? "" : "s");
    std::cout << "robustness of " << task->name << ": " << line;
    std::cout
        << "wrote " << (dir / "robustness.json").string() << ", "
        << (dir / "robustness.md").string()
        << " and the plots (success.svg, position_error.svg, attitude_error.svg, ee_error.svg)\n";
    return plan->status == planner::PlanStatus::kSuccess && !crashed ? kExitSuccess : kExitFailed;
  }

 private:
  // The parameters of --params and --param, or nullopt after printing their problems.
  std::optional<proto::RobustnessParams> LoadParams() const {
    proto::RobustnessParams params;
    if (!params_path_.empty()) {
      const std::optional<std::string> text = ReadFile(params_path_);
      if (!text) {
        std::cerr << params_path_ << ": cannot read the parameter document\n";
        return std::nullopt;
      }
      proto::RobustnessParamsResult parsed = proto::ParseRobustnessParams(*text);
      if (parsed.syntax_error) {
        std::cerr << SyntaxErrorLine(params_path_, *parsed.syntax_error) << "\n";
        return std::nullopt;
      }
      if (!parsed.ok()) {
        PrintProblems(params_path_, parsed.problems);
        return std::nullopt;
      }
      params = std::move(*parsed.params);
    }
    bool ok = true;
    for (const std::string& option : param_options_) {
      if (const std::optional<proto::Problem> problem =
              proto::AddParameterOption(option, &params)) {
        std::cerr << proto::FormatProblem(*problem) << "\n";
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
    return params;
  }

  bool PlanOnce(const planner::Task& task, const std::string& path) const {
    planner::PlanningContext context;
    const planner::PlanResult plan = [&] {
      Progress progress("planning " + task.name);
      context.on_step = [&progress](int step, int total, const planner::StepPlan& done) {
        progress.Set("step " + std::to_string(step + 1) + "/" + std::to_string(total) + " " +
                     done.action + ": " + planner::PlanStatusName(done.status));
      };
      return planner::PlanTask(task, context);
    }();
    if (plan.status != planner::PlanStatus::kSuccess) {
      std::cerr << kName << ": warning: the plan failed (" << planner::PlanStatusName(plan.status)
                << ": " << plan.message
                << "); every trial simulates the steps before the failure\n";
    }
    return WriteTextFile(path, proto::PlanToJson(plan, task.name), kName);
  }

  std::string RerunCommand(const std::string& plan_path) const {
    std::string command = "uamp robustness " + ShellWord(task_path_) + " --plan " +
                          ShellWord(plan_path) + " --trials " + std::to_string(trials_) +
                          " --seed " + std::to_string(seed_);
    if (!params_path_.empty()) command += " --params " + ShellWord(params_path_);
    for (const std::string& option : param_options_) command += " --param " + ShellWord(option);
    return command + " --out " + ShellWord(out_dir_) + " --trial ";
  }

  static proto::TrialOutcome Simulate(const planner::Task& task,
                                      const proto::TrialDocument& document,
                                      const planner::PlanResult& plan,
                                      sim::SimulationResult* result = nullptr) {
    sim::SimulationResult simulated = sim::Simulate(task, plan);
    proto::TrialOutcome outcome = proto::TrialOutcomeFromSimulation(task, document, simulated);
    if (result != nullptr) *result = std::move(simulated);
    return outcome;
  }

  int RunOneTrial(const planner::Task& task, const proto::TrialDocument& document,
                  const planner::PlanResult& plan) const {
    sim::SimulationResult result;
    const proto::TrialOutcome outcome = Simulate(task, document, plan, &result);
    if (outcome.failure == "invalid") {
      std::cerr << kName << ": " << outcome.status << ": " << outcome.message << "\n";
      return kExitBadInput;
    }
    const std::filesystem::path dir(out_dir_);
    const std::string stem = "trial-" + std::to_string(document.trial);
    proto::SimulationJsonOptions options;
    options.include_timing = !no_timing_;
    if (!WriteTextFile((dir / (stem + ".task.json")).string(), document.task_json + "\n", kName) ||
        !WriteTextFile((dir / (stem + ".sim.json")).string(),
                       proto::SimulationToJson(result, task.name, options), kName) ||
        !WriteTextFile((dir / (stem + ".json")).string(), proto::TrialOutcomeToJson(outcome) + "\n",
                       kName)) {
      return kExitBadInput;
    }
    std::cout << "trial " << document.trial << " (seed " << document.seed << ")";
    for (const auto& [pointer, value] : document.sampled)
      std::cout << " " << pointer << "=" << value;
    std::cout << "\n";
    PrintSimulationSummary(result, std::cout);
    std::cout << "wrote " << (dir / (stem + ".task.json")).string() << ", "
              << (dir / (stem + ".sim.json")).string() << ", " << (dir / (stem + ".json")).string()
              << "\n";
    return outcome.success() ? kExitSuccess : kExitFailed;
  }

  // Every trial, in J worker processes (J = 1: in this process); outcomes in trial order.
  std::vector<proto::TrialOutcome> RunTrials(const std::vector<planner::Task>& tasks,
                                             const std::vector<proto::TrialDocument>& documents,
                                             const planner::PlanResult& plan) const {
    const int n = static_cast<int>(tasks.size());
    std::vector<std::optional<proto::TrialOutcome>> outcomes(n);
    int done = 0, failed = 0;
    const int jobs = std::min(jobs_, n);
    // Workers are forked before the progress line's thread exists.
    struct Worker {
      int index = 0;  // Simulates trials index, index + jobs, ...
      pid_t pid = -1;
      int fd = -1;
      std::string buffer;
    };
    std::vector<Worker> workers;
    if (jobs > 1) {
      std::cout.flush();
      std::cerr.flush();
      for (int j = 0; j < jobs; ++j) {
        int fds[2];
        if (::pipe(fds) != 0) break;
        const pid_t pid = ::fork();
        if (pid < 0) {
          ::close(fds[0]);
          ::close(fds[1]);
          break;
        }
        if (pid == 0) {
          ::close(fds[0]);
          for (const Worker& w : workers) ::close(w.fd);
          // Trials j, j + J, j + 2J, ...: each one's outcome is one line.
          for (int k = j; k < n; k += jobs) {
            if (!WriteAll(
                    fds[1],
                    proto::TrialOutcomeToJson(Simulate(tasks[k], documents[k], plan)) + "\n")) {
              _exit(3);
            }
          }
          ::close(fds[1]);
          _exit(0);
        }
        ::close(fds[1]);
        workers.push_back({j, pid, fds[0], {}});
      }
    }
    Progress progress("robustness");
    progress.Set("trial 0/" + std::to_string(n));
    const auto start = std::chrono::steady_clock::now();
    auto record = [&](proto::TrialOutcome outcome) {
      const int index = outcome.trial - documents.front().trial;
      if (index < 0 || index >= n || outcomes[index]) return;
      failed += outcome.success() ? 0 : 1;
      outcomes[index] = std::move(outcome);
      ++done;
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      constexpr int kBar = 20;
      const int filled = done * kBar / n;
      progress.Set("[" + std::string(filled, '#') + std::string(kBar - filled, '.') + "] trial " +
                   std::to_string(done) + "/" + std::to_string(n) + ", " + std::to_string(failed) +
                   " failed, ETA " + DurationText(elapsed / done * (n - done)));
    };
    if (workers.empty()) {
      for (int k = 0; k < n; ++k) record(Simulate(tasks[k], documents[k], plan));
    } else {
      // Each worker's lines until its pipe closes.
      std::vector<bool> open(workers.size(), true);
      for (;;) {
        std::vector<pollfd> fds;
        std::vector<std::size_t> which;
        for (std::size_t i = 0; i < workers.size(); ++i) {
          if (!open[i]) continue;
          fds.push_back({workers[i].fd, POLLIN, 0});
          which.push_back(i);
        }
        if (fds.empty()) break;
        if (::poll(fds.data(), fds.size(), -1) < 0) {
          if (errno == EINTR) continue;
          break;
        }
        for (std::size_t f = 0; f < fds.size(); ++f) {
          if (fds[f].revents == 0) continue;
          Worker& w = workers[which[f]];
          char chunk[65536];
          const ssize_t got = ::read(w.fd, chunk, sizeof chunk);
          if (got < 0 && errno == EINTR) continue;
          if (got <= 0) {
            ::close(w.fd);
            open[which[f]] = false;
            continue;
          }
          w.buffer.append(chunk, static_cast<std::size_t>(got));
          std::size_t newline;
          while ((newline = w.buffer.find('\n')) != std::string::npos) {
            const std::string line = w.buffer.substr(0, newline);
            w.buffer.erase(0, newline + 1);
            try {
              record(proto::TrialOutcomeFromJson(line));
            } catch (const std::invalid_argument&) {
              // A garbled line: its trial counts as crashed below.
            }
          }
        }
      }
      // What a worker did not send: it died.
      for (Worker& w : workers) {
        int status = 0;
        while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
        }
        const std::string why =
            WIFSIGNALED(status)
                ? std::string("the worker process died: signal ") +
                      std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")"
                : "the worker process exited with status " +
                      std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1);
        for (int k = w.index; k < n; k += jobs) {
          if (!outcomes[k]) record(proto::CrashedTrial(documents[k], why));
        }
      }
    }
    std::vector<proto::TrialOutcome> ordered;
    for (std::optional<proto::TrialOutcome>& o : outcomes) {
      // A trial of a worker that could not be started (pipe or fork failed).
      ordered.push_back(o ? std::move(*o)
                          : proto::CrashedTrial(documents[ordered.size()],
                                                "its worker process could not be started"));
    }
    return ordered;
  }

  std::string task_path_;
  std::string plan_path_;
  std::string params_path_;
  std::vector<std::string> param_options_;
  int trials_ = 100;
  int jobs_ = 1;
  std::uint32_t seed_ = 0;
  std::string out_dir_ = "uamp-robustness";
  std::optional<int> trial_;
  bool no_timing_ = false;
  std::string rerun_command_;
};

}  // namespace

UAMP_REGISTER_COMMAND(RobustnessCommand, 320)

}  // namespace uamp::cli
