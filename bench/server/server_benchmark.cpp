// The JSON-RPC server under load, over real loopback sockets:
//  - ping round trip (p50 / p99 in counters) with 1 and 32 clients, idle or while both workers plan,
//    the clients on one thread each or all 32 on one thread (poll), so that the clients' own
//    threads do not compete with the server for the 2 cores;
//  - plans per second of a small task with 1 and 2 workers (clients = workers, closed loop);
//  - resident memory of a real `uamp serve` process with 32 clients connected and working.
// Figures: bench/RESULTS.md ("Server").

#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "../../tests/server/rpc_client.h"
#include "uamp/server/scheduling.h"
#include "uamp/server/server.h"

namespace {

using json = nlohmann::json;
using uamp::test::RpcClient;
using Clock = std::chrono::steady_clock;

class BenchServer {
 public:
  explicit BenchServer(int workers, bool short_io_slice = true, bool short_worker_slice = true) {
    uamp::server::ServerOptions options;
    options.port = 0;
    options.workers = workers;
    options.short_io_slice = short_io_slice;
    options.short_worker_slice = short_worker_slice;
    options.queue = 256;
    options.log = [](const std::string&) {};
    server_ = std::make_unique<uamp::server::Server>(options);
    thread_ = std::thread([this] { server_->Run(); });
  }
  ~BenchServer() {
    server_->Stop();
    thread_.join();
  }
  std::uint16_t port() const { return server_->port(); }

 private:
  std::unique_ptr<uamp::server::Server> server_;
  std::thread thread_;
};

void WaitUntilRunning(std::uint16_t port, int running) {
  RpcClient probe(port);
  for (int i = 0; i < 10000; ++i) {
    if (probe.Call("server.info", nullptr, i)["result"]["load"]["running"].get<int>() >= running) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

double Percentile(std::vector<double>& values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t i = std::min(values.size() - 1, static_cast<std::size_t>(q * static_cast<double>(values.size())));
  return values[i];
}

// With `busy`, both workers of the server plan a task that never finishes (the cage) from two
// extra connections, until the object is destroyed (then the plans are cancelled).
class BusyWorkers {
 public:
  BusyWorkers(std::uint16_t port, bool busy) {
    if (!busy) return;
    for (int i = 0; i < 2; ++i) {
      planners_.push_back(std::make_unique<RpcClient>(port));
      planners_.back()->Send(uamp::test::Request("plan", {{"task", uamp::test::CageTask(600.0)}}, "busy"));
    }
    WaitUntilRunning(port, 2);
  }
  ~BusyWorkers() {
    for (auto& p : planners_) p->Send(uamp::test::Request("cancel", {{"id", "busy"}}, "c"));
    for (auto& p : planners_) {
      p->Receive();  // the cancel's answer and the plan's -32800, in either order
      p->Receive();
    }
  }
  BusyWorkers(const BusyWorkers&) = delete;
  BusyWorkers& operator=(const BusyWorkers&) = delete;

 private:
  std::vector<std::unique_ptr<RpcClient>> planners_;
};

// Args: clients, busy (1: both workers plan a never-ending task meanwhile), pause_ms, slices.
// Every client pings in a closed loop for the benchmark's iterations: the next ping when the answer
// is in (pause_ms 0: flat out; the clients and the I/O thread then keep both cores busy by
// themselves) or pause_ms after it (a client polling the server, e.g. a mission executive at
// 100 Hz). slices: 0 every thread has the kernel's default time slice; 1 the server's I/O thread
// asks for the short one (ServerOptions::short_io_slice); 2 its workers as well
// (ServerOptions::short_worker_slice; 2 is the server's default); 3 the client threads as well
// (RequestShortTimeSlice), so that what is left of the round trip is the server's.
void BM_PingRoundTrip(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  const bool busy = state.range(1) != 0;
  const auto pause = std::chrono::milliseconds(state.range(2));
  const int slices = static_cast<int>(state.range(3));
  BenchServer server(2, slices >= 1, slices >= 2);
  const BusyWorkers planners(server.port(), busy);
  std::vector<std::unique_ptr<RpcClient>> connections;
  for (int c = 0; c < clients; ++c) connections.push_back(std::make_unique<RpcClient>(server.port()));
  std::vector<double> all_ms;
  std::mutex mutex;
  std::atomic<bool> no_short_slice{false};
  for (auto _ : state) {
    // One iteration: every client makes 50 round trips, all clients at once.
    std::vector<std::thread> threads;
    const Clock::time_point start = Clock::now();
    for (int c = 0; c < clients; ++c) {
      threads.emplace_back([&, c] {
        if (slices >= 3 && !uamp::server::RequestShortTimeSlice()) no_short_slice = true;
        std::vector<double> ms;
        for (int i = 0; i < 50; ++i) {
          const Clock::time_point t = Clock::now();
          connections[c]->Call("ping", nullptr, i);
          ms.push_back(1e3 * std::chrono::duration<double>(Clock::now() - t).count());
          if (pause.count() > 0) std::this_thread::sleep_for(pause);
        }
        std::lock_guard<std::mutex> lock(mutex);
        all_ms.insert(all_ms.end(), ms.begin(), ms.end());
      });
    }
    for (std::thread& t : threads) t.join();
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - start).count());
  }
  if (no_short_slice) state.SkipWithError("the kernel gives the client threads no short time slice");
  state.counters["p50_ms"] = Percentile(all_ms, 0.50);
  state.counters["p99_ms"] = Percentile(all_ms, 0.99);
  state.counters["max_ms"] = Percentile(all_ms, 1.0);
  state.counters["pings"] = static_cast<double>(all_ms.size());
}
BENCHMARK(BM_PingRoundTrip)
    ->ArgNames({"clients", "busy", "pause_ms", "slices"})
    ->Args({1, 0, 0, 2})
    ->Args({1, 1, 0, 2})
    ->Args({32, 0, 0, 2})
    ->Args({32, 1, 0, 0})
    ->Args({32, 1, 0, 2})
    ->Args({32, 0, 10, 2})
    ->Args({32, 1, 10, 0})
    ->Args({32, 1, 10, 1})
    ->Args({32, 1, 10, 2})
    ->Args({32, 1, 10, 3})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);

