#include "server/net/websocket_session.h"

#include <spdlog/spdlog.h>

namespace rollout::server::net {

WebSocketSession::WebSocketSession(tcp::socket socket, std::shared_ptr<WsSource> source,
                                   bool authorized, const HttpLimits& limits,
                                   std::unique_ptr<ConnectionSlot> slot)
    : ws_(std::move(socket)),
      source_(std::move(source)),
      authorized_(authorized),
      limits_(limits),
      drop_timer_(ws_.get_executor()),
      write_timer_(ws_.get_executor()),
      slot_(std::move(slot)) {}

WebSocketSession::~WebSocketSession() {
  if (source_) source_->Close();
}

void WebSocketSession::Run(Request upgrade) {
  beast::get_lowest_layer(ws_).expires_never();  // the websocket's own timeouts take over
  if (limits_.ws_send_buffer_bytes > 0) {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().set_option(
        asio::socket_base::send_buffer_size(limits_.ws_send_buffer_bytes), ignored);
  }
  websocket::stream_base::timeout timeouts =
      websocket::stream_base::timeout::suggested(beast::role_type::server);
  timeouts.idle_timeout = limits_.ws_idle_timeout;
  timeouts.keep_alive_pings = true;
  ws_.set_option(timeouts);
  ws_.set_option(websocket::stream_base::decorator(
      [protocol = source_->subprotocol()](websocket::response_type& res) {
        res.set(http::field::server, "rollout-server");
        if (!protocol.empty()) res.set(http::field::sec_websocket_protocol, protocol);
      }));
  ws_.read_message_max(limits_.ws_max_message_bytes);
  ws_.text(true);
  upgrade_ = std::move(upgrade);
  ws_.async_accept(upgrade_, beast::bind_front_handler(&WebSocketSession::OnAccept,
                                                      shared_from_this()));
}

void WebSocketSession::OnAccept(beast::error_code ec) {
  if (ec) {
    Stop();
    return;
  }
  accepted_ = true;
  std::weak_ptr<WebSocketSession> weak = weak_from_this();
  auto executor = ws_.get_executor();
  // Called from publisher threads: only posts to this connection's strand.
  source_->SetNotify([weak, executor] {
    asio::post(executor, [weak] {
      if (auto self = weak.lock()) self->OnWake();
    });
  });
  DoRead();
  Pump();
}

void WebSocketSession::DoRead() {
  ws_.async_read(read_buffer_,
                 beast::bind_front_handler(&WebSocketSession::OnRead, shared_from_this()));
}

void WebSocketSession::OnRead(beast::error_code ec, std::size_t /*bytes*/) {
  if (ec) {
    // message_too_big: Beast has already failed the connection with close code 1009.
    if (ec != websocket::error::closed && ec != asio::error::operation_aborted) {
      spdlog::debug("websocket read: {}", ec.message());
    }
    Stop();
    return;
  }
  std::string text = beast::buffers_to_string(read_buffer_.data());
  read_buffer_.consume(read_buffer_.size());
  std::optional<std::string> reply;
  if (!ws_.got_text()) {
    reply = source_->OnClientBinaryMessage(text);
  } else {
    reply = source_->OnClientMessage(text, authorized_);
  }
  if (reply) replies_.push_back(std::move(*reply));
  Pump();
  if (replies_.size() >= limits_.ws_max_pending_replies) {
    read_paused_ = true;  // resumed by OnWrite once a reply went out
    return;
  }
  DoRead();
}

void WebSocketSession::OnWake() {
  if (stopped_ || !accepted_) return;
  if (writing_ && source_->dropped()) {
    // The client stopped reading: give its socket a moment to take the last message, then cut.
    drop_timer_.expires_after(limits_.ws_drop_grace);
    drop_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec && self->writing_) beast::get_lowest_layer(self->ws_).close();
    });
    return;
  }
  Pump();
}

void WebSocketSession::Pump() {
  if (stopped_ || writing_ || closing_) return;
  std::shared_ptr<const std::string> next;
  const bool from_replies = !replies_.empty();  // replies are JSON text
  if (!replies_.empty()) {
    next = std::make_shared<const std::string>(std::move(replies_.front()));
    replies_.pop_front();
  } else {
    next = source_->TryPop();
  }
  if (next) {
    writing_ = true;
    in_flight_ = std::move(next);
    ws_.binary(!from_replies && source_->IsBinary(*in_flight_));
    ws_.async_write(asio::buffer(*in_flight_),
                    beast::bind_front_handler(&WebSocketSession::OnWrite, shared_from_this()));
    ArmWriteTimer();
    return;
  }
  if (source_->finished()) {
    closing_ = true;
    const websocket::close_reason reason =
        source_->dropped()
            ? websocket::close_reason(websocket::close_code::try_again_later, "too slow")
            : websocket::close_reason(websocket::close_code::normal, "end of stream");
    ws_.async_close(reason, [self = shared_from_this()](beast::error_code) { self->Stop(); });
    ArmWriteTimer();
  }
}

void WebSocketSession::ArmWriteTimer() {
  const std::uint64_t write = ++writes_started_;
  write_timer_.expires_after(limits_.ws_write_timeout);
  write_timer_.async_wait([self = shared_from_this(), write](beast::error_code ec) {
    if (ec || self->stopped_ || write != self->writes_started_) return;
    if (!self->writing_ && !self->closing_) return;
    spdlog::debug("websocket: the client took no message for {} ms; closing",
                  self->limits_.ws_write_timeout.count());
    beast::error_code ignored;
    beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(self->ws_).close();
  });
}

void WebSocketSession::OnWrite(beast::error_code ec, std::size_t /*bytes*/) {
  writing_ = false;
  in_flight_.reset();
  write_timer_.cancel();
  if (ec) {
    Stop();
    return;
  }
  Pump();
  if (read_paused_ && replies_.size() < limits_.ws_max_pending_replies) {
    read_paused_ = false;
    DoRead();
  }
}

void WebSocketSession::Stop() {
  if (stopped_) return;
  stopped_ = true;
  drop_timer_.cancel();
  write_timer_.cancel();
  if (source_) {
    source_->SetNotify({});
    source_->Close();
  }
}

}  // namespace rollout::server::net
