// The bad-input catalogue (tests/fuzz/README.md): each kind of bad input, at the boundary a user
// hits — the `uamp` executable (exit status 2 and a "pointer: message" line for a bad document, 1
// and a failure status with its reason for a plan that cannot be made) and the JSON-RPC server
// over a real loopback socket (-32602 with error.data.problems pointers, -32700, -32600, -32003,
// or a plan result with a failure status). Never a crash, a hang or a silent success.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "server/rpc_client.h"
#include "test_util.h"
#include "uamp/server/server.h"

namespace uamp {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::RpcClient;

std::string Quote(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

struct Outcome {
  int code = -1;    // exit status; -1: killed by a signal (a crash)
  std::string out;  // stdout
  std::string err;  // stderr
};

// A folder with the catalogue's URDF files, shared by the CLI (task files beside them) and the
// server (its model root).
const fs::path& Dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("uamp_bad_input_" + std::to_string(::getpid()));
    fs::create_directories(d);
    const std::string toy = test::ReadFile(test::SourceDir() + "/models/objects/toy.urdf");
    auto replace = [](std::string text, const std::string& from, const std::string& to) {
      const std::size_t at = text.find(from);
      if (at != std::string::npos) text.replace(at, from.size(), to);
      return text;
    };
    WriteFile(d / "toy_zero_mass.urdf",
              replace(replace(replace(replace(toy, "<mass value=\"0.05\"/>", "<mass value=\"0\"/>"),
                                      "ixx=\"1.76041666667e-05\"", "ixx=\"0\""),
                              "iyy=\"3e-05\"", "iyy=\"0\""),
                      "izz=\"1.76041666667e-05\"", "izz=\"0\""));
    WriteFile(d / "cycle.urdf", R"(<robot name="c">
  <link name="r"/><link name="b"/><link name="c"/>
  <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="cb" type="fixed"><parent link="c"/><child link="b"/></joint>
</robot>
)");
    WriteFile(d / "missing_parent.urdf", R"(<robot name="m">
  <link name="a"/><link name="b"/>
  <joint name="ab" type="fixed"><parent link="nope"/><child link="b"/></joint>
</robot>
)");
    WriteFile(d / "duplicate_link.urdf", R"(<robot name="d">
  <link name="a"/>
  <link name="b"/>
  <link name="a"/>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
</robot>
)");
    WriteFile(d / "duplicate_joint.urdf", R"(<robot name="d">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="j" type="fixed"><parent link="b"/><child link="c"/></joint>
</robot>
)");
    return d;
  }();
  return dir;
}

// Runs `uamp ARGUMENTS` in Dir() with the bundled models.
Outcome Uamp(const std::string& arguments) {
  static int counter = 0;
  const fs::path out = Dir() / ("out" + std::to_string(counter) + ".txt");
  const fs::path err = Dir() / ("err" + std::to_string(counter++) + ".txt");
  const std::string command = "cd " + Quote(Dir().string()) + " && UAMP_DATA_DIR=" + Quote(test::SourceDir()) +
                              " timeout -s KILL 600 " + Quote(UAMP_EXECUTABLE) + " " + arguments + " >" +
                              Quote(out.string()) + " 2>" + Quote(err.string()) + " </dev/null";
  const int status = std::system(command.c_str());
  Outcome run;
  run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = test::ReadFile(out);
  run.err = test::ReadFile(err);
  return run;
}

// `uamp COMMAND` on `task` written to NAME.json in Dir().
Outcome UampOnTask(const std::string& command, const std::string& name, const std::string& task_text,
               const std::string& extra = "") {
  WriteFile(Dir() / (name + ".json"), task_text);
  return Uamp(command + " " + name + ".json " + extra);
}

std::string Show(const Outcome& run) {
  return "exit " + std::to_string(run.code) + "\nstdout: " + run.out.substr(0, 2000) +
         "\nstderr: " + run.err.substr(0, 2000);
}

// A short free flight around a pillar (plans in a fraction of a second).
json Hop() {
  return json::parse(R"({
    "format": "uamp.task/1", "name": "hop",
    "start": {"base": {"xyz": [0, 0, 1.0]}},
    "scene": [{"name": "floor", "box": {"size": [6, 6, 0.02]}, "pose": {"xyz": [0, 0, -0.01]}},
              {"name": "pillar", "cylinder": {"radius": 0.15, "length": 2.0}, "pose": {"xyz": [0.8, 0, 1.0]}}],
    "steps": [{"action": "goto", "base": {"xyz": [1.6, 0.1, 1.0]}}],
    "planner": {"waypoints": 12, "seed": 3, "optimizer": "none"}
  })");
}

