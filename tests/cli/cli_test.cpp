// The `uamp` executable, run as a subprocess: exit codes, help and version, and `uamp validate` on every
// validation rule (exit 2, every problem on stderr as "pointer: message") and on the examples.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../proto/task_rules.h"
#include "test_util.h"

namespace uamp::cli {
namespace {

namespace fs = std::filesystem;

struct Output {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// The scratch folders of this process, removed when it exits.
const fs::path& ScratchRoot() {
  static const struct Root {
    fs::path path = fs::temp_directory_path() / ("uamp_cli_test_" + std::to_string(::getpid()));
    ~Root() {
      std::error_code error;
      fs::remove_all(path, error);
    }
  } root;
  return root.path;
}

// A scratch folder per test.
fs::path ScratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name();
  for (char& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  const fs::path dir = ScratchRoot() / name;
  fs::create_directories(dir);
  return fs::canonical(dir);
}

// Runs `uamp <arguments>` in `dir` with package://uamp/ pointing at the source tree.
Output Uamp(const std::string& arguments, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt";
  const fs::path err = dir / "stderr.txt";
  const std::string command = "cd " + ShellQuote(dir.string()) + " && UAMP_DATA_DIR=" +
                              ShellQuote(test::SourceDir()) + " " + ShellQuote(UAMP_EXECUTABLE) + " " +
                              arguments + " >" + ShellQuote(out.string()) + " 2>" + ShellQuote(err.string()) +
                              " </dev/null";
  const int status = std::system(command.c_str());
  Output run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = test::ReadFile(out);
  run.err = test::ReadFile(err);
  return run;
}

std::string Joined(const std::vector<std::string>& lines, const std::string& dir) {
  std::string text;
  for (std::string line : lines) {
    for (const auto& [key, value] : {std::pair<std::string, std::string>{"{dir}", dir},
                                     {"{data}", fs::weakly_canonical(test::SourceDir()).string()}}) {
      for (std::size_t at = line.find(key); at != std::string::npos; at = line.find(key, at)) {
        line.replace(at, key.size(), value);
      }
    }
    text += line + "\n";
  }
  return text;
}

TEST(Cli, HelpListsTheCommandsAndExitsZero) {
  const Output run = Uamp("--help", ScratchDir());
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("validate"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("Exit status: 0 success, 1 the plan or the simulation failed, 2 bad input"),
            std::string::npos)
      << run.out;
  const Output validate_help = Uamp("validate --help", ScratchDir());
  EXPECT_EQ(validate_help.exit_code, 0);
  EXPECT_NE(validate_help.out.find("Usage: uamp validate [OPTIONS] TASK"), std::string::npos) << validate_help.out;
}

TEST(Cli, VersionNamesTheTaskFormat) {
  const Output run = Uamp("--version", ScratchDir());
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_EQ(run.out, "uamp " UAMP_VERSION " (task format uamp.task/1)\n");
}

TEST(Cli, UsageErrorsExitTwo) {
  const fs::path dir = ScratchDir();
  for (const char* arguments : {"", "validate", "frobnicate", "--no-such-option", "validate a.json b.json"}) {
    const Output run = Uamp(arguments, dir);
    EXPECT_EQ(run.exit_code, 2) << arguments;
    EXPECT_FALSE(run.err.empty()) << arguments;
  }
}

TEST(CliValidate, ValidTaskPrintsValidAndExitsZero) {
  const fs::path dir = ScratchDir();
  std::ofstream(dir / "task.json") << test::BaseTask().dump(2);
  const Output run = Uamp("validate task.json", dir);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "valid\n");
  EXPECT_EQ(run.err, "");
}

TEST(CliValidate, UnreadableFileExitsTwo) {
  const fs::path dir = ScratchDir();
  Output run = Uamp("validate missing.json", dir);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err, "missing.json: cannot read the task file: no such file\n");
  EXPECT_EQ(run.out, "");
  run = Uamp("validate .", dir);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err, ".: cannot read the task file: it is a folder\n");
}

TEST(CliValidate, NonJsonExitsTwoWithLineAndColumn) {
  const fs::path dir = ScratchDir();
  std::ofstream(dir / "task.json") << "{\"format\": \"uamp.task/1\",\n \"steps\": [}\n";
  Output run = Uamp("validate task.json", dir);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err,
            "task.json:2:12: not valid JSON (at /steps/0): syntax error while parsing value - "
            "unexpected '}'; "
            "expected '[', '{', or a literal\n");
  std::ofstream(dir / "binary.json") << std::string("\x89PNG\r\n\x1a\n\0\0", 10);
  run = Uamp("validate binary.json", dir);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err.substr(0, 33), "binary.json:1:1: not valid JSON: ") << run.err;
}

