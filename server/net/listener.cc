#include "server/net/listener.h"

#include <spdlog/spdlog.h>

namespace rollout::server::net {

Listener::Listener(asio::io_context& ioc, const tcp::endpoint& endpoint,
                   std::shared_ptr<const HttpApp> app)
    : ioc_(ioc),
      acceptor_(asio::make_strand(ioc)),
      app_(std::move(app)),
      counter_(std::make_shared<ConnectionCounter>(app_->limits().max_connections)) {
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
  });
}

void Listener::DoAccept() {
  acceptor_.async_accept(asio::make_strand(ioc_),
                         beast::bind_front_handler(&Listener::OnAccept, shared_from_this()));
}

void Listener::OnAccept(beast::error_code ec, tcp::socket socket) {
  if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec) {
    spdlog::warn("accept: {}", ec.message());
  } else if (!counter_->TryAcquire()) {
    beast::error_code ignored;
    socket.close(ignored);  // over HttpLimits::max_connections: refused at once
  } else {
    beast::error_code ignored;
    socket.set_option(tcp::no_delay(true), ignored);
    std::make_shared<HttpSession>(std::move(socket), app_, counter_)->Run();
  }
  DoAccept();
}

}  // namespace rollout::server::net
