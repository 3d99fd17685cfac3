#pragma once

// The methods of the protocol: parameter checks (cheap, on the I/O thread) and the work (on a
// worker thread).

#include <atomic>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reply.h"
#include "uamp/proto/task.h"
#include "uamp/server/server.h"

namespace uamp::server {

/// Methods whose work runs on the worker pool.
bool IsPoolMethod(const std::string& method);
/// Every method this build serves, in the contract's order.
std::vector<std::string> MethodNames();

class Methods {
 public:
  explicit Methods(const ServerOptions& options);

  /// Checks the params of a pool method (the task itself is checked by the work); returns the
  /// -32602 reply, or a Reply with code 0 when they are fine. `timeout_s` receives the request's
  /// timeout (the server's limit when none is given, capped by it).
  Reply CheckParams(const std::string& method, const nlohmann::json* params,
                    double* timeout_s) const;

  /// Runs a pool method (after CheckParams accepted its params). `task_problems`: problems of the
  /// task document the parser cannot see once the JSON is parsed (repeated keys), pointers relative
  /// to the task. Never throws.
  Reply Run(const std::string& method, const nlohmann::json& params,
            const std::vector<proto::Problem>& task_problems, const std::atomic<bool>& cancel) const;

  /// The result of server.info.
  nlohmann::json Info(int running, int queued) const;

 private:
  Reply Validate(const nlohmann::json& params, const std::vector<proto::Problem>& task_problems) const;
  Reply Plan(const nlohmann::json& params, const std::vector<proto::Problem>& task_problems,
             const std::atomic<bool>& cancel) const;
  Reply Simulate(const nlohmann::json& params, const std::vector<proto::Problem>& task_problems,
                 const std::atomic<bool>& cancel) const;
  Reply PlanAndSimulate(const nlohmann::json& params, const std::vector<proto::Problem>& task_problems,
                        const std::atomic<bool>& cancel) const;
  // The parsed task, or the -32602 reply listing its problems (pointers under /task).
  std::optional<planner::Task> ParseTaskParam(const nlohmann::json& params,
                                              const std::vector<proto::Problem>& task_problems,
                                              Reply* problems) const;

  ServerOptions options_;
  proto::TaskContext context_;
};

}  // namespace uamp::server
