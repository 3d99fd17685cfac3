// The robustness documents (uamp/proto/robustness.h): the Wilson interval and percentiles against
// known values, the parameter document's problems and their pointers, the trials' task documents
// (seeds, sampled values, defaults, problems the task parser finds attributed to the parameter),
// the end-effector error from a time series, the worker line's round trip and the schemas.

#include "uamp/proto/robustness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "json_schema.h"
#include "test_util.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

using Json = nlohmann::ordered_json;

const test::JsonSchema& ParamsSchema() {
  static const test::JsonSchema schema =
      test::JsonSchema::FromFile(test::SourceDir() + "/proto/schema/robustness-params.schema.json");
  return schema;
}

const test::JsonSchema& ResultSchema() {
  static const test::JsonSchema schema =
      test::JsonSchema::FromFile(test::SourceDir() + "/proto/schema/robustness.schema.json");
  return schema;
}

void ExpectInterval(int successes, int trials, double low, double high) {
  const auto [l, h] = WilsonInterval95(successes, trials);
  EXPECT_NEAR(l, low, 1e-12) << successes << "/" << trials << ": low " << l << " vs " << low;
  EXPECT_NEAR(h, high, 1e-12) << successes << "/" << trials << ": high " << h << " vs " << high;
}

// Known values of the Wilson score interval at z = 1.959963984540054 (e.g. R's
// binom::binom.wilson, statsmodels' proportion_confint(method="wilson")).
TEST(Robustness, WilsonIntervalKnownValues) {
  ExpectInterval(0, 10, 0.0, 0.2775327998628892);
  ExpectInterval(10, 10, 0.7224672001371107, 1.0);
  ExpectInterval(7, 10, 0.39677814746114537, 0.8922087325936989);
  ExpectInterval(4, 4, 0.5101091635454027, 1.0);
  ExpectInterval(0, 0, 0.0, 1.0);
  // Narrows as 1/√n around the rate.
  const auto [l, h] = WilsonInterval95(500, 1000);
  const double wald = 2 * 1.959963984540054 * std::sqrt(0.25 / 1000);
  EXPECT_NEAR(h - l, wald, 0.01 * wald);
}

TEST(Robustness, PercentileInterpolatesLikeNumpy) {
  EXPECT_DOUBLE_EQ(Percentile({1, 2, 3, 4}, 50), 2.5);
  EXPECT_DOUBLE_EQ(Percentile({4, 1, 3, 2}, 95), 3.85);  // numpy.percentile([1,2,3,4], 95)
  EXPECT_DOUBLE_EQ(Percentile({4, 1, 3, 2}, 100), 4.0);
  EXPECT_DOUBLE_EQ(Percentile({7}, 95), 7.0);
  EXPECT_DOUBLE_EQ(Percentile({1, NAN, 3}, 50), 2.0);
  EXPECT_TRUE(std::isnan(Percentile({}, 50)));
}

