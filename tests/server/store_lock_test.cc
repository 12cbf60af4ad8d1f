// One server per database file (defect 12): a second rollout-server on the same file refuses to
// start, naming the process that holds it, and touches nothing (the first server's running run
// stays running); once the first has stopped, the file can be opened again.
#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <string>
#include <thread>

#include "http_client.h"
#include "server/store/database_lock.h"
#include "server_binary.h"
#include "stream_reader.h"
#include "temp_dir.h"

using namespace rollout::testing;

TEST_CASE("regression: a second server on the same database refuses to start and names the first",
          "[store][lock][process]") {
  rollout::test::TempDir dir;
  const std::string db = (dir.path() / "shared.db").string();
  const std::string web = (dir.path() / "web").string();
  ServerBinary first(db, web);
  REQUIRE(first.started());
  HttpClient client(first.port());
  auto live = client.Post("/api/runs",
                          R"({"scenario":"ball_plate.position","mode":"live","speed":1,"duration":60})");
  REQUIRE(live.status == 202);
  const std::string id = live.json().at("id");
  for (int i = 0; i < 500 && client.Get("/api/runs/" + id).json().at("status") != "running"; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(client.Get("/api/runs/" + id).json().at("status") == "running");

  ServerBinary second(db, web);
  CHECK_FALSE(second.started());
  REQUIRE(second.exit_code().has_value());
  CHECK(*second.exit_code() != 0);
  const std::string message = second.stderr_text();
  INFO(message);
  CHECK_THAT(message, Catch::Contains("database '" + db + "' is in use by another rollout-server"));
  CHECK_THAT(message, Catch::Contains("pid " + std::to_string(first.pid())));
  // The refused server did not run its recovery: the first one's run is still running.
  CHECK(client.Get("/api/runs/" + id).json().at("status") == "running");
  CHECK(client.Get("/api/health").status == 200);

  // The same refusal in-process (what Server::Start returns).
  auto in_process = rollout::server::DatabaseLock::Acquire(db);
  REQUIRE_FALSE(in_process.ok());
  CHECK(in_process.error().kind == rollout::server::ServiceError::Kind::kUnavailable);

  REQUIRE(first.Signal(SIGTERM, std::chrono::seconds(10)).has_value());
  ServerBinary third(db, web);
  REQUIRE(third.started());
  HttpClient after(third.port());
  CHECK(after.Get("/api/runs/" + id).json().at("status") == "interrupted");
}

TEST_CASE("store: the database lock is released when its holder ends, even by kill -9",
          "[store][lock][process]") {
  rollout::test::TempDir dir;
  const std::string db = (dir.path() / "killed.db").string();
  const std::string web = (dir.path() / "web").string();
  {
    ServerBinary first(db, web);
    REQUIRE(first.started());
    REQUIRE(first.Signal(SIGKILL, std::chrono::seconds(10)).has_value());
  }
  auto lock = rollout::server::DatabaseLock::Acquire(db);
  REQUIRE(lock.ok());
  {
    auto again = rollout::server::DatabaseLock::Acquire(db);
    CHECK_FALSE(again.ok());
  }
}
