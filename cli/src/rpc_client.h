#pragma once

// A blocking JSON-RPC client connection to a uamp server (or a balancer in front of several): one
// request at a time, one JSON value per line (protocol.md). One thread per connection.

#include <memory>
#include <optional>
#include <string>

namespace uamp::cli {

/// HOST:PORT (an IPv6 host in brackets, "[::1]:7700"). Returns false when `text` is not of that
/// form or the port is not in 1–65535.
bool ParseEndpoint(const std::string& text, std::string* host, std::string* port);

class RpcConnection {
 public:
  RpcConnection(std::string host, std::string port);
  ~RpcConnection();
  RpcConnection(const RpcConnection&) = delete;
  RpcConnection& operator=(const RpcConnection&) = delete;

  /// Sends `line` (ending in '\n'), connecting first when not connected, and returns the answer
  /// line (without '\n'). On any failure (cannot resolve or connect, the connection drops before
  /// the answer) returns nothing, sets `error` to the system's reason and closes the connection,
  /// so that the next call reconnects.
  std::optional<std::string> Call(const std::string& line, std::string* error);

  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uamp::cli