// Problems of a parameter document: (document, the pointers reported).
TEST(Robustness, ParameterDocumentProblemsHavePointers) {
  struct Case {
    const char* document;
    std::vector<std::string> pointers;
    const char* message_part;
  };
  const Case cases[] = {
      {R"({"parameters": {}})", {"/format"}, "missing"},
      {R"({"format": "uamp.robustness-params/2"})", {"/format"}, "uamp.robustness-params/1"},
      {R"({"format": "uamp.robustness-params/1", "params": {}})", {"/params"}, "unknown key"},
      {R"({"format": "uamp.robustness-params/1", "parameters": []})", {"/parameters"}, "object"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/planner/seed": {"fixed": 1}}})",
       {"/parameters/~1planner~1seed"},
       "under /simulation"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"simulation/seed": {"fixed": 1}}})",
       {"/parameters/simulation~1seed"},
       "JSON Pointer"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/a~2": {"fixed": 1}}})",
       {"/parameters/~1simulation~1a~02"},
       "JSON Pointer"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"uniform": [0.03, 0.01]}}})",
       {"/parameters/~1simulation~1delay_s/uniform"},
       "above high"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"uniform": [0, "a"]}}})",
       {"/parameters/~1simulation~1delay_s/uniform"},
       "[low, high]"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"normal": {"mean": 0}}}})",
       {"/parameters/~1simulation~1delay_s/normal/std"},
       "missing"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"normal": {"mean": 0, "std": -1}}}})",
       {"/parameters/~1simulation~1delay_s/normal/std"},
       "≥ 0"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"normal": {"mean": 0, "std": 1, "min": 2, "max": 1}}}})",
       {"/parameters/~1simulation~1delay_s/normal"},
       "above max"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/allocation": {"choice": []}}})",
       {"/parameters/~1simulation~1allocation/choice"},
       "non-empty"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"uniform": [0, 1], "fixed": 1}}})",
       {"/parameters/~1simulation~1delay_s"},
       "exactly one"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"gauss": 1}}})",
       {"/parameters/~1simulation~1delay_s/gauss"},
       "unknown key"},
      {R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"fixed": 1}, "/simulation/delay_s": {"fixed": 2}}})",
       {"/parameters/~1simulation~1delay_s"},
       "more than once"},
  };
  for (const Case& c : cases) {
    const RobustnessParamsResult result = ParseRobustnessParams(std::string_view(c.document));
    EXPECT_FALSE(result.ok()) << c.document;
    std::vector<std::string> pointers;
    std::string messages;
    for (const Problem& p : result.problems) {
      pointers.push_back(p.pointer);
      messages += p.message + "\n";
    }
    EXPECT_EQ(pointers, c.pointers) << c.document << "\n" << messages;
    EXPECT_NE(messages.find(c.message_part), std::string::npos) << c.document << "\n" << messages;
  }
  const RobustnessParamsResult not_json =
      ParseRobustnessParams(std::string_view("{\"format\": 1e999}"));
  ASSERT_TRUE(not_json.syntax_error.has_value());
  EXPECT_EQ(not_json.syntax_error->pointer, "/format");
}

TEST(Robustness, CommandLineParameters) {
  RobustnessParams params;
  EXPECT_FALSE(AddParameterOption("/simulation/delay_s={\"uniform\": [0.01, 0.03]}", &params));
  EXPECT_FALSE(AddParameterOption("/simulation/noise=false", &params));
  EXPECT_FALSE(AddParameterOption("/simulation/delay_s=0.025", &params));  // replaces the first
  ASSERT_EQ(params.parameters.size(), 2u);
  EXPECT_EQ(params.parameters[0].pointer, "/simulation/noise");
  EXPECT_EQ(params.parameters[1].pointer, "/simulation/delay_s");
  EXPECT_EQ(params.parameters[1].distribution.json, R"({"fixed":0.025})");
  const std::optional<Problem> no_equals = AddParameterOption("/simulation/delay_s", &params);
  ASSERT_TRUE(no_equals);
  EXPECT_EQ(no_equals->pointer, "--param /simulation/delay_s");
  const std::optional<Problem> bad =
      AddParameterOption("/simulation/delay_s={\"uniform\": [2, 1]}", &params);
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->pointer, "--param /simulation/delay_s");
  EXPECT_NE(bad->message.find("/uniform: low 2 is above high 1"), std::string::npos)
      << bad->message;
  const std::optional<Problem> outside = AddParameterOption("/steps/0/object=\"x\"", &params);
  ASSERT_TRUE(outside);
  EXPECT_NE(outside->message.find("under /simulation"), std::string::npos);
  const std::optional<Problem> not_json =
      AddParameterOption("/simulation/allocation=nullspace", &params);
  ASSERT_TRUE(not_json);
  EXPECT_NE(not_json->message.find("not JSON"), std::string::npos);
}

// The cabinet task, its document and its canonical document.
struct Example {
  planner::Task task;
  JsonValue document, canonical;
  TaskContext context;
};

const Example& Cabinet() {
  static const Example example = [] {
    const std::string path = test::SourceDir() + "/examples/cabinet.json";
    TaskParseResult parsed = ParseTaskFile(path);
    EXPECT_TRUE(parsed.ok());
    Example e{std::move(*parsed.task),
              *ParseJsonText(test::ReadFile(path)).value,
              {},
              TaskFileContext(path)};
    e.canonical = *ParseJsonText(TaskToJson(e.task)).value;
    return e;
  }();
  return example;
}

