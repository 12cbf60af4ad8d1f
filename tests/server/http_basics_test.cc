// The HTTP layer end to end on 127.0.0.1: health, scenarios, the OpenAPI document, routing
// (404, 405 + Allow, 426), keep-alive and pipelining, the body/header limits, timeouts and the
// bearer token.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <thread>

#include "http_client.h"
#include "rollout/core/scenario.h"
#include "test_server.h"
#include "rollout_build_paths.h"

using namespace rollout::testing;

namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("health, scenarios and the OpenAPI document", "[http]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());

  auto health = client.Get("/api/health");
  CHECK(health.status == 200);
  CHECK(health.header("content-type") == "application/json");
  CHECK(health.json().at("status") == "ok");
  CHECK(health.json().at("version") == ROLLOUT_VERSION);

  // Same connection (keep-alive): the scenario list is the registry, in order.
  auto list = client.Get("/api/scenarios");
  REQUIRE(list.status == 200);
  const auto scenarios = list.json().at("scenarios");
  REQUIRE(scenarios.size() == rollout::core::Scenarios().size());
  for (size_t i = 0; i < scenarios.size(); ++i) {
    CHECK(scenarios[i].at("id") == rollout::core::Scenarios()[i].info.id);
    CHECK(scenarios[i].at("params").size() == rollout::core::Scenarios()[i].info.params.size());
  }

  const std::string id = rollout::core::Scenarios().front().info.id;
  auto one = client.Get("/api/scenarios/" + id);
  REQUIRE(one.status == 200);
  CHECK(one.json().at("id") == id);
  // The default layout: t first.
  CHECK(one.json().at("layout").at("channels").at(0).at("name") == "t");

  auto missing = client.Get("/api/scenarios/no.such");
  CHECK(missing.status == 404);
  CHECK(missing.header("content-type") == "application/problem+json");
  CHECK(missing.json().at("status") == 404);

  auto openapi = client.Get("/api/openapi.json");
  REQUIRE(openapi.status == 200);
  CHECK(openapi.body == ReadFile(std::string(ROLLOUT_SOURCE_DIR) + "/api/openapi.json"));
  CHECK(openapi.json().at("openapi") == "3.1.0");
}

TEST_CASE("routing: 404, 405 with Allow, 426 for a plain GET on a WebSocket", "[http]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());

  auto r = client.Get("/api/nothing-here");
  CHECK(r.status == 404);
  CHECK(r.json().at("type") == "urn:rollout:problem:not-found");

  r = client.Request(http::verb::put, "/api/runs", "{}");
  CHECK(r.status == 405);
  CHECK(r.header("allow") == "POST, GET, HEAD");

  r = client.Request(http::verb::patch, "/api/health", "{}");
  CHECK(r.status == 405);
  CHECK(r.header("allow") == "GET, HEAD");

  r = client.Get("/api/stream");
  CHECK(r.status == 426);
  CHECK(r.header("upgrade") == "websocket");

  r = client.Post("/index.html", "{}");
  CHECK(r.status == 405);
  CHECK(r.header("allow") == "GET, HEAD");
}

TEST_CASE("pipelined requests are answered in order on one connection", "[http]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  std::string burst;
  for (int i = 0; i < 5; ++i) {
    burst += "GET /api/scenarios/" + std::string(i % 2 ? "no.such" : "") +
             (i % 2 ? "" : rollout::core::Scenarios().front().info.id) +
             " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  }
  burst += "GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  auto first = client.SendBytes(burst);
  CHECK(first.status == 200);
  for (int i = 1; i < 5; ++i) {
    auto next = client.ReadResponse(std::chrono::seconds(10));
    CHECK(next.status == (i % 2 ? 404u : 200u));
  }
  auto last = client.ReadResponse(std::chrono::seconds(10));
  CHECK(last.status == 200);
  CHECK(last.json().at("status") == "ok");
  CHECK(client.ServerClosed());
}

TEST_CASE("limits: 413 body, 431 headers, 400 garbage, idle timeout", "[http]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.limits.max_body_bytes = 4096;
  config.limits.read_timeout = std::chrono::milliseconds(300);
  TestServer server(config);

  {
    // Declared larger than the limit: refused from the header, before any body byte is read.
    HttpClient client(server.port());
    auto r = client.SendBytes(
        "POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
        "Content-Length: 100000000\r\n\r\n{");
    CHECK(r.status == 413);
    CHECK(r.json().at("status") == 413);
    CHECK(client.ServerClosed());
  }
  {
    // Chunked, growing past the limit.
    HttpClient client(server.port());
    std::string chunk(3000, ' ');
    std::stringstream hex;
    hex << std::hex << chunk.size();
    auto r = client.SendBytes("POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                              "Transfer-Encoding: chunked\r\nContent-Type: application/json\r\n\r\n" +
                              hex.str() + "\r\n" + chunk + "\r\n" + hex.str() + "\r\n" + chunk +
                              "\r\n0\r\n\r\n");
    CHECK(r.status == 413);
  }
  {
    HttpClient client(server.port());
    auto r = client.SendBytes("GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " +
                              std::string(20000, 'a') + "\r\n\r\n");
    CHECK(r.status == 431);
  }
  {
    HttpClient client(server.port());
    auto r = client.SendBytes("THIS IS NOT HTTP\r\n\r\n");
    CHECK(r.status == 400);
    CHECK(client.ServerClosed());
  }
  {
    // A connection that sends nothing is closed after the read timeout (300 ms here).
    HttpClient client(server.port());
    const auto start = std::chrono::steady_clock::now();
    CHECK(client.ServerClosed(std::chrono::seconds(5)));
    const auto waited = std::chrono::steady_clock::now() - start;
    CHECK(waited >= std::chrono::milliseconds(250));  // timer granularity allowance
  }
  {
    // A half-sent request (slowloris) is also cut at the read timeout.
    HttpClient client(server.port());
    CHECK_THROWS(client.SendBytes("GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n",
                                  std::chrono::seconds(3)));
  }
}

TEST_CASE("with --token, every state-changing request needs the bearer token", "[http]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.token = "s3cret-token";
  TestServer server(config);
  HttpClient client(server.port());
  const std::string id = rollout::core::Scenarios().front().info.id;
  const std::string body = "{\"scenario\":\"" + id + "\",\"duration\":1}";

  auto r = client.Post("/api/runs", body);
  CHECK(r.status == 401);
  CHECK(r.header("www-authenticate").find("Bearer") == 0);
  r = client.Post("/api/runs", body, {{"Authorization", "Bearer wrong"}});
  CHECK(r.status == 401);
  r = client.Post("/api/runs", body, {{"Authorization", "Basic s3cret-token"}});
  CHECK(r.status == 401);
  r = client.Delete("/api/runs/r_1_abc");
  CHECK(r.status == 401);
  r = client.Post("/api/runs/r_1_abc/cancel", "");
  CHECK(r.status == 401);
  // Reads stay open.
  CHECK(client.Get("/api/health").status == 200);
  CHECK(client.Get("/api/runs").status == 200);

  r = client.Post("/api/runs", body, {{"Authorization", "Bearer s3cret-token"}});
  REQUIRE(r.status == 202);
  const std::string run = r.json().at("id");
  r = client.Post("/api/runs/" + run + "/cancel", "", {{"Authorization", "bearer s3cret-token"}});
  CHECK((r.status == 200 || r.status == 202 || r.status == 409));
}
