#include "uamp/server/server.h"

#include <asio.hpp>
#include <atomic>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "envelope.h"
#include "methods.h"
#include "uamp/proto/problem.h"
#include "uamp/server/scheduling.h"
#include "reply.h"
#include "worker_pool.h"

namespace uamp::server {
namespace {

using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

/// Reading pauses while this many response bytes wait to be written to a slow reader.
constexpr std::size_t kMaxPendingWriteBytes = std::size_t{64} << 20;
constexpr std::size_t kReadChunk = 64 * 1024;

std::string UtcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const int ms = static_cast<int>(
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
  return buffer;
}

}  // namespace

std::string CheckOptions(const ServerOptions& o) {
  if (o.port < 0 || o.port > 65535) return "the port must be within 0 … 65535";
  if (o.workers < 1 || o.workers > 256) return "the worker count must be within 1 … 256";
  if (o.queue < 0 || o.queue > 100000) return "the queue length must be within 0 … 100000";
  // Bounded so that arrival + timeout stays far inside the steady clock's range (int64 ns).
  if (!(o.timeout_s > 0.0) || !(o.timeout_s <= kMaxTimeoutS)) {
    return "the timeout must be > 0 s and at most " + std::to_string(static_cast<long>(kMaxTimeoutS)) +
           " s (a week)";
  }
  if (o.max_line_bytes < 1024) return "the line limit must be at least 1024 bytes";
  if (!(o.shutdown_grace_s >= 0.0) || !(o.shutdown_grace_s <= kMaxTimeoutS)) {
    return "the shutdown grace must be >= 0 s and at most " +
           std::to_string(static_cast<long>(kMaxTimeoutS)) + " s";
  }
  if (o.max_connections < 1 || o.max_connections > 100000) {
    return "the connection limit must be within 1 … 100000";
  }
  if (!o.token.empty() && o.token.size() < kMinTokenBytes) {
    return "the token must have at least " + std::to_string(kMinTokenBytes) +
           " bytes (a short one is guessed by trying)";
  }
  asio::error_code ec;
  const asio::ip::address address = asio::ip::make_address(o.host, ec);
  if (ec) return "cannot listen on \"" + o.host + "\": not an IP address";
  if (!address.is_loopback() && o.token.empty() && !o.insecure) {
    return "refusing to listen on " + o.host +
           " without a token: anyone who reaches it could make this machine plan and simulate. "
           "Give a token file (--token-file), or --insecure on a network you trust";
  }
  return "";
}

bool TokenMatches(const std::optional<std::string>& given, const std::string& expected) {
  if (!given) return false;
  // Constant time in the token's content: every byte of the longer string is looked at.
  const std::string& a = *given;
  const std::size_t n = std::max(a.size(), expected.size());
  unsigned char difference = a.size() == expected.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < expected.size() ? static_cast<unsigned char>(expected[i]) : 0;
    difference |= static_cast<unsigned char>(x ^ y);
  }
  return difference == 0;
}

class Connection;

struct Batch {
  std::vector<std::string> lines;  // One per member; "" for notifications.
  std::size_t pending = 0;
};

// A request being answered. Owned by the I/O thread (the worker only carries a weak pointer).
struct Request {
  std::string id = "null";  // JSON text; the key of the connection's in-flight map
  bool notification = false;
  std::string method = "?";
  Clock::time_point received;
  std::shared_ptr<Job> job;
  std::unique_ptr<asio::steady_timer> timer;
  int forced_error = 0;  // kCancelled or kTimeout once decided
  std::string forced_message;       // The answer's message with forced_error.
  Clock::time_point interrupted{};  // When forced_error was decided.
  bool done = false;
  std::shared_ptr<Batch> batch;
  std::size_t slot = 0;
};

