// GET /api/health names the replica that answered and says whether its database can be reached:
// 200 while it can, 503 ("unavailable", reachable false, the reason) once it cannot, so a load
// balancer's readiness probe takes the replica out. Real server processes, a real SQLite file and
// a real PostgreSQL database that is dropped under the running server.
#include <catch2/catch.hpp>

#include <pqxx/pqxx>

#include "http_client.h"
#include "postgres_server.h"
#include "server_binary.h"
#include "temp_dir.h"

using namespace rollout::testing;

TEST_CASE("health: the replica is named, by --replica-id or host name and process id",
          "[http][health]") {
  rollout::test::TempDir dir;
  {
    ServerBinary server(dir.file("a.db"), dir.file("web"), {"--replica-id", "replica-a"});
    REQUIRE(server.started());
    HttpClient client(server.port());
    const auto health = client.Get("/api/health");
    CHECK(health.status == 200);
    CHECK(health.json().at("replica") == "replica-a");
    CHECK(health.json().at("database").at("reachable") == true);
  }
  ServerBinary server(dir.file("b.db"), dir.file("web"));
  REQUIRE(server.started());
  HttpClient client(server.port());
  const std::string replica = client.Get("/api/health").json().at("replica");
  char host[256] = {};
  REQUIRE(gethostname(host, sizeof host - 1) == 0);
  CHECK(replica == std::string(host) + ":" + std::to_string(server.pid()));
}

TEST_CASE("health: a replica whose PostgreSQL database is gone answers 503, then 200 again",
          "[http][health][postgres]") {
  rollout::test::TempDir dir;
  rollout::test::TempDatabase database;
  ServerBinary server(database.uri(), dir.file("web"), {"--replica-id", "pg-1"});
  REQUIRE(server.started());
  HttpClient client(server.port());
  auto health = client.Get("/api/health");
  REQUIRE(health.status == 200);
  CHECK(health.json().at("database").at("reachable") == true);

  // The database is dropped (its connections closed by the server): the replica is not ready.
  pqxx::connection admin(database.server().admin_uri());
  pqxx::nontransaction tx(admin);
  tx.exec("DROP DATABASE " + tx.quote_name(database.name()) + " WITH (FORCE)");
  health = client.Get("/api/health");
  CHECK(health.status == 503);
  INFO(health.body);
  CHECK(health.json().at("status") == "unavailable");
  CHECK(health.json().at("replica") == "pg-1");
  CHECK(health.json().at("database").at("reachable") == false);
  CHECK_THAT(health.json().at("database").at("unreachable_reason").get<std::string>(),
             Catch::Contains("store: ping"));
  // The process is alive and answers the rest (a liveness probe passes).
  CHECK(client.Get("/api/scenarios").status == 200);

  // The same database again (empty): reachable once more.
  tx.exec("CREATE DATABASE " + tx.quote_name(database.name()));
  health = client.Get("/api/health");
  CHECK(health.status == 200);
  CHECK(health.json().at("database").at("reachable") == true);
}
