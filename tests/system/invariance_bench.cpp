// `uamp_invariance_bench [--tasks cabinet,drawer,bulb] [--seeds N] [--first-seed S]
//                        [--transforms pi|quick|full|none] [--transform x,y,yaw]... [--check]`
//
// Each bundled task, and the same task moved and turned rigidly (planner::TransformTask: scene,
// start and goals) by translations of (±1 km, ±1 km, 0) and turns about z including exactly ±π
// (Transforms below; --transform adds one), is
// planned and flown in closed loop (PlanTask then Simulate, the task's own simulation options) for
// planner seeds S … S+N−1. Prints, per task and transform, how many seeds planned and how many
// planned and flew, and the grouped failure reasons; with --check, exits 1 when a transformed
// task's step outcomes (each step's plan status and flight success) differ from the original's for
// some seed, which is what CTest runs (bench/CMakeLists.txt).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "uamp/bench/generator.h"
#include "uamp/model/task_transform.h"
#include "uamp/planner/ompl_seeds.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/task.h"
#include "uamp/sim/simulate.h"

namespace {

using uamp::planner::PlanStatus;

struct Transform {
  std::string label;
  Eigen::Vector3d p_NW;
  double yaw;
};

// The frames: "pi" the translations by (±1 km, +1 km) with turns of exactly ±π; "quick" those and
// turns by −2.0 rad (with (−1 km, −1 km)) and π/2; "full" those, a turn by 0.7 rad (with
// (+1 km, −1 km)) and a translation by (+10 km, −10 km).
std::vector<Transform> Transforms(const std::string& which) {
  std::vector<Transform> frames;
  if (which == "none") return frames;
  frames.push_back({"(+1 km, +1 km) yaw +pi", {1000.0, 1000.0, 0.0}, M_PI});
  frames.push_back({"(-1 km, +1 km) yaw -pi", {-1000.0, 1000.0, 0.0}, -M_PI});
  if (which == "pi") return frames;
  frames.push_back({"(-1 km, -1 km) yaw -2.0", {-1000.0, -1000.0, 0.0}, -2.0});
  frames.push_back({"(0, 0) yaw +pi/2", {0.0, 0.0, 0.0}, M_PI / 2});
  if (which == "quick") return frames;
  frames.push_back({"(+1 km, -1 km) yaw 0.7", {1000.0, -1000.0, 0.0}, 0.7});
  frames.push_back({"(+10 km, -10 km) yaw 0", {1e4, -1e4, 0.0}, 0.0});
  return frames;
}

// One run: each step's plan status and flight success, and why the run failed (empty: it planned
// and flew).
struct Outcome {
  std::vector<std::string> steps;
  bool planned = false;
  bool flown = false;
  std::string reason;
};

Outcome Run(const uamp::planner::Task& task) {
  Outcome outcome;
  uamp::planner::PlanResult plan;
  {
    const uamp::planner::ThreadOmplSeeds seeds(task.planner.seed);
    plan = uamp::planner::PlanTask(task);
  }
  outcome.planned = plan.status == PlanStatus::kSuccess;
  const uamp::sim::SimulationResult flight = uamp::sim::Simulate(task, plan);
  outcome.flown = outcome.planned && flight.status == uamp::sim::SimulationStatus::kSuccess;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    std::string step = uamp::planner::PlanStatusName(plan.steps[i].status);
    if (i < flight.steps.size()) step += flight.steps[i].success ? "/flown" : "/not flown";
    outcome.steps.push_back(step);
  }
  if (!outcome.planned) {
    outcome.reason = "plan: " + plan.message;
  } else if (!outcome.flown) {
    outcome.reason = "flight: " + flight.message;
  }
  return outcome;
}

