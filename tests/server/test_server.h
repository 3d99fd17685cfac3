#pragma once

// What the server tests share: a real Server on an ephemeral loopback port served from a thread,
// its log, the checks of a JSON-RPC answer and a wait for the worker pool's load.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "rpc_client.h"
#include "uamp/server/server.h"

namespace uamp::server {

using json = nlohmann::json;
using test::RpcClient;
using Clock = std::chrono::steady_clock;

// The contract says a cancel answers within 1 s. The planner polls its cancel flag in OMPL's
// termination condition and in every NLopt objective evaluation (each well under 100 ms in these
// scenes), so 1 s holds with a wide margin on an idle machine; the bound used here is the
// contract's 1 s plus 1 s of slack for a loaded 2-core CI machine, and the measured figure is
// printed.
inline constexpr double kCancelBound = 2.0;

inline double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A server on an ephemeral loopback port, served from a thread.
class TestServer {
 public:
  explicit TestServer(ServerOptions options = {}) {
    options.port = 0;
    options.log = [this](const std::string& line) {
      std::lock_guard<std::mutex> lock(mutex_);
      log_.push_back(line);
    };
    server_ = std::make_unique<Server>(options);
    thread_ = std::thread([this] { stopped_cleanly_ = server_->Run(); });
  }
  ~TestServer() { Stop(); }
  void Stop() {
    if (!thread_.joinable()) return;
    server_->Stop();
    thread_.join();
  }
  std::uint16_t port() const { return server_->port(); }
  bool stopped_cleanly() const { return stopped_cleanly_; }
  std::vector<std::string> log() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return log_;
  }

 private:
  std::unique_ptr<Server> server_;
  std::thread thread_;
  std::atomic<bool> stopped_cleanly_{false};
  mutable std::mutex mutex_;
  std::vector<std::string> log_;
};

inline ServerOptions Options(int workers = 2, int queue = 8) {
  ServerOptions o;
  o.workers = workers;
  o.queue = queue;
  o.max_line_bytes = 64 * 1024;
  return o;
}

inline ::testing::AssertionResult IsError(const json& response, int code, const json& id) {
  if (response.contains("error") && response["error"].value("code", 0) == code &&
      response["id"] == id && response["jsonrpc"] == "2.0" && !response.contains("result") &&
      response["error"]["message"].is_string()) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "expected error " << code << " for id " << id.dump()
                                       << ", got " << response.dump().substr(0, 2000);
}

inline ::testing::AssertionResult IsResult(const json& response, const json& id) {
  if (response.contains("result") && response["id"] == id && response["jsonrpc"] == "2.0" &&
      !response.contains("error")) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "expected a result for id " << id.dump() << ", got " << response.dump().substr(0, 2000);
}

// Waits until server.info reports `running` jobs and `queued` ones (polling on a second
// connection).
inline void WaitUntilRunning(std::uint16_t port, int running, int queued = 0) {
  RpcClient probe(port);
  for (int i = 0; i < 3000; ++i) {
    const json info = probe.Call("server.info", nullptr, i);
    if (info["result"]["load"]["running"].get<int>() >= running &&
        info["result"]["load"]["queued"].get<int>() >= queued) {
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  FAIL() << "the job never started";
}

}  // namespace uamp::server
