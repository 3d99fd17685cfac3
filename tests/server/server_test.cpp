// End-to-end tests of the JSON-RPC server: a real Server on a real loopback socket, the real task
// parser and planner, clients on plain POSIX sockets. Every method, every error code a client can
// provoke, batches, notifications, cancel, timeout, busy, the line limit, the model root, 32
// concurrent clients, and the same plan as `uamp plan`.
//
// Only one timed assertion: the contract's "a cancel mid-plan returns -32800 within 1 s", checked
// with the bound kCancelBound (documented there). Other durations are printed, not asserted.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "rpc_client.h"
#include "test_server.h"
#include "test_util.h"
#include "uamp/server/server.h"

namespace uamp::server {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::RpcClient;
using Clock = std::chrono::steady_clock;

TEST(Server, PingAndServerInfo) {
  ServerOptions options = Options(3, 5);
  options.timeout_s = 42.0;
  TestServer server(options);
  RpcClient client(server.port());
  const json pong = client.Call("ping", nullptr, 1);
  ASSERT_TRUE(IsResult(pong, 1));
  EXPECT_EQ(pong["result"], json({{"pong", true}}));
  EXPECT_TRUE(IsResult(client.Call("ping", json::object(), "a"), "a"));  // empty params are "none"
  EXPECT_TRUE(IsResult(client.Call("ping", json::array(), 2.5), 2.5));

  const json info = client.Call("server.info", nullptr, 2);
  ASSERT_TRUE(IsResult(info, 2));
  const json& r = info["result"];
  EXPECT_EQ(r["version"], UAMP_VERSION);
  EXPECT_EQ(r["protocol_version"], 1);
  EXPECT_EQ(r["robots"], json::array({"uam"}));
  EXPECT_EQ(r["samplers"].size(), 9u);
  EXPECT_EQ(r["samplers"][0], "RRTConnect");
  EXPECT_EQ(r["optimizers"], json::array({"AUGLAG", "SLSQP", "CCSAQ", "none"}));
  EXPECT_EQ(r["workers"], 3);
  EXPECT_EQ(r["limits"]["workers"], 3);
  EXPECT_EQ(r["limits"]["queue"], 5);
  EXPECT_EQ(r["limits"]["timeout_s"], 42.0);
  EXPECT_EQ(r["limits"]["max_line_bytes"], 64 * 1024);
  EXPECT_EQ(r["load"], json({{"running", 0}, {"queued", 0}}));
  EXPECT_EQ(r["simulation_format"], "uamp.sim/1");
  for (const char* m : {"ping", "server.info", "task.validate", "plan", "simulate",
                        "plan_and_simulate", "bench.run", "robustness", "cancel"}) {
    EXPECT_NE(std::find(r["methods"].begin(), r["methods"].end(), m), r["methods"].end()) << m;
  }
}

// bench.run: one run of the suite its options define; a name, index or option of another suite is
// refused with a pointer to it.
TEST(Server, BenchRun) {
  TestServer server(Options());
  RpcClient client(server.port());
  json suite = {{"suite", "clutter"},   {"runs", 1},         {"seed", 1},
                {"time_s", 0.2},        {"samplers", "RRTConnect"},
                {"refinements", "simplifier"}, {"models", "vkc"},
                {"explicit_factors", true},    {"max_problems", 1}, {"task_runs", 0}};
  const json ok = client.Call("bench.run", {{"suite", suite}, {"index", 0}, {"name", "clutter/window"}}, 1);
  ASSERT_TRUE(ok.contains("result")) << ok.dump();
  EXPECT_EQ(ok["result"]["name"], "clutter/window");
  EXPECT_TRUE(ok["result"]["run"]["plan_status"].is_string()) << ok.dump();
  const json wrong_name =
      client.Call("bench.run", {{"suite", suite}, {"index", 0}, {"name", "cabinet/00_pick"}}, 2);
  EXPECT_EQ(wrong_name["error"]["code"], -32602) << wrong_name.dump();
  EXPECT_EQ(wrong_name["error"]["data"]["problems"][0]["pointer"], "/name") << wrong_name.dump();
  const json wrong_index =
      client.Call("bench.run", {{"suite", suite}, {"index", 7}, {"name", "clutter/window"}}, 3);
  EXPECT_EQ(wrong_index["error"]["data"]["problems"][0]["pointer"], "/index") << wrong_index.dump();
  suite["samplers"] = "RRT*";
  const json wrong_sampler =
      client.Call("bench.run", {{"suite", suite}, {"index", 0}, {"name", "clutter/window"}}, 4);
  EXPECT_EQ(wrong_sampler["error"]["data"]["problems"][0]["pointer"], "/suite")
      << wrong_sampler.dump();
  EXPECT_NE(wrong_sampler["error"]["message"].get<std::string>().find("unknown sampler 'RRT*'"),
            std::string::npos)
      << wrong_sampler.dump();
}

TEST(Server, TaskValidate) {
  TestServer server(Options());
  RpcClient client(server.port());
  const json ok = client.Call("task.validate", {{"task", test::SmallTask()}}, 1);
  ASSERT_TRUE(IsResult(ok, 1));
  EXPECT_EQ(ok["result"]["valid"], true);
  EXPECT_EQ(ok["result"]["problems"], json::array());

  json task = test::SmallTask();
  task["steps"][0] = {{"action", "pick"}, {"object", "toyy"}};
  task["scene"][0]["colour"] = "red";
  const json bad = client.Call("task.validate", {{"task", task}}, 2);
  ASSERT_TRUE(IsResult(bad, 2));  // an invalid document is a result of task.validate
  EXPECT_EQ(bad["result"]["valid"], false);
  const json& problems = bad["result"]["problems"];
  ASSERT_EQ(problems.size(), 2u) << problems.dump();
  EXPECT_EQ(problems[0]["pointer"], "/scene/0/colour");
  EXPECT_EQ(problems[1]["pointer"], "/steps/0/object");
  EXPECT_NE(problems[1]["message"].get<std::string>().find("no object named \"toyy\""), std::string::npos)
      << problems[1];
}

TEST(Server, PlanReturnsThePlanDocument) {
  TestServer server(Options());
  RpcClient client(server.port());
  const json response = client.Call("plan", {{"task", test::SmallTask()}}, 7);
  ASSERT_TRUE(IsResult(response, 7));
  const json& plan = response["result"];
  EXPECT_EQ(plan["format"], "uamp.plan/1");
  EXPECT_EQ(plan["task"], "hop");
  EXPECT_EQ(plan["status"], "success") << plan["message"];
  ASSERT_EQ(plan["steps"].size(), 1u);
  EXPECT_EQ(plan["steps"][0]["action"], "goto");
  EXPECT_GT(plan["steps"][0]["trajectory"]["times"].size(), 1u);

  // A planning failure is a result, not an error: a goal inside an obstacle.
  json blocked = test::SmallTask();
  blocked["steps"][0]["base"]["xyz"] = {0.8, 0.0, 1.0};
  const json failed = client.Call("plan", {{"task", blocked}}, 8);
  ASSERT_TRUE(IsResult(failed, 8));
  EXPECT_NE(failed["result"]["status"], "success");
  EXPECT_EQ(failed["result"]["failed_step"], 0);
  EXPECT_FALSE(failed["result"]["message"].get<std::string>().empty());
}

json WithoutTiming(json document) {
  document.erase("timing");
  if (document.contains("steps")) {
    for (json& step : document["steps"]) step.erase("timing");
  }
  return document;
}

TEST(Server, SimulateAndPlanAndSimulate) {
  TestServer server(Options());
  RpcClient client(server.port());
  json task = test::SmallTask();
  task["simulation"] = {{"duration_margin_s", 0.5}};
  const json both = client.Call("plan_and_simulate", {{"task", task}}, 1, 600.0);
  ASSERT_TRUE(IsResult(both, 1));
  const json& plan = both["result"]["plan"];
  const json& simulation = both["result"]["simulation"];
  EXPECT_EQ(plan["format"], "uamp.plan/1");
  EXPECT_EQ(plan["status"], "success") << plan["message"];
  EXPECT_EQ(simulation["format"], "uamp.sim/1");
  EXPECT_EQ(simulation["task"], "hop");
  ASSERT_EQ(simulation["steps"].size(), 1u) << simulation.dump().substr(0, 2000);
  EXPECT_GT(simulation["timeseries"]["data"].size(), 100u);  // >= 100 Hz over > 1 s
  EXPECT_EQ(simulation["timeseries"]["rate_hz"], 100);

  // `simulate` of the same plan gives the same simulation (deterministic, timing aside).
  const json again = client.Call("simulate", {{"task", task}, {"plan", plan}}, 2, 600.0);
  ASSERT_TRUE(IsResult(again, 2));
  EXPECT_EQ(WithoutTiming(again["result"]).dump(), WithoutTiming(simulation).dump());

  // A broken plan document is invalid params, with a pointer into it.
  json broken = plan;
  broken["format"] = "uamp.plan/0";
  const json bad = client.Call("simulate", {{"task", task}, {"plan", broken}}, 3);
  ASSERT_TRUE(IsError(bad, error::kInvalidParams, 3));
  EXPECT_EQ(bad["error"]["data"]["problems"][0]["pointer"], "/plan/format") << bad;
  const json missing = client.Call("simulate", {{"task", task}}, 4);
  ASSERT_TRUE(IsError(missing, error::kInvalidParams, 4));
  EXPECT_EQ(missing["error"]["data"]["problems"][0]["pointer"], "/plan") << missing;
}

// robustness: trials of one plan, each the simulation `simulate` gives with the trial's seed; a
// parameter's problems under /params; cancel stops it.
TEST(Server, Robustness) {
  TestServer server(Options());
  RpcClient client(server.port());
  json task = test::SmallTask();
  task["simulation"] = {{"duration_margin_s", 0.5}};
  const json plan = client.Call("plan", {{"task", task}}, 1, 600.0);
  ASSERT_TRUE(IsResult(plan, 1));
  const json r =
      client.Call("robustness",
                  {{"task", task}, {"plan", plan["result"]}, {"trials", 3}, {"seed", 9}}, 2, 600.0);
  ASSERT_TRUE(IsResult(r, 2));
  const json& doc = r["result"];
  EXPECT_EQ(doc["format"], "uamp.robustness/1");
  EXPECT_EQ(doc["trials"], 3);
  EXPECT_EQ(doc["success"]["successes"], 3) << doc.dump().substr(0, 2000);
  ASSERT_EQ(doc["trial_outcomes"].size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const json& trial = doc["trial_outcomes"][k];
    json seeded = task;
    seeded["simulation"]["seed"] = trial["seed"];
    EXPECT_EQ(trial["sampled"]["/simulation/seed"], trial["seed"]);
    const json sim =
        client.Call("simulate", {{"task", seeded}, {"plan", plan["result"]}}, 10 + k, 600.0);
    ASSERT_TRUE(IsResult(sim, 10 + k));
    EXPECT_EQ(trial["status"], sim["result"]["status"]);
    EXPECT_EQ(trial["simulated_s"], sim["result"]["totals"]["simulated_s"]);
    ASSERT_EQ(trial["steps"].size(), sim["result"]["steps"].size());
    EXPECT_EQ(trial["steps"][0]["message"], sim["result"]["steps"][0]["message"]);
    // The same 100 Hz samples: the same largest position error.
    EXPECT_NEAR(trial["errors"]["position_max_m"].get<double>(),
                sim["result"]["tracking"]["position_max_m"].get<double>(), 1e-12);
  }
  // Without a plan the server plans first; a parameter's problem points into params.params.
  const json params = {{"format", "uamp.robustness-params/1"},
                       {"parameters", {{"/simulation/delay_s", {{"uniform", {0.01, 0.03}}}}}}};
  const json varied =
      client.Call("robustness", {{"task", task}, {"trials", 2}, {"params", params}}, 3, 600.0);
  ASSERT_TRUE(IsResult(varied, 3));
  for (const json& trial : varied["result"]["trial_outcomes"]) {
    EXPECT_GE(trial["sampled"]["/simulation/delay_s"].get<double>(), 0.01);
    EXPECT_LT(trial["sampled"]["/simulation/delay_s"].get<double>(), 0.03);
  }
  const json unknown = client.Call("robustness",
                                   {{"task", task},
                                    {"plan", plan["result"]},
                                    {"trials", 2},
                                    {"params",
                                     {{"format", "uamp.robustness-params/1"},
                                      {"parameters", {{"/simulation/gust", {{"fixed", 1}}}}}}}},
                                   4);
  ASSERT_TRUE(IsError(unknown, error::kInvalidParams, 4));
  EXPECT_EQ(unknown["error"]["data"]["problems"][0]["pointer"],
            "/params/parameters/~1simulation~1gust")
      << unknown;
  const json bad =
      client.Call("robustness",
                  {{"task", task},
                   {"plan", plan["result"]},
                   {"trials", 2},
                   {"params",
                    {{"format", "uamp.robustness-params/1"},
                     {"parameters", {{"/simulation/delay_s", {{"uniform", {2, 1}}}}}}}}},
                  5);
  ASSERT_TRUE(IsError(bad, error::kInvalidParams, 5));
  EXPECT_EQ(bad["error"]["data"]["problems"][0]["pointer"],
            "/params/parameters/~1simulation~1delay_s/uniform")
      << bad;
  const json no_trials = client.Call("robustness", {{"task", task}, {"trials", 0}}, 6);
  ASSERT_TRUE(IsError(no_trials, error::kInvalidParams, 6));
  EXPECT_EQ(no_trials["error"]["data"]["problems"][0]["pointer"], "/trials") << no_trials;
  const json bad_seed = client.Call("robustness", {{"task", task}, {"trials", 1}, {"seed", -1}}, 7);
  ASSERT_TRUE(IsError(bad_seed, error::kInvalidParams, 7));
  // Cancel stops a long run.
  client.Send(test::Request(
      "robustness", {{"task", task}, {"plan", plan["result"]}, {"trials", 100000}}, "long"));
  WaitUntilRunning(server.port(), 1);
  client.Send(test::Request("cancel", {{"id", "long"}}, "c"));
  std::map<std::string, json> answers;
  for (int i = 0; i < 2; ++i) {
    const json a = client.Receive(120.0);
    answers[a["id"].get<std::string>()] = a;
  }
  EXPECT_TRUE(IsError(answers["long"], error::kCancelled, "long"));
  EXPECT_EQ(answers["c"]["result"]["cancelled"], true);
}

TEST(Server, CancelMidSimulationAnswersWithinOneSecond) {
  TestServer server(Options(1, 4));
  RpcClient client(server.port());
  json task = test::SmallTask();
  task["planner"]["optimizer"] = "none";
  task["simulation"] = {{"duration_margin_s", 600.0}};  // minutes of simulated hovering
  const json plan = client.Call("plan", {{"task", task}}, "p", 600.0);
  ASSERT_TRUE(IsResult(plan, "p"));
  client.Send(test::Request("simulate", {{"task", task}, {"plan", plan["result"]}}, "s"));
  WaitUntilRunning(server.port(), 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const Clock::time_point t = Clock::now();
  client.Send(test::Request("cancel", {{"id", "s"}}, "c"));
  std::map<std::string, json> answers;
  double seconds = -1.0;
  for (int i = 0; i < 2; ++i) {
    const json r = client.Receive(60.0);
    if (r["id"] == "s") seconds = SecondsSince(t);
    answers[r["id"].get<std::string>()] = r;
  }
  std::printf("cancel during the simulation answered after %.3f s\n", seconds);
  EXPECT_TRUE(IsError(answers["s"], error::kCancelled, "s"));
  EXPECT_EQ(answers["c"]["result"]["cancelled"], true);
  EXPECT_LE(seconds, kCancelBound);
}

TEST(Server, ParseErrors) {
  TestServer server(Options());
  RpcClient client(server.port());
  client.SendRaw("{\"jsonrpc\": \"2.0\", \"id\": 1, \"method\": \"pi\n");  // truncated
  const json truncated = client.Receive();
  EXPECT_TRUE(IsError(truncated, error::kParseError, nullptr));
  EXPECT_EQ(
      truncated["error"]["message"],
      "parse error: line 1, column 39 (at /method): syntax error while parsing value - invalid "
      "string: missing closing quote")
      << truncated;
  EXPECT_EQ(truncated["error"]["data"],
            (json{{"line", 1}, {"column", 39}, {"pointer", "/method"}}));

  client.SendRaw("{\"jsonrpc\": \"2.0\", \"id\": 1, \"method\": \"p\xff\xfeng\"}\n");  // not UTF-8
  const json utf8 = client.Receive();
  EXPECT_TRUE(IsError(utf8, error::kParseError, nullptr));
  EXPECT_NE(utf8["error"]["message"].get<std::string>().find("UTF-8"), std::string::npos) << utf8;
  EXPECT_EQ(utf8["error"]["data"], (json{{"line", 1}, {"column", 39}, {"pointer", "/method"}}));

  // A number too large for a double: at its column, with the pointer into the request line.
  client.SendRaw(
      R"({"jsonrpc":"2.0","id":1,"method":"task.validate","params":{"task":{"a":[1e999]}}})"
      "\n");
  const json overflow = client.Receive();
  EXPECT_TRUE(IsError(overflow, error::kParseError, nullptr));
  EXPECT_EQ(
      overflow["error"]["message"],
      "parse error: line 1, column 73 (at /params/task/a/0): number 1e999 does not fit a double")
      << overflow;
  EXPECT_EQ(overflow["error"]["data"],
            (json{{"line", 1}, {"column", 73}, {"pointer", "/params/task/a/0"}}));

  // Text after the request: the top level.
  client.SendRaw("{\"jsonrpc\": \"2.0\", \"id\": 1, \"method\": \"ping\"} x\n");
  const json trailing = client.Receive();
  EXPECT_TRUE(IsError(trailing, error::kParseError, nullptr));
  EXPECT_EQ(trailing["error"]["data"], (json{{"line", 1}, {"column", 47}, {"pointer", ""}}))
      << trailing;

  client.SendRaw(std::string(300, '[') + std::string(300, ']') + "\n");  // too deep
  EXPECT_TRUE(IsError(client.Receive(), error::kInvalidRequest, nullptr));

  // The connection is still usable.
  EXPECT_TRUE(IsResult(client.Call("ping", nullptr, 9), 9));
}

TEST(Server, InvalidRequests) {
  TestServer server(Options());
  RpcClient client(server.port());
  struct Case {
    std::string line;
    json id;
    std::string says;
  };
  const std::vector<Case> cases = {
      {R"({"jsonrpc": "2.0", "id": 1})", 1, "missing member \"method\""},
      {R"({"jsonrpc": "2.0", "id": 2, "method": 5})", 2, "\"method\" must be a string"},
      {R"({"id": 3, "method": "ping"})", 3, "\"jsonrpc\" must be \"2.0\""},
      {R"({"jsonrpc": "1.0", "id": 4, "method": "ping"})", 4, "\"jsonrpc\" must be \"2.0\""},
      {R"({"jsonrpc": "2.0", "id": {"a": 1}, "method": "ping"})", nullptr, "\"id\" must be"},
      {R"({"jsonrpc": "2.0", "id": 6, "method": "ping", "params": 3})", 6, "\"params\" must be"},
      {R"({"jsonrpc": "2.0", "id": 7, "method": "ping", "param": {}})", 7, "unknown member \"param\""},
      {R"(42)", nullptr, "must be a JSON object"},
      {R"([])", nullptr, "empty batch"},
      // Missing method without an id: still answered (the id cannot be known).
      {R"({"jsonrpc": "2.0"})", nullptr, "missing member \"method\""},
  };
  for (const Case& c : cases) {
    client.SendRaw(c.line + "\n");
    const json r = client.Receive();
    EXPECT_TRUE(IsError(r, error::kInvalidRequest, c.id)) << c.line;
    EXPECT_NE(r["error"]["message"].get<std::string>().find(c.says), std::string::npos)
        << c.line << " -> " << r["error"]["message"];
  }
}

TEST(Server, UnknownMethod) {
  TestServer server(Options());
  RpcClient client(server.port());
  const json r = client.Call("plan.everything", nullptr, "x");
  EXPECT_TRUE(IsError(r, error::kMethodNotFound, "x"));
  EXPECT_NE(r["error"]["message"].get<std::string>().find("\"plan.everything\""), std::string::npos);
  EXPECT_NE(r["error"]["message"].get<std::string>().find("ping"), std::string::npos);  // lists methods
}

TEST(Server, InvalidParamsCarryPointers) {
  TestServer server(Options());
  RpcClient client(server.port());
  struct Case {
    std::string method;
    json params;
    std::vector<std::string> pointers;
  };
  json bad_task = test::SmallTask();
  bad_task["steps"][0]["base"]["xyz"] = {0, 0};
  bad_task["planner"]["sampler"] = "RRT*";
  const std::vector<Case> cases = {
      {"plan", nullptr, {""}},
      {"plan", json::array({test::SmallTask()}), {""}},
      {"plan", json::object(), {"/task"}},
      {"plan", {{"task", test::SmallTask()}, {"timeout_s", -1}}, {"/timeout_s"}},
      {"plan", {{"task", test::SmallTask()}, {"timeout_s", "soon"}}, {"/timeout_s"}},
      {"plan", {{"task", test::SmallTask()}, {"seed", 3}}, {"/seed"}},
      {"plan", {{"task", "not a task"}}, {"/task"}},
      {"plan", {{"task", bad_task}}, {"/task/steps/0/base/xyz", "/task/planner/sampler"}},
      {"task.validate", {{"task", test::SmallTask()}, {"timeout_s", 3}}, {"/timeout_s"}},
      {"ping", {{"x", 1}}, {""}},
      {"cancel", json::object(), {"/id"}},
  };
  int id = 0;
  for (const Case& c : cases) {
    const json r = client.Call(c.method, c.params, ++id);
    ASSERT_TRUE(IsError(r, error::kInvalidParams, id)) << c.method << " " << c.params.dump();
    ASSERT_TRUE(r["error"].contains("data")) << r;
    std::vector<std::string> pointers;
    for (const json& p : r["error"]["data"]["problems"]) {
      pointers.push_back(p["pointer"]);
      EXPECT_FALSE(p["message"].get<std::string>().empty());
    }
    std::sort(pointers.begin(), pointers.end());
    std::vector<std::string> expected = c.pointers;
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(pointers, expected) << c.method << " " << c.params.dump() << " -> " << r;
  }
}

TEST(Server, RepeatedKeysAreReported) {
  TestServer server(Options());
  RpcClient client(server.port());
  // JSON parsers keep the last of two equal keys; the server reports them as the task parser does.
  const std::string task = R"({"format": "uamp.task/1", "name": "a", "steps": [{"action": "release", "retreat": 0.1, "retreat": 0.2}], "name": "b"})";
  client.SendRaw(R"({"jsonrpc": "2.0", "id": 1, "method": "task.validate", "params": {"task": )" + task + "}}\n");
  const json validate = client.Receive();
  ASSERT_TRUE(IsResult(validate, 1));
  EXPECT_EQ(validate["result"]["valid"], false);
  std::set<std::string> pointers;
  for (const json& p : validate["result"]["problems"]) pointers.insert(p["pointer"]);
  EXPECT_TRUE(pointers.count("/name")) << validate;
  EXPECT_TRUE(pointers.count("/steps/0/retreat")) << validate;

  client.SendRaw(R"([{"jsonrpc": "2.0", "id": 2, "method": "ping"}, {"jsonrpc": "2.0", "id": 3, "method": "plan", "params": {"task": )" +
                 task + "}}]\n");
  const json batch = client.Receive();
  ASSERT_TRUE(batch.is_array() && batch.size() == 2) << batch;
  const json& plan = batch[0]["id"] == 3 ? batch[0] : batch[1];
  ASSERT_TRUE(IsError(plan, error::kInvalidParams, 3));
  pointers.clear();
  for (const json& p : plan["error"]["data"]["problems"]) pointers.insert(p["pointer"]);
  EXPECT_TRUE(pointers.count("/task/name")) << plan;
  EXPECT_TRUE(pointers.count("/task/steps/0/retreat")) << plan;

  client.SendRaw(R"({"jsonrpc": "2.0", "id": 4, "method": "ping", "method": "plan"})" "\n");
  const json envelope = client.Receive();
  EXPECT_TRUE(IsError(envelope, error::kInvalidRequest, 4));
  EXPECT_NE(envelope["error"]["message"].get<std::string>().find("\"method\" appears more than once"),
            std::string::npos) << envelope;
  // The same inside a batch member (its own top level), as for a single request.
  client.SendRaw(R"([{"jsonrpc": "2.0", "id": 5, "method": "ping", "method": "plan"}, {"jsonrpc": "2.0", "id": 6, "method": "ping"}])" "\n");
  const json members = client.Receive();
  ASSERT_TRUE(members.is_array() && members.size() == 2) << members;
  const json& repeated = members[0]["id"] == 5 ? members[0] : members[1];
  EXPECT_TRUE(IsError(repeated, error::kInvalidRequest, 5));
  EXPECT_NE(repeated["error"]["message"].get<std::string>().find("\"method\" appears more than once"),
            std::string::npos) << members;
}

TEST(Server, ModelPathsStayInsideTheModelRoot) {
  const fs::path root = fs::temp_directory_path() / ("uamp_server_models_" + std::to_string(::getpid()));
  const fs::path outside = fs::temp_directory_path() / ("uamp_server_outside_" + std::to_string(::getpid()));
  fs::create_directories(root / "objects");
  fs::create_directories(outside);
  const fs::path toy = fs::path(test::SourceDir()) / "models/objects/toy.urdf";
  fs::copy_file(toy, root / "objects/toy.urdf", fs::copy_options::overwrite_existing);
  fs::copy_file(toy, outside / "toy.urdf", fs::copy_options::overwrite_existing);
  std::error_code ec;
  fs::remove(root / "link.urdf", ec);
  fs::create_symlink(outside / "toy.urdf", root / "link.urdf");

  ServerOptions options = Options();
  options.models_dir = root.string();
  TestServer server(options);
  RpcClient client(server.port());
  auto task_with = [](const std::string& path) {
    json task = test::SmallTask();
    task["scene"].push_back({{"name", "toy"}, {"urdf", path}, {"pose", {{"xyz", {0.3, 0.8, 0.1}}}}});
    return task;
  };
  const json inside = client.Call("task.validate", {{"task", task_with("objects/toy.urdf")}}, 1);
  ASSERT_TRUE(IsResult(inside, 1));
  EXPECT_EQ(inside["result"]["valid"], true) << inside;
  const json package = client.Call("task.validate", {{"task", task_with("package://uamp/models/objects/toy.urdf")}}, 2);
  EXPECT_EQ(package["result"]["valid"], true) << package;

  int id = 10;
  for (const std::string& path : {std::string("../") + outside.filename().string() + "/toy.urdf",
                                  std::string("objects/../../") + outside.filename().string() + "/toy.urdf",
                                  (outside / "toy.urdf").string(), "file://" + (outside / "toy.urdf").string(),
                                  std::string("link.urdf")}) {
    const json r = client.Call("plan", {{"task", task_with(path)}}, ++id);
    ASSERT_TRUE(IsError(r, error::kInvalidParams, id)) << path;
    const json& problems = r["error"]["data"]["problems"];
    ASSERT_EQ(problems.size(), 1u) << r;
    EXPECT_EQ(problems[0]["pointer"], "/task/scene/2/urdf") << path;
    // Messages never show the server's folders.
    EXPECT_EQ(r.dump().find(root.string()), std::string::npos) << r;
    const json v = client.Call("task.validate", {{"task", task_with(path)}}, ++id);
    EXPECT_EQ(v["result"]["valid"], false) << path;
  }
  fs::remove_all(root);
  fs::remove_all(outside);
}

TEST(Server, OversizeLineIsRefusedAndTheConnectionStaysUsable) {
  TestServer server(Options());  // 64 KiB lines
  RpcClient client(server.port());
  json big = test::Request("task.validate", {{"task", test::SmallTask()}}, 1);
  big["params"]["task"]["extensions"] = {{"padding", std::string(200 * 1024, 'x')}};
  client.Send(big);
  const json r = client.Receive();
  EXPECT_TRUE(IsError(r, error::kTooLarge, nullptr));
  EXPECT_EQ(r["error"]["data"]["max_line_bytes"], 64 * 1024);
  // Only one answer for the oversize line, then the connection works.
  EXPECT_TRUE(IsResult(client.Call("ping", nullptr, 2), 2));
  // A line just under the limit is fine.
  json fits = test::Request("task.validate", {{"task", test::SmallTask()}}, 3);
  fits["params"]["task"]["extensions"] = {{"padding", std::string(60 * 1024, 'x')}};
  client.Send(fits);
  const json ok = client.Receive();
  EXPECT_TRUE(IsResult(ok, 3));
  EXPECT_EQ(ok["result"]["valid"], true);
}

TEST(Server, BatchAndNotifications) {
  TestServer server(Options());
  RpcClient client(server.port());
  // A notification gets no answer: the next line is the answer to the request after it.
  client.Send({{"jsonrpc", "2.0"}, {"method", "ping"}});
  client.Send({{"jsonrpc", "2.0"}, {"method", "plan"}, {"params", {{"task", test::SmallTask()}}}});
  EXPECT_TRUE(IsResult(client.Call("ping", nullptr, "after"), "after"));

  const json batch = json::array({test::Request("ping", nullptr, 1),
                                  test::Request("task.validate", {{"task", test::SmallTask()}}, 2),
                                  json({{"jsonrpc", "2.0"}, {"method", "ping"}}),  // notification
                                  json({{"jsonrpc", "2.0"}, {"id", 4}}),          // invalid
                                  test::Request("nope", nullptr, 5), 17});
  client.Send(batch);
  const json answer = client.Receive();
  ASSERT_TRUE(answer.is_array()) << answer;
  ASSERT_EQ(answer.size(), 5u) << answer;
  std::map<std::string, json> by_id;
  for (const json& r : answer) by_id[r["id"].dump()] = r;
  EXPECT_TRUE(IsResult(by_id["1"], 1));
  EXPECT_TRUE(IsResult(by_id["2"], 2));
  EXPECT_TRUE(IsError(by_id["4"], error::kInvalidRequest, 4));
  EXPECT_TRUE(IsError(by_id["5"], error::kMethodNotFound, 5));
  EXPECT_TRUE(IsError(by_id["null"], error::kInvalidRequest, nullptr));

  // A batch of notifications only gets no answer at all.
  client.Send(json::array({json({{"jsonrpc", "2.0"}, {"method", "ping"}})}));
  EXPECT_TRUE(IsResult(client.Call("ping", nullptr, "last"), "last"));
}

TEST(Server, ManyRequestsInFlightOnOneConnectionAnswerOutOfOrder) {
  TestServer server(Options(2, 8));
  RpcClient client(server.port());
  client.Send(test::Request("plan", {{"task", test::CageTask()}}, "slow"));
  WaitUntilRunning(server.port(), 1);
  client.Send(test::Request("task.validate", {{"task", test::SmallTask()}}, "fast"));
  client.Send(test::Request("ping", nullptr, "ping"));
  std::set<std::string> seen;
  for (int i = 0; i < 2; ++i) seen.insert(client.Receive()["id"].get<std::string>());
  EXPECT_EQ(seen, (std::set<std::string>{"fast", "ping"}));  // before the plan sent first
  // A second request with an id already in flight is refused.
  EXPECT_TRUE(IsError(client.Call("plan", {{"task", test::SmallTask()}}, "slow"), error::kInvalidRequest, "slow"));
  const json cancel = client.Call("cancel", {{"id", "slow"}}, "c");
  ASSERT_TRUE(IsResult(cancel, "c")) << cancel;
  EXPECT_EQ(cancel["result"]["cancelled"], true);
  EXPECT_TRUE(IsError(client.Receive(), error::kCancelled, "slow"));
  // Nothing left to cancel.
  EXPECT_EQ(client.Call("cancel", {{"id", "slow"}}, "c2")["result"]["cancelled"], false);
}

TEST(Server, PingAnswersWhileBothWorkersPlan) {
  TestServer server(Options(2, 8));
  RpcClient planner_a(server.port());
  RpcClient planner_b(server.port());
  planner_a.Send(test::Request("plan", {{"task", test::CageTask()}}, 1));
  planner_b.Send(test::Request("plan", {{"task", test::CageTask()}}, 1));
  WaitUntilRunning(server.port(), 2);
  RpcClient client(server.port());
  std::vector<double> ms;
  for (int i = 0; i < 200; ++i) {
    const Clock::time_point t = Clock::now();
    ASSERT_TRUE(IsResult(client.Call("ping", nullptr, i), i));
    ms.push_back(1e3 * SecondsSince(t));
  }
  std::sort(ms.begin(), ms.end());
  std::printf("ping while both workers are busy: p50 %.3f ms, p99 %.3f ms, max %.3f ms\n", ms[100], ms[198],
              ms.back());
  EXPECT_EQ(client.Call("server.info", nullptr, "i")["result"]["load"]["running"], 2);
  planner_a.Send(test::Request("cancel", {{"id", 1}}, 2));
  planner_b.Send(test::Request("cancel", {{"id", 1}}, 2));
  for (RpcClient* c : {&planner_a, &planner_b}) {
    std::map<int, json> answers;
    for (int i = 0; i < 2; ++i) {
      const json r = c->Receive();
      answers[r["id"].get<int>()] = r;
    }
    EXPECT_TRUE(IsError(answers[1], error::kCancelled, 1));
    EXPECT_EQ(answers[2]["result"]["cancelled"], true);
  }
}

// Cancels a running plan after `delay_s` and returns how long the -32800 took to arrive.
double CancelAfter(std::uint16_t port, const json& task, double delay_s) {
  RpcClient client(port);
  client.Send(test::Request("plan", {{"task", task}}, "p"));
  WaitUntilRunning(port, 1);
  std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
  const Clock::time_point t = Clock::now();
  client.Send(test::Request("cancel", {{"id", "p"}}, "c"));
  std::map<std::string, json> answers;
  for (int i = 0; i < 2; ++i) {
    const json r = client.Receive();
    answers[r["id"].get<std::string>()] = r;
    if (r["id"] == "p") {
      const double seconds = SecondsSince(t);
      if (answers.size() == 1 && r.contains("result")) {
        // The plan finished before the cancel arrived: not a mid-plan cancel.
        EXPECT_EQ(client.Receive()["result"]["cancelled"], false);
        return -1.0;
      }
      EXPECT_TRUE(IsError(r, error::kCancelled, "p"));
      EXPECT_EQ(answers["c"]["result"]["cancelled"], true);
      return seconds;
    }
  }
  return -1.0;
}

TEST(Server, CancelMidPlanAnswersWithinOneSecond) {
  TestServer server(Options(1, 4));
  // In the sampling stage (OMPL's termination condition).
  const double sampling = CancelAfter(server.port(), test::CageTask(), 0.5);
  std::printf("cancel during sampling answered after %.3f s\n", sampling);
  EXPECT_GE(sampling, 0.0);
  EXPECT_LE(sampling, kCancelBound);
  // At several moments of the cabinet task: IK, sampling and the optimiser (NLopt's force-stop).
  std::ifstream file(test::SourceDir() + "/examples/cabinet.json");
  const json cabinet = json::parse(file);
  for (const double delay : {0.05, 0.4, 0.9, 1.5}) {
    const double seconds = CancelAfter(server.port(), cabinet, delay);
    std::printf("cancel of the cabinet task after %.2f s answered after %.3f s\n", delay, seconds);
    if (seconds < 0.0) continue;  // finished first (a fast machine)
    EXPECT_LE(seconds, kCancelBound) << "cancel after " << delay << " s";
  }
  // The worker is free again: a new plan runs.
  RpcClient client(server.port());
  EXPECT_EQ(client.Call("plan", {{"task", test::SmallTask()}}, 1)["result"]["status"], "success");
}

TEST(Server, TimeoutStopsTheWork) {
  TestServer server(Options(1, 4));
  RpcClient client(server.port());
  const Clock::time_point t = Clock::now();
  const json r = client.Call("plan", {{"task", test::CageTask()}, {"timeout_s", 0.5}}, 1);
  std::printf("timeout_s 0.5 answered after %.3f s\n", SecondsSince(t));
  EXPECT_TRUE(IsError(r, error::kTimeout, 1));
  // The worker stopped: the next plan runs at once.
  EXPECT_EQ(client.Call("plan", {{"task", test::SmallTask()}}, 2)["result"]["status"], "success");
  // A timeout while queued.
  RpcClient other(server.port());
  other.Send(test::Request("plan", {{"task", test::CageTask()}}, "long"));
  WaitUntilRunning(server.port(), 1);
  EXPECT_TRUE(IsError(client.Call("plan", {{"task", test::SmallTask()}, {"timeout_s", 0.2}}, 3), error::kTimeout, 3));
  other.Send(test::Request("cancel", {{"id", "long"}}, "c"));
}

TEST(Server, BusyWhenTheQueueIsFull) {
  TestServer server(Options(1, 1));
  RpcClient client(server.port());
  client.Send(test::Request("plan", {{"task", test::CageTask()}}, 1));  // runs
  WaitUntilRunning(server.port(), 1);
  client.Send(test::Request("plan", {{"task", test::CageTask()}}, 2));  // waits
  const json busy = client.Call("task.validate", {{"task", test::SmallTask()}}, 3);
  EXPECT_TRUE(IsError(busy, error::kBusy, 3));
  EXPECT_EQ(busy["error"]["data"]["queue"], 1);
  EXPECT_TRUE(IsResult(client.Call("ping", nullptr, 4), 4));  // light methods are never busy
  // Cancelling the queued one answers at once and frees its place.
  client.Send(test::Request("cancel", {{"id", 2}}, 5));
  std::map<int, json> answers;
  for (int i = 0; i < 2; ++i) {
    const json r = client.Receive();
    answers[r["id"].get<int>()] = r;
  }
  EXPECT_TRUE(IsError(answers[2], error::kCancelled, 2));
  EXPECT_EQ(answers[5]["result"]["cancelled"], true);
  const json queued = client.Call("server.info", nullptr, 6);
  EXPECT_EQ(queued["result"]["load"]["queued"], 0);
  client.Send(test::Request("cancel", {{"id", 1}}, 7));
  answers.clear();
  for (int i = 0; i < 2; ++i) {
    const json r = client.Receive();
    answers[r["id"].get<int>()] = r;
  }
  EXPECT_TRUE(IsError(answers[1], error::kCancelled, 1));
}

TEST(Server, ThirtyTwoConcurrentClients) {
  TestServer server(Options(2, 64));
  constexpr int kClients = 32;
  std::vector<std::thread> threads;
  std::atomic<int> good{0};
  std::mutex mutex;
  std::vector<std::string> failures;
  for (int c = 0; c < kClients; ++c) {
    threads.emplace_back([&, c] {
      try {
        RpcClient client(server.port());
        // Pipelined: every request sent before any answer is read.
        client.Send(test::Request("ping", nullptr, c * 10 + 0));
        client.Send(test::Request("server.info", nullptr, c * 10 + 1));
        client.Send(test::Request("task.validate", {{"task", test::SmallTask()}}, c * 10 + 2));
        if (c % 4 == 0) client.Send(test::Request("plan", {{"task", test::SmallTask(c)}}, c * 10 + 3));
        const int expected = c % 4 == 0 ? 4 : 3;
        std::set<int> ids;
        for (int i = 0; i < expected; ++i) {
          const json r = client.Receive(300.0);
          if (!r.contains("result")) throw std::runtime_error("error answer " + r.dump());
          const int id = r["id"].get<int>();
          if (id % 10 == 3 && r["result"]["status"] != "success") {
            throw std::runtime_error("plan failed: " + r["result"]["message"].dump());
          }
          ids.insert(id);
        }
        if (static_cast<int>(ids.size()) != expected || *ids.begin() != c * 10) {
          throw std::runtime_error("wrong ids");
        }
        ++good;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        failures.push_back("client " + std::to_string(c) + ": " + e.what());
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(good.load(), kClients);
  for (const std::string& f : failures) ADD_FAILURE() << f;
}

TEST(Server, LogsOneLinePerRequest) {
  TestServer server(Options());
  {
    RpcClient client(server.port());
    client.Call("ping", nullptr, 11);
    client.Call("nope", nullptr, "zz");
    client.Call("task.validate", {{"task", test::SmallTask()}}, 12);
  }
  server.Stop();
  std::vector<std::string> requests;
  for (const std::string& line : server.log()) {
    if (line.find(" id=") != std::string::npos) requests.push_back(line);
  }
  ASSERT_EQ(requests.size(), 3u);
  EXPECT_NE(requests[0].find("ping id=11"), std::string::npos) << requests[0];
  EXPECT_NE(requests[0].find(" ok"), std::string::npos) << requests[0];
  EXPECT_NE(requests[1].find("nope id=\"zz\""), std::string::npos) << requests[1];
  EXPECT_NE(requests[1].find("error -32601"), std::string::npos) << requests[1];
  EXPECT_NE(requests[2].find("task.validate id=12"), std::string::npos) << requests[2];
  EXPECT_EQ(requests[2].substr(0, 2), "20");  // an ISO 8601 time first
}

TEST(Server, StopCancelsWorkInFlight) {
  auto server = std::make_unique<TestServer>(Options(1, 4));
  RpcClient client(server->port());
  client.Send(test::Request("plan", {{"task", test::CageTask()}}, 1));
  WaitUntilRunning(server->port(), 1);
  client.Send(test::Request("plan", {{"task", test::CageTask()}}, 2));  // queued
  WaitUntilRunning(server->port(), 1, 1);
  server->Stop();
  std::map<int, json> answers;
  for (int i = 0; i < 2; ++i) {
    const json r = client.Receive(30.0);
    answers[r["id"].get<int>()] = r;
  }
  EXPECT_TRUE(IsError(answers[1], error::kCancelled, 1));
  EXPECT_TRUE(IsError(answers[2], error::kCancelled, 2));
  EXPECT_FALSE(client.ReadLine(10.0).has_value());
  EXPECT_TRUE(client.closed());
  EXPECT_TRUE(server->stopped_cleanly());
  EXPECT_THROW(RpcClient{server->port()}, std::runtime_error);  // no longer accepting
}

TEST(Server, RejectsBadOptions) {
  ServerOptions o;
  o.workers = 0;
  EXPECT_NE(CheckOptions(o).find("worker"), std::string::npos);
  EXPECT_THROW(Server{o}, std::runtime_error);
  o = {};
  o.timeout_s = -1;
  EXPECT_NE(CheckOptions(o).find("timeout"), std::string::npos);
  o = {};
  o.host = "not-an-address";
  o.port = 0;
  EXPECT_THROW(Server{o}, std::runtime_error);
}

}  // namespace
}  // namespace uamp::server