class Server::Impl {
 public:
  explicit Impl(ServerOptions options)
      : options_(std::move(options)),
        methods_(options_),
        acceptor_(io_),
        signals_(io_),
        shutdown_timer_(io_),
        pool_(options_.workers, options_.queue, options_.short_worker_slice) {
    asio::error_code ec;
    const asio::ip::address address = asio::ip::make_address(options_.host, ec);
    if (ec) throw std::runtime_error("cannot listen on \"" + options_.host + "\": not an IP address");
    const tcp::endpoint endpoint(address, static_cast<unsigned short>(options_.port));
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(tcp::acceptor::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) {
      throw std::runtime_error("cannot listen on " + options_.host + ":" +
                               std::to_string(options_.port) + ": " + ec.message());
    }
    port_ = acceptor_.local_endpoint().port();
  }

  std::uint16_t port() const { return port_; }

  bool Run(bool handle_signals) {
    Log(UtcNow() + " listening on " + options_.host + ":" + std::to_string(port_) + " (" +
        std::to_string(options_.workers) + " workers, queue " + std::to_string(options_.queue) + ")");
    if (handle_signals) {
      signals_.add(SIGINT);
      signals_.add(SIGTERM);
      signals_.async_wait([this](const asio::error_code& ec, int signal) {
        if (ec) return;
        Log(UtcNow() + " signal " + std::to_string(signal) + ": shutting down");
        BeginShutdown();
      });
    }
    Accept();
    if (options_.short_io_slice && !RequestShortTimeSlice()) {
      Log(UtcNow() + " note: the kernel keeps the I/O thread's default time slice");
    }
    io_.run();
    const bool stopped = pool_.WaitIdle(shutdown_deadline_);
    Log(UtcNow() + (stopped ? " stopped" : " stopped with work still running"));
    return stopped;
  }

  void Stop() {
    asio::post(io_, [this] { BeginShutdown(); });
  }

  // --- used by connections (I/O thread) ---
  void Log(const std::string& line) {
    if (options_.log) {
      options_.log(line);
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
      std::fflush(stderr);
    }
  }
  const ServerOptions& options() const { return options_; }
  const Methods& methods() const { return methods_; }
  WorkerPool& pool() { return pool_; }
  asio::io_context& io() { return io_; }
  bool stopping() const { return stopping_; }
  void Forget(const std::shared_ptr<Connection>& c) { connections_.erase(c); }

 private:
  void Accept();
  void Refuse(tcp::socket socket);
  void BeginShutdown();
  void CheckShutdown();

  ServerOptions options_;
  Methods methods_;
  asio::io_context io_;
  tcp::acceptor acceptor_;
  asio::signal_set signals_;
  asio::steady_timer shutdown_timer_;
  std::uint16_t port_ = 0;
  std::set<std::shared_ptr<Connection>> connections_;
  bool stopping_ = false;
  Clock::time_point shutdown_deadline_ = Clock::now();
  // Last member: its destructor joins the workers before the io_context they post to goes away.
  WorkerPool pool_;
};

class Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(Server::Impl& server, tcp::socket socket)
      : server_(server), socket_(std::move(socket)), chunk_(kReadChunk) {
    asio::error_code ec;
    const tcp::endpoint peer = socket_.remote_endpoint(ec);
    peer_ = ec ? "?" : peer.address().to_string() + ":" + std::to_string(peer.port());
    socket_.set_option(tcp::no_delay(true), ec);
  }

  void Start() { Read(); }

  // Shutdown: no more reading; cancel everything in flight (`dropped`: jobs that will never run).
  void CancelAll(const std::vector<std::shared_ptr<Job>>& dropped) {
    reading_stopped_ = true;
    std::vector<std::shared_ptr<Request>> requests;
    for (auto& [key, r] : inflight_) requests.push_back(r);
    for (const std::shared_ptr<Request>& r : requests) {
      if (r->forced_error == 0) {
        MarkInterrupted(*r, error::kCancelled, "cancelled: the server is shutting down");
      }
      if (!r->job) continue;
      r->job->cancel = true;
      const bool never_runs =
          std::find(dropped.begin(), dropped.end(), r->job) != dropped.end() ||
          server_.pool().RemoveQueued(r->job.get());
      if (never_runs) Finish(r, Reply::Error(r->forced_error, "cancelled: the server is shutting down"));
    }
    MaybeClose();
  }

  bool Idle() const { return inflight_.empty() && writes_.empty() && !writing_; }

  // The client closed the connection (EOF: at least its sending side) or it broke: nobody reads
  // the answers any more, so its queued requests are dropped and its running ones cancelled (their
  // workers stop at the next check of the cancel flag); the connection closes once they have.
  void HangUp(const std::string& reason) {
    if (closed_ || hung_up_) return;
    hung_up_ = true;
    eof_ = true;
    // Answers not yet on their way are dropped (the one being written, if any, finishes).
    while (writes_.size() > (writing_ ? 1u : 0u)) {
      pending_write_bytes_ -= writes_.back().size();
      writes_.pop_back();
    }
    std::vector<std::shared_ptr<Request>> requests;
    for (auto& [key, r] : inflight_) {
      if (!r->done && r->forced_error == 0) requests.push_back(r);
    }
    int queued = 0;
    for (const std::shared_ptr<Request>& r : requests) {
      const bool was_queued = r->job && server_.pool().RemoveQueued(r->job.get());
      queued += was_queued ? 1 : 0;
      if (was_queued) r->job->cancel = true;
      MarkInterrupted(*r, error::kCancelled, "cancelled: the client hung up");
      if (was_queued) {
        Finish(r, Reply());
      } else if (r->job) {
        r->job->cancel = true;
      }
    }
    if (!requests.empty()) {
      const int running = static_cast<int>(requests.size()) - queued;
      server_.Log(UtcNow() + " " + peer_ + " hung up (" + reason + "): cancelled " +
                  std::to_string(queued) + " queued and " + std::to_string(running) +
                  " running request" + (running == 1 ? "" : "s"));
    }
    MaybeClose();
  }

  void Close() {
    if (closed_) return;
    closed_ = true;
    for (auto& [key, r] : inflight_) {
      if (r->job) {
        r->job->cancel = true;
        server_.pool().RemoveQueued(r->job.get());
      }
      if (r->timer) r->timer->cancel();
    }
    inflight_.clear();
    asio::error_code ec;
    socket_.shutdown(tcp::socket::shutdown_both, ec);
    socket_.close(ec);
    server_.Forget(shared_from_this());
  }

 private:
  void Read() {
    if (closed_ || reading_ || reading_stopped_ || eof_) return;
    if (pending_write_bytes_ > kMaxPendingWriteBytes) return;  // resumed by Write
    reading_ = true;
    socket_.async_read_some(asio::buffer(chunk_), [self = shared_from_this()](
                                                      const asio::error_code& ec, std::size_t n) {
      self->reading_ = false;
      if (self->closed_) return;
      if (ec) {
        self->HangUp(ec == asio::error::eof ? "closed the connection" : ec.message());
        return;
      }
      self->OnData(n);
      self->Read();
    });
  }

  void OnData(std::size_t n) {
    const std::size_t limit = server_.options().max_line_bytes;
    std::size_t begin = 0;
    while (begin < n && !closed_) {
      const char* start = chunk_.data() + begin;
      const void* found = std::memchr(start, '\n', n - begin);
      const std::size_t end = found ? static_cast<std::size_t>(static_cast<const char*>(found) - chunk_.data()) : n;
      if (!discarding_) {
        line_.append(start, end - begin);
        if (line_.size() > limit) {
          Oversize();
        }
      }
      if (found) {
        if (discarding_) {
          discarding_ = false;
        } else {
          std::string line;
          line.swap(line_);
          HandleLine(line);
        }
        begin = end + 1;
      } else {
        begin = n;
      }
    }
  }

  void Oversize() {
    const std::size_t limit = server_.options().max_line_bytes;
    line_.clear();
    line_.shrink_to_fit();
    discarding_ = true;
    auto r = NewRequest(nullptr, 0);
    r->method = "(too large)";
    Finish(r, Reply::Error(error::kTooLarge,
                           "request too large: a line may hold at most " + std::to_string(limit) +
                               " bytes; the rest of the line is skipped",
                           {{"max_line_bytes", limit}}));
  }

  void HandleLine(std::string& line) {
    ParsedLine parsed =
        ParseRequestLine(line, server_.methods(), server_.pool().running(), server_.pool().queued());
    if (parsed.blank) return;
    if (!parsed.batch) return Dispatch(std::move(parsed.requests.front()), nullptr, 0);
    auto batch = std::make_shared<Batch>();
    batch->lines.resize(parsed.requests.size());
    batch->pending = parsed.requests.size();
    for (std::size_t i = 0; i < parsed.requests.size(); ++i) {
      Dispatch(std::move(parsed.requests[i]), batch, i);
    }
  }

  std::shared_ptr<Request> NewRequest(std::shared_ptr<Batch> batch, std::size_t slot) {
    auto r = std::make_shared<Request>();
    r->received = Clock::now();
    r->batch = std::move(batch);
    r->slot = slot;
    return r;
  }

  void Dispatch(Envelope e, std::shared_ptr<Batch> batch, std::size_t slot) {
    auto r = NewRequest(std::move(batch), slot);
    r->id = e.id;
    r->method = e.method;
    r->notification = e.notification;
    if (e.kind == Envelope::Kind::kReply) return Finish(r, std::move(e.reply));
    if (e.kind == Envelope::Kind::kCancel) return Cancel(r, e.cancel_id);
    if (server_.stopping()) {
      return Finish(r, Reply::Error(error::kCancelled, "cancelled: the server is shutting down"));
    }
    if (inflight_.count(r->id)) {
      return Finish(r, Reply::Error(error::kInvalidRequest, "invalid request: a request with id " + r->id +
                                                                " is already in flight on this connection"));
    }
    const double timeout_s = e.timeout_s;
    auto job = std::make_shared<Job>();
    r->job = job;
    std::weak_ptr<Request> weak_request = r;
    std::weak_ptr<Connection> weak_connection = shared_from_this();
    Server::Impl* server = &server_;
    job->run = [server, weak_request, weak_connection, method = r->method, id = r->id,
                params = std::move(e.params)](const std::atomic<bool>& cancel) {
      // Progress notifications ({"jsonrpc": "2.0", "method": "progress", "params": {"id": ..,
      // ...}}) go out on the I/O thread, in order, before the answer.
      const ::uamp::server::Notify notify = [server, weak_connection, id](nlohmann::json progress) {
        nlohmann::json line = {{"jsonrpc", "2.0"}, {"method", "progress"}};
        progress["id"] = nlohmann::json::parse(id);
        line["params"] = std::move(progress);
        asio::post(server->io(), [weak_connection, text = line.dump()]() mutable {
          if (auto connection = weak_connection.lock()) connection->Notify(std::move(text));
        });
      };
      Reply reply = server->methods().Run(method, params, cancel, notify);
      asio::post(server->io(), [weak_request, weak_connection, reply = std::move(reply)]() mutable {
        auto connection = weak_connection.lock();
        auto request = weak_request.lock();
        if (connection && request) connection->Finish(request, std::move(reply));
      });
    };
    if (!server_.pool().TrySubmit(job)) {
      r->job.reset();
      return Finish(r, Reply::Error(error::kBusy,
                                    "server busy: " + std::to_string(server_.pool().queued()) +
                                        " requests are waiting for " +
                                        std::to_string(server_.pool().workers()) + " workers; retry later",
                                    {{"queue", server_.options().queue}, {"workers", server_.options().workers}}));
    }
    inflight_[r->id] = r;
    r->timer = std::make_unique<asio::steady_timer>(server_.io());
    r->timer->expires_at(r->received + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout_s)));
    r->timer->async_wait([weak_request, weak_connection](const asio::error_code& ec) {
      if (ec) return;
      auto connection = weak_connection.lock();
      auto request = weak_request.lock();
      if (connection && request) connection->Interrupt(request, error::kTimeout);
    });
  }

  // `cancel` of the request with `id` (JSON text; proto checked the params).
  void Cancel(const std::shared_ptr<Request>& r, const std::string& id) {
    const auto it = inflight_.find(id);
    bool cancelled = false;
    if (it != inflight_.end() && !it->second->done && it->second->forced_error == 0) {
      cancelled = true;
      Interrupt(it->second, error::kCancelled);
    }
    Finish(r, Reply::Result({{"cancelled", cancelled}}));
  }

 public:
  // Cancels the work of `r` because of `code` (kCancelled or kTimeout). A queued job is answered at
  // once; a running one when its worker returns (the planner checks the flag).
  // `r` by value: it may be the in-flight map's own pointer, which Finish erases.
  void Interrupt(std::shared_ptr<Request> r, int code) {
    if (r->done || r->forced_error != 0) return;
    MarkInterrupted(*r, code,
                    code == error::kTimeout ? "timeout: the request ran out of its time" : "cancelled");
    if (!r->job) return;
    r->job->cancel = true;
    if (server_.pool().RemoveQueued(r->job.get())) Finish(r, Reply());
  }

  static void MarkInterrupted(Request& r, int code, std::string message) {
    r.forced_error = code;
    r.forced_message = std::move(message);
    r.interrupted = Clock::now();
  }

  // `r` by value: it may be the in-flight map's own pointer, which this erases.
  void Finish(std::shared_ptr<Request> r, Reply reply) {
    if (r->done) return;
    r->done = true;
    if (r->timer) r->timer->cancel();
    std::string stopped_after;  // For the log: how long the work took to stop once interrupted.
    if (r->forced_error != 0) {
      reply = Reply::Error(r->forced_error, r->forced_message);
      char text[64];
      std::snprintf(text, sizeof(text), " (stopped %.3fs after the cancel)",
                    std::chrono::duration<double>(Clock::now() - r->interrupted).count());
      stopped_after = text;
    }
    if (r->job) {
      const auto it = inflight_.find(r->id);
      if (it != inflight_.end() && it->second == r) inflight_.erase(it);
      r->job.reset();
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - r->received).count();
    char timing[32];
    std::snprintf(timing, sizeof(timing), "%.3fs", seconds);
    server_.Log(UtcNow() + " " + peer_ + " " + r->method + " id=" +
                (r->notification ? std::string("-") : r->id) + " " + timing + " " +
                (reply.is_error ? "error " + std::to_string(reply.code) + " " + reply.message : "ok") +
                stopped_after);
    std::string line = r->notification ? std::string() : ResponseLine(r->id, reply);
    if (r->batch) {
      Batch& b = *r->batch;
      b.lines[r->slot] = std::move(line);
      if (--b.pending > 0) return;
      std::string joined;
      for (const std::string& l : b.lines) {
        if (l.empty()) continue;
        joined += joined.empty() ? "[" : ",";
        joined += l;
      }
      if (!joined.empty()) Write(joined + "]");
    } else if (!line.empty()) {
      Write(std::move(line));
    }
    MaybeClose();
  }

  /// Writes a notification line (no answer to any request; the connection may be closing).
  void Notify(std::string line) { Write(std::move(line)); }

 private:
  void Write(std::string line) {
    if (closed_ || hung_up_) return;
    line += '\n';
    pending_write_bytes_ += line.size();
    writes_.push_back(std::move(line));
    WriteNext();
  }

  void WriteNext() {
    if (writing_ || writes_.empty() || closed_) return;
    writing_ = true;
    asio::async_write(socket_, asio::buffer(writes_.front()),
                      [self = shared_from_this()](const asio::error_code& ec, std::size_t) {
                        self->writing_ = false;
                        if (self->closed_) return;
                        if (ec) return self->Close();
                        self->pending_write_bytes_ -= self->writes_.front().size();
                        self->writes_.pop_front();
                        self->WriteNext();
                        self->Read();
                        self->MaybeClose();
                      });
  }

  // After the peer's EOF (or during shutdown), closes once every answer is written.
  void MaybeClose() {
    if ((eof_ || server_.stopping()) && Idle()) Close();
  }

  Server::Impl& server_;
  tcp::socket socket_;
  std::string peer_;
  std::vector<char> chunk_;
  std::string line_;
  bool discarding_ = false;
  bool reading_ = false;
  bool reading_stopped_ = false;
  bool eof_ = false;
  bool hung_up_ = false;  // HangUp: the answers have no reader
  bool closed_ = false;
  bool writing_ = false;
  std::deque<std::string> writes_;
  std::size_t pending_write_bytes_ = 0;
  std::map<std::string, std::shared_ptr<Request>> inflight_;
};

