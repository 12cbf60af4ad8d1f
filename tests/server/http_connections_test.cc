// The connection bound over real sockets on 127.0.0.1 (server/net/limits.h): idle connections
// cannot lock out new clients (the idle ones are closed first, and sooner under pressure), one
// client address cannot take every place, and WebSocket sessions hold their place too.
#include <catch2/catch.hpp>

#include <memory>
#include <thread>
#include <vector>

#include "http_client.h"
#include "test_server.h"

using namespace rollout::testing;
using ConnClock = std::chrono::steady_clock;

namespace {

// Waits (bounded) until the server's count `count()` reaches `n`.
template <typename Count>
bool CountReaches(Count count, size_t n,
                  std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  const auto until = ConnClock::now() + timeout;
  while (ConnClock::now() < until) {
    if (count() == n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return count() == n;
}

// Waits (bounded) until the server counts `n` open connections.
bool OpenConnectionsReach(TestServer& server, size_t n,
                          std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  return CountReaches([&] { return server.server().open_connections(); }, n, timeout);
}

}  // namespace

TEST_CASE("connections: at the bound, idle keep-alive connections make room for new clients",
          "[http][connections]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.limits.max_connections = 40;
  config.limits.read_timeout = std::chrono::seconds(30);  // idle time without pressure
  // This test is about the bound alone: no shorter idle time above 3/4 of it (the next test).
  config.limits.pressure_idle_timeout = config.limits.read_timeout;
  TestServer server(config);

  // 40 idle connections: each made one request and keeps the connection open. The server
  // counts a connection idle once it has written the response, which the client can read
  // before that: wait for the count, so the server's idle order is the order made here.
  std::vector<std::unique_ptr<HttpClient>> idle;
  for (size_t i = 0; i < 40; ++i) {
    idle.push_back(std::make_unique<HttpClient>(server.port()));
    REQUIRE(idle.back()->Get("/api/health").status == 200);
    REQUIRE(CountReaches([&] { return server.server().idle_connections(); }, i + 1));
  }
  REQUIRE(OpenConnectionsReach(server, 40));

  // Every new client is served at once (before: refused until an idle one timed out, 30 s).
  const auto start = ConnClock::now();
  for (int i = 0; i < 10; ++i) {
    HttpClient fresh(server.port());
    CHECK(fresh.Get("/api/health").status == 200);
  }
  CHECK(ConnClock::now() - start < std::chrono::seconds(5));
  CHECK(server.server().open_connections() <= 40);
  // The oldest idle ones were closed to make the room.
  CHECK(idle.front()->ServerClosed(std::chrono::seconds(2)));
  CHECK(idle.back()->Get("/api/health").status == 200);  // the youngest stays
}

TEST_CASE("connections: above 3/4 of the bound idle connections are closed after 1 s",
          "[http][connections]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.limits.max_connections = 40;
  config.limits.read_timeout = std::chrono::seconds(30);
  config.limits.pressure_idle_timeout = std::chrono::milliseconds(500);
  TestServer server(config);
  // 30 idle connections made before any pressure (30 s timers), then 5 busy viewers: 35 open,
  // above 3/4 of 40.
  std::vector<std::unique_ptr<HttpClient>> held;
  for (int i = 0; i < 30; ++i) held.push_back(std::make_unique<HttpClient>(server.port()));
  REQUIRE(OpenConnectionsReach(server, 30));
  std::vector<std::unique_ptr<WsClient>> viewers;
  for (int i = 0; i < 5; ++i) {
    viewers.push_back(std::make_unique<WsClient>(server.port()));
    REQUIRE(viewers.back()->Connect("/api/stream") == 101);
  }
  REQUIRE(OpenConnectionsReach(server, 35));
  // A connection made under pressure that sends nothing is closed after 0.5 s, not 30 s.
  HttpClient quiet(server.port());
  const auto start = ConnClock::now();
  CHECK(quiet.ServerClosed(std::chrono::seconds(5)));
  CHECK(ConnClock::now() - start < std::chrono::seconds(3));
  // The ones idle since before the pressure are closed as soon as a new client arrives.
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  HttpClient fresh(server.port());
  CHECK(fresh.Get("/api/health").status == 200);
  CHECK(held.front()->ServerClosed(std::chrono::seconds(2)));
  CHECK(held.back()->ServerClosed(std::chrono::seconds(2)));
  CHECK(OpenConnectionsReach(server, 6));  // the viewers and the fresh client
}

TEST_CASE("connections: one client address holds at most max_connections_per_client",
          "[http][connections]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.limits.max_connections = 100;
  config.limits.max_connections_per_client = 5;  // every loopback test client is 127.0.0.1
  TestServer server(config);
  std::vector<std::unique_ptr<HttpClient>> mine;
  for (int i = 0; i < 5; ++i) {
    mine.push_back(std::make_unique<HttpClient>(server.port()));
    REQUIRE(mine.back()->Get("/api/health").status == 200);
  }
  {
    HttpClient sixth(server.port());  // the kernel accepts, the server closes at once
    CHECK(sixth.ServerClosed(std::chrono::seconds(2)));
  }
  CHECK(OpenConnectionsReach(server, 5));
  mine.pop_back();
  REQUIRE(OpenConnectionsReach(server, 4));
  HttpClient again(server.port());
  CHECK(again.Get("/api/health").status == 200);
}

TEST_CASE("connections: WebSocket sessions count against the bound", "[ws][connections]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.limits.max_connections = 6;
  TestServer server(config);
  std::vector<std::unique_ptr<WsClient>> viewers;
  for (int i = 0; i < 6; ++i) {
    viewers.push_back(std::make_unique<WsClient>(server.port()));
    REQUIRE(viewers.back()->Connect("/api/stream") == 101);
  }
  REQUIRE(OpenConnectionsReach(server, 6));
  // No place is idle (viewers are not closed for others): a seventh connection is refused.
  HttpClient seventh(server.port());
  CHECK(seventh.ServerClosed(std::chrono::seconds(2)));
  CHECK(OpenConnectionsReach(server, 6));
  viewers.front()->Close();
  REQUIRE(OpenConnectionsReach(server, 5));
  HttpClient next(server.port());
  CHECK(next.Get("/api/health").status == 200);
}
