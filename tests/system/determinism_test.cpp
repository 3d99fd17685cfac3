// Determinism across the two front ends: the plan the real `uamp serve` returns for a bundled task
// is, byte for byte, the plan document `uamp plan --no-timing` writes for it, once the wall-clock
// "timing" members (the only non-reproducible ones, proto/plan.h) are removed from the server's
// result and it is written in the CLI's layout.
//
// Why this comparison: the server embeds the plan document as the result on one line (indent -1,
// server/src/methods.cpp), the CLI writes it indented, and only the server's carries "timing";
// both are PlanToJson of the same PlanResult with an ordered JSON object, so parsing the server's
// line into an ordered object, erasing "timing" and dumping it with the CLI's indent reproduces
// the CLI's bytes exactly when the plans are equal (every double is written in its shortest
// round-trip form, so parse + dump is the identity on numbers). A difference in any bit of any
// number, any key or its order shows.
//
// The planner's budgets are counted in work (OMPL's state checks and projections, NLopt's
// evaluations), not in seconds, so a loaded machine plans the same; the wall clock only caps them
// (a sampling cap fails the plan as a timeout, an optimisation cap keeps the segment's seed). The bundled tasks go to both front ends with
// "sampling_time_s": 60 all the same, so that an ASan build's slowdown cannot reach a cap.
// CommandLinePlanUnderLoadIsTheIdlePlan then plans with budgets that do run out (a segment
// retried with the next seed), once on an idle machine and once with every core busy.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "server/rpc_client.h"
#include "test_util.h"

