// The `uamp` command line against the contract's table (shared/spec/protocol.md, "Command line"):
// `--help` on every command, exit status 0 / 1 / 2, and progress on a terminal only (the terminal is a
// pseudo-terminal from util-linux's `script`).

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_util.h"

namespace uamp::cli {
namespace {

namespace fs = std::filesystem;

struct Output {
  int exit_code = -1;
  std::string out;
  std::string err;
};

fs::path Scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::temp_directory_path() /
                       ("uamp_cli_contract_" + std::to_string(::getpid()) + "_" + info->name());
  fs::create_directories(dir);
  return dir;
}

// Runs `uamp <arguments>` (a shell fragment) in `dir`, stdin from /dev/null.
Output Uamp(const std::string& arguments, const fs::path& dir) {
  const std::string command = "cd '" + dir.string() + "' && UAMP_DATA_DIR='" + test::SourceDir() + "' '" +
                              UAMP_EXECUTABLE + "' " + arguments + " >out.txt 2>err.txt </dev/null";
  const int status = std::system(command.c_str());
  Output run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = test::ReadFile(dir / "out.txt");
  run.err = test::ReadFile(dir / "err.txt");
  return run;
}

const char* kSmallTask = R"({"format": "uamp.task/1", "name": "hop",
  "start": {"base": {"xyz": [0, 0, 1.0]}},
  "scene": [{"name": "floor", "box": {"size": [6, 6, 0.02]}, "pose": {"xyz": [0, 0, -0.01]}},
            {"name": "pillar", "cylinder": {"radius": 0.15, "length": 2.0}, "pose": {"xyz": [0.8, 0, 1.0]}}],
  "steps": [{"action": "goto", "base": {"xyz": [1.6, 0.1, 1.0]}}],
  "planner": {"seed": 3, "waypoints": 12}})";

TEST(CliContract, HelpOnEveryCommand) {
  const fs::path dir = Scratch();
  const Output top = Uamp("--help", dir);
  EXPECT_EQ(top.exit_code, 0) << top.err;
  for (const std::string command : {"validate", "plan", "serve"}) {
    EXPECT_NE(top.out.find(command), std::string::npos) << command << " missing from:\n" << top.out;
    const Output help = Uamp(command + " --help", dir);
    EXPECT_EQ(help.exit_code, 0) << command << ": " << help.err;
    EXPECT_NE(help.out.find("Usage"), std::string::npos) << help.out;
    EXPECT_NE(help.out.find("--help"), std::string::npos) << help.out;
    const Output short_help = Uamp(command + " -h", dir);
    EXPECT_EQ(short_help.exit_code, 0) << command;
  }
  fs::remove_all(dir);
}

TEST(CliContract, UsageErrorsExitTwo) {
  const fs::path dir = Scratch();
  for (const std::string arguments : {"", "frobnicate", "plan", "validate", "plan --no-such-option x.json",
                                      "validate a.json b.json", "serve --port x", "plan missing.json"}) {
    const Output run = Uamp(arguments, dir);
    EXPECT_EQ(run.exit_code, 2) << "uamp " << arguments << "\n" << run.out << run.err;
    EXPECT_FALSE(run.err.empty()) << "uamp " << arguments << ": no message on stderr";
  }
  fs::remove_all(dir);
}

TEST(CliContract, PlanExitStatusAndProgress) {
  const fs::path dir = Scratch();
  std::ofstream(dir / "hop.json") << kSmallTask;
  nlohmann::json blocked = nlohmann::json::parse(kSmallTask);
  blocked["steps"][0]["base"]["xyz"] = {0.8, 0.0, 1.0};  // inside the pillar
  std::ofstream(dir / "blocked.json") << blocked.dump();

  // Not a terminal: no progress, only the summary on stdout.
  const Output ok = Uamp("plan hop.json -o plan.json", dir);
  EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
  EXPECT_EQ(ok.err, "");
  EXPECT_NE(ok.out.find("task hop: success"), std::string::npos) << ok.out;
  EXPECT_TRUE(fs::exists(dir / "plan.json"));

  const Output failed = Uamp("plan blocked.json -o failed.json", dir);
  EXPECT_EQ(failed.exit_code, 1) << failed.out << failed.err;
  EXPECT_TRUE(fs::exists(dir / "failed.json"));  // the result is still written

  const Output unwritable = Uamp("plan hop.json -o /nonexistent/dir/plan.json", dir);
  EXPECT_EQ(unwritable.exit_code, 2);
  EXPECT_NE(unwritable.err.find("cannot write"), std::string::npos) << unwritable.err;

  // On a terminal (a pseudo-terminal from `script`): a progress line with the elapsed time.
  const std::string command = "cd '" + dir.string() + "' && UAMP_DATA_DIR='" + test::SourceDir() +
                              "' script -qec \"'" + UAMP_EXECUTABLE +
                              "' plan hop.json -o tty.json\" /dev/null >tty.txt 2>&1 </dev/null";
  const int status = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  const std::string tty = test::ReadFile(dir / "tty.txt");
  EXPECT_NE(tty.find("planning hop"), std::string::npos) << tty;
  EXPECT_NE(tty.find("step 1/1 goto: success"), std::string::npos) << tty;
  EXPECT_NE(tty.find(" s "), std::string::npos) << tty;  // the elapsed seconds
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uamp::cli
