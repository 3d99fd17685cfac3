// The sampling stage on every step of the three bundled tasks (examples/*.json): each step is
// planned alone from the state the whole task reaches before it (StepProblems), with the task's
// sampler and budget, the optimiser off ("none": sampling, OMPL's simplifier and the dense
// re-validation only), a new seed per iteration. The iteration's time is the step's measured
// sampling-stage time (StepMetrics::sampling_time_s: IK goals + OMPL + simplifier; 0 for steps
// that are straight lines only); Google Benchmark's median over the repetitions is the figure of
// bench/RESULTS.md. Counters: success rate over the iterations.

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "uamp/bench/benchmark.h"
#include "uamp/planner/sampling.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/task.h"

namespace uamp::planner {
namespace {

const std::vector<BenchmarkProblem>& Problems(const std::string& task_name) {
  static std::map<std::string, std::vector<BenchmarkProblem>> cache;
  auto it = cache.find(task_name);
  if (it != cache.end()) return it->second;
  proto::TaskParseResult parsed =
      proto::ParseTaskFile(std::string(UAMP_BENCH_DATA_DIR) + "/examples/" + task_name + ".json");
  if (!parsed.task) throw std::runtime_error("cannot load the bundled task " + task_name);
  std::string note;
  std::vector<BenchmarkProblem> problems = StepProblems(*parsed.task, task_name, "task", &note);
  return cache.emplace(task_name, std::move(problems)).first->second;
}

void BM_SampleBundledStep(benchmark::State& state, const std::string& task_name) {
  const std::vector<BenchmarkProblem>& problems = Problems(task_name);
  const int step = static_cast<int>(state.range(0));
  if (step >= static_cast<int>(problems.size())) {
    state.SkipWithError("the task has fewer planned steps");
    return;
  }
  const BenchmarkProblem& problem = problems[step];
  Task task = problem.task;
  task.planner.optimizer = "none";
  std::uint32_t seed = 1;
  int solved = 0;
  int runs = 0;
  for (auto _ : state) {
    task.planner.seed = seed;
    ReseedOmpl(seed);
    ++seed;
    const StepPlan plan = PlanTaskStep(task, problem.start, problem.step);
    ++runs;
    if (plan.status == PlanStatus::kSuccess) ++solved;
    state.SetIterationTime(plan.metrics.sampling_time_s);
  }
  state.SetLabel(problem.name);
  state.counters["success"] = runs > 0 ? static_cast<double>(solved) / runs : 0.0;
}

void Register() {
  for (const char* task : {"cabinet", "drawer", "bulb"}) {
    const int steps = std::string(task) == "bulb" ? 3 : 8;
    benchmark::internal::Benchmark* b =
        benchmark::RegisterBenchmark((std::string("BM_SampleBundledStep/") + task).c_str(),
                                     BM_SampleBundledStep, std::string(task));
    b->ArgName("step")->DenseRange(0, steps - 1)->UseManualTime()->Unit(benchmark::kMillisecond);
    // One iteration per repetition: each repetition is one seed; the median aggregate is over
    // the seeds.
    b->Iterations(1)->Repetitions(20)->ReportAggregatesOnly(true);
  }
}

}  // namespace
}  // namespace uamp::planner

int main(int argc, char** argv) {
  uamp::planner::Register();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
