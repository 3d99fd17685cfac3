// `uamp serve`: the JSON-RPC 2.0 server (shared/spec/protocol.md; README "Protocol").

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "command.h"
#include "token_file.h"
#include "uamp/server/server.h"

namespace uamp::cli {
namespace {

class ServeCommand : public Command {
 public:
  CLI::App* Define(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        "serve", "Serve planning over TCP (JSON-RPC 2.0, one JSON value per line)");
    sub->add_option("--host", options_.host, "Address to listen on")->capture_default_str();
    sub->add_option("--port", options_.port, "TCP port (0: pick a free one)")
        ->capture_default_str();
    sub->add_option("--models", options_.models_dir,
                    "Model root: relative paths in tasks resolve under it and may not leave it "
                    "(default: none, only package://uamp/ paths)");
    sub->add_option("--workers", options_.workers,
                    "Worker threads for validation, planning and simulation")
        ->capture_default_str();
    sub->add_option("--queue", options_.queue,
                    "Requests that may wait for a worker; beyond them requests get -32002 (busy)")
        ->capture_default_str();
    sub->add_option("--timeout-s", options_.timeout_s,
                    "Default and upper bound of a request's timeout_s [s]")
        ->capture_default_str();
    sub->add_option("--max-line-bytes", options_.max_line_bytes,
                    "Longest request line; longer ones get -32003 (request too large)")
        ->capture_default_str();
    sub->add_option(
           "--shutdown-grace-s", options_.shutdown_grace_s,
           "On SIGTERM/SIGINT: time for cancelled work to stop and answers to be written [s]")
        ->capture_default_str();
    sub->add_option("--max-connections", options_.max_connections,
                    "Connections open at once; a new one beyond them is answered -32002 (busy) and "
                    "closed")
        ->capture_default_str();
    sub->add_option("--token-file", token_file_,
                    "File holding a shared secret (at least 16 bytes; trailing white space is "
                    "dropped): every request except ping must carry it as its \"token\" member, "
                    "others get -32004 (unauthorized)");
    sub->add_flag("--insecure", options_.insecure,
                  "Allow listening on an address other than loopback without --token-file");
    sub->footer(
        "Prints \"listening on HOST:PORT\" on stdout once it accepts connections, one log line "
        "per\n"
        "request on stderr (time, peer, method, id, duration, outcome). SIGTERM or SIGINT: stops\n"
        "accepting, cancels the work in flight (answered -32800) and exits 0. Exit 2 on bad "
        "options\n"
        "or when the address cannot be bound. A host other than loopback needs --token-file (or\n"
        "--insecure). The README's \"Access control\" says what a client can and cannot make the\n"
        "server do.");
    return sub;
  }

  int Run() override {
    if (!token_file_.empty()) {
      std::string error;
      if (!ReadTokenFile(token_file_, &options_.token, &error)) {
        std::cerr << "uamp serve: --token-file " << token_file_ << ": " << error << "\n";
        return kExitBadInput;
      }
    }
    const std::string problem = server::CheckOptions(options_);
    if (!problem.empty()) {
      std::cerr << "uamp serve: " << problem << "\n";
      return kExitBadInput;
    }
    if (!options_.models_dir.empty()) {
      std::error_code ec;
      if (!std::filesystem::is_directory(options_.models_dir, ec)) {
        std::cerr << "uamp serve: --models " << options_.models_dir << " is not a folder\n";
        return kExitBadInput;
      }
    }
    std::unique_ptr<server::Server> server;
    try {
      server = std::make_unique<server::Server>(options_);
    } catch (const std::exception& e) {
      std::cerr << "uamp serve: " << e.what() << "\n";
      return kExitBadInput;
    }
    std::printf("listening on %s:%u\n", options_.host.c_str(),
                static_cast<unsigned>(server->port()));
    std::fflush(stdout);
    if (!server->Run(/*handle_signals=*/true)) {
      // A worker did not stop within the grace period: leave without joining it.
      std::fflush(stderr);
      _exit(kExitSuccess);
    }
    return kExitSuccess;
  }

 private:
  server::ServerOptions options_;
  std::string token_file_;
};

}  // namespace

UAMP_REGISTER_COMMAND(ServeCommand, 500)

}  // namespace uamp::cli
