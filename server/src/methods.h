#pragma once

// The methods of the protocol: the work of the pool methods (on a worker thread; proto has read
// their params) and server.info.

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "reply.h"
#include "uamp/bench/suite.h"
#include "uamp/proto/rpc.h"
#include "uamp/proto/task.h"
#include "uamp/server/server.h"

namespace uamp::server {

/// Methods whose work runs on the worker pool.
bool IsPoolMethod(const std::string& method);
/// Every method this build serves, in the contract's order.
std::vector<std::string> MethodNames();

/// Sends one progress notification's params object (the method adds the request's id).
using Notify = std::function<void(nlohmann::json params)>;

class Methods {
 public:
  explicit Methods(const ServerOptions& options);

  /// The timeout of a request [s]: its `timeout_s` capped by the server's limit, or the limit when
  /// it gives none.
  double Timeout(const std::optional<double>& timeout_s) const;

  /// Runs a pool method on params proto accepted (the task and the plan are read here). Never
  /// throws.
  /// `notify` sends a progress notification (the params object; the request's id is added)
  /// on the request's connection; may be empty.
  Reply Run(const std::string& method, const proto::TaskMethodParams& params,
            const std::atomic<bool>& cancel, const Notify& notify = {}) const;

  const ServerOptions& options() const { return options_; }

  /// The result of server.info.
  nlohmann::json Info(int running, int queued) const;

 private:
  Reply Validate(const proto::TaskMethodParams& params) const;
  Reply Plan(const proto::TaskMethodParams& params, const std::atomic<bool>& cancel) const;
  Reply Simulate(const proto::TaskMethodParams& params, const std::atomic<bool>& cancel) const;
  Reply PlanAndSimulate(const proto::TaskMethodParams& params, const std::atomic<bool>& cancel,
                        const Notify& notify) const;
  Reply Execute(const proto::TaskMethodParams& params, const std::atomic<bool>& cancel,
                const Notify& notify) const;
  Reply BenchRun(const proto::TaskMethodParams& params, const std::atomic<bool>& cancel) const;
  Reply Robustness(const proto::TaskMethodParams& params, const std::atomic<bool>& cancel) const;
  // The parsed task, or the -32602 reply listing its problems (pointers under /task).
  std::optional<planner::Task> ParseTaskParam(const proto::TaskMethodParams& params,
                                              Reply* problems) const;

  // A benchmark suite built for bench.run, shared by the runs of its jobs.
  struct BenchSuite {
    planner::BenchmarkResults results;
    std::vector<planner::Task> tasks;
    std::vector<planner::BenchmarkJob> jobs;
  };
  // The suite of `options` (built on first use, then cached), or the reply saying why not.
  std::shared_ptr<const BenchSuite> Suite(const planner::BenchmarkSuiteOptions& options,
                                          Reply* failure) const;

  ServerOptions options_;
  proto::TaskContext context_;
  // Suites of bench.run by their options (BenchmarkSuiteOptionsJson); built under the mutex.
  mutable std::mutex suites_mutex_;
  mutable std::map<std::string, std::shared_ptr<const BenchSuite>> suites_;
};

}  // namespace uamp::server