// One loopback connection with one ping in flight at a time, driven by PingMultiplexed.
struct PingConnection {
  int fd = -1;
  std::string received;
  Clock::time_point sent;
  int done = 0;
};

int ConnectLoopback(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) std::abort();
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) std::abort();
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

void SendPing(PingConnection* c) {
  const std::string line =
      R"({"jsonrpc":"2.0","method":"ping","id":)" + std::to_string(c->done) + "}\n";
  c->sent = Clock::now();
  if (::send(c->fd, line.data(), line.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(line.size())) {
    std::abort();
  }
}

// Args: clients, busy. As BM_PingRoundTrip, but all clients' connections are driven by the
// benchmark's one thread (poll): every connection always has one ping in flight, and the next
// ping goes out as soon as its answer is in.
void BM_PingRoundTripOneClientThread(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  const bool busy = state.range(1) != 0;
  BenchServer server(2);
  const BusyWorkers planners(server.port(), busy);
  std::vector<PingConnection> connections(clients);
  for (PingConnection& c : connections) c.fd = ConnectLoopback(server.port());
  std::vector<double> all_ms;
  for (auto _ : state) {
    const Clock::time_point start = Clock::now();
    std::vector<pollfd> fds(clients);
    for (int c = 0; c < clients; ++c) {
      connections[c].done = 0;
      connections[c].received.clear();
      fds[c] = pollfd{connections[c].fd, POLLIN, 0};
      SendPing(&connections[c]);
    }
    int open = clients;
    while (open > 0) {
      if (::poll(fds.data(), fds.size(), 10000) <= 0) std::abort();
      for (int c = 0; c < clients; ++c) {
        if ((fds[c].revents & POLLIN) == 0) continue;
        PingConnection& connection = connections[c];
        char buffer[4096];
        const ssize_t n = ::recv(connection.fd, buffer, sizeof buffer, 0);
        if (n <= 0) std::abort();
        connection.received.append(buffer, static_cast<std::size_t>(n));
        if (connection.received.find('\n') == std::string::npos) continue;
        all_ms.push_back(1e3 * std::chrono::duration<double>(Clock::now() - connection.sent).count());
        if (connection.received.find(R"("result")") == std::string::npos) std::abort();
        connection.received.clear();
        if (++connection.done < 50) {
          SendPing(&connection);
        } else {
          fds[c].events = 0;
          --open;
        }
      }
    }
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - start).count());
  }
  for (PingConnection& c : connections) ::close(c.fd);
  state.counters["p50_ms"] = Percentile(all_ms, 0.50);
  state.counters["p99_ms"] = Percentile(all_ms, 0.99);
  state.counters["max_ms"] = Percentile(all_ms, 1.0);
  state.counters["pings"] = static_cast<double>(all_ms.size());
}
BENCHMARK(BM_PingRoundTripOneClientThread)
    ->ArgNames({"clients", "busy"})
    ->Args({32, 0})
    ->Args({32, 1})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);