namespace uamp {
namespace {

namespace fs = std::filesystem;

// `uamp serve --port 0` as a child process.
class Serve {
 public:
  Serve() {
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      const std::FILE* err = std::freopen("/dev/null", "w", stderr);
      (void)err;
      ::close(out[0]);
      ::setenv("UAMP_DATA_DIR", test::SourceDir().c_str(), 1);
      ::execl(UAMP_EXECUTABLE, UAMP_EXECUTABLE, "serve", "--port", "0", "--workers", "2",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(out[1]);
    std::FILE* pipe = ::fdopen(out[0], "r");
    char line[256] = {};
    const bool read = std::fgets(line, sizeof(line), pipe) != nullptr;
    std::fclose(pipe);
    const std::string first = read ? line : "";
    const std::size_t colon = first.rfind(':');
    if (first.rfind("listening on ", 0) != 0 || colon == std::string::npos) {
      throw std::runtime_error("uamp serve: unexpected first line \"" + first + "\"");
    }
    port_ = static_cast<std::uint16_t>(std::stoi(first.substr(colon + 1)));
  }
  ~Serve() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  std::uint16_t port() const { return port_; }

 private:
  pid_t pid_ = -1;
  std::uint16_t port_ = 0;
};

// The CLI's plan file bytes for a task file.
std::string CliPlan(const std::string& task_path, const fs::path& out) {
  const std::string command = "UAMP_DATA_DIR='" + test::SourceDir() + "' '" + UAMP_EXECUTABLE +
                              "' plan --no-timing -o '" + out.string() + "' '" + task_path + "' >/dev/null 2>&1";
  const int status = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
  return test::ReadFile(out);
}

// The server's plan result in the CLI's layout, timing removed.
std::string ServerPlanInCliLayout(const std::string& result_line) {
  nlohmann::ordered_json answer = nlohmann::ordered_json::parse(result_line);
  nlohmann::ordered_json plan = answer.at("result");
  EXPECT_TRUE(plan.contains("timing"));
  plan.erase("timing");
  for (nlohmann::ordered_json& step : plan.at("steps")) step.erase("timing");
  return plan.dump(1) + "\n";
}

TEST(Determinism, ServerPlanIsTheCommandLinePlanByteForByte) {
  const fs::path dir = fs::temp_directory_path() / ("uamp_determinism_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Serve serve;
  test::RpcClient client(serve.port());
  int id = 0;
  for (const std::string name : {"cabinet", "drawer", "bulb"}) {
    nlohmann::json task = nlohmann::json::parse(test::ReadFile(test::SourceDir() + "/examples/" + name + ".json"));
    task["planner"]["sampling_time_s"] = 60;
    task["planner"]["time_limit_s"] = 3600;  // as in CommandLinePlanUnderLoadIsTheIdlePlan
    // Beside the bundled file, so that its package:// and relative paths mean the same.
    const std::string task_path = (dir / (name + ".json")).string();
    std::ofstream(task_path) << task.dump(2);
    const std::string expected = CliPlan(task_path, dir / (name + ".plan.json"));
    ASSERT_FALSE(expected.empty()) << name;
    // Twice: the second plan runs after others in the same server process.
    for (int round = 0; round < 2; ++round) {
      client.Send(test::Request("plan", {{"task", task}}, ++id));
      const std::optional<std::string> line = client.ReadLine(600.0);
      ASSERT_TRUE(line.has_value()) << name << ": no answer";
      const std::string actual = ServerPlanInCliLayout(*line);
      EXPECT_EQ(actual.size(), expected.size()) << name << " round " << round;
      EXPECT_TRUE(actual == expected) << name << " round " << round << ": the documents differ first at byte "
                                      << std::mismatch(actual.begin(), actual.end(), expected.begin(),
                                                       expected.end()).first - actual.begin();
    }
  }
  // And the CLI with itself: a second run writes the same bytes.
  EXPECT_EQ(CliPlan((dir / "cabinet.json").string(), dir / "again.plan.json"),
            test::ReadFile(dir / "cabinet.plan.json"));
  fs::remove_all(dir);
}

// The drawer with a sampling budget of 0.05 s (15,000 work units) per attempt: the closing
// move_joint runs out of it twice and succeeds with the third seed. With wall-clock budgets, how
// many attempts run out depends on the machine's load, and so does the plan.
TEST(Determinism, CommandLinePlanUnderLoadIsTheIdlePlan) {
  const fs::path dir = fs::temp_directory_path() / ("uamp_load_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  nlohmann::json task = nlohmann::json::parse(test::ReadFile(test::SourceDir() + "/examples/drawer.json"));
  task["planner"]["sampling_time_s"] = 0.05;
  // The task's own wall-clock limit (120 s by default) is not what this test is about: a sanitizer
  // build plans ~35x slower and, under the load below, reached it.
  task["planner"]["time_limit_s"] = 3600;
  const std::string task_path = (dir / "drawer.json").string();
  std::ofstream(task_path) << task.dump(2);
  const auto idle_start = std::chrono::steady_clock::now();
  const std::string idle = CliPlan(task_path, dir / "idle.plan.json");
  const double idle_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - idle_start).count();
  std::string loaded;
  double loaded_s = 0.0;
  {
    const test::CpuLoad load;
    const auto start = std::chrono::steady_clock::now();
    loaded = CliPlan(task_path, dir / "loaded.plan.json");
    loaded_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  std::printf("drawer: %.2f s idle, %.2f s with every core busy\n", idle_s, loaded_s);
  ASSERT_FALSE(idle.empty());
  const nlohmann::json plan = nlohmann::json::parse(idle);
  int retries = 0;
  for (const nlohmann::json& step : plan.at("steps")) retries += step.at("metrics").at("retries").get<int>();
  // The budget must run out somewhere, or this proves nothing about it.
  EXPECT_GT(retries, 0) << "no segment ran out of its sampling budget";
  EXPECT_EQ(plan.at("status"), "success");
  EXPECT_EQ(loaded.size(), idle.size());
  EXPECT_TRUE(loaded == idle) << "the loaded plan differs first at byte "
                              << std::mismatch(loaded.begin(), loaded.end(), idle.begin(), idle.end()).first -
                                     loaded.begin();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uamp
