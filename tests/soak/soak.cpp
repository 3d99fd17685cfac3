// uamp_soak: a bounded load test of the real `uamp serve` executable over loopback TCP.
//
//   uamp_soak --uamp build/bin/uamp --duration-s 600 --clients 16 [--seed 1] [--json FILE]
//
// Starts `uamp serve --port 0` as a child process, then `clients` threads, each on its own
// connection, send a mix of valid and invalid requests until the duration is over: pings, server
// info, valid and invalid task documents, small plans, plans that run into their timeout_s, plans
// cancelled mid-flight, batches, notifications, parse errors, invalid envelopes and params, unknown
// methods and lines over the server's line limit. Every request that must be answered is checked:
// its answer arrives (within 120 s), carries its id and has one of the outcomes that request may
// have. The server's resident memory is sampled every second; after a warm-up (the first fifth
// of the run, at least 10 s) it must stay flat: the largest RSS of the last fifth at most 1.25×
// + 32 MiB the RSS at the end of the warm-up. Then SIGTERM: the server must exit 0.
// Under ASan (scripts/sanitize.sh, the same build as the server), freed memory is held in ASan's
// quarantine, up to quarantine_size_mb (256 MiB unless ASAN_OPTIONS sets it), before it is reused,
// so the server's RSS grows by up to that much whatever the server does: the bound allows it. A
// leak is still caught there, by LeakSanitizer when the server exits (a non-zero exit status).
// Exits 0 when every check held, 1 otherwise; prints the counts and the RSS figures.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sanitizer_build.h"
#include "server/rpc_client.h"

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using uamp::test::RpcClient;

constexpr std::size_t kMaxLineBytes = 1 << 20;  // the server's --max-line-bytes in the soak

struct Options {
  std::string uamp = "uamp";
  double duration_s = 60.0;
  int clients = 16;
  int workers = 2;
  std::uint32_t seed = 1;
  std::string json_path;
  std::string server_log = "/dev/null";  // the server's stderr (one line per request)
};

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// The child `uamp serve`.
class Serve {
 public:
  Serve(const Options& o, const std::string& data_dir) {
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      const std::FILE* err = std::freopen(o.server_log.c_str(), "w", stderr);
      (void)err;
      ::close(out[0]);
      if (!data_dir.empty()) ::setenv("UAMP_DATA_DIR", data_dir.c_str(), 1);
      const std::string workers = std::to_string(o.workers);
      const std::string line = std::to_string(kMaxLineBytes);
      ::execl(o.uamp.c_str(), o.uamp.c_str(), "serve", "--host", "127.0.0.1", "--port", "0", "--workers",
              workers.c_str(), "--queue", "32", "--timeout-s", "60", "--max-line-bytes", line.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(out[1]);
    std::FILE* stdout_pipe = ::fdopen(out[0], "r");
    char buffer[256] = {};
    if (!std::fgets(buffer, sizeof(buffer), stdout_pipe)) throw std::runtime_error("uamp serve printed nothing");
    const std::string first = buffer;
    const std::size_t colon = first.rfind(':');
    if (first.rfind("listening on ", 0) != 0 || colon == std::string::npos) {
      throw std::runtime_error("unexpected first line of uamp serve: " + first);
    }
    port_ = static_cast<std::uint16_t>(std::stoi(first.substr(colon + 1)));
    std::fclose(stdout_pipe);
  }
  ~Serve() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  std::uint16_t port() const { return port_; }
  pid_t pid() const { return pid_; }
  /// After alive() returned false: the exit status, or 128 + the signal that ended it.
  int exit_status() const { return exit_status_; }
  bool alive() {
    if (exited_) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return false;
    }
    return true;
  }
  // SIGTERM, then the exit status (-1: not within `limit_s`).
  int Terminate(double limit_s) {
    if (!alive()) return exit_status_;
    ::kill(pid_, SIGTERM);
    const auto deadline = Clock::now() + std::chrono::duration<double>(limit_s);
    while (Clock::now() < deadline) {
      if (!alive()) return exit_status_;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }
  // Resident set size [bytes] from /proc, 0 when gone.
  long Rss() const {
    std::ifstream status("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6)) * 1024;
    }
    return 0;
  }

 private:
  pid_t pid_ = -1;
  std::uint16_t port_ = 0;
  bool exited_ = false;
  int exit_status_ = -1;
};

// The server tests' small flight (tests/server/rpc_client.h), lighter still: 8 waypoints and no
// optimisation stage, so that 16 clients can keep two workers busy without a backlog.
json Hop(std::uint32_t seed) {
  json task = uamp::test::SmallTask(seed);
  task["planner"]["waypoints"] = 8;
  task["planner"]["optimizer"] = "none";
  return task;
}

// The server tests' cage with a 600 s sampling budget: the plan runs until its timeout_s or a
// cancel stops it.
json Cage() { return uamp::test::CageTask(600.0); }

using uamp::test::Request;

struct Tally {
  std::mutex mutex;
  std::map<std::string, long> sent;      // by kind
  std::map<std::string, long> outcomes;  // "kind -> outcome"
  long answered = 0;
  std::vector<std::string> failures;
  void Fail(const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex);
    if (failures.size() < 50) failures.push_back(what);
  }
  void Count(const std::string& kind, const std::string& outcome, long answers) {
    std::lock_guard<std::mutex> lock(mutex);
    ++sent[kind];
    ++outcomes[kind + " -> " + outcome];
    answered += answers;
  }
  std::size_t failure_count() {
    std::lock_guard<std::mutex> lock(mutex);
    return failures.size();
  }
};