// FILE:LINE:COLUMN first (editors jump there), the pointer of the value, then why; the same line
// from every command that reads the task.
TEST(CliValidate, ANumberTooLargeIsReportedAtItsLineColumnAndPointer) {
  const fs::path dir = ScratchDir();
  std::ofstream(dir / "bad.json") << "{\"format\":\"uamp.task/1\",\n \"name\": \"x\",\n \"robot\": "
                                     "{\"pose\": [1e999, 0, 0]}}\n";
  const std::string expected =
      "bad.json:3:21: not valid JSON (at /robot/pose/0): number 1e999 does not fit a double\n";
  std::ofstream(dir / "plan.json") << "{}";
  for (const char* command : {"validate bad.json", "plan bad.json", "simulate bad.json plan.json",
                              "plan-and-simulate bad.json --out out"}) {
    const Output run = Uamp(command, dir);
    EXPECT_EQ(run.exit_code, 2) << command;
    EXPECT_EQ(run.err, expected) << command;
    EXPECT_EQ(run.out, "") << command;
  }
}

TEST(CliValidate, RelativePathsResolveAgainstTheTaskFileNotTheWorkingDirectory) {
  const fs::path dir = ScratchDir();
  fs::create_directories(dir / "tasks" / "meshes");
  fs::copy_file(fs::path(test::SourceDir()) / "tests" / "proto" / "data" / "wedge.stl",
                dir / "tasks" / "meshes" / "rock.stl");
  test::Json document{{"format", "uamp.task/1"}, {"scene", {{{"name", "rock"}, {"mesh", {{"file", "meshes/rock.stl"}}}}}}};
  std::ofstream(dir / "tasks" / "task.json") << document.dump();
  const Output run = Uamp("validate tasks/task.json", dir);
  EXPECT_EQ(run.exit_code, 0) << run.err;
}

class CliRule : public ::testing::TestWithParam<test::RuleCase> {};

TEST_P(CliRule, ExitsTwoAndListsEveryProblem) {
  const test::RuleCase& rule = GetParam();
  const fs::path dir = ScratchDir();
  test::Json document = test::BaseTask();
  rule.edit(&document);
  std::ofstream(dir / "task.json") << document.dump(2);
  const Output run = Uamp("validate task.json", dir);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err, Joined(rule.expected, dir.string()));
  EXPECT_EQ(run.out, "");
}

INSTANTIATE_TEST_SUITE_P(Rules, CliRule, ::testing::ValuesIn(test::RuleCases()), test::RuleCaseName());

TEST(CliValidate, ExamplesValidateAsExpected) {
  const fs::path examples = fs::path(test::SourceDir()) / "proto" / "examples";
  for (const auto& entry : fs::directory_iterator(examples / "valid")) {
    const Output run = Uamp("validate " + ShellQuote(entry.path().string()), ScratchDir());
    EXPECT_EQ(run.exit_code, 0) << entry.path() << "\n" << run.err;
    EXPECT_EQ(run.out, "valid\n") << entry.path();
  }
  for (const auto& entry : fs::directory_iterator(examples / "invalid")) {
    if (entry.path().extension() != ".json") continue;
    // Run from the examples' folder with a relative name, as a user would.
    const Output run = Uamp("validate " + entry.path().filename().string(), examples / "invalid");
    fs::path expected = entry.path();
    expected.replace_extension(".expected");
    std::istringstream lines(test::ReadFile(expected));
    std::vector<std::string> expected_lines;
    for (std::string line; std::getline(lines, line);) expected_lines.push_back(line);
    EXPECT_EQ(run.exit_code, 2) << entry.path();
    EXPECT_EQ(run.err, Joined(expected_lines, fs::weakly_canonical(examples / "invalid").string())) << entry.path();
  }
}

