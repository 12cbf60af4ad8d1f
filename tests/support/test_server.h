#pragma once
// A real rollout server for tests: 127.0.0.1 with an OS-chosen port, a fresh SQLite file in a
// temporary directory, and (optionally) a temporary web root.
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>

#include "server/app/server.h"
#include "temp_dir.h"

namespace rollout::testing {

// Both test namespaces name the same TempDir (one definition: unity builds merge files).
using rollout::test::TempDir;

inline server::app::Config TestConfig(const TempDir& dir) {
  server::app::Config config;
  config.host = "127.0.0.1";
  config.port = 0;
  config.db = (dir.path() / "rollout.db").string();
  config.web = (dir.path() / "web").string();
  config.workers = 2;
  config.io_threads = 2;
  return config;
}

// Starts the server; REQUIREs it started.
class TestServer {
 public:
  explicit TestServer(server::app::Config config) {
    auto started = server::app::Server::Start(config);
    if (!started.ok()) throw std::runtime_error("server start: " + started.error().message);
    server_ = std::move(started).value();
  }
  unsigned short port() const { return server_->port(); }
  server::app::Server& server() { return *server_; }
  void Stop() { server_->Stop(); }

 private:
  std::unique_ptr<server::app::Server> server_;
};

}  // namespace rollout::testing