// "result" or the error code of an answer; "" when it is not a well-formed answer to `id`.
std::string Outcome(const json& answer, const json& id) {
  if (!answer.is_object() || answer.value("jsonrpc", "") != "2.0" || !answer.contains("id") ||
      answer["id"] != id) {
    return "";
  }
  if (answer.contains("result") && !answer.contains("error")) return "result";
  if (answer.contains("error") && answer["error"].is_object() && answer["error"]["code"].is_number_integer() &&
      answer["error"]["message"].is_string() && !answer.contains("result")) {
    return std::to_string(answer["error"]["code"].get<int>());
  }
  return "";
}

class Client {
 public:
  Client(int index, std::uint16_t port, std::uint32_t seed, Tally* tally, Clock::time_point deadline)
      : index_(index), port_(port), random_(seed * 7919u + static_cast<std::uint32_t>(index)), tally_(tally),
        deadline_(deadline) {}

  void Run() {
    try {
      client_ = std::make_unique<RpcClient>(port_);
      while (Clock::now() < deadline_ && tally_->failure_count() == 0) Once();
    } catch (const std::exception& e) {
      tally_->Fail("client " + std::to_string(index_) + ": " + e.what());
    }
  }

 private:
  json NextId() {
    ++counter_;
    if (counter_ % 3 == 0) return "c" + std::to_string(index_) + "-" + std::to_string(counter_);
    return index_ * 1000000 + counter_;
  }

  // The answer to `id` (the next line), checked against the allowed outcomes.
  std::string Expect(const std::string& kind, const json& id, const std::set<std::string>& allowed) {
    const std::optional<std::string> line = client_->ReadLine(120.0);
    if (!line) {
      tally_->Fail(kind + ": no answer to id " + id.dump() + (client_->closed() ? " (connection closed)" : ""));
      return "";
    }
    json answer;
    try {
      answer = json::parse(*line);
    } catch (const json::exception&) {
      tally_->Fail(kind + ": an answer is not JSON: " + line->substr(0, 200));
      return "";
    }
    const std::string outcome = Outcome(answer, id);
    if (!allowed.count(outcome)) {
      tally_->Fail(kind + ": unexpected answer to id " + id.dump() + ": " + line->substr(0, 300));
    }
    return outcome;
  }

