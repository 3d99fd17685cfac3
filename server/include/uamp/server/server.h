#pragma once

/// @file
/// The uamp JSON-RPC 2.0 server (contract: shared/spec/protocol.md; README "Protocol").
///
/// One JSON value per line over TCP. One I/O thread reads, parses the envelopes and answers the
/// light methods (`ping`, `server.info`, `cancel`) itself; `task.validate`, `plan`, `simulate` and
/// `plan_and_simulate` run on a pool of worker threads behind a bounded queue. Responses carry the
/// request's id and come back in completion order.
///
/// Plans run in parallel on the workers and are reproducible: OMPL's random numbers normally come
/// from one process-global seed generator (uamp/planner/sampling.h), so each plan's worker draws
/// them from a seed stream of its own instead, started from the task's seed exactly as a fresh
/// `uamp plan` process starts OMPL's (uamp/planner/ompl_seeds.h). The plan of a task over the
/// protocol is then the plan `uamp plan` writes, whatever else the server runs before or meanwhile.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "uamp/proto/rpc.h"

namespace uamp::server {

/// Version of the wire protocol (shared/spec/protocol.md, "version 1").
inline constexpr int kProtocolVersion = 1;

/// JSON-RPC error codes of the contract (proto/rpc.h).
namespace error = proto::rpc_error;

/// Shortest ServerOptions::token [bytes]: a short secret is guessed by trying.
inline constexpr std::size_t kMinTokenBytes = 16;

/// Largest ServerOptions::timeout_s and shutdown_grace_s [s]: a week.
inline constexpr double kMaxTimeoutS = 7 * 86400.0;

struct ServerOptions {
  std::string host = "127.0.0.1";  ///< Address to listen on.
  int port = 7700;                 ///< TCP port; 0 picks a free one (see Server::port()).
  /// Model root: relative paths in task documents resolve under it and may not leave it (also
  /// through `..` or symbolic links); absolute paths are rejected. Empty: no root, so only
  /// `package://uamp/...` paths are accepted.
  std::string models_dir;
  int workers = 2;      ///< Worker threads, >= 1.
  int queue = 64;       ///< Jobs waiting for a worker beyond which requests get kBusy, >= 0.
  /// Default and upper bound of a request's `timeout_s` [s], counted from its arrival, > 0 and
  /// at most kMaxTimeoutS.
  double timeout_s = 600.0;
  std::size_t max_line_bytes = std::size_t{16} << 20;  ///< Longest request line, newline excluded.
  /// How long a shutdown waits for cancelled work to stop and answers to be written [s].
  double shutdown_grace_s = 5.0;
  /// The I/O thread asks for the shortest time slice (uamp/server/scheduling.h), so that it
  /// preempts busy workers as soon as a request arrives. Off: the kernel's default slice.
  bool short_io_slice = true;
  /// The workers ask for a short time slice as well (0.2 ms, twice the I/O thread's). A worker then
  /// keeps the CPU for at most that long after it was last picked before a waking thread that is
  /// due (a client on the same machine) gets it, instead of up to the default slice (1.4 ms on two
  /// cores), and the I/O thread, whose slice is shorter still, preempts it at once. Their share of
  /// the CPU is unchanged: that is set by their nice value (WorkerPool::kWorkerNice). Off: the
  /// kernel's default slice.
  bool short_worker_slice = true;
  /// Shared secret that every request except `ping` must carry as its "token" member (README,
  /// "Access control"); others are answered kUnauthorized. At least kMinTokenBytes when set.
  /// Empty: no token is needed.
  std::string token;
  /// Allows listening on an address that is not a loopback one without a token. Without it such
  /// options are refused: anyone who reaches the port could make this machine plan.
  bool insecure = false;
  /// Connections open at once beyond which a new one is answered kBusy (id null) and closed,
  /// >= 1.
  int max_connections = 64;
  /// Receives one line per request (and the start/stop lines), without the newline. Called from
  /// the I/O thread only. Empty: standard error.
  std::function<void(const std::string& line)> log;
};

/// Checks the options; returns "" when they are usable, else a sentence naming the bad one
/// (also: a non-loopback host without a token or `insecure`).
std::string CheckOptions(const ServerOptions& options);

/// True when `given` is `expected` (compared in time independent of where they differ).
bool TokenMatches(const std::optional<std::string>& given, const std::string& expected);

class Server {
 public:
  /// Binds and listens (so connections queue up before Run). Throws std::runtime_error when the
  /// options are invalid or the address cannot be bound.
  explicit Server(ServerOptions options);
  /// Stops (as Stop(), then waits like Run()) if still running.
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// The port listened on (the chosen one when options.port was 0).
  std::uint16_t port() const;

  /// Serves on the calling thread until Stop() or, when `handle_signals`, SIGINT/SIGTERM. Then
  /// stops accepting, cancels queued and running work (their requests answer kCancelled), writes
  /// the pending answers and closes the connections, all within options.shutdown_grace_s. Returns
  /// true when every worker stopped within that time (false: a worker is still running and the
  /// caller should end the process without joining it). Call at most once.
  bool Run(bool handle_signals = false);

  /// Asks Run() to shut down as above. Thread-safe; returns at once.
  void Stop();

  class Impl;  ///< Opaque (server.cpp).

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace uamp::server