void Server::Impl::Accept() {
  acceptor_.async_accept([this](const asio::error_code& ec, tcp::socket socket) {
    if (stopping_) return;
    if (!ec) {
      if (connections_.size() >= static_cast<std::size_t>(options_.max_connections)) {
        Refuse(std::move(socket));
      } else {
        auto connection = std::make_shared<Connection>(*this, std::move(socket));
        connections_.insert(connection);
        connection->Start();
      }
    }
    Accept();
  });
}

// One connection too many: answered kBusy (id null), then closed.
void Server::Impl::Refuse(tcp::socket socket) {
  auto refused = std::make_shared<tcp::socket>(std::move(socket));
  asio::error_code ec;
  const tcp::endpoint peer = refused->remote_endpoint(ec);
  const std::string peer_text =
      ec ? "?" : peer.address().to_string() + ":" + std::to_string(peer.port());
  const std::string limit = std::to_string(options_.max_connections);
  Log(UtcNow() + " " + peer_text + " refused: " + limit + " connections are open (the limit)");
  auto line = std::make_shared<std::string>(
      ResponseLine("null", Reply::Error(error::kBusy,
                                        "server busy: " + limit +
                                            " connections are open, the server's limit; retry later",
                                        {{"max_connections", options_.max_connections}})) +
      "\n");
  asio::async_write(*refused, asio::buffer(*line),
                    [refused, line](const asio::error_code&, std::size_t) {
                      asio::error_code ignored;
                      refused->shutdown(tcp::socket::shutdown_both, ignored);
                      refused->close(ignored);
                    });
}