// Args: workers. As many clients as workers, each planning the small task in a closed loop.
void BM_PlansPerSecond(benchmark::State& state) {
  const int workers = static_cast<int>(state.range(0));
  BenchServer server(workers);
  std::vector<std::unique_ptr<RpcClient>> clients;
  for (int c = 0; c < workers; ++c) clients.push_back(std::make_unique<RpcClient>(server.port()));
  const json task = uamp::test::SmallTask(3);
  std::int64_t plans = 0;
  for (auto _ : state) {
    std::vector<std::thread> threads;
    for (int c = 0; c < workers; ++c) {
      threads.emplace_back([&, c] {
        const json r = clients[c]->Call("plan", {{"task", task}}, c, 600.0);
        if (!r.contains("result") || r["result"]["status"] != "success") std::abort();
      });
    }
    for (std::thread& t : threads) t.join();
    plans += workers;
  }
  state.counters["plans_per_s"] = benchmark::Counter(static_cast<double>(plans), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlansPerSecond)->ArgName("workers")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

long StatusKb(pid_t pid, const std::string& key) {
  std::ifstream file("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(file, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
  }
  return -1;
}

// A real `uamp serve --workers 2` with 32 clients: each validates and plans the small task and then
// stays connected; RSS and peak RSS of the server process after all have been answered.
void BM_ServerMemory32Clients(benchmark::State& state) {
  for (auto _ : state) {
    int out[2];
    if (::pipe(out) != 0) std::abort();
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, STDERR_FILENO);
      ::execl(UAMP_EXECUTABLE, UAMP_EXECUTABLE, "serve", "--port", "0", "--workers", "2", nullptr);
      ::_exit(127);
    }
    ::close(out[1]);
    std::FILE* stdout_pipe = ::fdopen(out[0], "r");
    char line[256] = {};
    if (!std::fgets(line, sizeof(line), stdout_pipe)) std::abort();
    const std::string text = line;
    const auto port = static_cast<std::uint16_t>(std::stoi(text.substr(text.rfind(':') + 1)));
    const long idle_kb = StatusKb(pid, "VmRSS");
    std::vector<std::unique_ptr<RpcClient>> clients;
    for (int c = 0; c < 32; ++c) clients.push_back(std::make_unique<RpcClient>(port));
    std::vector<std::thread> threads;
    for (int c = 0; c < 32; ++c) {
      threads.emplace_back([&, c] {
        clients[c]->Call("task.validate", {{"task", uamp::test::SmallTask(static_cast<std::uint32_t>(c))}}, 1, 600.0);
        clients[c]->Call("plan", {{"task", uamp::test::SmallTask(static_cast<std::uint32_t>(c))}}, 2, 600.0);
      });
    }
    for (std::thread& t : threads) t.join();
    state.counters["idle_rss_MB"] = static_cast<double>(idle_kb) / 1024.0;
    state.counters["rss_MB"] = static_cast<double>(StatusKb(pid, "VmRSS")) / 1024.0;
    state.counters["peak_rss_MB"] = static_cast<double>(StatusKb(pid, "VmHWM")) / 1024.0;
    clients.clear();
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
    std::fclose(stdout_pipe);
  }
}
BENCHMARK(BM_ServerMemory32Clients)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
