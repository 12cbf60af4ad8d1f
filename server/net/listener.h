#pragma once
// Accepts TCP connections and starts an HttpSession (on its own strand) for each.
#include <memory>

#include "server/net/beast.h"
#include "server/net/connection_registry.h"
#include "server/net/http_app.h"
#include "server/net/http_session.h"

namespace rollout::server::net {

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Binds and listens (port 0: the OS chooses; see port()). Throws boost::system::system_error
  // if the address cannot be bound.
  Listener(asio::io_context& ioc, const tcp::endpoint& endpoint, std::shared_ptr<const HttpApp> app);
  void Start();
  void Stop();  // closes the acceptor; open connections finish on their own
  unsigned short port() const { return port_; }
  std::size_t open_connections() const { return registry_->open(); }
  std::size_t idle_connections() const { return registry_->idle(); }
  const ConnectionRegistry& connections() const { return *registry_; }

 private:
  void DoAccept();
  void OnAccept(beast::error_code ec, tcp::socket socket);

  asio::io_context& ioc_;
  tcp::acceptor acceptor_;
  std::shared_ptr<const HttpApp> app_;
  std::shared_ptr<ConnectionRegistry> registry_;
  asio::steady_timer retry_timer_;  // accept retry after an error
  unsigned short port_ = 0;
};

}  // namespace rollout::server::net
