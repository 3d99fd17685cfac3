#pragma once

// A blocking JSON-RPC client over a loopback TCP socket (POSIX sockets, no Asio), and the tasks the
// server tests and benchmarks plan.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

namespace uamp::test {

class RpcClient {
 public:
  explicit RpcClient(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) throw std::runtime_error("socket() failed");
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
      ::close(fd_);
      throw std::runtime_error("cannot connect to 127.0.0.1:" + std::to_string(port));
    }
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  }
  ~RpcClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  RpcClient(const RpcClient&) = delete;
  RpcClient& operator=(const RpcClient&) = delete;

  /// Sends `bytes` as they are (add the newline yourself).
  void SendRaw(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) throw std::runtime_error("send() failed");
      sent += static_cast<std::size_t>(n);
    }
  }
  void Send(const nlohmann::json& message) { SendRaw(message.dump() + "\n"); }

  /// The next line (without '\n'), or nullopt when none arrives within `timeout_s` or the server
  /// closed the connection (closed() tells which).
  std::optional<std::string> ReadLine(double timeout_s = 60.0) {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(timeout_s));
    for (;;) {
      const std::size_t newline = buffer_.find('\n');
      if (newline != std::string::npos) {
        std::string line = buffer_.substr(0, newline);
        buffer_.erase(0, newline + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            deadline - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
      char chunk[65536];
      const ssize_t n = ::recv(fd_, chunk, sizeof(chunk), 0);
      if (n <= 0) {
        closed_ = true;
        return std::nullopt;
      }
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  /// The next response, parsed; throws when none arrives within `timeout_s`.
  nlohmann::json Receive(double timeout_s = 60.0) {
    const std::optional<std::string> line = ReadLine(timeout_s);
    if (!line) throw std::runtime_error(closed_ ? "the server closed the connection" : "no answer in time");
    return nlohmann::json::parse(*line);
  }

  /// Sends a request and waits for its response (the next line).
  nlohmann::json Call(const std::string& method, const nlohmann::json& params, const nlohmann::json& id,
                      double timeout_s = 120.0) {
    nlohmann::json request = {{"jsonrpc", "2.0"}, {"method", method}, {"id", id}};
    if (!params.is_null()) request["params"] = params;
    Send(request);
    return Receive(timeout_s);
  }

  bool closed() const { return closed_; }
  void ShutdownWrite() { ::shutdown(fd_, SHUT_WR); }

 private:
  int fd_ = -1;
  std::string buffer_;
  bool closed_ = false;
};

inline nlohmann::json Request(const std::string& method, const nlohmann::json& params, const nlohmann::json& id) {
  nlohmann::json request = {{"jsonrpc", "2.0"}, {"method", method}, {"id", id}};
  if (!params.is_null()) request["params"] = params;
  return request;
}

/// A short free flight around a pillar: plans in a fraction of a second.
inline nlohmann::json SmallTask(std::uint32_t seed = 3) {
  nlohmann::json task = nlohmann::json::parse(R"({
    "format": "uamp.task/1", "name": "hop",
    "start": {"base": {"xyz": [0, 0, 1.0]}},
    "scene": [{"name": "floor", "box": {"size": [6, 6, 0.02]}, "pose": {"xyz": [0, 0, -0.01]}},
              {"name": "pillar", "cylinder": {"radius": 0.15, "length": 2.0}, "pose": {"xyz": [0.8, 0, 1.0]}}],
    "steps": [{"action": "goto", "base": {"xyz": [1.6, 0.1, 1.0]}}],
    "planner": {"waypoints": 12}
  })");
  task["planner"]["seed"] = seed;
  return task;
}

/// A flight into a closed cage: goal configurations exist inside it but no path does, so the
/// sampling stage searches until its time runs out (`sampling_time_s`, 60 s here) or it is cancelled.
inline nlohmann::json CageTask(double sampling_time_s = 60.0) {
  nlohmann::json task = nlohmann::json::parse(R"({
    "format": "uamp.task/1", "name": "cage",
    "start": {"base": {"xyz": [0, 0, 1.0]}},
    "scene": [{"name": "floor", "box": {"size": [8, 8, 0.02]}, "pose": {"xyz": [0, 0, -0.01]}},
              {"name": "cage_bottom", "box": {"size": [1.6, 1.6, 0.05]}, "pose": {"xyz": [2.5, 0, 0.2]}},
              {"name": "cage_top", "box": {"size": [1.6, 1.6, 0.05]}, "pose": {"xyz": [2.5, 0, 1.8]}},
              {"name": "cage_left", "box": {"size": [1.6, 0.05, 1.6]}, "pose": {"xyz": [2.5, 0.8, 1.0]}},
              {"name": "cage_right", "box": {"size": [1.6, 0.05, 1.6]}, "pose": {"xyz": [2.5, -0.8, 1.0]}},
              {"name": "cage_front", "box": {"size": [0.05, 1.6, 1.6]}, "pose": {"xyz": [1.7, 0, 1.0]}},
              {"name": "cage_back", "box": {"size": [0.05, 1.6, 1.6]}, "pose": {"xyz": [3.3, 0, 1.0]}}],
    "steps": [{"action": "goto", "base": {"xyz": [2.5, 0, 1.0]}}],
    "planner": {"seed": 1, "time_limit_s": 600}
  })");
  task["planner"]["sampling_time_s"] = sampling_time_s;
  return task;
}

}  // namespace uamp::test