json Cabinet() {
  std::ifstream file(test::SourceDir() + "/examples/cabinet.json");
  return json::parse(file);
}

// The CLI's verdict on a bad document: exit 2, and a line "POINTER: ..." naming the value and
// containing `words`.
::testing::AssertionResult RejectedAt(const Outcome& run, const std::string& pointer, const std::string& words) {
  if (run.code != 2) return ::testing::AssertionFailure() << "expected exit 2; " << Show(run);
  std::istringstream lines(run.err);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(pointer + ": ", 0) == 0 && line.find(words) != std::string::npos) {
      return ::testing::AssertionSuccess();
    }
  }
  return ::testing::AssertionFailure() << "no line \"" << pointer << ": ..." << words << "...\"; " << Show(run);
}

// The CLI's verdict on a plan that cannot be made: exit 1, plan.json written with a failure status
// whose message contains `words`.
::testing::AssertionResult PlanFailsWith(const Outcome& run, const fs::path& plan_path, const std::string& words) {
  if (run.code != 1) return ::testing::AssertionFailure() << "expected exit 1; " << Show(run);
  json plan;
  try {
    plan = json::parse(test::ReadFile(plan_path));
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "no plan document: " << e.what() << "; " << Show(run);
  }
  const std::string message = plan.value("message", "");
  if (plan.value("status", "") == "success" || message.find(words) == std::string::npos ||
      (run.out + run.err).find(words) == std::string::npos) {
    return ::testing::AssertionFailure() << "expected a failure whose message has \"" << words << "\", got status "
                                         << plan.value("status", "?") << " message \"" << message << "\"; "
                                         << Show(run);
  }
  return ::testing::AssertionSuccess();
}

// The in-process server, its model root Dir(), on an ephemeral loopback port.
class Service {
 public:
  Service() {
    server::ServerOptions options;
    options.port = 0;
    options.models_dir = Dir().string();
    options.workers = 2;
    options.log = [](const std::string&) {};
    server_ = std::make_unique<server::Server>(options);
    thread_ = std::thread([this] { server_->Run(); });
  }
  ~Service() {
    server_->Stop();
    thread_.join();
  }
  std::uint16_t port() const { return server_->port(); }

 private:
  std::unique_ptr<server::Server> server_;
  std::thread thread_;
};

Service& TheService() {
  static Service* service = new Service();  // lives until the process ends
  return *service;
}

// The server's -32602 answer lists a problem at `pointer` (relative to params) containing `words`.
// With `prefix`, the problem's pointer need only start with `pointer`.
::testing::AssertionResult InvalidParamsAt(const json& response, const std::string& pointer,
                                           const std::string& words, bool prefix = false) {
  if (!response.contains("error") || response["error"].value("code", 0) != server::error::kInvalidParams) {
    return ::testing::AssertionFailure() << "expected -32602, got " << response.dump().substr(0, 2000);
  }
  for (const json& p : response["error"]["data"]["problems"]) {
    const std::string at = p.value("pointer", "");
    if ((prefix ? at.rfind(pointer, 0) == 0 : at == pointer) && p.value("message", "").find(words) != std::string::npos) {
      return ::testing::AssertionSuccess();
    }
  }
  return ::testing::AssertionFailure() << "no problem at " << pointer << " with \"" << words << "\" in "
                                       << response.dump().substr(0, 2000);
}

::testing::AssertionResult ErrorCode(const json& response, int code) {
  if (response.contains("error") && response["error"].value("code", 0) == code &&
      !response["error"].value("message", "").empty()) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "expected error " << code << ", got " << response.dump().substr(0, 2000);
}

json Validate(RpcClient& client, const json& task, int id = 1) {
  return client.Call("task.validate", {{"task", task}}, id);
}

// --- NaN, Inf and huge numbers -------------------------------------------------------------------