TEST(Robustness, TrialDocumentsSeedsAndSampledValues) {
  const Example& cabinet = Cabinet();
  const RobustnessParamsResult params = ParseRobustnessParams(
      test::ReadFile(test::SourceDir() + "/proto/examples/robustness/cabinet-params.json"));
  ASSERT_TRUE(params.ok());
  std::set<std::uint32_t> seeds;
  std::set<std::string> allocations;
  for (int k = 0; k < 200; ++k) {
    const TrialDocument trial =
        MakeTrialDocument(cabinet.document, cabinet.canonical, *params.params, 7, k);
    ASSERT_TRUE(trial.problems.empty());
    EXPECT_EQ(trial.seed, MakeTrialSeeds(7, k).simulation_seed);
    seeds.insert(trial.seed);
    // Same inputs, same document.
    EXPECT_EQ(
        MakeTrialDocument(cabinet.document, cabinet.canonical, *params.params, 7, k).task_json,
        trial.task_json);
    const Json doc = Json::parse(trial.task_json);
    const Json& s = doc["simulation"];
    EXPECT_EQ(s["seed"], trial.seed);
    EXPECT_GE(s["delay_s"].get<double>(), 0.015);
    EXPECT_LT(s["delay_s"].get<double>(), 0.03);
    ASSERT_EQ(s["wind"].size(), 3u);  // the task has no wind: the array comes from the defaults
    for (const Json& w : s["wind"]) EXPECT_LE(std::abs(w.get<double>()), 2.0);
    allocations.insert(s["allocation"].get<std::string>());
    EXPECT_EQ(s["noise"], true);
    ASSERT_EQ(trial.sampled.size(), 5u);
    EXPECT_EQ(trial.sampled[0].first, "/simulation/seed");
    EXPECT_EQ(trial.sampled[1].first, "/simulation/delay_s");
    EXPECT_EQ(Json::parse(trial.sampled[1].second), s["delay_s"]);
    // The rest of the document is the task's.
    Json rest = doc;
    rest.erase("simulation");
    Json original = Json::parse(test::ReadFile(test::SourceDir() + "/examples/cabinet.json"));
    original.erase("simulation");
    EXPECT_EQ(rest, original);
    // And it is a valid task whose simulation options are the sampled ones.
    if (k < 3) {
      const TaskParseResult parsed = ParseTask(trial.task_json, cabinet.context);
      ASSERT_TRUE(parsed.ok()) << FormatProblems(parsed.problems);
      EXPECT_EQ(parsed.task->simulation.seed, trial.seed);
      EXPECT_EQ(parsed.task->simulation.delay_s, s["delay_s"].get<double>());
      EXPECT_EQ(parsed.task->simulation.wind_W.x(), s["wind"][0].get<double>());
    }
  }
  EXPECT_EQ(seeds.size(), 200u);
  EXPECT_EQ(allocations, (std::set<std::string>{"nullspace", "downwash_aware"}));
  // Another run seed, other trial seeds.
  EXPECT_NE(MakeTrialSeeds(8, 0).simulation_seed, MakeTrialSeeds(7, 0).simulation_seed);
}

