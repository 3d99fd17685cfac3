// The server against clients that hang up, that lack the shared token, or that open too many
// connections: a real Server on a real loopback socket, clients on plain POSIX sockets.
//
// Timing: the hang-up test's bound is that a plan sent after six hung-up ones is answered before
// even one of them could have finished (each would search for 60 s); how long the work took to
// stop after each hang-up is printed from the server's log (README, "Benchmarks" has the figures).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "rpc_client.h"
#include "test_server.h"
#include "test_util.h"
#include "uamp/server/server.h"

namespace uamp::server {
namespace {

const std::string kToken = "0123456789abcdef-shared-secret";

json WithToken(json request, const std::string& token) {
  request["token"] = token;
  return request;
}

// The log's "(stopped S s after the cancel)" figures of the requests that `reason` cancelled.
std::vector<double> StopDelays(const std::vector<std::string>& log, const std::string& reason) {
  static const std::regex stopped(R"(\(stopped ([0-9.]+)s after the cancel\))");
  std::vector<double> delays;
  for (const std::string& line : log) {
    std::smatch m;
    if (line.find(reason) != std::string::npos && std::regex_search(line, m, stopped)) {
      delays.push_back(std::stod(m[1].str()));
    }
  }
  return delays;
}

TEST(ServerHangUp, TheWorkOfClientsThatHungUpIsCancelled) {
  TestServer server(Options(/*workers=*/1, /*queue=*/8));
  // Solo time of the small plan, for comparison.
  double solo_s = 0.0;
  {
    RpcClient client(server.port());
    const Clock::time_point t = Clock::now();
    ASSERT_TRUE(IsResult(client.Call("plan", {{"task", test::SmallTask()}}, 0), 0));
    solo_s = SecondsSince(t);
  }
  // Six clients each send a plan that would search for 60 s and hang up: one runs, five queue.
  constexpr int kClients = 6;
  for (int i = 0; i < kClients; ++i) {
    RpcClient client(server.port());
    client.Send(test::Request("plan", {{"task", test::CageTask()}}, i));
    if (i == 0) WaitUntilRunning(server.port(), 1);
  }  // each client's destructor closes its socket
  // A plan sent now is answered in about its solo time: none of the six runs on.
  RpcClient client(server.port());
  const Clock::time_point t = Clock::now();
  const json answer = client.Call("plan", {{"task", test::SmallTask()}}, "after");
  const double after_s = SecondsSince(t);
  std::printf("plan alone %.3f s; after %d clients hung up %.3f s (%.2fx)\n", solo_s, kClients,
              after_s, after_s / solo_s);
  ASSERT_TRUE(IsResult(answer, "after"));
  EXPECT_LT(after_s, 30.0) << "the hung-up clients' plans were not cancelled";
  // Nothing left on the pool (the worker that answered may take a moment to count itself idle).
  json load;
  for (int i = 0; i < 500; ++i) {
    load = client.Call("server.info", nullptr, i)["result"]["load"];
    if (load == json({{"running", 0}, {"queued", 0}})) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(load, json({{"running", 0}, {"queued", 0}}));

  // The log says so: one "hung up" line per client, each plan cancelled for that reason.
  server.Stop();
  const std::vector<std::string> log = server.log();
  const auto hung_up = std::count_if(log.begin(), log.end(), [](const std::string& l) {
    return l.find(" hung up (closed the connection): cancelled ") != std::string::npos;
  });
  EXPECT_EQ(hung_up, kClients);
  const std::vector<double> delays = StopDelays(log, "cancelled: the client hung up");
  ASSERT_EQ(delays.size(), static_cast<std::size_t>(kClients));
  const double worst = *std::max_element(delays.begin(), delays.end());
  std::printf("work stopped after a hang-up within %.3f s (worst of %d)\n", worst, kClients);
  EXPECT_LE(worst, kCancelBound);
}

TEST(ServerHangUp, ARequestOnAConnectionClosedRightAfterItIsNotRun) {
  TestServer server(Options(1, 4));
  {
    RpcClient client(server.port());
    client.Send(test::Request("plan", {{"task", test::CageTask()}}, 1));
  }
  RpcClient probe(server.port());
  EXPECT_TRUE(IsResult(probe.Call("plan", {{"task", test::SmallTask()}}, 2, 30.0), 2));
}

ServerOptions TokenOptions() {
  ServerOptions o = Options(1, 4);
  o.token = kToken;
  return o;
}

TEST(ServerToken, MissingWrongAndRightTokens) {
  TestServer server(TokenOptions());
  RpcClient client(server.port());
  // Missing.
  client.Send(test::Request("server.info", nullptr, 1));
  json r = client.Receive();
  ASSERT_TRUE(IsError(r, proto::rpc_error::kUnauthorized, 1));
  EXPECT_NE(r["error"]["message"].get<std::string>().find("needs a token"), std::string::npos);
  // Wrong: same length, one byte off; shorter; longer.
  std::string off_by_one = kToken;
  off_by_one.back() ^= 1;
  for (const std::string& wrong : {off_by_one, kToken.substr(1), kToken + "x", std::string()}) {
    client.Send(WithToken(test::Request("plan", {{"task", test::SmallTask()}}, 2), wrong));
    r = client.Receive();
    ASSERT_TRUE(IsError(r, proto::rpc_error::kUnauthorized, 2)) << wrong;
    EXPECT_NE(r["error"]["message"].get<std::string>().find("wrong"), std::string::npos);
  }
  // A token that is not a string is an invalid request.
  json not_string = test::Request("server.info", nullptr, 3);
  not_string["token"] = 42;
  client.Send(not_string);
  EXPECT_TRUE(IsError(client.Receive(), proto::rpc_error::kInvalidRequest, 3));
  // Invalid params without the token: unauthorized, nothing about the method is said.
  client.Send(test::Request("plan", {{"tusk", 1}}, 4));
  EXPECT_TRUE(IsError(client.Receive(), proto::rpc_error::kUnauthorized, 4));
  // Right.
  client.Send(WithToken(test::Request("plan", {{"task", test::SmallTask()}}, 5), kToken));
  r = client.Receive();
  ASSERT_TRUE(IsResult(r, 5));
  EXPECT_EQ(r["result"]["status"], "success");
  client.Send(WithToken(test::Request("server.info", nullptr, 6), kToken));
  r = client.Receive();
  ASSERT_TRUE(IsResult(r, 6));
  EXPECT_EQ(r["result"]["token_required"], true);
  // ping needs none (health checks), and a batch checks each member.
  EXPECT_TRUE(IsResult(client.Call("ping", nullptr, 7), 7));
  client.SendRaw("[" + WithToken(test::Request("server.info", nullptr, 8), kToken).dump() + "," +
                 test::Request("server.info", nullptr, 9).dump() + "]\n");
  const json batch = json::parse(*client.ReadLine());
  ASSERT_TRUE(batch.is_array());
  ASSERT_EQ(batch.size(), 2u);
  for (const json& member : batch) {
    if (member["id"] == 8) {
      EXPECT_TRUE(IsResult(member, 8));
    } else {
      EXPECT_TRUE(IsError(member, proto::rpc_error::kUnauthorized, 9));
    }
  }
}

TEST(ServerToken, ATokenMatchesOnlyItself) {
  EXPECT_TRUE(TokenMatches(kToken, kToken));
  EXPECT_FALSE(TokenMatches(std::nullopt, kToken));
  EXPECT_FALSE(TokenMatches(std::string(), kToken));
  EXPECT_FALSE(TokenMatches(kToken + '\0', kToken));
  for (std::size_t i = 0; i < kToken.size(); ++i) {
    std::string changed = kToken;
    changed[i] = static_cast<char>(changed[i] + 1);
    EXPECT_FALSE(TokenMatches(changed, kToken)) << i;
    EXPECT_FALSE(TokenMatches(kToken.substr(0, i), kToken)) << i;
  }
}

TEST(ServerToken, NonLoopbackNeedsATokenOrInsecure) {
  ServerOptions o;
  o.port = 0;
  for (const char* host : {"0.0.0.0", "::", "192.0.2.1"}) {
    o.host = host;
    o.token.clear();
    o.insecure = false;
    EXPECT_NE(CheckOptions(o).find("without a token"), std::string::npos) << host;
    EXPECT_THROW(Server{o}, std::runtime_error) << host;
    o.insecure = true;
    EXPECT_EQ(CheckOptions(o), "") << host;
    o.insecure = false;
    o.token = kToken;
    EXPECT_EQ(CheckOptions(o), "") << host;
  }
  for (const char* host : {"127.0.0.1", "127.0.0.2", "::1"}) {
    o.host = host;
    o.token.clear();
    EXPECT_EQ(CheckOptions(o), "") << host;
  }
  o.host = "127.0.0.1";
  o.token = "short";
  EXPECT_NE(CheckOptions(o).find("at least 16 bytes"), std::string::npos);
}

TEST(ServerConnections, ConnectionsBeyondTheLimitAreAnsweredBusyAndClosed) {
  ServerOptions o = Options(1, 4);
  o.max_connections = 2;
  TestServer server(o);
  RpcClient first(server.port());
  RpcClient second(server.port());
  EXPECT_TRUE(IsResult(first.Call("ping", nullptr, 1), 1));
  EXPECT_TRUE(IsResult(second.Call("ping", nullptr, 2), 2));
  {
    RpcClient third(server.port());
    const json r = third.Receive(10.0);
    EXPECT_TRUE(IsError(r, proto::rpc_error::kBusy, nullptr));
    EXPECT_EQ(r["error"]["data"]["max_connections"], 2);
    EXPECT_FALSE(third.ReadLine(10.0).has_value());
    EXPECT_TRUE(third.closed());
  }
  // The two keep working; once one closes, a new connection is served.
  EXPECT_TRUE(IsResult(first.Call("ping", nullptr, 3), 3));
  second.ShutdownWrite();
  EXPECT_FALSE(second.ReadLine(10.0).has_value());
  for (int attempt = 0;; ++attempt) {
    RpcClient next(server.port());
    next.Send(test::Request("ping", nullptr, 4));
    const json r = next.Receive(10.0);
    if (IsResult(r, 4)) break;
    // The server may not have seen the second connection's close yet.
    ASSERT_LT(attempt, 100) << r.dump();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace
}  // namespace uamp::server