std::string Join(const std::vector<std::string>& parts) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> tasks = {"cabinet", "drawer", "bulb"};
  int seeds = 1;
  int first_seed = -1;  // -1: the task's own seed first
  std::string transforms = "quick";
  bool check = false;
  std::vector<Transform> extra;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << arg << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--tasks") {
      tasks.clear();
      std::stringstream list(value());
      for (std::string t; std::getline(list, t, ',');) tasks.push_back(t);
    } else if (arg == "--seeds") {
      seeds = std::atoi(value().c_str());
    } else if (arg == "--first-seed") {
      first_seed = std::atoi(value().c_str());
    } else if (arg == "--transforms") {
      transforms = value();
      if (transforms != "pi" && transforms != "quick" && transforms != "full" &&
          transforms != "none") {
        std::cerr << "--transforms is pi, quick, full or none\n";
        return 2;
      }
    } else if (arg == "--transform") {
      // One more frame: "x,y,yaw" (m, m, rad).
      double x = 0, y = 0, yaw = 0;
      if (std::sscanf(value().c_str(), "%lf,%lf,%lf", &x, &y, &yaw) != 3) {
        std::cerr << "--transform is x,y,yaw\n";
        return 2;
      }
      extra.push_back(
          {"(" + std::to_string(x) + ", " + std::to_string(y) + ") yaw " + std::to_string(yaw),
           {x, y, 0.0},
           yaw});
    } else if (arg == "--check") {
      check = true;
    } else {
      std::cerr << "usage: uamp_invariance_bench [--tasks a,b] [--seeds N] [--first-seed S] "
                   "[--transforms quick|full] [--check]\n";
      return 2;
    }
  }
  const char* source = std::getenv("UAMP_SOURCE_DIR");
  const std::string dir = std::string(source ? source : UAMP_BENCH_SOURCE_DIR) + "/examples/";
  bool differ = false;
  std::cout << "| task | frame | planned | planned and flown |\n|---|---|---|---|\n";
  std::map<std::string, int> reasons;
  for (const std::string& name : tasks) {
    const uamp::proto::TaskParseResult parsed = uamp::proto::ParseTaskFile(dir + name + ".json");
    if (!parsed.ok()) {
      std::cerr << name << ": " << uamp::proto::FormatProblem(parsed.problems.front()) << "\n";
      return 2;
    }
    std::vector<Transform> frames = {{"original", Eigen::Vector3d::Zero(), 0.0}};
    for (const Transform& t : Transforms(transforms)) frames.push_back(t);
    for (const Transform& t : extra) frames.push_back(t);
    std::vector<std::vector<Outcome>> outcomes(frames.size());
    for (int s = 0; s < seeds; ++s) {
      uamp::planner::Task base = *parsed.task;
      if (first_seed >= 0)
        base.planner.seed = static_cast<std::uint32_t>(first_seed + s);
      else
        base.planner.seed += static_cast<std::uint32_t>(s);
      for (std::size_t f = 0; f < frames.size(); ++f) {
        const uamp::planner::Task task =
            f == 0 ? base
                   : uamp::planner::TransformTask(
                         base, uamp::planner::PlanarTransform(frames[f].p_NW, frames[f].yaw));
        outcomes[f].push_back(Run(task));
        const Outcome& o = outcomes[f].back();
        std::cerr << name << " seed " << base.planner.seed << " " << frames[f].label << ": "
                  << Join(o.steps) << (o.reason.empty() ? "" : " — " + o.reason) << "\n";
        if (!o.reason.empty()) ++reasons[name + ", " + uamp::planner::FailureGroup(o.reason)];
        if (f > 0 && o.steps != outcomes[0].back().steps) {
          differ = true;
          std::cerr << "  differs from the original: " << Join(outcomes[0].back().steps) << "\n";
        }
      }
    }
    for (std::size_t f = 0; f < frames.size(); ++f) {
      int planned = 0, flown = 0;
      for (const Outcome& o : outcomes[f]) {
        planned += o.planned;
        flown += o.flown;
      }
      std::cout << "| " << name << " | " << frames[f].label << " | " << planned << "/" << seeds
                << " | " << flown << "/" << seeds << " |\n";
    }
  }
  std::cout << "\nFailure reasons (task, reason with numbers as #: runs):\n";
  for (const auto& [reason, count] : reasons) std::cout << "- " << reason << ": " << count << "\n";
  if (check && differ) {
    std::cout << "\nA transformed task's step outcomes differ from the original's.\n";
    return 1;
  }
  return 0;
}