TEST(BadInput, NonFiniteNumbersAreNotJson) {
  std::string text = Hop().dump();
  const std::string start = "[0,0,1.0]";
  ASSERT_NE(text.find(start), std::string::npos);
  // The bad number and its element of the pose.
  for (const auto& [bad, index] :
       std::vector<std::pair<std::string, std::string>>{{"[1e999,0,1.0]", "0"},
                                                        {"[NaN,0,1.0]", "0"},
                                                        {"[0,-Infinity,1.0]", "1"},
                                                        {"[0,0,inf]", "2"}}) {
    std::string doc = text;
    const std::size_t at = doc.find(start);
    doc.replace(at, start.size(), bad);
    const std::size_t column = at + bad.find_first_not_of("[0,") + 1;
    const Outcome run = UampOnTask("validate", "non_finite", doc);
    EXPECT_EQ(run.code, 2) << bad << "\n" << Show(run);
    EXPECT_NE(run.err.find(":1:" + std::to_string(column) + ": not valid JSON (at /"),
              std::string::npos)
        << bad << "\n"
        << Show(run);
    RpcClient client(TheService().port());
    const std::string prefix =
        R"({"jsonrpc":"2.0","id":1,"method":"task.validate","params":{"task":)";
    client.SendRaw(prefix + doc + "}}\n");
    const json response = client.Receive();
    EXPECT_TRUE(ErrorCode(response, server::error::kParseError)) << bad;
    EXPECT_TRUE(response["id"].is_null());
    EXPECT_EQ(response["error"]["data"]["column"], prefix.size() + column) << response;
    const std::string pointer = response["error"]["data"]["pointer"].get<std::string>();
    EXPECT_TRUE(pointer.starts_with("/params/task/") && pointer.ends_with("/" + index)) << response;
  }
}

TEST(BadInput, HugeNumbersInPosesFailWithAReason) {
  json task = Hop();
  task["start"]["base"]["xyz"] = {1e300, 0, 1};
  Outcome run = UampOnTask("plan", "huge_start", task.dump(), "-o huge_start.plan.json");
  EXPECT_TRUE(PlanFailsWith(run, Dir() / "huge_start.plan.json", "outside its limits"));
  task = Hop();
  task["steps"][0]["base"]["xyz"] = {1.6, -1e300, 1};
  run = UampOnTask("plan", "huge_goal", task.dump(), "-o huge_goal.plan.json");
  EXPECT_TRUE(PlanFailsWith(run, Dir() / "huge_goal.plan.json", "out of reach"));
  task = Hop();
  task["scene"][1]["pose"]["xyz"] = {1e300, 1e300, 1e300};  // a pillar far away: plans
  run = UampOnTask("plan", "huge_obstacle", task.dump(), "-o huge_obstacle.plan.json");
  EXPECT_EQ(run.code, 0) << Show(run);
  task = Hop();
  task["scene"][1]["cylinder"]["length"] = 1e300;
  run = UampOnTask("validate", "huge_size", task.dump());
  EXPECT_TRUE(RejectedAt(run, "/scene/1/cylinder/length", "at most"));
  // The server: a failure status with its reason.
  RpcClient client(TheService().port());
  task = Hop();
  task["steps"][0]["base"]["xyz"] = {1.6, -1e300, 1};
  const json response = client.Call("plan", {{"task", task}}, 7, 300.0);
  ASSERT_TRUE(response.contains("result")) << response.dump().substr(0, 2000);
  EXPECT_NE(response["result"]["status"], "success");
  EXPECT_NE(response["result"]["message"].get<std::string>().find("out of reach"), std::string::npos)
      << response["result"]["message"];
}

