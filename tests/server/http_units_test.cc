// The HTTP layer's pure pieces, without a socket: target parsing, routing, the access policy,
// the status code table, the configuration.
#include <catch2/catch.hpp>

#include <functional>
#include <memory>
#include <vector>

#include "server/app/config.h"
#include "server/net/access.h"
#include "server/net/connection_registry.h"
#include "server/net/problem.h"
#include "server/net/router.h"
#include "server/net/target.h"

using namespace rollout::server::net;

TEST_CASE("targets are percent-decoded into segments and query parameters", "[http][unit]") {
  std::string error;
  auto t = ParseTarget("/api/runs/r%5F1/samples?channels=x%2Cy&every=2&label=a+b&every=3", &error);
  REQUIRE(t);
  CHECK(t->segments == std::vector<std::string>{"api", "runs", "r_1", "samples"});
  CHECK(t->query.at("channels") == "x,y");
  CHECK(t->query.at("every") == "3");  // the last value wins
  CHECK(t->query.at("label") == "a b");
  t = ParseTarget("/", &error);
  REQUIRE(t);
  CHECK(t->segments.empty());
  t = ParseTarget("/a/", &error);
  REQUIRE(t);
  CHECK(t->segments == std::vector<std::string>{"a", ""});
  t = ParseTarget("/%2e%2e/x%2fy", &error);
  REQUIRE(t);
  CHECK(t->segments == std::vector<std::string>{"..", "x/y"});  // decoded, for the checks
  for (const char* bad : {"", "*", "http://example.com/", "api/runs", "/a%zz", "/a b", "/a\\b",
                          "/%", "/a?x=%g1"}) {
    INFO(bad);
    CHECK(!ParseTarget(bad, &error));
  }
}

TEST_CASE("the router matches method and pattern, and lists allowed methods", "[http][unit]") {
  Router<int> router;
  router.Add(http::verb::get, "/api/runs", 1);
  router.Add(http::verb::post, "/api/runs", 2);
  router.Add(http::verb::get, "/api/runs/{id}", 3);
  router.Add(http::verb::delete_, "/api/runs/{id}", 4);
  router.Add(http::verb::get, "/api/runs/{id}/samples", 5);
  auto m = router.Find(http::verb::get, {"api", "runs", "r_9", "samples"});
  REQUIRE(m);
  REQUIRE(m->handler != nullptr);
  CHECK(*m->handler == 5);
  CHECK(m->params.at("id") == "r_9");
  m = router.Find(http::verb::delete_, {"api", "runs", "x"});
  REQUIRE(m);
  CHECK(*m->handler == 4);
  m = router.Find(http::verb::put, {"api", "runs"});
  REQUIRE(m);
  CHECK(m->handler == nullptr);
  CHECK(Router<int>::AllowHeader(m->allowed) == "GET, POST");
  CHECK(!router.Find(http::verb::get, {"api", "runs", "x", "nope"}));
  CHECK(!router.Find(http::verb::get, {"api", "runs", ""}));  // captures are never empty
  CHECK(!router.Find(http::verb::get, {"api"}));
}

