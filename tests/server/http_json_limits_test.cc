// What the server does with hostile or careless JSON, over real HTTP and WebSocket on
// 127.0.0.1: nesting deeper than the limit (the 400 KB body that overflowed the stack), duplicate
// keys, labels counted in characters, a seed on a scenario without one, speeds too small for
// the pacing clock, a t_f too small for the integrator.
#include <catch2/catch.hpp>

#include "http_client.h"
#include "test_server.h"

using namespace rollout::testing;

namespace {

// The problem document of a refused request; checks the shape every refusal shares.
nlohmann::json RefusalOf(const HttpResponse& r, unsigned status) {
  CHECK(r.status == status);
  CHECK(r.header("content-type") == "application/problem+json");
  auto doc = r.json();
  CHECK(doc.at("status") == status);
  return doc;
}

std::string FirstPointer(const nlohmann::json& problem) {
  REQUIRE(!problem.at("errors").empty());
  return problem.at("errors").at(0).at("pointer");
}

}  // namespace

TEST_CASE("JSON limits: 200 000 nested arrays in params get 400 naming the depth, the server lives",
          "[http][json]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  const std::string body = R"({"scenario":"unicycle.straight","params":)" +
                           std::string(200'000, '[') + std::string(200'000, ']') + "}";
  const auto doc = RefusalOf(client.Post("/api/runs", body), 400);
  CHECK(doc.at("detail").get<std::string>().find("nesting deeper than 64") != std::string::npos);
  CHECK(FirstPointer(doc).rfind("/params/0/0", 0) == 0);
  // 64 levels are a document like any other (here refused for its content, not its shape).
  const std::string deep64 = R"({"scenario":"unicycle.straight","params":{"x0":)" +
                             std::string(62, '[') + std::string(62, ']') + "}}";
  const auto content = RefusalOf(client.Post("/api/runs", deep64), 422);
  CHECK(FirstPointer(content).rfind("/params/x0", 0) == 0);
  HttpClient other(server.port());
  CHECK(other.Get("/api/health").status == 200);
}

TEST_CASE("JSON limits: a duplicate key is refused with 400 naming it", "[http][json]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  auto doc = RefusalOf(
      client.Post("/api/runs", R"({"scenario":"unicycle.straight","params":{"t_f":1,"t_f":9}})"),
      400);
  CHECK(FirstPointer(doc) == "/params/t_f");
  CHECK(doc.at("detail").get<std::string>().find("duplicate key 't_f'") != std::string::npos);
  doc = RefusalOf(client.Post("/api/runs", R"({"scenario":"a","scenario":"unicycle.straight"})"),
                  400);
  CHECK(FirstPointer(doc) == "/scenario");
  CHECK(client.Get("/api/runs").json().at("runs").empty());
}

TEST_CASE("JSON limits: a label is limited to 200 characters, not bytes", "[http][json]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  std::string label200;
  for (int i = 0; i < 200; ++i) label200 += "\xc3\xa9";  // 200 characters, 400 bytes
  const nlohmann::json ok = {{"scenario", "unicycle.straight"}, {"label", label200}};
  auto accepted = client.Post("/api/runs", ok.dump());
  REQUIRE(accepted.status == 202);
  CHECK(accepted.json().at("label") == label200);
  const nlohmann::json too_long = {{"scenario", "unicycle.straight"}, {"label", label200 + "x"}};
  const auto doc = RefusalOf(client.Post("/api/runs", too_long.dump()), 422);
  CHECK(FirstPointer(doc) == "/label");
  CHECK(doc.at("errors").at(0).at("message").get<std::string>().find("200 characters") !=
        std::string::npos);
}

TEST_CASE("JSON limits: a seed on a scenario without a seed parameter is kept as the run's seed",
          "[http][json]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  auto r = client.Post("/api/runs", R"({"scenario":"unicycle.straight","seed":17})");
  REQUIRE(r.status == 202);
  CHECK(r.json().at("seed") == 17);
  const std::string id = r.json().at("id");
  CHECK(client.Get("/api/runs/" + id).json().at("seed") == 17);
}

TEST_CASE("JSON limits: speeds below 1e-6 and a t_f too small to integrate are refused",
          "[http][json]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  for (const char* speed : {"1e-12", "9e-7", "5e-324"}) {
    INFO(speed);
    const auto doc = RefusalOf(
        client.Post("/api/runs", std::string(R"({"scenario":"unicycle.straight","mode":"live",)") +
                                     R"("speed":)" + speed + "}"),
        422);
    CHECK(FirstPointer(doc) == "/speed");
  }
  auto slow = client.Post(
      "/api/runs", R"({"scenario":"unicycle.straight","mode":"live","speed":1e-6})");
  CHECK(slow.status == 202);
  const std::string slow_id = slow.json().at("id");
  CHECK(client.Post("/api/runs/" + slow_id + "/cancel", "").status < 300);

  const auto doc = RefusalOf(
      client.Post("/api/runs", R"({"scenario":"unicycle.straight","params":{"t_f":5e-324}})"),
      422);
  CHECK(FirstPointer(doc) == "/params/t_f");
}

TEST_CASE("JSON limits: WebSocket commands are depth-limited and refuse duplicate keys",
          "[ws][json]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  auto r = client.Post("/api/runs", R"({"scenario":"ball_plate.position","mode":"live",)"
                                    R"("speed":1,"duration":30})");
  REQUIRE(r.status == 202);
  const std::string id = r.json().at("id");
  WsClient ws(server.port());
  REQUIRE(ws.Connect("/api/runs/" + id + "/stream") == 101);
  auto error_reply = [&]() -> nlohmann::json {
    while (auto msg = ws.ReadJson(std::chrono::seconds(20))) {
      if (msg->at("type") == "error") return *msg;
    }
    FAIL("the stream closed before an error reply");
    return {};
  };
  ws.Write(R"({"type":"disturb","set":)" + std::string(30'000, '[') + std::string(30'000, ']') +
           "}");
  auto reply = error_reply();
  CHECK(reply.at("message").get<std::string>().find("nesting deeper than 64") != std::string::npos);
  CHECK(reply.at("errors").at(0).at("pointer").get<std::string>().rfind("/set/0/0", 0) == 0);
  ws.Write(R"({"type":"pace","speed":1,"speed":2})");
  reply = error_reply();
  CHECK(reply.at("errors").at(0).at("pointer") == "/speed");
  CHECK(reply.at("message").get<std::string>().find("duplicate key") != std::string::npos);
  ws.Write(R"({"type":"cancel"})");
  while (auto msg = ws.ReadJson(std::chrono::seconds(20))) {
    if (msg->at("type") == "end") break;
  }
}
