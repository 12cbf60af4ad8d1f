#pragma once
// One HTTP/1.1 connection: read a request (bounded and timed), dispatch it, write the
// response, repeat while keep-alive; hand WebSocket upgrades to a WebSocketSession.
#include <array>
#include <atomic>
#include <memory>
#include <optional>

#include "server/net/beast.h"
#include "server/net/connection_registry.h"
#include "server/net/http_app.h"

namespace rollout::server::net {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  // `slot`: this connection's place in the connection bound (passed on to a WebSocket session).
  HttpSession(tcp::socket socket, std::shared_ptr<const HttpApp> app,
              std::unique_ptr<ConnectionSlot> slot);
  void Run();

 private:
  void DoRead();
  void OnRead(beast::error_code ec, std::size_t bytes);
  void Send(http::message_generator response, bool close_after);
  void OnWrite(bool keep_alive, beast::error_code ec, std::size_t bytes);
  void DoClose();
  void OnEvicted();  // closed to admit another connection (connection_registry.h)
  // After an error response: stop sending, then read and discard what the client still sends
  // (bounded in bytes and time) before closing, so the client reads the response instead of a
  // connection reset.
  void DoLingeringClose();
  void OnLinger(beast::error_code ec, std::size_t bytes);

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::shared_ptr<const HttpApp> app_;
  std::unique_ptr<ConnectionSlot> slot_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::array<char, 8192> linger_buffer_{};
  std::size_t lingered_bytes_ = 0;
};

}  // namespace rollout::server::net
