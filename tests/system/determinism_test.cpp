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
// The plans depend on wall-clock budgets only when a budget runs out: OMPL's sampling time per step
// (2 s by default) and the optimiser's 1 s per segment. On a loaded 2-core machine (or under ASan)
// the drawer's sampling can run out of its 2 s, so both front ends get the bundled tasks with
// "sampling_time_s": 60 (the same document to both); the optimiser keeps its default (AUGLAG),
// whose segments end far inside their budget on these tasks (bench/RESULTS.md).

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

#include "server/rpc_client.h"
#include "test_util.h"

namespace uamp {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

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
  return ReadFile(out);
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
    nlohmann::json task = nlohmann::json::parse(ReadFile(test::SourceDir() + "/examples/" + name + ".json"));
    task["planner"]["sampling_time_s"] = 60;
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
            ReadFile(dir / "cabinet.plan.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uamp
