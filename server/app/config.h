#pragma once
// rollout-server's options: one struct with documented defaults and one validator (STYLE.md 4).
// Sources, later ones winning: defaults, environment variables ROLLOUT_<NAME>, command line.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rollout/core/status.h"
#include "server/net/limits.h"

namespace rollout::server::app {

struct Config {
  std::string host = "127.0.0.1";       // --host, ROLLOUT_HOST; 0.0.0.0 to listen on all
  int port = 8080;                      // --port, ROLLOUT_PORT; 0: the OS chooses
  // --db, ROLLOUT_DB: a SQLite file (created if missing), or a PostgreSQL URI
  // postgresql://user:password@host:port/database?param=value (also postgres://; libpq's form).
  // Anything else of the form scheme://... is refused (store/db_uri.h).
  std::string db = "./data/rollout.db";
  // --db-file, ROLLOUT_DB_FILE: a file whose content (surrounding white space dropped) is the
  // --db value, so a password never shows in `ps` or the environment; wins over --db/ROLLOUT_DB.
  // ParseCommandLine reads it into `db`.
  std::string db_file;
  std::string web = "./web";            // --web, ROLLOUT_WEB (static viewer root)
  std::string openapi;                  // --openapi, ROLLOUT_OPENAPI; "" = the built-in path
  std::string figures;                  // --figures, ROLLOUT_FIGURES; "" = the built-in path
  int workers = 2;                      // --workers, ROLLOUT_WORKERS: batch simulation threads
  int live_workers = 4;                 // --live-workers: live simulation threads (RunServiceOptions)
  double max_run_wall_s = 3600;         // --max-run-wall-s: wall-clock limit per run [s]
  std::int64_t max_run_rows = 5'000'000;  // --max-run-rows: sample rows per run at most
  std::int64_t max_study_members = 100'000;  // --max-study-members: members per study at most
  int io_threads = 2;                   // --io-threads, ROLLOUT_IO_THREADS: socket threads
  // --replica-id, ROLLOUT_REPLICA_ID: the name GET /api/health answers with, to tell replicas on
  // one database apart; "" = HOSTNAME:PID (ReplicaId()).
  std::string replica_id;
  // --lease-s, ROLLOUT_LEASE_S: with PostgreSQL, how long a replica's claims outlive its last
  // renewal (store/run_claims.h); a replica that dies has its runs handed to the others after
  // at most this plus half of it. In [0.1, 3600] s.
  double lease_s = 10.0;
  std::string token;                    // --token, ROLLOUT_TOKEN: bearer token for changes
  std::vector<std::string> allowed_origins;  // --allowed-origins, ROLLOUT_ALLOWED_ORIGINS
  // --allowed-hosts, ROLLOUT_ALLOWED_HOSTS: Host names served besides localhost, 127.0.0.1, ::1
  // and the --host address ("*": any). Others get 421 (DNS rebinding).
  std::vector<std::string> allowed_hosts;
  std::size_t queue_capacity = 256;     // --queue-capacity: waiting runs (then 429)
  std::size_t subscriber_queue = 1024;  // --subscriber-queue: messages per WS subscriber
  std::size_t max_subscribers_per_run = 64;  // --max-subscribers: per run (then 503)
  // --max-db-bytes, ROLLOUT_MAX_DB_BYTES: the database's size bound (SqliteStoreOptions);
  // writes past it fail and the run ends `failed`. >= 1 MiB; default 10 GiB.
  std::int64_t max_db_bytes = std::int64_t{10} << 30;
  // body 1 MiB (--max-body), WS message 64 KiB (--ws-max-message), connections 4096
  // (--max-connections), per client address 1024 (--max-connections-per-client), WebSocket
  // write timeout 30 s (--ws-write-timeout-ms), ...
  net::HttpLimits limits;

  // Empty if valid, else the first problem ("--port must be in 0..65535").
  core::Status Validate() const;  // the field is the command-line option ("--port")
  // Where the OpenAPI document is read from.
  std::string OpenApiPath() const;
  std::string FiguresPath() const;  // the gallery's catalogue (api/figures.json by default)
  std::string ReplicaId() const;    // replica_id, or HOSTNAME:PID
  std::int64_t LeaseMs() const;
};

// Reads config.db_file (if set) into config.db. Empty if fine, else the problem, which names the
// file but never shows its content.
std::string ReadDbFile(Config& config);

// "--port must be in 0..65535": a Validate() problem as the command line reports it.
std::string OptionProblem(const core::Status& status);

// Parses the command line (and the environment). Returns -1 to go on, else the exit code
// (0 after --help, 2 for a usage error, with the message printed).
int ParseCommandLine(int argc, const char* const* argv, Config& config);

}  // namespace rollout::server::app