// A sampled value the task rejects, or a pointer the task does not have: a problem at the
// parameter, naming it and the value.
TEST(Robustness, ValuesTheTaskRejectsAreProblemsOfTheParameter) {
  const Example& cabinet = Cabinet();
  struct Case {
    const char* option;
    const char* message_part;
  };
  const Case cases[] = {
      {"/simulation/delay_s=5", "/simulation/delay_s = 5: must be at most 1 s, got 5"},
      {"/simulation/noise={\"uniform\": [0, 1]}", "/simulation/noise = 0."},
      {"/simulation/gust_s=1", "unknown key \"gust_s\""},
      {"/simulation/wind/3=1", "the array at /simulation/wind has 3 elements, no element \"3\""},
      {"/simulation/delay_s/0=1", "/simulation/delay_s is 0.02, not an object or an array"},
      {"/simulation/allocation={\"choice\": [\"pseudo_inverse\", \"best\"]}", "allocation"},
  };
  for (const Case& c : cases) {
    RobustnessParams params;
    ASSERT_FALSE(AddParameterOption(c.option, &params)) << c.option;
    bool found = false;
    std::string all;
    for (int k = 0; k < 8 && !found; ++k) {
      const TrialDocument trial =
          MakeTrialDocument(cabinet.document, cabinet.canonical, params, 1, k);
      std::vector<Problem> problems = trial.problems;
      if (problems.empty()) {
        problems =
            TrialProblems(trial, params, ParseTask(trial.task_json, cabinet.context).problems);
      }
      for (const Problem& p : problems) {
        EXPECT_EQ(p.pointer, params.parameters[0].source) << c.option << ": " << FormatProblem(p);
        found = found || p.message.find(c.message_part) != std::string::npos;
        all += FormatProblem(p) + "\n";
      }
    }
    EXPECT_TRUE(found) << c.option << " gave\n" << all;
  }
}

sim::SimulationResult HoverResult(const planner::Task& task, const Eigen::Vector3d& offset) {
  sim::SimulationResult r;
  r.seed = 5;
  r.simulated_time_s = 0.02;
  sim::StepSimulation step;
  step.action = "goto";
  step.success = true;
  r.steps.push_back(step);
  sim::TimeSeries& ts = r.timeseries;
  ts.columns = {"t",       "step", "ref_x", "ref_y", "ref_z", "ref_roll", "ref_pitch",
                "ref_yaw", "x",    "y",     "z",     "roll",  "pitch",    "yaw"};
  const int arms = static_cast<int>(task.robot.arm_joints.size());
  for (int j = 0; j < arms; ++j) ts.columns.push_back("ref_arm_" + std::to_string(j + 1));
  for (int j = 0; j < arms; ++j) ts.columns.push_back("arm_" + std::to_string(j + 1));
  for (int row = 0; row < 3; ++row) {
    const double pose[6] = {0.1, -0.2, 1.0, 0.05, -0.1, 0.3};
    ts.data.push_back(0.01 * row);
    ts.data.push_back(0);
    for (double v : pose) ts.data.push_back(v);
    for (int i = 0; i < 6; ++i) ts.data.push_back(pose[i] + (i < 3 ? offset(i) * row : 0.0));
    for (int j = 0; j < 2 * arms; ++j) ts.data.push_back(0.2 * (j % arms) - 0.3);
  }
  return r;
}

// A base displaced without rotation moves the end effector by the same displacement.
TEST(Robustness, EndEffectorErrorFollowsTheBase) {
  const Example& cabinet = Cabinet();
  ASSERT_FALSE(cabinet.task.robot.arm_joints.empty());
  const TrialDocument trial = MakeTrialDocument(cabinet.document, cabinet.canonical, {}, 0, 0);
  const TrialOutcome still =
      TrialOutcomeFromSimulation(cabinet.task, trial, HoverResult(cabinet.task, {0, 0, 0}));
  EXPECT_EQ(still.errors.position_max_m, 0.0);
  EXPECT_EQ(still.errors.ee_max_m, 0.0);
  const TrialOutcome moved =
      TrialOutcomeFromSimulation(cabinet.task, trial, HoverResult(cabinet.task, {0.003, 0.004, 0}));
  EXPECT_NEAR(moved.errors.position_max_m, 0.01, 1e-12);  // row 2: 2 · 5 mm
  EXPECT_NEAR(moved.errors.ee_max_m, 0.01, 1e-9);
  EXPECT_NEAR(moved.errors.ee_rmse_m, std::sqrt((0.005 * 0.005 + 0.01 * 0.01) / 3), 1e-9);
  EXPECT_NEAR(moved.errors.attitude_max_rad, 0.0, 1e-7);
  ASSERT_EQ(moved.steps.size(), 1u);
  EXPECT_NEAR(moved.steps[0].errors.ee_max_m, 0.01, 1e-9);
  EXPECT_EQ(moved.status, "success");
  EXPECT_EQ(moved.failure, "");
}

