// uamp._native: the library behind the Python package (python/uamp). Tasks are parsed and
// validated by proto, planned by the planner and flown by the simulator, exactly as `uamp plan` and
// `uamp simulate` do; documents cross the boundary as the JSON text proto writes, so that a plan
// made here is the command line's document byte for byte. The GIL is released while a task is
// parsed, planned or simulated, so that Python threads plan in parallel; each plan draws OMPL's
// random numbers from a stream of its own thread (uamp/planner/ompl_seeds.h), as a fresh process
// does.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "uamp/planner/ompl_seeds.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/sim_json.h"
#include "uamp/proto/task.h"
#include "uamp/sim/simulate.h"

namespace py = pybind11;

namespace uamp::python {
namespace {

// A validated task, immutable once made (shared by the Python objects that hold it).
struct NativeTask {
  planner::Task task;
  std::vector<std::pair<std::string, std::string>> warnings;  // (pointer, message)
};

using Problems = std::vector<std::pair<std::string, std::string>>;

Problems ToPairs(const std::vector<proto::Problem>& problems) {
  Problems out;
  out.reserve(problems.size());
  for (const proto::Problem& p : problems) out.emplace_back(p.pointer, p.message);
  return out;
}

// Parses a task document: (the task or None, problems, warnings). `base_dir` is where the
// document's relative paths resolve (a task file's folder; empty: the working directory).
py::tuple ParseTaskText(const std::string& text, const std::string& base_dir) {
  proto::TaskParseResult parsed;
  {
    py::gil_scoped_release release;
    proto::TaskContext context;
    context.path_policy = proto::PathPolicy::kRelativeToTaskFile;
    context.base_dir = base_dir;
    parsed = proto::ParseTask(text, context);
  }
  if (!parsed.ok())
    return py::make_tuple(py::none(), ToPairs(parsed.problems), ToPairs(parsed.warnings));
  auto native = std::make_shared<NativeTask>();
  native->task = std::move(*parsed.task);
  native->warnings = ToPairs(parsed.warnings);
  return py::make_tuple(native, Problems{}, native->warnings);
}

std::string Canonical(const NativeTask& native) { return proto::TaskToJson(native.task); }

// The plan document of `native`'s task (PlanToJson's text).
std::string PlanTaskText(const NativeTask& native, bool include_timing) {
  py::gil_scoped_release release;
  const planner::ThreadOmplSeeds seeds(native.task.planner.seed);
  const planner::PlanResult plan = planner::PlanTask(native.task);
  proto::PlanJsonOptions options;
  options.include_timing = include_timing;
  return proto::PlanToJson(plan, native.task.name, options);
}

// The simulation document of `plan_text` (a plan document of this task) flown in closed loop.
std::string SimulateText(const NativeTask& native, const std::string& plan_text,
                         bool include_timing) {
  py::gil_scoped_release release;
  const planner::PlanResult plan = proto::PlanFromJson(plan_text);
  const sim::SimulationResult result = sim::Simulate(native.task, plan);
  proto::SimulationJsonOptions options;
  options.include_timing = include_timing;
  return proto::SimulationToJson(result, native.task.name, options);
}

}  // namespace
}  // namespace uamp::python

PYBIND11_MODULE(_native, m) {
  using uamp::python::NativeTask;
  m.doc() = "uamp's planner and simulator (use the package `uamp`, not this module)";
  py::class_<NativeTask, std::shared_ptr<NativeTask>>(m, "NativeTask")
      .def_property_readonly("name", [](const NativeTask& t) { return t.task.name; })
      .def_property_readonly("num_steps", [](const NativeTask& t) { return t.task.steps.size(); })
      .def("canonical_json", &uamp::python::Canonical,
           "The task as a canonical uamp.task/1 document (every default explicit)");
  m.def("parse_task", &uamp::python::ParseTaskText, py::arg("text"), py::arg("base_dir"),
        "(task or None, problems, warnings); problems and warnings are (pointer, message) pairs");
  m.def("plan", &uamp::python::PlanTaskText, py::arg("task"), py::arg("include_timing"),
        "The plan document (JSON text) of a parsed task");
  m.def("simulate", &uamp::python::SimulateText, py::arg("task"), py::arg("plan_text"),
        py::arg("include_timing"), "The simulation document (JSON text) of a plan of the task");
  // PlanFromJson throws std::invalid_argument for a document it cannot read: ValueError.
}
