// rollout-server's stdout carries exactly one line, "rollout-server listening on http://HOST:PORT",
// which scripts and tests read to learn the port (with --port 0); log lines go to stderr. On
// stdout, a line logged during start-up (recovery after a crash: re-queued runs, resumed studies;
// a missing OpenAPI document) would come before the listening line, and a server restarted after
// kill -9 would look as if it had never started.
#include <catch2/catch.hpp>

#include <csignal>
#include <string>

#include "http_client.h"
#include "server_binary.h"
#include "temp_dir.h"

using namespace rollout::testing;

TEST_CASE("regression: a line logged at start-up goes to stderr, stdout's first line is the port",
          "[process][startup]") {
  rollout::test::TempDir dir;
  // No OpenAPI document at this path: Server::Start logs a warning before it listens.
  const std::string missing = dir.file("no/openapi.json");
  ServerBinary server(dir.file("rollout.db"), dir.file("web"), {"--openapi", missing});
  REQUIRE(server.started());
  HttpClient client(server.port());
  CHECK(client.Get("/api/health").status == 200);
  CHECK(client.Get("/api/openapi.json").status == 404);
  REQUIRE(server.Signal(SIGTERM, std::chrono::seconds(10)).has_value());
  const std::string log = server.stderr_text();
  INFO(log);
  CHECK_THAT(log, Catch::Contains("OpenAPI document not found at " + missing));
  CHECK_THAT(log, Catch::Contains("signal 15: stopping"));
}