TrialOutcome ExampleOutcome(int trial, bool success) {
  TrialOutcome t;
  t.trial = trial;
  t.seed = 1000 + trial;
  t.sampled = {{"/simulation/seed", std::to_string(1000 + trial)},
               {"/simulation/allocation", "\"nullspace\""}};
  t.status = success ? "success" : "step_failed";
  t.message = success ? "" : "step 1 (move_joint) failed: door at 1.2 rad";
  t.failed_step = success ? -1 : 1;
  t.failure = success ? "" : "move_joint_failed";
  t.simulated_s = 12.5;
  t.errors.position_max_m = 0.001 * (trial + 1) + 1.0 / 3.0;
  t.errors.ee_max_m = std::nan("");
  for (int s = 0; s < 2; ++s) {
    TrialStepOutcome step;
    step.success = success || s == 0;
    step.message = "measured";
    step.errors.position_max_m = 0.1 * s + 1e-17;
    t.steps.push_back(step);
  }
  return t;
}

TEST(Robustness, WorkerLineRoundTripsExactly) {
  const TrialOutcome t = ExampleOutcome(3, false);
  const std::string line = TrialOutcomeToJson(t);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const TrialOutcome back = TrialOutcomeFromJson(line);
  EXPECT_EQ(TrialOutcomeToJson(back), line);
  EXPECT_EQ(back.errors.position_max_m, t.errors.position_max_m);
  EXPECT_TRUE(std::isnan(back.errors.ee_max_m));
  EXPECT_EQ(back.sampled, t.sampled);
  EXPECT_THROW(TrialOutcomeFromJson("{\"trial\": 1}"), std::invalid_argument);
  EXPECT_THROW(TrialOutcomeFromJson("not json"), std::invalid_argument);
}

TEST(Robustness, SummaryDocumentsFollowTheSchema) {
  RobustnessRun run;
  run.task_name = "cabinet";
  run.seed = 4;
  run.trials = 10;
  ASSERT_FALSE(
      AddParameterOption("/simulation/allocation={\"choice\": [\"nullspace\"]}", &run.params));
  run.plan_status = "success";
  run.step_actions = {"pick", "move_joint"};
  run.rerun_command = "uamp robustness cabinet.json --plan plan.json --trials 10 --seed 4 --trial ";
  std::vector<TrialOutcome> outcomes;
  for (int k = 0; k < 10; ++k) outcomes.push_back(ExampleOutcome(k, k % 10 < 7));
  outcomes.push_back(CrashedTrial(
      MakeTrialDocument(Cabinet().document, Cabinet().canonical, {}, 4, 10), "signal 9"));
  outcomes.pop_back();
  const Json doc = Json::parse(RobustnessToJson(run, outcomes));
  EXPECT_EQ(ResultSchema().Validate(doc), std::vector<std::string>{})
      << doc.dump(2).substr(0, 3000);
  EXPECT_EQ(doc["success"]["successes"], 7);
  EXPECT_NEAR(doc["success"]["wilson95"][0].get<double>(), 0.39677814746114537, 1e-15);
  EXPECT_EQ(doc["steps"][0]["successes"], 10);
  EXPECT_EQ(doc["steps"][1]["successes"], 7);
  ASSERT_EQ(doc["failures"].size(), 1u);
  EXPECT_EQ(doc["failures"][0],
            Json::parse(R"({"category": "move_joint_failed", "count": 3, "steps": {"1": 3}})"));
  // The worst trials: the failures first, the largest error first among them.
  EXPECT_EQ(doc["worst"][0]["trial"], 9);
  EXPECT_EQ(doc["worst"][0]["command"], run.rerun_command + "9");
  EXPECT_EQ(doc["worst"][3]["trial"], 6);
  EXPECT_TRUE(doc["errors"]["ee_max_m"]["p50"].is_null());
  EXPECT_NEAR(doc["errors"]["position_max_m"]["max"].get<double>(), 0.010 + 1.0 / 3.0, 1e-15);
  EXPECT_EQ(doc["trial_outcomes"].size(), 10u);
  // A crashed trial is schema-valid too.
  outcomes.push_back(CrashedTrial(
      MakeTrialDocument(Cabinet().document, Cabinet().canonical, {}, 4, 10), "signal 9"));
  run.trials = 11;
  EXPECT_EQ(ResultSchema().Validate(Json::parse(RobustnessToJson(run, outcomes))),
            std::vector<std::string>{});
  const std::string md = RobustnessMarkdown(run, outcomes);
  EXPECT_NE(md.find("**Success: 7 / 11"), std::string::npos) << md;
  EXPECT_NE(md.find("`move_joint_failed`: 3 (step 1: 3)"), std::string::npos) << md;
  EXPECT_NE(md.find("`crashed`: 1"), std::string::npos) << md;
  const auto plots = RobustnessPlots(run, outcomes);
  ASSERT_EQ(plots.size(), 4u);
  for (const auto& [name, svg] : plots) {
    EXPECT_EQ(svg.rfind("<svg", 0), 0u) << name;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << name;
  }
}

