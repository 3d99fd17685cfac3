// Any plan of a bundled task must fly, not only the default seed's: `uamp plan-and-simulate` of
// each task with ten other planner seeds, each in a fresh process (so the plan is exactly the one a
// user gets with that seed, see uamp/planner/sampling.h on OMPL's process-global generator), succeeds in
// closed loop for at least nine of them — the bar issue 7 sets for the simulation's noise seeds.
//
// Why: the cabinet task's plans came back from placing the toy with ~1.5 cm between a rotor and the
// open door (the task kept 5 mm). In flight the base is a few millimetres off its reference and the
// yaw error, 1–2° while the vehicle turns towards the handle, moves a rotor 0.3 m out from the
// centre by another ~1 cm: in 9 of 20 seeds a rotor pushed the door further open and the re-grasp
// missed the handle. The task file now keeps 1.5 cm (examples/cabinet.json; proto/README.md says
// how to choose the safety distance).

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_util.h"

namespace uamp {
namespace {

namespace fs = std::filesystem;

// The sweep: planner seeds 2..11, at least nine of which must fly. A sanitizer build plans each
// task at 35-50x the cost (tests/system/tasks_test.cpp), so it flies seed 2 only, through the same
// code, and keeps the same slack in failures: there it checks that every run ends cleanly.
constexpr int kFirstSeed = 2;
constexpr int kSeeds = test::kSanitizerBuild ? 1 : 10;
constexpr int kRequired = kSeeds - 1;

class PlannerSeeds : public ::testing::TestWithParam<std::string> {};

TEST_P(PlannerSeeds, PlansOfTenOtherSeedsSucceedInClosedLoop) {
  const std::string name = GetParam();
  const fs::path dir =
      fs::temp_directory_path() / ("uamp_planner_seeds_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ::setenv("UAMP_DATA_DIR", test::SourceDir().c_str(), 1);
  nlohmann::ordered_json task = nlohmann::ordered_json::parse(
      test::ReadFile(test::SourceDir() + "/examples/" + name + ".json"));
  // Budgets in work, not seconds (see determinism_test.cpp): the wall-clock cap out of reach of a
  // sanitizer build's slowdown.
  task["planner"]["sampling_time_s"] = 60;
  int succeeded = 0;
  for (int seed = kFirstSeed; seed < kFirstSeed + kSeeds; ++seed) {
    task["planner"]["seed"] = seed;
    const fs::path file = dir / ("seed_" + std::to_string(seed) + ".json");
    std::ofstream(file) << task.dump(2);
    const fs::path out = dir / ("out_" + std::to_string(seed));
    const fs::path log = dir / ("seed_" + std::to_string(seed) + ".log");
    const std::string command = std::string(UAMP_EXECUTABLE) + " plan-and-simulate " +
                                file.string() + " --out " + out.string() + " > " + log.string() +
                                " 2>&1";
    const int status = std::system(command.c_str());
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    // Only a failed plan or simulation (exit 1) counts against the seeds; a crash or bad input is
    // an error of its own.
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) <= 1) << command << "\n"
                                                               << test::ReadFile(log);
    if (ok) {
      ++succeeded;
    } else {
      std::cout << name << " planner seed " << seed << " failed:\n" << test::ReadFile(log) << "\n";
    }
  }
  std::cout << name << ": " << succeeded << "/" << kSeeds
            << " planner seeds succeeded in closed loop\n";
  EXPECT_GE(succeeded, kRequired);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Examples, PlannerSeeds, ::testing::Values("cabinet", "drawer", "bulb"));

}  // namespace
}  // namespace uamp