TEST(BadInput, HugeNumbersInOptionsAreRejected) {
  struct Case {
    std::string pointer;
    json value;
    std::string words;
  };
  const std::vector<Case> cases = {
      {"/planner/sampling_time_s", 1e300, "at most 3600 s"},
      {"/planner/time_limit_s", 1e300, "at most 86400 s"},
      {"/planner/waypoints", 1e12, "between 2 and 1000"},
      {"/planner/seed", 1e20, "between 0 and 4294967295"},
      {"/planner/safety_distance", 1e300, "at most 1 m"},
      {"/planner/velocity_weight", 1e300, "at most 1e+06"},
      {"/planner/acceleration_weight", 1e300, "at most 1e+06"},
      {"/simulation/delay_s", 1e300, "at most 1 s"},
      {"/simulation/duration_margin_s", 1e300, "between 0 s and 600 s"},
      {"/simulation/wind/0", 1e300, "at most 100 N"},
      {"/simulation/wind/2", -1e300, "at least -100 N"},
  };
  RpcClient client(TheService().port());
  for (const Case& c : cases) {
    json task = Hop();
    task["simulation"] = {{"wind", {0, 0, 0}}};
    task[json::json_pointer(c.pointer)] = c.value;
    const Outcome run = UampOnTask("validate", "huge_option", task.dump());
    EXPECT_TRUE(RejectedAt(run, c.pointer, c.words)) << c.pointer;
    EXPECT_TRUE(InvalidParamsAt(client.Call("plan", {{"task", task}}, 1), "/task" + c.pointer, c.words))
        << c.pointer;
  }
  // A request's timeout_s beyond the server's is capped by it; a non-number or <= 0 is refused.
  EXPECT_TRUE(InvalidParamsAt(client.Call("plan", {{"task", Hop()}, {"timeout_s", -1}}, 2), "/timeout_s", "> 0"));
  EXPECT_TRUE(InvalidParamsAt(client.Call("plan", {{"task", Hop()}, {"timeout_s", "1"}}, 3), "/timeout_s", "> 0"));
  const json capped = client.Call("plan", {{"task", Hop()}, {"timeout_s", 1e300}}, 4, 300.0);
  ASSERT_TRUE(capped.contains("result")) << capped.dump().substr(0, 2000);
  EXPECT_EQ(capped["result"]["status"], "success");
  // The server's own limits.
  for (const std::string option : {"--timeout-s 1e300", "--timeout-s nan", "--workers 100000000000",
                                    "--max-line-bytes 1e30", "--queue -5"}) {
    const Outcome serve = Uamp("serve --port 0 " + option);
    EXPECT_EQ(serve.code, 2) << option << "\n" << Show(serve);
    EXPECT_FALSE(serve.err.empty()) << option;
  }
}

// --- Joint values, goals ---------------------------------------------------------------------------

TEST(BadInput, JointValuesOutsideTheirLimits) {
  json task = Hop();
  task["start"]["joints"] = {{"arm_1", 10.0}};
  Outcome run = UampOnTask("validate", "joint_start", task.dump());
  EXPECT_TRUE(RejectedAt(run, "/start/joints/arm_1", "outside the limits"));
  task = Cabinet();
  task["scene"][1]["joints"]["door_hinge"] = -3.0;
  run = UampOnTask("validate", "joint_object", task.dump());
  EXPECT_TRUE(RejectedAt(run, "/scene/1/joints/door_hinge", "outside the limits"));
  task = Cabinet();
  task["steps"][1]["to"] = 40.0;
  run = UampOnTask("validate", "joint_goal", task.dump());
  EXPECT_TRUE(RejectedAt(run, "/steps/1/to", "outside the limits"));
  RpcClient client(TheService().port());
  EXPECT_TRUE(InvalidParamsAt(client.Call("plan", {{"task", task}}, 1), "/task/steps/1/to", "outside the limits"));
}

TEST(BadInput, UnreachableGoalFailsWithAReason) {
  json task = Hop();
  task["steps"][0] = {{"action", "goto"}, {"ee", {{"xyz", {50, 0, 1}}}}};
  const Outcome run = UampOnTask("plan", "unreachable", task.dump(), "-o unreachable.plan.json");
  EXPECT_TRUE(PlanFailsWith(run, Dir() / "unreachable.plan.json", "out of reach"));
}

TEST(BadInput, GoalInsideAnObstacleFailsWithAReason) {
  json task = Hop();
  task["steps"][0]["base"]["xyz"] = {0.8, 0, 1.0};  // the pillar's axis
  const Outcome run = UampOnTask("plan", "in_obstacle", task.dump(), "-o in_obstacle.plan.json");
  EXPECT_TRUE(PlanFailsWith(run, Dir() / "in_obstacle.plan.json", "collision"));
  EXPECT_NE((run.out + run.err).find("pillar"), std::string::npos) << Show(run);
  RpcClient client(TheService().port());
  const json response = client.Call("plan", {{"task", task}}, 1, 300.0);
  ASSERT_TRUE(response.contains("result")) << response.dump().substr(0, 2000);
  EXPECT_NE(response["result"]["status"], "success");
  EXPECT_NE(response["result"]["message"].get<std::string>().find("pillar"), std::string::npos);
}

// --- Sizes -----------------------------------------------------------------------------------------