TEST_CASE("bearer token and Origin policy", "[http][unit]") {
  AccessPolicy open;
  CHECK(IsAuthorized(open, ""));
  AccessPolicy locked{"abc", {}, {}};
  CHECK(!IsAuthorized(locked, ""));
  CHECK(!IsAuthorized(locked, "Bearer"));
  CHECK(!IsAuthorized(locked, "Bearer ab"));
  CHECK(!IsAuthorized(locked, "Bearer abcd"));
  CHECK(!IsAuthorized(locked, "Basic abc"));
  CHECK(IsAuthorized(locked, "Bearer abc"));
  CHECK(IsAuthorized(locked, "bearer  abc "));
  CHECK(TokenMatches(locked, "abc"));
  CHECK(!TokenMatches(locked, "abC"));

  CHECK(IsOriginAllowed(open, "", "127.0.0.1:8080"));  // no Origin: not a browser
  CHECK(IsOriginAllowed(open, "http://127.0.0.1:8080", "127.0.0.1:8080"));
  CHECK(IsOriginAllowed(open, "http://LOCALHOST:8080", "localhost:8080"));
  CHECK(IsOriginAllowed(open, "http://example.com", "example.com:80"));
  CHECK(IsOriginAllowed(open, "https://example.com", "example.com"));
  CHECK(!IsOriginAllowed(open, "http://127.0.0.1:8081", "127.0.0.1:8080"));
  CHECK(!IsOriginAllowed(open, "http://evil.example", "127.0.0.1:8080"));
  CHECK(!IsOriginAllowed(open, "null", "127.0.0.1:8080"));
  CHECK(!IsOriginAllowed(open, "file://", "127.0.0.1:8080"));
  CHECK(!IsOriginAllowed(open, "http://127.0.0.1:8080.evil.example", "127.0.0.1:8080"));
  AccessPolicy listed{"", {"http://viewer:5173"}, {}};
  CHECK(IsOriginAllowed(listed, "http://viewer:5173", "127.0.0.1:8080"));
  CHECK(!IsOriginAllowed(listed, "http://viewer:5174", "127.0.0.1:8080"));
  AccessPolicy any{"", {"*"}, {}};
  CHECK(IsOriginAllowed(any, "http://anything", "127.0.0.1:8080"));

  CHECK(ChangesState("POST"));
  CHECK(ChangesState("DELETE"));
  CHECK(!ChangesState("GET"));
  CHECK(!ChangesState("HEAD"));
}

TEST_CASE("Host allow-list and JSON content types", "[http][unit]") {
  CHECK(HostName("Example.COM:80") == "example.com");
  CHECK(HostName("[::1]:8080") == "::1");
  CHECK(HostName("localhost.") == "localhost");
  CHECK(HostName("") == "");
  CHECK(HostName("a:b") == "");
  CHECK(HostName("[::1") == "");
  CHECK(HostName("user@host") == "");
  AccessPolicy loopback;
  for (const char* ok : {"localhost", "localhost:8080", "127.0.0.1:1", "[::1]:8080", "LOCALHOST"}) {
    CHECK(IsHostAllowed(loopback, ok));
  }
  for (const char* bad : {"evil.example:8080", "localhost.evil.example", "127.0.0.2", "",
                          "[::2]", "localhost:x"}) {
    CHECK(!IsHostAllowed(loopback, bad));
  }
  AccessPolicy listed{"", {}, {"rollout.lan", "10.0.0.5", "fd00::1", "[fd00::2]"}};
  CHECK(IsHostAllowed(listed, "Rollout.LAN:8080"));
  CHECK(IsHostAllowed(listed, "10.0.0.5:80"));
  CHECK(IsHostAllowed(listed, "[fd00::1]:8080"));
  CHECK(IsHostAllowed(listed, "[FD00::2]"));
  CHECK(!IsHostAllowed(listed, "rollout.lan.evil.example"));
  AccessPolicy any{"", {}, {"*"}};
  CHECK(IsHostAllowed(any, "anything.example:1"));
  CHECK(!IsHostAllowed(any, ""));

  CHECK(IsJsonContentType("application/json"));
  CHECK(IsJsonContentType("Application/JSON; charset=utf-8"));
  CHECK(IsJsonContentType("application/problem+json"));
  CHECK(!IsJsonContentType(""));
  CHECK(!IsJsonContentType("text/plain"));
  CHECK(!IsJsonContentType("application/jsonx"));
  CHECK(!IsJsonContentType("application/+json"));
  CHECK(!IsJsonContentType("text/x+json"));
}