  void Once() {
    std::uniform_int_distribution<int> pick(0, 99);
    const int r = pick(random_);
    const json id = NextId();
    // Pool requests may also meet a full queue (-32002) while the other clients keep it busy.
    if (r < 15) {
      client_->Send(Request("ping", nullptr, id));
      tally_->Count("ping", Expect("ping", id, {"result"}), 1);
    } else if (r < 20) {
      client_->Send(Request("server.info", nullptr, id));
      tally_->Count("server.info", Expect("server.info", id, {"result"}), 1);
    } else if (r < 32) {
      client_->Send(Request("task.validate", {{"task", Hop(1)}}, id));
      tally_->Count("validate valid", Expect("validate valid", id, {"result", "-32002"}), 1);
    } else if (r < 40) {
      json task = Hop(1);
      task["steps"][0]["object"] = "nothing";
      task["scene"][1]["cylinder"]["radius"] = -1;
      client_->Send(Request("task.validate", {{"task", task}}, id));
      tally_->Count("validate invalid", Expect("validate invalid", id, {"result", "-32002"}), 1);
    } else if (r < 52) {
      client_->Send(Request("plan", {{"task", Hop(static_cast<std::uint32_t>(counter_ % 5))}, {"timeout_s", 60}}, id));
      tally_->Count("plan", Expect("plan", id, {"result", "-32002", "-32001"}), 1);
    } else if (r < 57) {
      client_->Send(Request("plan", {{"task", Cage()}, {"timeout_s", 0.3}}, id));
      tally_->Count("plan timeout", Expect("plan timeout", id, {"-32001", "-32002"}), 1);
    } else if (r < 62) {
      // A plan cancelled mid-flight: two answers, in either order.
      client_->Send(Request("plan", {{"task", Cage()}, {"timeout_s", 30}}, id));
      std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 200)(random_)));
      const json cancel_id = NextId();
      client_->Send(Request("cancel", {{"id", id}}, cancel_id));
      std::string plan_outcome;
      std::string cancel_outcome;
      for (int i = 0; i < 2; ++i) {
        const std::optional<std::string> line = client_->ReadLine(120.0);
        if (!line) {
          tally_->Fail("cancel: no answer to id " + id.dump() + " or " + cancel_id.dump());
          return;
        }
        json answer = json::parse(*line, nullptr, false);
        if (answer.is_object() && answer.value("id", json()) == cancel_id) {
          cancel_outcome = Outcome(answer, cancel_id);
        } else {
          plan_outcome = Outcome(answer, id);
        }
      }
      // Cancelled (-32800), or busy (-32002: never queued, so the cancel finds nothing).
      if (!((plan_outcome == "-32800" && cancel_outcome == "result") ||
            (plan_outcome == "-32002" && cancel_outcome == "result"))) {
        tally_->Fail("cancel: plan " + plan_outcome + ", cancel " + cancel_outcome);
      }
      tally_->Count("plan cancelled", plan_outcome, 2);
    } else if (r < 65) {
      client_->Send(Request("simulate", {{"task", Hop(1)}, {"plan", {{"format", "uamp.plan/1"}}}}, id));
      tally_->Count("simulate bad plan", Expect("simulate bad plan", id, {"-32602", "-32002"}), 1);
    } else if (r < 72) {
      client_->SendRaw(std::string(R"({"jsonrpc":"2.0","method":"ping","id":)") + "[1,2\n");
      tally_->Count("parse error", Expect("parse error", nullptr, {"-32700"}), 1);
    } else if (r < 77) {
      client_->Send({{"jsonrpc", "1.0"}, {"method", "ping"}, {"id", id}, {"extra", true}});
      tally_->Count("invalid request", Expect("invalid request", id, {"-32600"}), 1);
    } else if (r < 80) {
      client_->Send(Request("no.such.method", nullptr, id));
      tally_->Count("unknown method", Expect("unknown method", id, {"-32601"}), 1);
    } else if (r < 86) {
      client_->Send(Request("plan", {{"task", Hop(1)}, {"timeout_s", "soon"}, {"colour", "red"}}, id));
      tally_->Count("invalid params", Expect("invalid params", id, {"-32602"}), 1);
    } else if (r < 91) {
      const json ping_id = NextId();
      const json bad_id = NextId();
      json batch = json::array({Request("ping", nullptr, ping_id), json{{"jsonrpc", "2.0"}, {"method", "ping"}},
                                Request("task.validate", {{"task", {{"format", "uamp.task/0"}}}}, bad_id)});
      client_->Send(batch);
      const std::optional<std::string> line = client_->ReadLine(120.0);
      json answer = line ? json::parse(*line, nullptr, false) : json();
      bool ok = answer.is_array() && answer.size() == 2;
      for (const json& a : ok ? answer : json::array()) {
        const std::string o = a.value("id", json()) == ping_id ? Outcome(a, ping_id) : Outcome(a, bad_id);
        ok = ok && (o == "result" || o == "-32002");
      }
      if (!ok) tally_->Fail("batch: " + (line ? line->substr(0, 300) : std::string("no answer")));
      tally_->Count("batch", ok ? "array of 2" : "bad", 1);
    } else if (r < 95) {
      // A notification gets no answer; the ping after it must be the next line.
      client_->Send({{"jsonrpc", "2.0"}, {"method", "ping"}});
      client_->Send(Request("ping", nullptr, id));
      tally_->Count("notification + ping", Expect("notification", id, {"result"}), 1);
    } else if (r < 97) {
      client_->SendRaw(std::string(kMaxLineBytes + 1000, ' ') + "\n");
      tally_->Count("too large", Expect("too large", nullptr, {"-32003"}), 1);
    } else {
      // Reconnect: a client that goes away with a plan in flight.
      client_->Send(Request("plan", {{"task", Cage()}, {"timeout_s", 30}}, id));
      client_ = std::make_unique<RpcClient>(port_);
      client_->Send(Request("ping", nullptr, id));
      tally_->Count("disconnect mid-plan", Expect("disconnect mid-plan", id, {"result"}), 1);
    }
  }

  int index_;
  std::uint16_t port_;
  std::mt19937 random_;
  Tally* tally_;
  Clock::time_point deadline_;
  std::unique_ptr<RpcClient> client_;
  long counter_ = 0;
};