TEST(BadInput, ZeroOrNegativeSizesAreRejected) {
  struct Case {
    std::string pointer;
    json object;
  };
  const std::vector<Case> cases = {
      {"/scene/2/box/size/0", {{"name", "x"}, {"box", {{"size", {0, 1, 1}}}}}},
      {"/scene/2/box/size/2", {{"name", "x"}, {"box", {{"size", {1, 1, -0.5}}}}}},
      {"/scene/2/cylinder/radius", {{"name", "x"}, {"cylinder", {{"radius", -1}, {"length", 1}}}}},
      {"/scene/2/cylinder/length", {{"name", "x"}, {"cylinder", {{"radius", 1}, {"length", 0}}}}},
      {"/scene/2/sphere/radius", {{"name", "x"}, {"sphere", {{"radius", 0}}}}},
  };
  RpcClient client(TheService().port());
  for (const Case& c : cases) {
    json task = Hop();
    task["scene"].push_back(c.object);
    task["scene"][2]["pose"] = {{"xyz", {-2, 0, 1}}};
    EXPECT_TRUE(RejectedAt(UampOnTask("validate", "size", task.dump()), c.pointer, "positive")) << c.pointer;
    EXPECT_TRUE(InvalidParamsAt(client.Call("plan", {{"task", task}}, 2), "/task" + c.pointer, "positive"))
        << c.pointer;
  }
}

// --- URDFs -----------------------------------------------------------------------------------------

TEST(BadInput, BrokenUrdfsNameTheirProblem) {
  struct Case {
    std::string file;
    std::string words;
  };
  const std::vector<Case> cases = {
      {"cycle.urdf", "closes a kinematic loop"},
      {"missing_parent.urdf", "parent link 'nope' does not exist"},
      {"duplicate_link.urdf", "duplicate link name"},
      {"duplicate_joint.urdf", "duplicate joint name"},
  };
  RpcClient client(TheService().port());
  for (const Case& c : cases) {
    json task = Hop();
    task["scene"].push_back({{"name", "thing"}, {"urdf", c.file}, {"pose", {{"xyz", {-2, 0, 0.5}}}}});
    EXPECT_TRUE(RejectedAt(UampOnTask("validate", "urdf", task.dump()), "/scene/2/urdf", c.words)) << c.file;
    EXPECT_TRUE(InvalidParamsAt(client.Call("plan", {{"task", task}}, 1), "/task/scene/2/urdf", c.words)) << c.file;
  }
}

TEST(BadInput, ZeroMassObjectIsSimulatedAsTheMinimumMass) {
  // Massless bodies get ODE's minimum (1 g, sim/src/physics.cpp) rather than an ODE assertion:
  // the toy is picked and put back where it was; the simulation runs to the end with a status per step.
  json task = Cabinet();
  task["scene"][3]["urdf"] = "toy_zero_mass.urdf";
  task["steps"] = json::parse(R"([{"action": "pick", "object": "toy"},
                                  {"action": "place", "object": "toy", "pose": {"xyz": [0.05, 1.2, 0.752]}}])");
  task["planner"]["optimizer"] = "none";
  const Outcome run = UampOnTask("plan-and-simulate", "zero_mass", task.dump(), "--out zero_mass_out");
  ASSERT_LE(run.code, 1) << Show(run);
  ASSERT_GE(run.code, 0) << Show(run);
  const json sim = json::parse(test::ReadFile(Dir() / "zero_mass_out" / "sim.json"));
  ASSERT_EQ(sim["steps"].size(), 2u) << sim.dump().substr(0, 2000);
  for (const json& step : sim["steps"]) EXPECT_TRUE(step.contains("success")) << step.dump().substr(0, 500);
}

// --- Size of the input -----------------------------------------------------------------------------

TEST(BadInput, ThousandSceneObjectsPlan) {
  json task = Hop();
  task["scene"] = json::array();
  task["scene"].push_back({{"name", "floor"}, {"box", {{"size", {8, 8, 0.02}}}}, {"pose", {{"xyz", {0, 0, -0.01}}}}});
  for (int i = 0; i < 1000; ++i) {
    task["scene"].push_back({{"name", "b" + std::to_string(i)},
                             {"box", {{"size", {0.05, 0.05, 0.05}}}},
                             {"pose", {{"xyz", {3.0 + 0.1 * (i % 30), -1.5 + 0.1 * (i / 30), 0.5}}}}});
  }
  const Outcome run = UampOnTask("plan", "thousand", task.dump(), "-o thousand.plan.json");
  EXPECT_EQ(run.code, 0) << Show(run);
  RpcClient client(TheService().port());
  const json response = Validate(client, task);
  ASSERT_TRUE(response.contains("result")) << response.dump().substr(0, 2000);
  EXPECT_TRUE(response["result"]["valid"].get<bool>());
}

