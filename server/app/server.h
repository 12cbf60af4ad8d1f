#pragma once
// The whole service in one object, for main() and for tests: store -> RunService (jobs, stream
// hub) -> routes -> listener on io threads. Start() returns once the port is bound, so a test can
// start it on 127.0.0.1:0 and read port().
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "server/app/config.h"
#include "server/jobs/run_service.h"
#include "server/net/beast.h"
#include "server/net/listener.h"
#include "server/store/postgres_run_notices.h"
#include "server/studies/study_service.h"

namespace rollout::server::app {

class Server {
 public:
  // kUnavailable if the database cannot be opened or the address cannot be bound.
  static ServiceResult<std::unique_ptr<Server>> Start(const Config& config);
  ~Server();  // Stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  unsigned short port() const { return port_; }
  const Config& config() const { return config_; }
  RunService& service() { return *service_; }
  StudyService* studies() { return studies_.get(); }
  // Open HTTP + WebSocket connections (the connection bound, server/net/limits.h).
  std::size_t open_connections() const { return listener_ ? listener_->open_connections() : 0; }
  // Of those, the HTTP keep-alive connections waiting for a request (the first to be closed).
  std::size_t idle_connections() const { return listener_ ? listener_->idle_connections() : 0; }

  // Stops accepting, stops the simulations (running runs are stored as interrupted, queued ones
  // stay queued), then closes the connections and joins the threads. Idempotent.
  void Stop();

 private:
  explicit Server(Config config);

  Config config_;
  std::unique_ptr<RunService> service_;
  std::unique_ptr<StudyService> studies_;  // after service_: destroyed (stopped) first
  // Replicas: the other replicas' notices, delivered to service_ (stopped before it).
  std::shared_ptr<PostgresRunNotices> notices_;
  net::asio::io_context ioc_;
  std::shared_ptr<net::Listener> listener_;
  std::vector<std::thread> threads_;
  unsigned short port_ = 0;
  bool stopped_ = false;
};

}  // namespace rollout::server::app
