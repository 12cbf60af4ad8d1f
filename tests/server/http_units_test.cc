// The HTTP layer's pure pieces, without a socket: target parsing, routing, the access policy,
// the status code table, the configuration.
#include <catch2/catch.hpp>

#include <functional>

#include "server/app/config.h"
#include "server/net/access.h"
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
  AccessPolicy locked{"abc", {}};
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
  AccessPolicy listed{"", {"http://viewer:5173"}};
  CHECK(IsOriginAllowed(listed, "http://viewer:5173", "127.0.0.1:8080"));
  CHECK(!IsOriginAllowed(listed, "http://viewer:5174", "127.0.0.1:8080"));
  AccessPolicy any{"", {"*"}};
  CHECK(IsOriginAllowed(any, "http://anything", "127.0.0.1:8080"));

  CHECK(ChangesState("POST"));
  CHECK(ChangesState("DELETE"));
  CHECK(!ChangesState("GET"));
  CHECK(!ChangesState("HEAD"));
}

TEST_CASE("problem kinds map to their status codes in one table", "[http][unit]") {
  CHECK(StatusOf(ProblemKind::kMalformed) == http::status::bad_request);
  CHECK(StatusOf(ProblemKind::kInvalid) == http::status::unprocessable_entity);
  CHECK(StatusOf(ProblemKind::kNotFound) == http::status::not_found);
  CHECK(StatusOf(ProblemKind::kConflict) == http::status::conflict);
  CHECK(StatusOf(ProblemKind::kPayloadTooLarge) == http::status::payload_too_large);
  CHECK(StatusOf(ProblemKind::kQueueFull) == http::status::too_many_requests);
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
  CHECK(defaults.Validate().empty());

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
  CHECK(!bad.Validate().empty());
}