TEST(CliSimulate, HelpAndBadInput) {
  const fs::path dir = ScratchDir();
  const Output help = Uamp("simulate --help", dir);
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("Usage: uamp simulate [OPTIONS] TASK PLAN"), std::string::npos) << help.out;
  const Output pas_help = Uamp("plan-and-simulate --help", dir);
  EXPECT_EQ(pas_help.exit_code, 0);
  EXPECT_NE(pas_help.out.find("--out"), std::string::npos) << pas_help.out;
  const std::string task = ShellQuote(test::SourceDir() + "/examples/cabinet.json");
  const Output missing = Uamp("simulate " + task + " missing.json", dir);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("missing.json: cannot read the plan"), std::string::npos) << missing.err;
  std::ofstream(dir / "bad.json") << "{\"format\": \"uamp.plan/1\"";
  const Output bad = Uamp("simulate " + task + " bad.json", dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(
      bad.err,
      "bad.json:1:25: not valid JSON: syntax error while parsing object - unexpected end of input; "
      "expected '}'\n");
  std::ofstream(dir / "huge.json")
      << "{\"format\": \"uamp.plan/1\",\n \"steps\": [{\"trajectory\": "
         "{\"times\": [0, 1e999]}}]}";
  const Output huge = Uamp("simulate " + task + " huge.json", dir);
  EXPECT_EQ(huge.exit_code, 2);
  EXPECT_EQ(huge.err,
            "huge.json:2:41: not valid JSON (at /steps/0/trajectory/times/1): number 1e999 does "
            "not fit a "
            "double\n");
  std::ofstream(dir / "empty.json") << "{}";
  const Output malformed = Uamp("simulate " + task + " empty.json", dir);
  EXPECT_EQ(malformed.exit_code, 2);
  EXPECT_EQ(malformed.err.substr(0, 12), "empty.json: ") << malformed.err;
}

// The bundled cabinet task end to end: plan, simulate, the three files; then `uamp simulate` on the plan.
TEST(CliSimulate, PlanAndSimulateTheBundledCabinetWritesThreeFiles) {
  const fs::path dir = ScratchDir();
  const Output run = Uamp("plan-and-simulate --out out", dir);
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  for (const char* file : {"plan.json", "sim.json", "timeseries.csv"}) {
    EXPECT_TRUE(fs::exists(dir / "out" / file)) << file;
  }
  const std::string csv = test::ReadFile(dir / "out" / "timeseries.csv");
  EXPECT_EQ(csv.substr(0, 30), "t,step,ref_x,ref_y,ref_z,ref_r");
  EXPECT_NE(csv.find(",beta_4,cabinet/door_hinge\n"), std::string::npos);
  EXPECT_NE(test::ReadFile(dir / "out" / "sim.json").find("\"format\":\"uamp.sim/1\""), std::string::npos);
  EXPECT_NE(run.out.find("simulation: success"), std::string::npos) << run.out;
  const std::string task = ShellQuote(test::SourceDir() + "/examples/cabinet.json");
  const Output again = Uamp("simulate " + task + " out/plan.json -o again.json --no-timing", dir);
  EXPECT_EQ(again.exit_code, 0) << again.out << again.err;
  const std::string again_text = test::ReadFile(dir / "again.json");
  EXPECT_NE(again_text.find("\"status\":\"success\""), std::string::npos);
  EXPECT_EQ(again_text.find("\"timing\""), std::string::npos);
}

// The cabinet task with a 1-cosine gust over the door-handle grasp (t = 4.9 … 6.9 s, peak at the grasp):
// 2 m/s still succeeds; 6 m/s blows the hand out of the grasp tolerance (sim/README.md has the sweep).
TEST(CliSimulate, TheBundledCabinetRidesOutAModerateGustAndNotAStrongOne) {
  const fs::path dir = ScratchDir();
  const std::string plan_task = ShellQuote(test::SourceDir() + "/examples/cabinet.json");
  const Output planned = Uamp("plan " + plan_task + " -o plan.json --no-timing", dir);
  ASSERT_EQ(planned.exit_code, 0) << planned.out << planned.err;
  test::Json task = test::Json::parse(test::ReadFile(test::SourceDir() + "/examples/cabinet.json"));
  for (const double amplitude : {2.0, 6.0}) {
    task["simulation"]["wind_velocity"] = test::Json::parse(
        R"({"gust": {"start_s": 4.9, "duration_s": 2.0, "direction": [1, 0, 0], "amplitude_m_s": )" +
        std::to_string(amplitude) + "}}");
    std::ofstream(dir / "gust.json") << task.dump(1);
    const Output run = Uamp("simulate gust.json plan.json -o sim.json --no-timing", dir);
    const test::Json sim = test::Json::parse(test::ReadFile(dir / "sim.json"));
    ASSERT_TRUE(sim["steps"][0].contains("wind")) << "amplitude " << amplitude;
    EXPECT_NEAR(sim["steps"][0]["wind"]["max_speed_m_s"].get<double>(), amplitude, 1e-3);
    if (amplitude < 3.0) {
      EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
      EXPECT_EQ(sim["status"], "success") << sim["message"];
    } else {
      EXPECT_EQ(run.exit_code, 1) << run.out << run.err;
      EXPECT_EQ(sim["status"], "step_failed") << sim["message"];
      EXPECT_EQ(sim["failed_step"], 0);
    }
  }
}

}  // namespace
}  // namespace uamp::cli
