#include "server/net/listener.h"

#include <spdlog/spdlog.h>

namespace rollout::server::net {

Listener::Listener(asio::io_context& ioc, const tcp::endpoint& endpoint,
                   std::shared_ptr<const HttpApp> app)
    : ioc_(ioc),
      acceptor_(asio::make_strand(ioc)),
      app_(std::move(app)),
      registry_(std::make_shared<ConnectionRegistry>(app_->limits())),
      retry_timer_(acceptor_.get_executor()) {
  acceptor_.open(endpoint.protocol());
  acceptor_.set_option(asio::socket_base::reuse_address(true));
  acceptor_.bind(endpoint);
  acceptor_.listen(asio::socket_base::max_listen_connections);
  port_ = acceptor_.local_endpoint().port();
}

void Listener::Start() { DoAccept(); }

void Listener::Stop() {
  asio::post(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
    self->retry_timer_.cancel();
  });
}

void Listener::DoAccept() {
  acceptor_.async_accept(asio::make_strand(ioc_),
                         beast::bind_front_handler(&Listener::OnAccept, shared_from_this()));
}

void Listener::OnAccept(beast::error_code ec, tcp::socket socket) {
  if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec) {
    // Out of file descriptors (EMFILE/ENFILE) or a transient error: the pending connection
    // stays in the backlog, so accepting again at once would spin. Free an idle connection's
    // descriptor and retry shortly.
    spdlog::warn("accept: {}", ec.message());
    registry_->EvictOldestIdle();
    retry_timer_.expires_after(std::chrono::milliseconds(20));
    retry_timer_.async_wait([self = shared_from_this()](beast::error_code wait_ec) {
      if (!wait_ec && self->acceptor_.is_open()) self->DoAccept();
    });
    return;
  }
  beast::error_code remote_ec;
  const tcp::endpoint remote = socket.remote_endpoint(remote_ec);
  std::unique_ptr<ConnectionSlot> slot =
      remote_ec ? nullptr : registry_->Admit(remote.address());
  if (!slot) {
    beast::error_code ignored;
    socket.close(ignored);  // over a connection bound (limits.h): refused at once
  } else {
    beast::error_code ignored;
    socket.set_option(tcp::no_delay(true), ignored);
    std::make_shared<HttpSession>(std::move(socket), app_, std::move(slot))->Run();
  }
  DoAccept();
}

}  // namespace rollout::server::net
