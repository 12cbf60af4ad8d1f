// rollout-server: wiring only (ARCHITECTURE.md): config -> Server (store, jobs, stream, listener)
// -> wait for SIGINT/SIGTERM -> orderly stop.
#include <csignal>
#include <iostream>

#include <boost/asio/signal_set.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "server/app/config.h"
#include "server/app/server.h"
#include "server/store/db_uri.h"

int main(int argc, char** argv) {
  // A peer (or a parent that closed our stdout pipe) going away must not kill the server:
  // write errors are handled where they happen.
  std::signal(SIGPIPE, SIG_IGN);
  // Log lines go to stderr: stdout carries one line, the "listening" line below, and scripts and
  // tests take the first stdout line as it. spdlog's default logger writes to stdout, where a
  // line logged while Server::Start recovers the database (re-queued runs, resumed studies) would
  // come first.
  spdlog::set_default_logger(
      std::make_shared<spdlog::logger>("", std::make_shared<spdlog::sinks::stderr_color_sink_mt>()));
  rollout::server::app::Config config;
  if (const int code = rollout::server::app::ParseCommandLine(argc, argv, config); code >= 0) {
    return code;
  }
  auto server = rollout::server::app::Server::Start(config);
  if (!server.ok()) {
    std::cerr << "rollout-server: " << server.error().message << "\n";
    return 1;
  }
  // One line on stdout that scripts and tests read to learn the port (with --port 0).
  std::cout << "rollout-server listening on http://" << config.host << ":" << (*server)->port()
            << std::endl;
  const auto db = rollout::server::ParseDbUri(config.db);  // valid: ParseCommandLine checked it
  spdlog::info("database {}, web root {}, {} workers{}", db.ok() ? db->display : "?", config.web,
               config.workers,
               config.token.empty() ? "" : ", token required for changes");

  boost::asio::io_context signals_ioc;
  boost::asio::signal_set signals(signals_ioc, SIGINT, SIGTERM);
  signals.async_wait([](const boost::system::error_code&, int signal) {
    spdlog::info("signal {}: stopping", signal);
  });
  signals_ioc.run();
  (*server)->Stop();
  return 0;
}
