// The real `uamp serve` executable as a subprocess: it prints where it listens, answers over TCP,
// and on SIGTERM / SIGINT stops accepting, cancels the plan in flight (answered -32800) and exits 0.
// Also its option checks (exit 2) and the plan it returns against `uamp plan` of the same task.

#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "rpc_client.h"
#include "test_util.h"

namespace uamp::server {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::RpcClient;

// A `uamp serve` child process with its stdout on a pipe and its stderr in a file.
class ServeProcess {
 public:
  explicit ServeProcess(const std::vector<std::string>& arguments) {
    stderr_path_ = fs::temp_directory_path() / ("uamp_serve_" + std::to_string(::getpid()) + "_" +
                                                std::to_string(counter_++) + ".log");
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      const int err = ::open(stderr_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(err, STDERR_FILENO);
      ::close(out[0]);
      ::setenv("UAMP_DATA_DIR", test::SourceDir().c_str(), 1);
      std::vector<std::string> args = {UAMP_EXECUTABLE, "serve"};
      args.insert(args.end(), arguments.begin(), arguments.end());
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(UAMP_EXECUTABLE, argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    stdout_ = ::fdopen(out[0], "r");
  }
  ~ServeProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (stdout_) std::fclose(stdout_);
    std::error_code ec;
    fs::remove(stderr_path_, ec);
  }

  /// The first line on stdout ("listening on HOST:PORT"), or "" at EOF.
  std::string FirstLine() {
    char buffer[256] = {};
    if (!std::fgets(buffer, sizeof(buffer), stdout_)) return "";
    return buffer;
  }
  std::uint16_t Port() {
    const std::string line = FirstLine();
    const std::size_t colon = line.rfind(':');
    if (line.rfind("listening on ", 0) != 0 || colon == std::string::npos) {
      throw std::runtime_error("unexpected first line \"" + line + "\"; stderr: " + Stderr());
    }
    return static_cast<std::uint16_t>(std::stoi(line.substr(colon + 1)));
  }
  void Signal(int signal) { ::kill(pid_, signal); }
  pid_t pid() const { return pid_; }
  /// The exit status, waiting at most `limit_s` (-1: still running, -2: killed by a signal).
  int Wait(double limit_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }
  std::string Stderr() const {
    std::ifstream file(stderr_path_);
    std::ostringstream text;
    text << file.rdbuf();
    return text.str();
  }

 private:
  static inline int counter_ = 0;
  pid_t pid_ = -1;
  bool exited_ = false;
  std::FILE* stdout_ = nullptr;
  fs::path stderr_path_;
};

void WaitUntilRunning(std::uint16_t port) {
  RpcClient probe(port);
  for (int i = 0; i < 3000; ++i) {
    if (probe.Call("server.info", nullptr, i)["result"]["load"]["running"].get<int>() >= 1) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  FAIL() << "the plan never started";
}

TEST(ServeProcess, SigtermCancelsThePlanInFlightAndExitsZero) {
  ServeProcess serve({"--port", "0", "--workers", "1"});
  const std::uint16_t port = serve.Port();
  RpcClient client(port);
  EXPECT_EQ(client.Call("ping", nullptr, 1)["result"]["pong"], true);
  client.Send(test::Request("plan", {{"task", test::CageTask()}}, 2));
  WaitUntilRunning(port);
  serve.Signal(SIGTERM);
  const json answer = client.Receive(30.0);
  EXPECT_EQ(answer["id"], 2);
  EXPECT_EQ(answer["error"]["code"], -32800) << answer;
  EXPECT_FALSE(client.ReadLine(30.0).has_value());
  EXPECT_TRUE(client.closed());
  // 30 s only keeps a broken server from hanging the suite; the log shows the real time.
  EXPECT_EQ(serve.Wait(30.0), 0) << serve.Stderr();
  const std::string log = serve.Stderr();
  EXPECT_NE(log.find("signal 15: shutting down"), std::string::npos) << log;
  EXPECT_NE(log.find("plan id=2"), std::string::npos) << log;
  EXPECT_NE(log.find("error -32800"), std::string::npos) << log;
  EXPECT_NE(log.find(" stopped"), std::string::npos) << log;
  EXPECT_THROW(RpcClient{port}, std::runtime_error);
}

// The time slices of the I/O thread and the workers (uamp/server/scheduling.h) as the kernel
// reports them: the `se.slice` line of /proc/PID/task/TID/sched [ns] (Linux >= 6.6).
TEST(ServeProcess, TheIoThreadAndTheWorkersRunWithTheShortTimeSlice) {
  ServeProcess serve({"--port", "0", "--workers", "2"});
  RpcClient client(serve.Port());
  EXPECT_EQ(client.Call("ping", nullptr, 1)["result"]["pong"], true);  // Run() is past the request
  // The I/O thread at 0.1 ms, and each worker at 0.2 ms (WorkerPool::kWorkerSliceNs) as soon as it
  // has started; ASan's helper threads, if any, keep theirs.
  std::vector<long> slices_ns;
  for (int attempt = 0; attempt < 100; ++attempt) {
    slices_ns.clear();
    for (const fs::directory_entry& task : fs::directory_iterator("/proc/" + std::to_string(serve.pid()) + "/task")) {
      std::ifstream sched(task.path() / "sched");
      for (std::string line; std::getline(sched, line);) {
        if (line.rfind("se.slice", 0) == 0) slices_ns.push_back(std::stol(line.substr(line.find(':') + 1)));
      }
    }
    if (slices_ns.empty() || std::count(slices_ns.begin(), slices_ns.end(), 200'000L) >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (slices_ns.empty()) GTEST_SKIP() << "this kernel does not report se.slice";
  EXPECT_EQ(std::count(slices_ns.begin(), slices_ns.end(), 100'000L), 1) << ::testing::PrintToString(slices_ns);
  EXPECT_EQ(std::count(slices_ns.begin(), slices_ns.end(), 200'000L), 2) << ::testing::PrintToString(slices_ns);
  EXPECT_GE(slices_ns.size(), 3u);  // the I/O thread and two workers
  EXPECT_EQ(serve.Stderr().find("default time slice"), std::string::npos) << serve.Stderr();
}

TEST(ServeProcess, SigintWhenIdleExitsZero) {
  ServeProcess serve({"--port", "0"});
  const std::uint16_t port = serve.Port();
  {
    RpcClient client(port);
    EXPECT_EQ(client.Call("ping", nullptr, 1)["result"]["pong"], true);
  }
  RpcClient idle(port);  // an open, idle connection does not hold the shutdown up
  serve.Signal(SIGINT);
  EXPECT_EQ(serve.Wait(30.0), 0) << serve.Stderr();
  EXPECT_FALSE(idle.ReadLine(10.0).has_value());
  EXPECT_TRUE(idle.closed());
}

TEST(ServeProcess, LimitsFromTheCommandLineReachServerInfo) {
  ServeProcess serve({"--port", "0", "--workers", "3", "--queue", "7", "--timeout-s", "12.5",
                      "--max-line-bytes", "4096", "--max-connections", "9", "--models",
                      test::SourceDir() + "/models"});
  const std::uint16_t port = serve.Port();
  RpcClient client(port);
  const json info = client.Call("server.info", nullptr, 1)["result"];
  EXPECT_EQ(info["limits"], json({{"workers", 3},
                                  {"queue", 7},
                                  {"timeout_s", 12.5},
                                  {"max_line_bytes", 4096},
                                  {"max_connections", 9}}));
  EXPECT_EQ(info["token_required"], false);
  EXPECT_EQ(info["models_root"], true);
  // A relative path resolves under --models.
  json task = test::SmallTask();
  task["scene"].push_back({{"name", "toy"}, {"urdf", "objects/toy.urdf"}, {"pose", {{"xyz", {0.3, 0.8, 0.1}}}}});
  EXPECT_EQ(client.Call("task.validate", {{"task", task}}, 2)["result"]["valid"], true);
  client.SendRaw(std::string(5000, ' ') + "x\n");
  EXPECT_EQ(client.Receive()["error"]["code"], -32003);
  serve.Signal(SIGTERM);
  EXPECT_EQ(serve.Wait(30.0), 0);
}

std::string Shell(const std::string& command, int* exit_code) {
  const fs::path out = fs::temp_directory_path() / ("uamp_serve_cmd_" + std::to_string(::getpid()) + ".txt");
  const int status = std::system((command + " >" + out.string() + " 2>&1 </dev/null").c_str());
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream file(out);
  std::ostringstream text;
  text << file.rdbuf();
  fs::remove(out);
  return text.str();
}

TEST(ServeProcess, BadOptionsExitTwo) {
  const std::string uamp = std::string(UAMP_EXECUTABLE) + " serve";
  int code = 0;
  std::string output = Shell(uamp + " --workers 0", &code);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("worker"), std::string::npos) << output;
  output = Shell(uamp + " --port 0 --models /nonexistent/folder", &code);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("not a folder"), std::string::npos) << output;
  output = Shell(uamp + " --port banana", &code);
  EXPECT_EQ(code, 2) << output;
  output = Shell(uamp + " --help", &code);
  EXPECT_EQ(code, 0) << output;
  for (const char* option : {"--host", "--port", "--models", "--workers", "--queue", "--timeout-s",
                             "--max-line-bytes", "--max-connections", "--token-file", "--insecure"}) {
    EXPECT_NE(output.find(option), std::string::npos) << option;
  }
  // A port already taken.
  ServeProcess first({"--port", "0"});
  const std::uint16_t port = first.Port();
  output = Shell(uamp + " --port " + std::to_string(port), &code);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("cannot listen"), std::string::npos) << output;
  first.Signal(SIGTERM);
  EXPECT_EQ(first.Wait(30.0), 0);
}

// --token-file: read, checked, and required of every request but ping; a host other than loopback
// is refused without it (or --insecure).
TEST(ServeProcess, TokenFileAndNonLoopbackHosts) {
  const std::string uamp = std::string(UAMP_EXECUTABLE) + " serve --port 0";
  const fs::path folder = fs::temp_directory_path() / ("uamp_token_" + std::to_string(::getpid()));
  fs::create_directories(folder);
  const fs::path token_file = folder / "token";
  const std::string token = "a-secret-of-at-least-sixteen-bytes";
  std::ofstream(token_file) << token << "\n";
  fs::permissions(token_file, fs::perms::owner_read | fs::perms::owner_write);
  int code = 0;
  std::string output = Shell(uamp + " --host 0.0.0.0", &code);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("without a token"), std::string::npos) << output;
  output = Shell(uamp + " --token-file " + (folder / "missing").string(), &code);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("cannot read it"), std::string::npos) << output;
  std::ofstream(folder / "empty") << "\n";
  output = Shell(uamp + " --token-file " + (folder / "empty").string(), &code);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("empty"), std::string::npos) << output;
  std::ofstream(folder / "short") << "abc";
  output = Shell(uamp + " --token-file " + (folder / "short").string(), &code);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("at least 16 bytes"), std::string::npos) << output;

  // Any address with the token; the token from the file without its newline.
  {
    ServeProcess serve({"--port", "0", "--host", "0.0.0.0", "--token-file", token_file.string()});
    RpcClient client(serve.Port());
    EXPECT_EQ(client.Call("server.info", nullptr, 1)["error"]["code"], -32004);
    json request = test::Request("server.info", nullptr, 2);
    request["token"] = token;
    client.Send(request);
    EXPECT_EQ(client.Receive()["result"]["token_required"], true);
    EXPECT_EQ(client.Call("ping", nullptr, 3)["result"]["pong"], true);
    serve.Signal(SIGTERM);
    EXPECT_EQ(serve.Wait(30.0), 0);
  }
  {
    ServeProcess serve({"--port", "0", "--host", "0.0.0.0", "--insecure"});
    RpcClient client(serve.Port());
    EXPECT_EQ(client.Call("server.info", nullptr, 1)["result"]["token_required"], false);
    serve.Signal(SIGTERM);
    EXPECT_EQ(serve.Wait(30.0), 0);
  }
  fs::remove_all(folder);
}

// Strips the wall-clock "timing" members (the only ones that differ between two runs).
json WithoutTiming(json plan) {
  plan.erase("timing");
  for (json& step : plan["steps"]) step.erase("timing");
  return plan;
}

// The server's plan of a task is the plan `uamp plan` writes in a fresh process, also when other
// plans ran before it in the same server and while other plans run in parallel.
TEST(ServeProcess, PlanEqualsTheCommandLinePlan) {
  const fs::path dir = fs::temp_directory_path() / ("uamp_serve_same_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // The planner's budgets are counts (OMPL's work, NLopt's evaluations), so the optimisation stage
  // stays on: what differs between the server and the CLI is only what the server controls, OMPL's
  // process-global random numbers, and the load of the other workers.
  std::vector<json> tasks = {test::SmallTask(3), test::SmallTask(4), test::SmallTask(5)};
  tasks[2]["steps"][0]["base"] = {{"xyz", {1.5, -0.4, 1.2}}, {"rpy", {0, 0, 0.5}}};
  std::vector<json> expected;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const fs::path task_path = dir / ("task" + std::to_string(i) + ".json");
    std::ofstream(task_path) << tasks[i].dump(2);
    int code = 0;
    const std::string output = Shell("UAMP_DATA_DIR=" + test::SourceDir() + " " + UAMP_EXECUTABLE + " plan --no-timing -o " +
                                       (dir / "plan.json").string() + " " + task_path.string(),
                                   &code);
    ASSERT_LE(code, 1) << output;
    std::ifstream plan_file(dir / "plan.json");
    expected.push_back(json::parse(plan_file));
  }
  ServeProcess serve({"--port", "0", "--workers", "3"});
  const std::uint16_t port = serve.Port();
  // Meanwhile a third worker samples without end, drawing OMPL random numbers all along.
  RpcClient busy(port);
  busy.Send(test::Request("plan", {{"task", test::CageTask()}}, "cage"));
  WaitUntilRunning(port);
  RpcClient a(port);
  RpcClient b(port);
  // Each task twice, in different orders, two at a time.
  for (int round = 0; round < 2; ++round) {
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const std::size_t j = (i + 1 + round) % tasks.size();
      a.Send(test::Request("plan", {{"task", tasks[i]}}, static_cast<int>(i)));
      b.Send(test::Request("plan", {{"task", tasks[j]}}, static_cast<int>(j)));
      const json ra = a.Receive(300.0);
      const json rb = b.Receive(300.0);
      ASSERT_TRUE(ra.contains("result")) << ra;
      ASSERT_TRUE(rb.contains("result")) << rb;
      EXPECT_EQ(WithoutTiming(ra["result"]).dump(), expected[i].dump()) << "task " << i << " round " << round;
      EXPECT_EQ(WithoutTiming(rb["result"]).dump(), expected[j].dump()) << "task " << j << " round " << round;
    }
  }
  busy.Send(test::Request("cancel", {{"id", "cage"}}, "c"));
  serve.Signal(SIGTERM);
  EXPECT_EQ(serve.Wait(30.0), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uamp::server