// The RSS [bytes] that ASan may hold for the server beyond what the server itself keeps: the
// quarantine of freed memory (ASAN_OPTIONS quarantine_size_mb, default 256 MiB); 0 in other builds.
long SanitizerHeldBytes() {
  if (!UAMP_TEST_ASAN) return 0;
  long mib = 256;
  const char* options = std::getenv("ASAN_OPTIONS");
  const std::string text = options ? options : "";
  const std::string key = "quarantine_size_mb=";
  const std::size_t at = text.find(key);
  if (at != std::string::npos) mib = std::strtol(text.c_str() + at + key.size(), nullptr, 10);
  return std::max(0L, mib) * 1024 * 1024;
}

int Main(const Options& o) {
  const char* data_dir = std::getenv("UAMP_DATA_DIR");
  Serve serve(o, data_dir ? data_dir : "");
  std::printf("soak: uamp serve pid %d on 127.0.0.1:%u, %d workers; %d clients for %.0f s\n", serve.pid(),
              serve.port(), o.workers, o.clients, o.duration_s);
  std::fflush(stdout);
  const Clock::time_point start = Clock::now();
  const Clock::time_point deadline = start + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(o.duration_s));
  Tally tally;
  std::vector<std::thread> threads;
  std::vector<std::unique_ptr<Client>> clients;
  for (int i = 0; i < o.clients; ++i) {
    clients.push_back(std::make_unique<Client>(i, serve.port(), o.seed, &tally, deadline));
  }
  for (auto& c : clients) threads.emplace_back([&c] { c->Run(); });

  const double warmup_s = std::max(10.0, o.duration_s / 5.0);
  const long rss_first = serve.Rss();
  long rss_warm = 0;
  long rss_peak = 0;
  long rss_last_fifth_max = 0;
  bool crashed = false;
  while (Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    if (!serve.alive()) {
      crashed = true;
      break;
    }
    const double t = Seconds(Clock::now() - start);
    const long rss = serve.Rss();
    rss_peak = std::max(rss_peak, rss);
    if (t <= warmup_s) rss_warm = rss;
    if (t >= o.duration_s * 0.8) rss_last_fifth_max = std::max(rss_last_fifth_max, rss);
  }
  for (std::thread& t : threads) t.join();
  const long rss_end = serve.Rss();
  const double elapsed = Seconds(Clock::now() - start);
  const int exit_status = crashed ? -2 : serve.Terminate(30.0);

  long sent = 0;
  for (const auto& [kind, n] : tally.sent) sent += n;
  std::printf("soak: %ld requests (%ld answers) in %.1f s, %.1f requests/s\n", sent, tally.answered, elapsed,
              sent / elapsed);
  for (const auto& [what, n] : tally.outcomes) std::printf("soak:   %-40s %ld\n", what.c_str(), n);
  const double mib = 1024.0 * 1024.0;
  std::printf("soak: server RSS %.1f MiB at start, %.1f MiB after the %.0f s warm-up, %.1f MiB at the end "
              "(peak %.1f MiB, largest in the last fifth %.1f MiB)\n",
              rss_first / mib, rss_warm / mib, warmup_s, rss_end / mib, rss_peak / mib, rss_last_fifth_max / mib);
  bool ok = tally.failures.empty();
  for (const std::string& f : tally.failures) std::printf("soak: FAILED: %s\n", f.c_str());
  if (crashed) {
    std::printf("soak: FAILED: the server died (status %d: 128 + signal, or exit status)\n", serve.exit_status());
    ok = false;
  }
  const long held = SanitizerHeldBytes();
  const long bound = static_cast<long>(1.25 * rss_warm) + 32L * 1024 * 1024 + held;
  const std::string quarantine =
      held > 0 ? " + " + std::to_string(held / (1024 * 1024)) + " MiB of ASan's quarantine" : "";
  std::printf("soak: RSS bound %.1f MiB (1.25 x the warm-up RSS + 32 MiB%s)\n", bound / mib,
              quarantine.c_str());
  const bool flat = rss_last_fifth_max <= bound;
  if (!flat) {
    std::printf("soak: FAILED: memory grew after the warm-up\n");
    ok = false;
  }
  if (exit_status != 0) {
    std::printf("soak: FAILED: SIGTERM exit status %d (want 0)\n", exit_status);
    ok = false;
  }
  if (!o.json_path.empty()) {
    json report = {{"duration_s", elapsed},     {"clients", o.clients},     {"workers", o.workers},
                   {"requests", sent},          {"answers", tally.answered}, {"outcomes", tally.outcomes},
                   {"rss_start_bytes", rss_first}, {"rss_warm_bytes", rss_warm}, {"rss_end_bytes", rss_end},
                   {"rss_peak_bytes", rss_peak}, {"failures", tally.failures}, {"ok", ok}};
    std::ofstream(o.json_path) << report.dump(2) << "\n";
  }
  std::printf("soak: %s\n", ok ? "every request answered as expected, memory flat, clean exit" : "FAILED");
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "uamp_soak: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (arg == "--uamp") {
        o.uamp = value();
      } else if (arg == "--duration-s") {
        o.duration_s = std::stod(value());
      } else if (arg == "--clients") {
        o.clients = std::stoi(value());
      } else if (arg == "--workers") {
        o.workers = std::stoi(value());
      } else if (arg == "--seed") {
        o.seed = static_cast<std::uint32_t>(std::stoul(value()));
      } else if (arg == "--server-log") {
        o.server_log = value();
      } else if (arg == "--json") {
        o.json_path = value();
      } else {
        std::fprintf(stderr, "usage: uamp_soak --uamp PATH [--duration-s S] [--clients N] [--workers N] "
                             "[--seed S] [--json FILE] [--server-log FILE]\n");
        return 2;
      }
    } catch (const std::exception&) {
      std::fprintf(stderr, "uamp_soak: bad value for %s\n", arg.c_str());
      return 2;
    }
  }
  if (!(o.duration_s > 0.0 && o.duration_s <= 7200.0) || o.clients < 1 || o.clients > 256) {
    std::fprintf(stderr, "uamp_soak: the duration must be within (0, 7200] s and the clients within 1 … 256\n");
    return 2;
  }
  try {
    return Main(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uamp_soak: %s\n", e.what());
    return 1;
  }
}