TEST(BadInput, TenMegabyteTask) {
  json task = Hop();
  task["extensions"] = {{"blob", std::string(10 << 20, 'x')}};
  const Outcome run = UampOnTask("validate", "ten_mb", task.dump());
  EXPECT_EQ(run.code, 0) << Show(run);
  EXPECT_EQ(run.out, "valid\n");
  RpcClient client(TheService().port());
  json response = Validate(client, task);
  ASSERT_TRUE(response.contains("result")) << response.dump().substr(0, 2000);
  EXPECT_TRUE(response["result"]["valid"].get<bool>());
  // Beyond the server's line limit (16 MiB): -32003, and the connection stays usable.
  task["extensions"]["blob"] = std::string(17 << 20, 'x');
  client.Send(test::Request("task.validate", {{"task", task}}, 2));
  response = client.Receive();
  EXPECT_TRUE(ErrorCode(response, server::error::kTooLarge));
  EXPECT_TRUE(client.Call("ping", nullptr, 3).contains("result"));
}

TEST(BadInput, DeepNesting) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  Outcome run = UampOnTask("validate", "deep", deep);
  EXPECT_EQ(run.code, 2) << Show(run);
  EXPECT_NE(run.err.find("nest deeper than 128"), std::string::npos) << Show(run);
  json task = Hop();
  json nested = json::array();
  for (int i = 0; i < 200; ++i) nested = json::array({nested});
  task["name"] = nested;
  run = UampOnTask("validate", "deep_name", task.dump());
  EXPECT_EQ(run.code, 2) << Show(run);
  EXPECT_NE(run.err.find("/name"), std::string::npos) << Show(run);
  RpcClient client(TheService().port());
  client.SendRaw(R"({"jsonrpc":"2.0","id":1,"method":"task.validate","params":{"task":)" + deep + "}}\n");
  EXPECT_TRUE(ErrorCode(client.Receive(), server::error::kInvalidRequest));
  EXPECT_TRUE(InvalidParamsAt(client.Call("plan", {{"task", task}}, 2), "/task/name/0/0/0", "deeper than 128", true));
}

// --- Wrong types everywhere ------------------------------------------------------------------------

// Every leaf of the bundled cabinet task, replaced by a value of every other JSON type: the server
// and the CLI reject the document with a problem at the leaf or at one of its parents (a pose form
// or an object kind may be what is wrong), never planning from it.
TEST(BadInput, WrongTypesEverywhere) {
  const json cabinet = Cabinet();
  const json flat = cabinet.flatten();
  const std::vector<json> replacements = {json("text"), json(3.5), json(true), json(nullptr), json::object(),
                                          json::array({1})};
  auto kind = [](const json& v) { return v.is_number() ? 1 : static_cast<int>(v.type()); };
  RpcClient client(TheService().port());
  int checked = 0;
  int id = 0;
  for (const auto& [pointer, value] : flat.items()) {
    for (const json& replacement : replacements) {
      if (kind(replacement) == kind(value)) continue;
      json task = cabinet;
      task[json::json_pointer(pointer)] = replacement;
      const json response = client.Call("plan", {{"task", task}}, ++id);
      ASSERT_TRUE(ErrorCode(response, server::error::kInvalidParams))
          << pointer << " = " << replacement.dump() << ": " << response.dump().substr(0, 1000);
      bool located = false;
      for (const json& p : response["error"]["data"]["problems"]) {
        const std::string at = p["pointer"].get<std::string>().substr(std::string("/task").size());
        // At the leaf, at a parent (a pose form, an object kind), or inside what replaced it.
        located = located || pointer.rfind(at, 0) == 0 || at.rfind(pointer + "/", 0) == 0;
      }
      EXPECT_TRUE(located) << pointer << " = " << replacement.dump() << ": " << response.dump().substr(0, 1000);
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
  // The same at the command line, for a few.
  for (const std::string pointer : {"/steps/1/to", "/scene/0/box/size/1", "/planner/seed", "/robot"}) {
    json task = cabinet;
    task[json::json_pointer(pointer)] = json::array({"wrong"});
    EXPECT_TRUE(RejectedAt(UampOnTask("validate", "wrong_type", task.dump()), pointer, "")) << pointer;
  }
}

}  // namespace
}  // namespace uamp
