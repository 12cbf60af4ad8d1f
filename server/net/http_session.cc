#include "server/net/http_session.h"

#include <functional>

#include <spdlog/spdlog.h>

#include "server/net/websocket_session.h"

namespace rollout::server::net {
namespace {

// Writes a response piece by piece, arming the write timeout before each write: a streamed body
// (chunk_body.h) is produced while it is written, so one timeout for the whole response would
// cut every download that takes longer; per piece, only a client that stops reading is cut.
void WritePieces(beast::tcp_stream& stream, std::shared_ptr<http::message_generator> generator,
                 std::chrono::milliseconds timeout,
                 std::function<void(beast::error_code, std::size_t)> done) {
  beast::error_code ec;
  const auto buffers = generator->prepare(ec);
  if (ec) {
    done(ec, 0);
    return;
  }
  // A body whose writer ends with an empty get() (a streamed body without chunked coding, for
  // HTTP/1.0) completes inside prepare() without new buffers, and the generator then returns
  // the previous, already written ones: nothing is left to write.
  if (generator->is_done()) {
    done({}, 0);
    return;
  }
  stream.expires_after(timeout);
  stream.async_write_some(buffers, [&stream, generator, timeout, done = std::move(done)](
                                       beast::error_code write_ec, std::size_t n) mutable {
    generator->consume(n);
    if (write_ec || generator->is_done()) {
      done(write_ec, n);
      return;
    }
    WritePieces(stream, std::move(generator), timeout, std::move(done));
  });
}

}  // namespace

HttpSession::HttpSession(tcp::socket socket, std::shared_ptr<const HttpApp> app,
                         std::unique_ptr<ConnectionSlot> slot)
    : stream_(std::move(socket)),
      // Pipelined bytes wait here; bounded (HttpLimits, pipelining bound).
      buffer_(app->limits().max_header_bytes + app->limits().max_body_bytes + 64 * 1024),
      app_(std::move(app)),
      slot_(std::move(slot)) {}

void HttpSession::Run() {
  asio::dispatch(stream_.get_executor(),
                 beast::bind_front_handler(&HttpSession::DoRead, shared_from_this()));
}

void HttpSession::DoRead() {
  parser_.emplace();
  parser_->body_limit(app_->limits().max_body_bytes);
  parser_->header_limit(app_->limits().max_header_bytes);
  // Waiting for a request is idle: under pressure the timeout is short and the connection may
  // be closed to admit a new one (limits.h, connection bound).
  std::weak_ptr<HttpSession> weak = weak_from_this();
  const bool tracked = slot_->MarkIdle([weak, executor = stream_.get_executor()] {
    asio::post(executor, [weak] {
      if (auto self = weak.lock()) self->OnEvicted();
    });
  });
  if (!tracked) {
    DoClose();
    return;
  }
  stream_.expires_after(slot_->IdleTimeout());
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&HttpSession::OnRead, shared_from_this()));
}

void HttpSession::OnRead(beast::error_code ec, std::size_t /*bytes*/) {
  slot_->MarkBusy();
  if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
      ec == asio::error::connection_reset || ec == asio::error::operation_aborted) {
    DoClose();
    return;
  }
  if (ec) {
    // The request could not be read whole: answer once and close (the rest of the bytes on the
    // connection are not a request we can find the start of).
    Problem problem;
    if (ec == http::error::body_limit) {
      problem = MakeProblem(ProblemKind::kPayloadTooLarge,
                            "request body exceeds " +
                                std::to_string(app_->limits().max_body_bytes) + " bytes");
    } else if (ec == http::error::header_limit) {
      problem = MakeProblem(ProblemKind::kHeadersTooLarge,
                            "request headers exceed " +
                                std::to_string(app_->limits().max_header_bytes) + " bytes");
    } else if (ec == http::error::buffer_overflow) {
      problem = MakeProblem(ProblemKind::kPayloadTooLarge, "too much pipelined data");
    } else {
      problem = MakeProblem(ProblemKind::kMalformed, "malformed HTTP request: " + ec.message());
    }
    const unsigned version = parser_->is_header_done() ? parser_->get().version() : 11;
    Send(ProblemResponse(problem, version, false), true);
    return;
  }

  Request request = parser_->release();
  if (websocket::is_upgrade(request)) {
    WsDecision decision = app_->HandleUpgrade(request);
    if (decision.refusal) {
      decision.refusal->keep_alive(false);
      Send(std::move(*decision.refusal), true);
      return;
    }
    // The socket now belongs to the WebSocket session; this session ends here.
    std::make_shared<WebSocketSession>(stream_.release_socket(), std::move(decision.source),
                                       decision.authorized, app_->limits(), std::move(slot_))
        ->Run(std::move(request));
    return;
  }
  Send(app_->Handle(request), false);
}

void HttpSession::Send(http::message_generator response, bool close_after) {
  const bool keep_alive = response.keep_alive() && !close_after;
  WritePieces(stream_, std::make_shared<http::message_generator>(std::move(response)),
              app_->limits().write_timeout,
              beast::bind_front_handler(&HttpSession::OnWrite, shared_from_this(), keep_alive));
}

void HttpSession::OnWrite(bool keep_alive, beast::error_code ec, std::size_t /*bytes*/) {
  if (ec) {
    DoClose();
    return;
  }
  if (!keep_alive) {
    DoLingeringClose();
    return;
  }
  DoRead();
}

void HttpSession::DoLingeringClose() {
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  if (ec) {
    DoClose();
    return;
  }
  stream_.expires_after(std::chrono::seconds(2));
  stream_.async_read_some(asio::buffer(linger_buffer_),
                          beast::bind_front_handler(&HttpSession::OnLinger, shared_from_this()));
}

void HttpSession::OnLinger(beast::error_code ec, std::size_t bytes) {
  lingered_bytes_ += bytes;
  // Bounded: at most a few MiB or 2 s of discarding, then the connection is closed anyway.
  if (ec || lingered_bytes_ > (4u << 20)) {
    DoClose();
    return;
  }
  stream_.async_read_some(asio::buffer(linger_buffer_),
                          beast::bind_front_handler(&HttpSession::OnLinger, shared_from_this()));
}

void HttpSession::OnEvicted() {
  // Even if a request arrived meanwhile (the race of any keep-alive close, RFC 9112 9.6): its
  // place in the bound is given away already.
  DoClose();
}

void HttpSession::DoClose() {
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  stream_.socket().close(ec);
}

}  // namespace rollout::server::net
