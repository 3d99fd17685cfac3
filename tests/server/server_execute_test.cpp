// The `execute` method and the progress notifications of `execute` and `plan_and_simulate`, over a
// real TCP socket: notifications ({"jsonrpc": "2.0", "method": "progress", "params": {"id": ...}},
// no id of their own) come before the answer and only when asked for; a replan is announced;
// `cancel` stops an execution mid-flight; bad params get -32602 with their pointer.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "test_server.h"
#include "test_util.h"

namespace uamp::server {
namespace {

// Reads lines until the answer of `id`: the notifications before it, and the answer.
std::vector<json> UntilAnswer(RpcClient& client, const json& id, json* answer,
                              double timeout_s = 240.0) {
  std::vector<json> notifications;
  for (;;) {
    const json line = client.Receive(timeout_s);
    if (line.contains("method")) {
      notifications.push_back(line);
      continue;
    }
    if (line["id"] == id) {
      *answer = line;
      return notifications;
    }
  }
}

std::vector<std::string> Events(const std::vector<json>& notifications) {
  std::vector<std::string> events;
  for (const json& n : notifications) events.push_back(n["params"]["event"].get<std::string>());
  return events;
}

TEST(ServerExecute, StreamsProgressAndAnswersTheExecution) {
  TestServer server(Options(1, 4));
  RpcClient client(server.port());
  client.Send(test::Request("execute", {{"task", test::SmallTask()}, {"progress", true}}, "e"));
  json answer;
  const std::vector<json> notifications = UntilAnswer(client, "e", &answer);
  ASSERT_TRUE(IsResult(answer, "e"));
  EXPECT_EQ(answer["result"]["execution"]["format"], "uamp.exec/1");
  EXPECT_EQ(answer["result"]["execution"]["status"], "success")
      << answer["result"]["execution"]["message"];
  EXPECT_EQ(answer["result"]["plan"]["format"], "uamp.plan/1");
  EXPECT_EQ(answer["result"]["simulation"]["format"], "uamp.sim/1");
  EXPECT_EQ(Events(notifications), (std::vector<std::string>{"step_started", "step_finished"}));
  for (const json& n : notifications) {
    EXPECT_EQ(n["jsonrpc"], "2.0");
    EXPECT_EQ(n["method"], "progress");
    EXPECT_FALSE(n.contains("id")) << n;
    EXPECT_EQ(n["params"]["id"], "e") << n;
  }
  // Without "progress": only the answer.
  client.Send(test::Request("execute", {{"task", test::SmallTask()}}, "quiet"));
  const json quiet = client.Receive(240.0);
  EXPECT_TRUE(IsResult(quiet, "quiet")) << quiet.dump().substr(0, 300);
}

TEST(ServerExecute, PlanAndSimulateStreamsProgressWhenAsked) {
  TestServer server(Options(1, 4));
  RpcClient client(server.port());
  client.Send(
      test::Request("plan_and_simulate", {{"task", test::SmallTask()}, {"progress", true}}, 7));
  json answer;
  const std::vector<json> notifications = UntilAnswer(client, 7, &answer);
  ASSERT_TRUE(IsResult(answer, 7));
  EXPECT_EQ(answer["result"]["simulation"]["status"], "success");
  EXPECT_EQ(Events(notifications), (std::vector<std::string>{"step_planned", "step_started"}));
  for (const json& n : notifications) EXPECT_EQ(n["params"]["id"], 7) << n;
  // Without it the answer is the first line, as before.
  const json plain = client.Call("plan_and_simulate", {{"task", test::SmallTask()}}, 8, 240.0);
  EXPECT_TRUE(IsResult(plain, 8)) << plain.dump().substr(0, 300);
}

TEST(ServerExecute, AnnouncesAReplan) {
  TestServer server(Options(1, 4));
  RpcClient client(server.port());
  std::ifstream file(test::SourceDir() + "/examples/cabinet.json");
  json task = json::parse(file);
  task["simulation"] = {{"faults", json::array({{{"type", "object_pose_offset"},
                                                 {"before_step", 3},
                                                 {"object", "toy"},
                                                 {"translation_m", {0.0, 0.07, 0.0}}}})}};
  client.Send(test::Request("execute", {{"task", task}, {"progress", true}}, "r"));
  json answer;
  const std::vector<json> notifications = UntilAnswer(client, "r", &answer);
  ASSERT_TRUE(IsResult(answer, "r"));
  const json& execution = answer["result"]["execution"];
  EXPECT_EQ(execution["status"], "success") << execution["message"];
  const std::vector<std::string> events = Events(notifications);
  const auto replanning = std::find(events.begin(), events.end(), "replanning");
  ASSERT_NE(replanning, events.end());
  EXPECT_NE(std::find(replanning, events.end(), "replanned"), events.end());
  EXPECT_EQ(execution["totals"]["replans"].get<int>(),
            std::count(events.begin(), events.end(), std::string("replanning")));
}

TEST(ServerExecute, CancelStopsAnExecutionMidFlight) {
  TestServer server(Options(1, 4));
  RpcClient client(server.port());
  json task = test::SmallTask();
  task["planner"]["optimizer"] = "none";
  task["simulation"] = {{"duration_margin_s", 600.0}};  // minutes of simulated hovering
  client.Send(test::Request("execute", {{"task", task}, {"progress", true}}, "x"));
  // Wait until the flight has started, then cancel.
  for (;;) {
    const json n = client.Receive(240.0);
    ASSERT_TRUE(n.contains("method")) << n.dump().substr(0, 300);
    if (n["params"]["event"] == "step_started") break;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const Clock::time_point t = Clock::now();
  client.Send(test::Request("cancel", {{"id", "x"}}, "c"));
  std::map<std::string, json> answers;
  double seconds = -1.0;
  while (answers.size() < 2) {
    const json r = client.Receive(60.0);
    if (r.contains("method")) continue;
    if (r["id"] == "x") seconds = SecondsSince(t);
    answers[r["id"].get<std::string>()] = r;
  }
  std::printf("cancel during the execution answered after %.3f s\n", seconds);
  EXPECT_TRUE(IsError(answers["x"], error::kCancelled, "x"));
  EXPECT_EQ(answers["c"]["result"]["cancelled"], true);
  EXPECT_LE(seconds, kCancelBound);
}

TEST(ServerExecute, BadParamsArePointedAt) {
  TestServer server(Options(1, 4));
  RpcClient client(server.port());
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"task", test::SmallTask()}, {"max_replans_per_step", -1}}, "/max_replans_per_step"},
      {{{"task", test::SmallTask()}, {"max_replans_per_step", 2.5}}, "/max_replans_per_step"},
      {{{"task", test::SmallTask()}, {"replan_budget_s", 0}}, "/replan_budget_s"},
      {{{"task", test::SmallTask()}, {"progress", "yes"}}, "/progress"},
      {{{"task", test::SmallTask()}, {"trials", 3}}, "/trials"},
  };
  int id = 0;
  for (const auto& [params, pointer] : cases) {
    const json r = client.Call("execute", params, ++id);
    ASSERT_TRUE(IsError(r, error::kInvalidParams, id)) << params.dump();
    EXPECT_EQ(r["error"]["data"]["problems"][0]["pointer"], pointer) << r.dump();
  }
  // server.info lists the method.
  const json info = client.Call("server.info", nullptr, "i");
  const json& methods = info["result"]["methods"];
  EXPECT_NE(std::find(methods.begin(), methods.end(), "execute"), methods.end());
}

}  // namespace
}  // namespace uamp::server
