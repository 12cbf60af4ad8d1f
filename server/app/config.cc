#include "server/app/config.h"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include "server/store/db_uri.h"
#include "rollout_build_paths.h"

namespace rollout::server::app {

std::string OptionProblem(const core::Status& status) {
  if (status.field().empty()) return status.message();
  return status.field() + " " + status.message();
}

core::Status Config::Validate() const {
  using core::Status;
  if (host.empty()) return Status::Invalid("--host", "must not be empty");
  if (port < 0 || port > 65535) return Status::Invalid("--port", "must be in 0..65535");
  if (db.empty()) return Status::Invalid("--db", "must not be empty");
  // ParseDbUri's message starts with the option it was given ("--db-file PATH: ...").
  if (auto uri = ParseDbUri(db, db_file.empty() ? "--db" : "--db-file " + db_file); !uri.ok()) {
    return Status::Invalid("", uri.error().message);
  }
  if (workers < 1 || workers > 64) return Status::Invalid("--workers", "must be in 1..64");
  if (io_threads < 1 || io_threads > 64) return Status::Invalid("--io-threads", "must be in 1..64");
  if (live_workers < 1 || live_workers > 64) {
    return Status::Invalid("--live-workers", "must be in 1..64");
  }
  if (!(max_run_wall_s > 0 && max_run_wall_s <= 1e7)) {
    return Status::Invalid("--max-run-wall-s", "must be in (0, 1e7]");
  }
  if (max_run_rows < 1) return Status::Invalid("--max-run-rows", "must be >= 1");
  if (max_study_members < 1 || max_study_members > 100'000'000) {
    return Status::Invalid("--max-study-members", "must be in 1..100000000");
  }
  if (queue_capacity < 1) return Status::Invalid("--queue-capacity", "must be >= 1");
  if (subscriber_queue < 2) return Status::Invalid("--subscriber-queue", "must be >= 2");
  if (max_subscribers_per_run < 1) return Status::Invalid("--max-subscribers", "must be >= 1");
  if (max_db_bytes < (std::int64_t{1} << 20)) {
    return Status::Invalid("--max-db-bytes", "must be >= 1048576 (1 MiB)");
  }
  if (!(lease_s >= 0.1 && lease_s <= 3600)) {
    return Status::Invalid("--lease-s", "must be in [0.1, 3600] seconds");
  }
  if (limits.max_body_bytes < 1024) return Status::Invalid("--max-body", "must be >= 1024 bytes");
  if (limits.ws_max_message_bytes < 128) {
    return Status::Invalid("--ws-max-message", "must be >= 128 bytes");
  }
  if (limits.max_connections < 1 || limits.max_connections > 1'000'000) {
    return Status::Invalid("--max-connections", "must be in 1..1000000");
  }
  if (limits.max_connections_per_client < 1) {
    return Status::Invalid("--max-connections-per-client", "must be >= 1");
  }
  if (limits.ws_write_timeout.count() < 1) {
    return Status::Invalid("--ws-write-timeout-ms", "must be >= 1");
  }
  return Status::Ok();
}

std::string Config::OpenApiPath() const {
  if (!openapi.empty()) return openapi;
  return std::string(ROLLOUT_API_DIR) + "/openapi.json";
}

std::string Config::ReplicaId() const {
  if (!replica_id.empty()) return replica_id;
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) std::snprintf(name, sizeof name, "localhost");
  return std::string(name) + ":" + std::to_string(getpid());
}

std::int64_t Config::LeaseMs() const { return static_cast<std::int64_t>(lease_s * 1000.0); }

std::string Config::FiguresPath() const {
  if (!figures.empty()) return figures;
  return std::string(ROLLOUT_API_DIR) + "/figures.json";
}

std::string ReadDbFile(Config& config) {
  if (config.db_file.empty()) return {};
  std::ifstream in(config.db_file, std::ios::binary);
  if (!in) return "--db-file " + config.db_file + ": cannot read it (" + std::strerror(errno) + ")";
  std::ostringstream text;
  text << in.rdbuf();
  std::string value = text.str();
  const auto first = value.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "--db-file " + config.db_file + ": the file is empty";
  value = value.substr(first, value.find_last_not_of(" \t\r\n") - first + 1);
  if (value.find_first_of("\r\n") != std::string::npos) {
    return "--db-file " + config.db_file + ": the file must hold one line (the --db value)";
  }
  config.db = std::move(value);
  return {};
}

