#include "uamp/bench/suite.h"

#include <cstdio>
#include <random>
#include <sstream>

#include "uamp/planner/ompl_seeds.h"
#include "uamp/planner/sampling.h"

namespace uamp::planner {
namespace {

constexpr int kVariantsPerTask = 2;

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string MakeConfigurations(const BenchmarkSuiteOptions& options, BenchmarkResults* results) {
  const std::vector<std::string> samplers = Split(options.samplers);
  const std::vector<std::string> refinements = Split(options.refinements);
  const std::vector<std::string> models = Split(options.models);
  for (const std::string& s : samplers) {
    if (!IsSamplerName(s)) return "unknown sampler '" + s + "'";
  }
  for (const std::string& r : refinements) {
    if (r != "simplifier" && r != "nlopt") {
      return "unknown refinement '" + r + "' (simplifier, nlopt)";
    }
  }
  for (const std::string& m : models) {
    if (m != "vkc" && m != "decoupled") return "unknown model '" + m + "' (vkc, decoupled)";
  }
  if (samplers.empty() || refinements.empty() || models.empty()) {
    return "no configuration to run";
  }
  if (options.suite == "paper" && !options.explicit_factors) {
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
    return "";
  }
  results->configurations = BenchmarkConfigurations(samplers, refinements, models);
  return "";
}

// Builds the problems of a suite; stops growing (and planning tasks) once it has
// `max_problems`.
class ProblemMaker {
 public:
  ProblemMaker(const BenchmarkSuiteOptions& options, BenchmarkResults* results)
      : options_(options), results_(results) {}

  bool Full() const {
    return options_.max_problems > 0 &&
           static_cast<int>(results_->problems.size()) >= options_.max_problems;
  }

  // The problems of `task`'s steps (planned once, on this thread's own OMPL seed stream).
  std::vector<BenchmarkProblem> Steps(const Task& task, const std::string& name,
                                      const std::string& family) {
    std::string note;
    std::vector<BenchmarkProblem> problems;
    {
      const ThreadOmplSeeds seeds(task.planner.seed);
      problems = StepProblems(task, name, family, &note);
    }
    if (!note.empty()) results_->notes.push_back(note);
    return problems;
  }

  void Add(const Task& task, const std::string& name, const std::string& family) {
    if (Full()) return;
    for (BenchmarkProblem& p : Steps(task, name, family))
      results_->problems.push_back(std::move(p));
  }

  void AddClutter(const RobotSpec& robot) {
    const std::uint32_t seed = options_.seed;
    std::vector<Task> flights;
    flights.push_back(
        FreeFlightTask(robot, WindowScene(), {-1.5, -0.5, 1.0}, {1.5, -0.5, 1.0}, "window"));
    flights.push_back(
        FreeFlightTask(robot, GroveScene(), {-1.5, 0.0, 1.0}, {1.5, 0.0, 1.0}, "grove"));
    std::vector<std::string> descriptions = {
        "a wall at x = 0 with a 0.9 m window centred at y = 1.0, z = 1.05; from (−1.5, −0.5, 1) "
        "to (1.5, −0.5, 1)",
        "7 pillars (r = 0.1 m) in staggered rows; from (−1.5, 0, 1) to (1.5, 0, 1)"};
    // Randomised: a window anywhere in the wall, and groves of 7 pillars at least 0.75 m apart.
    for (int k = 0; k < 2; ++k) {
      std::mt19937 rng(RunSeed(seed, 2000, k));
      std::uniform_real_distribution<double> u(0.0, 1.0);
      const double wy = -1.0 + 2.0 * u(rng);
      const double wz = 0.9 + 0.5 * u(rng);
      const double y0 = -1.0 + 2.0 * u(rng);
      const double y1 = -1.0 + 2.0 * u(rng);
      flights.push_back(FreeFlightTask(robot, WindowScene(wy, wz), {-1.5, y0, 1.0}, {1.5, y1, 1.0},
                                       "window~" + std::to_string(k)));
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
      flights.push_back(FreeFlightTask(robot, PillarGrove(pillars), {-1.5, 0.0, 1.0},
                                       {1.5, 0.0, 1.0}, "grove~" + std::to_string(k)));
      std::string where = "random grove of " + std::to_string(pillars.size()) + " pillars at";
      for (const Eigen::Vector2d& p : pillars) {
        std::snprintf(text, sizeof text, " (%.2f, %.2f)", p.x(), p.y());
        where += text;
      }
      descriptions.push_back(where + "; from (−1.5, 0, 1) to (1.5, 0, 1)");
    }
    for (std::size_t i = 0; i < flights.size() && !Full(); ++i) {
      flights[i].planner.seed = seed;
      for (BenchmarkProblem& p : Steps(flights[i], "clutter", "clutter")) {
        p.name = "clutter/" + flights[i].name;
        p.description = descriptions[i];
        results_->problems.push_back(std::move(p));
      }
    }
  }

