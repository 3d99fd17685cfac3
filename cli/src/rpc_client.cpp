#include "rpc_client.h"

#include <asio.hpp>

namespace uamp::cli {

bool ParseEndpoint(const std::string& text, std::string* host, std::string* port) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) return false;
  std::string h = text.substr(0, colon);
  if (h.front() == '[') {
    if (h.back() != ']' || h.size() < 3) return false;
    h = h.substr(1, h.size() - 2);
  }
  const std::string p = text.substr(colon + 1);
  if (p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos) return false;
  const int number = std::stoi(p);
  if (number < 1 || number > 65535) return false;
  *host = h;
  *port = p;
  return true;
}

struct RpcConnection::Impl {
  std::string host, port;
  asio::io_context io;
  asio::ip::tcp::socket socket{io};
  std::string buffer;  // Bytes read past the last answer's '\n'.
};

RpcConnection::RpcConnection(std::string host, std::string port) : impl_(std::make_unique<Impl>()) {
  impl_->host = std::move(host);
  impl_->port = std::move(port);
}

RpcConnection::~RpcConnection() = default;

void RpcConnection::Close() {
  asio::error_code ignored;
  impl_->socket.close(ignored);
  impl_->buffer.clear();
}

std::optional<std::string> RpcConnection::Call(const std::string& line, std::string* error) {
  asio::error_code ec;
  auto fail = [&](const std::string& what) {
    *error = what + ": " + ec.message();
    Close();
    return std::nullopt;
  };
  if (!impl_->socket.is_open()) {
    asio::ip::tcp::resolver resolver(impl_->io);
    const auto endpoints = resolver.resolve(impl_->host, impl_->port, ec);
    if (ec) return fail("cannot resolve " + impl_->host);
    asio::connect(impl_->socket, endpoints, ec);
    if (ec) return fail("cannot connect to " + impl_->host + ":" + impl_->port);
    impl_->socket.set_option(asio::ip::tcp::no_delay(true), ec);
  }
  asio::write(impl_->socket, asio::buffer(line), ec);
  if (ec) return fail("cannot send the request");
  const std::size_t n =
      asio::read_until(impl_->socket, asio::dynamic_buffer(impl_->buffer), '\n', ec);
  if (ec) {
    if (ec == asio::error::eof) {
      *error = "the connection closed before the answer";
      Close();
      return std::nullopt;
    }
    return fail("the connection dropped");
  }
  std::string answer = impl_->buffer.substr(0, n - 1);
  impl_->buffer.erase(0, n);
  return answer;
}

}  // namespace uamp::cli