// The disturbance and mismatch options (wind velocity, gust, turbulence, mismatch) as parameters:
// every sampled trial document is a valid task, with the values at their pointers.
TEST(Robustness, DisturbanceParametersMakeValidTrialTasks) {
  const Example& cabinet = Cabinet();
  const RobustnessParamsResult params = ParseRobustnessParams(test::ReadFile(
      test::SourceDir() + "/proto/examples/robustness/cabinet-disturbed-params.json"));
  ASSERT_TRUE(params.ok());
  for (int k = 0; k < 100; ++k) {
    const TrialDocument trial =
        MakeTrialDocument(cabinet.document, cabinet.canonical, *params.params, 3, k);
    ASSERT_TRUE(trial.problems.empty()) << "trial " << k << ": " << FormatProblems(trial.problems);
    const TaskParseResult parsed = ParseTask(trial.task_json, cabinet.context);
    ASSERT_TRUE(parsed.ok()) << "trial " << k << ": " << FormatProblems(parsed.problems);
    const Json doc = Json::parse(trial.task_json);
    const Json& wind = doc["simulation"]["wind_velocity"];
    EXPECT_GE(wind["gust"]["amplitude_m_s"].get<double>(), 0.0);
    EXPECT_LT(wind["gust"]["amplitude_m_s"].get<double>(), 2.0);
    EXPECT_EQ(wind["turbulence"]["sigma_m_s"].size(), 3u);
    const double mass_scale = doc["simulation"]["mismatch"]["mass_scale"].get<double>();
    EXPECT_GE(mass_scale, 0.9);
    EXPECT_LE(mass_scale, 1.1);
    EXPECT_EQ(parsed.task->simulation.mismatch.mass_scale, mass_scale);
  }
}

TEST(Robustness, ParameterExamplesFollowTheSchemaAndParse) {
  for (const char* name : {"cabinet-params.json", "cabinet-disturbed-params.json"}) {
    const std::string path = test::SourceDir() + "/proto/examples/robustness/" + name;
    EXPECT_EQ(ParamsSchema().Validate(Json::parse(test::ReadFile(path))),
              std::vector<std::string>{})
        << name;
    EXPECT_TRUE(ParseRobustnessParams(test::ReadFile(path)).ok()) << name;
  }
  // What the reader rejects for its structure, the schema rejects too.
  for (
      const char* bad :
      {R"({"parameters": {}})", R"({"format": "uamp.robustness-params/1", "params": {}})",
       R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"gauss": 1}}})",
       R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"uniform": [1]}}})",
       R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"normal": {"mean": 1}}}})",
       R"({"format": "uamp.robustness-params/1", "parameters": {"/simulation/a": {"choice": []}}})"}) {
    EXPECT_FALSE(ParamsSchema().Validate(Json::parse(bad)).empty()) << bad;
    EXPECT_FALSE(ParseRobustnessParams(std::string_view(bad)).ok()) << bad;
  }
}

}  // namespace
}  // namespace uamp::proto