 private:
  const BenchmarkSuiteOptions& options_;
  BenchmarkResults* results_;
};

}  // namespace

std::string BenchmarkSuiteCommand(const BenchmarkSuiteOptions& o) {
  char time[32];
  std::snprintf(time, sizeof time, "%g", o.sampling_time_s);
  std::string command = "uamp bench --suite " + o.suite + " --runs " + std::to_string(o.runs) +
                        " --seed " + std::to_string(o.seed) + " --time " + time;
  if (o.explicit_factors) {
    command +=
        " --samplers " + o.samplers + " --refinements " + o.refinements + " --models " + o.models;
  }
  if (o.max_problems > 0) command += " --max-problems " + std::to_string(o.max_problems);
  if (o.task_runs >= 0) command += " --task-runs " + std::to_string(o.task_runs);
  return command;
}

std::string MakeBenchmarkSuite(const BenchmarkSuiteOptions& options, std::vector<Task>* tasks,
                               BenchmarkResults* results) {
  results->suite = options.suite;
  results->seed = options.seed;
  results->runs_per_configuration = options.runs;
  results->sampling_time_s = options.sampling_time_s;
  results->command = BenchmarkSuiteCommand(options);
  const std::string error = MakeConfigurations(options, results);
  if (!error.empty()) return error;
  if (tasks->empty()) return "no bundled task";
  for (Task& task : *tasks) task.planner.seed = options.seed;

  ProblemMaker maker(options, results);
  if (options.suite == "paper" || options.suite == "full") {
    for (const Task& task : *tasks) maker.Add(task, task.name, "task");
  }
  if (options.suite == "full") {
    for (std::size_t t = 0; t < tasks->size(); ++t) {
      for (int v = 0; v < kVariantsPerTask; ++v) {
        std::string description;
        const Task variant = PerturbTask(
            (*tasks)[t], RunSeed(options.seed, 1000 + static_cast<int>(t), v), {}, &description);
        const std::string name = (*tasks)[t].name + "~" + std::to_string(v);
        const std::size_t first = results->problems.size();
        maker.Add(variant, name, "variant");
        for (std::size_t p = first; p < results->problems.size(); ++p) {
          results->problems[p].description += ": " + description;
        }
      }
    }
  }
  if (options.suite == "clutter" || options.suite == "full") {
    maker.AddClutter(tasks->front().robot);
  }
  if (options.max_problems > 0 &&
      static_cast<int>(results->problems.size()) > options.max_problems) {
    results->problems.resize(options.max_problems);
  }
  if (results->problems.empty()) return "the suite has no problems";

  const int problems = static_cast<int>(results->problems.size());
  const int configurations = static_cast<int>(results->configurations.size());
  results->runs.assign(problems, std::vector<std::vector<BenchmarkRun>>(
                                     configurations, std::vector<BenchmarkRun>(options.runs)));
  results->problem_time_s.assign(problems, 0.0);
  const int task_runs =
      options.suite == "clutter" ? 0 : (options.task_runs >= 0 ? options.task_runs : options.runs);
  if (task_runs > 0) {
    // RRTConnect with the simplifier and with NLopt, for every model asked for.
    for (const std::string& model : Split(options.models)) {
      for (const char* refinement : {"simplifier", "nlopt"}) {
        results->task_configurations.push_back({"RRTConnect", refinement, model});
      }
    }
    for (const Task& task : *tasks) results->task_names.push_back(task.name);
    results->task_runs.assign(tasks->size(),
                              std::vector<std::vector<TaskRun>>(results->task_configurations.size(),
                                                                std::vector<TaskRun>(task_runs)));
  }
  return "";
}

std::vector<BenchmarkJob> BenchmarkJobs(const BenchmarkResults& results) {
  std::vector<BenchmarkJob> jobs;
  const int configurations = static_cast<int>(results.configurations.size());
  for (int p = 0; p < static_cast<int>(results.problems.size()); ++p) {
    for (int r = 0; r < results.runs_per_configuration; ++r) {
      for (int c = 0; c < configurations; ++c) jobs.push_back({false, p, c, r});
    }
  }
  for (int t = 0; t < static_cast<int>(results.task_runs.size()); ++t) {
    const int task_configurations = static_cast<int>(results.task_configurations.size());
    const int runs = task_configurations > 0 ? static_cast<int>(results.task_runs[t][0].size()) : 0;
    for (int r = 0; r < runs; ++r) {
      for (int c = 0; c < task_configurations; ++c) jobs.push_back({true, t, c, r});
    }
  }
  return jobs;
}

std::uint32_t BenchmarkJobSeed(const BenchmarkResults& results, const BenchmarkJob& job) {
  return job.whole_task ? RunSeed(results.seed, 100000 + job.problem, job.run)
                        : RunSeed(results.seed, job.problem, job.run);
}

std::string BenchmarkJobName(const BenchmarkResults& results, const BenchmarkJob& job) {
  if (job.whole_task) {
    return results.task_names.at(job.problem) + " (whole task) × " +
           results.task_configurations.at(job.configuration).Name() + ", run " +
           std::to_string(job.run);
  }
  return results.problems.at(job.problem).name + " × " +
         results.configurations.at(job.configuration).Name() + ", run " + std::to_string(job.run);
}

}  // namespace uamp::planner