void Server::Impl::BeginShutdown() {
  if (stopping_) return;
  stopping_ = true;
  shutdown_deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(options_.shutdown_grace_s));
  asio::error_code ec;
  acceptor_.close(ec);
  signals_.cancel(ec);
  const std::vector<std::shared_ptr<Job>> dropped = pool_.Shutdown();
  const std::vector<std::shared_ptr<Connection>> connections(connections_.begin(), connections_.end());
  for (const auto& c : connections) c->CancelAll(dropped);
  CheckShutdown();
}

void Server::Impl::CheckShutdown() {
  bool idle = pool_.running() == 0;
  for (const auto& c : connections_) idle = idle && c->Idle();
  if (idle || Clock::now() >= shutdown_deadline_) {
    const std::vector<std::shared_ptr<Connection>> connections(connections_.begin(), connections_.end());
    for (const auto& c : connections) c->Close();
    io_.stop();
    return;
  }
  shutdown_timer_.expires_after(std::chrono::milliseconds(20));
  shutdown_timer_.async_wait([this](const asio::error_code& ec) {
    if (!ec) CheckShutdown();
  });
}

Server::Server(ServerOptions options) {
  const std::string problem = CheckOptions(options);
  if (!problem.empty()) throw std::runtime_error(problem);
  impl_ = std::make_unique<Impl>(std::move(options));
}

Server::~Server() {
  if (!impl_) return;
  if (!impl_->stopping()) {
    // Never run (or Run already returned): nothing else to do; the pool joins its workers.
  }
}

std::uint16_t Server::port() const { return impl_->port(); }

bool Server::Run(bool handle_signals) { return impl_->Run(handle_signals); }

void Server::Stop() { impl_->Stop(); }

}  // namespace uamp::server