int ParseCommandLine(int argc, const char* const* argv, Config& config) {
  CLI::App cli{"rollout-server: the rollout simulation service (HTTP + WebSocket)"};
  cli.add_option("--host", config.host, "address to bind")->envname("ROLLOUT_HOST")
      ->capture_default_str();
  cli.add_option("--port", config.port, "TCP port (0: any free port)")->envname("ROLLOUT_PORT")
      ->capture_default_str();
  cli.add_option("--db", config.db,
                 "SQLite database file, or postgresql://user:password@host:port/database")
      ->envname("ROLLOUT_DB")->capture_default_str();
  cli.add_option("--db-file", config.db_file,
                 "file holding the --db value (keeps a password out of ps); wins over --db")
      ->envname("ROLLOUT_DB_FILE");
  cli.add_option("--web", config.web, "static viewer directory")->envname("ROLLOUT_WEB")
      ->capture_default_str();
  cli.add_option("--openapi", config.openapi, "OpenAPI document served at /api/openapi.json")
      ->envname("ROLLOUT_OPENAPI");
  cli.add_option("--figures", config.figures,
                 "the gallery's figure catalogue served at /api/figures (api/figures.json)")
      ->envname("ROLLOUT_FIGURES");
  cli.add_option("--workers", config.workers, "simulation threads")->envname("ROLLOUT_WORKERS")
      ->capture_default_str();
  cli.add_option("--live-workers", config.live_workers,
                 "simulation threads for live runs (batch runs have --workers of their own)")
      ->envname("ROLLOUT_LIVE_WORKERS")->capture_default_str();
  cli.add_option("--max-run-wall-s", config.max_run_wall_s,
                 "wall-clock limit per run, paused time included [s] (then it fails)")
      ->envname("ROLLOUT_MAX_RUN_WALL_S")->capture_default_str();
  cli.add_option("--max-run-rows", config.max_run_rows,
                 "sample rows one run may store (422 at submit, or the run fails at the cap)")
      ->envname("ROLLOUT_MAX_RUN_ROWS")->capture_default_str();
  cli.add_option("--max-study-members", config.max_study_members,
                 "members one study may have (a larger study is refused with 422)")
      ->envname("ROLLOUT_MAX_STUDY_MEMBERS")->capture_default_str();
  cli.add_option("--replica-id", config.replica_id,
                 "this replica's name: GET /api/health answers with it, and with PostgreSQL it owns the "
                 "runs it claims; unique among running replicas (default: host name:process id)")
      ->envname("ROLLOUT_REPLICA_ID");
  cli.add_option("--lease-s", config.lease_s,
                 "with PostgreSQL: seconds a replica's claimed runs outlive its last lease "
                 "renewal before other replicas take them over")
      ->envname("ROLLOUT_LEASE_S")->capture_default_str();
  cli.add_option("--io-threads", config.io_threads, "network threads")
      ->envname("ROLLOUT_IO_THREADS")->capture_default_str();
  cli.add_option("--token", config.token,
                 "bearer token required for POST/DELETE and WebSocket commands")
      ->envname("ROLLOUT_TOKEN");
  cli.add_option("--allowed-origins", config.allowed_origins,
                 "extra WebSocket origins (comma list, or *)")
      ->envname("ROLLOUT_ALLOWED_ORIGINS")->delimiter(',');
  cli.add_option("--allowed-hosts", config.allowed_hosts,
                 "Host names served besides loopback and --host (comma list, or *)")
      ->envname("ROLLOUT_ALLOWED_HOSTS")->delimiter(',');
  cli.add_option("--queue-capacity", config.queue_capacity, "runs waiting at most (then 429)")
      ->envname("ROLLOUT_QUEUE_CAPACITY")->capture_default_str();
  cli.add_option("--subscriber-queue", config.subscriber_queue,
                 "messages queued per WebSocket subscriber before it is dropped")
      ->envname("ROLLOUT_SUBSCRIBER_QUEUE")->capture_default_str();
  cli.add_option("--max-subscribers", config.max_subscribers_per_run,
                 "WebSocket subscribers per run at most (then 503)")
      ->envname("ROLLOUT_MAX_SUBSCRIBERS")->capture_default_str();
  cli.add_option("--max-db-bytes", config.max_db_bytes,
                 "database size limit [bytes]; runs that would grow it further fail")
      ->envname("ROLLOUT_MAX_DB_BYTES")->capture_default_str();
  cli.add_option("--max-body", config.limits.max_body_bytes, "request body limit [bytes]")
      ->envname("ROLLOUT_MAX_BODY")->capture_default_str();
  cli.add_option("--ws-max-message", config.limits.ws_max_message_bytes,
                 "WebSocket client message limit [bytes]")
      ->envname("ROLLOUT_WS_MAX_MESSAGE")->capture_default_str();
  cli.add_option("--max-connections", config.limits.max_connections,
                 "open HTTP + WebSocket connections at most (idle ones are closed first)")
      ->envname("ROLLOUT_MAX_CONNECTIONS")->capture_default_str();
  cli.add_option("--max-connections-per-client", config.limits.max_connections_per_client,
                 "open connections per client address at most")
      ->envname("ROLLOUT_MAX_CONNECTIONS_PER_CLIENT")->capture_default_str();
  std::int64_t ws_write_timeout_ms = config.limits.ws_write_timeout.count();
  cli.add_option("--ws-write-timeout-ms", ws_write_timeout_ms,
                 "a WebSocket message not taken by the client within this time drops it [ms]")
      ->envname("ROLLOUT_WS_WRITE_TIMEOUT_MS")->capture_default_str();
  try {
    cli.parse(argc, argv);
    config.limits.ws_write_timeout = std::chrono::milliseconds(ws_write_timeout_ms);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e);
  }
  if (std::string problem = ReadDbFile(config); !problem.empty()) {
    std::cerr << "rollout-server: " << problem << "\n";
    return 2;
  }
  if (core::Status problem = config.Validate(); !problem.ok()) {
    std::cerr << "rollout-server: " << OptionProblem(problem) << "\n";
    return 2;
  }
  return -1;
}

}  // namespace rollout::server::app