TEST_CASE("the connection registry: bound, per-client bound, idle ones make room",
          "[http][unit]") {
  using rollout::server::net::ConnectionRegistry;
  using rollout::server::net::ConnectionSlot;
  HttpLimits limits;
  limits.max_connections = 4;
  limits.max_connections_per_client = 3;
  auto registry = std::make_shared<ConnectionRegistry>(limits);
  const auto a = boost::asio::ip::make_address("10.0.0.1");
  const auto b = boost::asio::ip::make_address("::ffff:10.0.0.2");  // IPv4-mapped = 10.0.0.2
  std::vector<std::unique_ptr<ConnectionSlot>> slots;
  for (int i = 0; i < 3; ++i) slots.push_back(registry->Admit(a));
  CHECK(registry->Admit(a) == nullptr);  // per client
  CHECK(registry->open_from(a) == 3);
  slots.push_back(registry->Admit(b));
  REQUIRE(slots.back() != nullptr);
  CHECK(registry->open_from(boost::asio::ip::make_address("10.0.0.2")) == 1);
  CHECK(registry->open() == 4);
  CHECK(registry->under_pressure());
  CHECK(registry->Admit(b) == nullptr);  // full and nothing idle
  int closed = 0;
  CHECK(slots[1]->MarkIdle([&] { ++closed; }));
  CHECK(registry->idle() == 1);
  CHECK(slots[1]->IdleTimeout() == limits.pressure_idle_timeout);
  auto admitted = registry->Admit(b);  // the idle one makes room
  CHECK(admitted != nullptr);
  CHECK(closed == 1);
  CHECK(registry->open() == 4);
  CHECK(!slots[1]->MarkIdle([] {}));  // its place is gone: the session must close
  slots[1].reset();
  CHECK(registry->open() == 4);  // released once only
  slots.clear();
  admitted.reset();
  CHECK(registry->open() == 0);
  CHECK(registry->idle() == 0);
}

TEST_CASE("problem kinds map to their status codes in one table", "[http][unit]") {
  CHECK(StatusOf(ProblemKind::kMalformed) == http::status::bad_request);
  CHECK(StatusOf(ProblemKind::kInvalid) == http::status::unprocessable_entity);
  CHECK(StatusOf(ProblemKind::kNotFound) == http::status::not_found);
  CHECK(StatusOf(ProblemKind::kConflict) == http::status::conflict);
  CHECK(StatusOf(ProblemKind::kPayloadTooLarge) == http::status::payload_too_large);
  CHECK(StatusOf(ProblemKind::kQueueFull) == http::status::too_many_requests);
  CHECK(StatusOf(ProblemKind::kMisdirected) == http::status::misdirected_request);
  CHECK(StatusOf(ProblemKind::kNotImplemented) == http::status::not_implemented);
  CHECK(StatusOf(ProblemKind::kUnsupportedMedia) == http::status::unsupported_media_type);
  auto p = MakeProblem(ProblemKind::kInvalid, "bad", {{"/params/rho", "must be > 0"}});
  auto j = p.ToJson();
  CHECK(j.at("status") == 422);
  CHECK(j.at("type") == "urn:rollout:problem:invalid");
  CHECK(j.at("errors").at(0).at("pointer") == "/params/rho");
  auto res = ProblemResponse(p, 11, true);
  CHECK(res[http::field::content_type] == "application/problem+json");
}

TEST_CASE("configuration: defaults, environment and command line", "[http][unit]") {
  using rollout::server::app::Config;
  using rollout::server::app::ParseCommandLine;
  Config defaults;
  CHECK(defaults.host == "127.0.0.1");
  CHECK(defaults.port == 8080);
  CHECK(defaults.db == "./data/rollout.db");
  CHECK(defaults.web == "./web");
  CHECK(defaults.Validate().ok());

  setenv("ROLLOUT_PORT", "9090", 1);
  setenv("ROLLOUT_ALLOWED_ORIGINS", "http://a:1,http://b:2", 1);
  Config c;
  const char* argv[] = {"rollout-server", "--workers", "3", "--token", "t0k"};
  CHECK(ParseCommandLine(5, argv, c) == -1);
  CHECK(c.port == 9090);
  CHECK(c.workers == 3);
  CHECK(c.token == "t0k");
  CHECK(c.allowed_origins == std::vector<std::string>{"http://a:1", "http://b:2"});
  const char* argv2[] = {"rollout-server", "--port", "7070"};
  Config c2;
  CHECK(ParseCommandLine(3, argv2, c2) == -1);
  CHECK(c2.port == 7070);  // the command line wins over the environment
  unsetenv("ROLLOUT_PORT");
  unsetenv("ROLLOUT_ALLOWED_ORIGINS");

  Config bad;
  const char* argv3[] = {"rollout-server", "--workers", "0"};
  CHECK(ParseCommandLine(3, argv3, bad) == 2);
  bad.workers = 1;
  bad.port = 70000;
  CHECK(bad.Validate().field() == "--port");
  CHECK(rollout::server::app::OptionProblem(bad.Validate()) == "--port must be in 0..65535");
}
