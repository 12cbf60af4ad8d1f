// WebSocket access and hygiene: the Origin check, the client message size limit (1009),
// malformed client messages answered with an error (the socket stays usable), the bearer token
// for commands, refusals for unknown runs.
#include <catch2/catch.hpp>

#include "http_client.h"
#include "stream_reader.h"
#include "test_server.h"

using namespace rollout::testing;

namespace {

std::string SubmitLive(HttpClient& client, double duration = 30.0,
                       const std::map<std::string, std::string>& headers = {}) {
  nlohmann::json body = {{"scenario", "ball_plate.position"}, {"mode", "live"},
                         {"speed", 1.0}, {"duration", duration}};
  auto r = client.Post("/api/runs", body.dump(), headers);
  REQUIRE(r.status == 202);
  return r.json().at("id");
}

// Reads until a message of `type` (skipping stream traffic); nullopt if the socket closed.
std::optional<nlohmann::json> ReadUntilType(WsClient& ws, const std::string& type) {
  while (auto msg = ws.ReadJson(std::chrono::seconds(20))) {
    if (msg->at("type") == type) return msg;
  }
  return std::nullopt;
}

}  // namespace

TEST_CASE("WebSocket: a foreign Origin is refused, same origin and listed origins pass", "[ws]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.allowed_origins = {"http://viewer.example:5173"};
  TestServer server(config);
  const std::string host = "127.0.0.1:" + std::to_string(server.port());
  {
    WsClient ws(server.port());
    CHECK(ws.Connect("/api/stream", {{"Origin", "http://evil.example"}}) == 403);
  }
  {
    WsClient ws(server.port());
    CHECK(ws.Connect("/api/stream", {{"Origin", "http://127.0.0.1:1"}}) == 403);  // other port
  }
  {
    WsClient ws(server.port());
    CHECK(ws.Connect("/api/stream", {{"Origin", "null"}}) == 403);
  }
  {
    WsClient ws(server.port());
    CHECK(ws.Connect("/api/stream", {{"Origin", "http://" + host}}) == 101);
  }
  {
    WsClient ws(server.port());
    CHECK(ws.Connect("/api/stream", {{"Origin", "http://viewer.example:5173"}}) == 101);
  }
  {
    WsClient ws(server.port());  // not a browser: no Origin
    CHECK(ws.Connect("/api/stream") == 101);
  }
  {
    WsClient ws(server.port());
    CHECK(ws.Connect("/api/runs/r_0000000000000_000000/stream") == 404);
  }
  {
    WsClient ws(server.port());
    CHECK(ws.Connect("/api/runs/..%2f..%2fx/stream") == 404);
  }
  {
    WsClient ws(server.port());
    CHECK(ws.Connect("/api/nothing") == 404);
  }
}

TEST_CASE("WebSocket: an oversize client message closes with 1009", "[ws]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.limits.ws_max_message_bytes = 1024;
  TestServer server(config);
  WsClient ws(server.port());
  REQUIRE(ws.Connect("/api/stream") == 101);
  ws.Write(std::string(4096, 'x'));
  while (ws.Read(std::chrono::seconds(10))) {
  }
  CHECK(ws.raw_close_code() == 1009);
}

TEST_CASE("WebSocket: malformed commands get an error message, not a crash", "[ws]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  const std::string id = SubmitLive(client);
  WsClient ws(server.port());
  REQUIRE(ws.Connect("/api/runs/" + id + "/stream") == 101);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"not json", ""},
      {"[1,2,3]", ""},
      {"{\"no_type\":1}", "/type"},
      {"{\"type\":\"fly\"}", "/type"},
      {"{\"type\":\"pace\"}", "/speed"},
      {"{\"type\":\"pace\",\"speed\":-1}", "/speed"},
      {"{\"type\":\"pace\",\"speed\":\"fast\"}", "/speed"},
      {"{\"type\":\"disturb\"}", "/set"},
      {"{\"type\":\"disturb\",\"set\":{\"no_such_state\":1}}", "/set/no_such_state"},
      {"{\"type\":\"disturb\",\"set\":{\"xb\":\"far\"}}", "/set/xb"},
  };
  for (const auto& [text, pointer] : bad) {
    INFO(text);
    ws.Write(text);
    auto reply = ReadUntilType(ws, "error");
    REQUIRE(reply);
    CHECK(!reply->at("message").get<std::string>().empty());
    if (!pointer.empty()) {
      REQUIRE(!reply->at("errors").empty());
      CHECK(reply->at("errors").at(0).at("pointer") == pointer);
    }
  }
  // Still alive: a good command is acknowledged, and cancel ends the stream.
  ws.Write(R"({"type":"pause"})");
  auto ack = ReadUntilType(ws, "ack");
  REQUIRE(ack);
  CHECK(ack->at("paused") == true);
  ws.Write(R"({"type":"cancel"})");
  auto end = ReadUntilType(ws, "end");
  REQUIRE(end);
  CHECK(end->at("status") == "cancelled");
}

TEST_CASE("WebSocket: with --token, client commands need the token", "[ws]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.token = "tkn";
  TestServer server(config);
  HttpClient client(server.port());
  const std::string id = SubmitLive(client, 30.0, {{"Authorization", "Bearer tkn"}});
  {
    WsClient ws(server.port());  // reading is open to everyone
    REQUIRE(ws.Connect("/api/runs/" + id + "/stream") == 101);
    ws.Write(R"({"type":"pause"})");
    auto reply = ReadUntilType(ws, "error");
    REQUIRE(reply);
    CHECK(reply->at("code") == "unauthorized");
    CHECK(client.Get("/api/runs/" + id).json().at("status") != "cancelled");
  }
  {
    WsClient ws(server.port());
    REQUIRE(ws.Connect("/api/runs/" + id + "/stream?token=wrong") == 101);
    ws.Write(R"({"type":"cancel"})");
    auto reply = ReadUntilType(ws, "error");
    REQUIRE(reply);
    CHECK(reply->at("code") == "unauthorized");
  }
  {
    WsClient ws(server.port());
    REQUIRE(ws.Connect("/api/runs/" + id + "/stream?token=tkn") == 101);
    ws.Write(R"({"type":"pause"})");
    auto ack = ReadUntilType(ws, "ack");
    REQUIRE(ack);
    CHECK(ack->at("paused") == true);
  }
  {
    WsClient ws(server.port());
    REQUIRE(ws.Connect("/api/runs/" + id + "/stream", {{"Authorization", "Bearer tkn"}}) == 101);
    ws.Write(R"({"type":"cancel"})");
    auto end = ReadUntilType(ws, "end");
    REQUIRE(end);
    CHECK(end->at("status") == "cancelled");
  }
}

TEST_CASE("WebSocket: the lifecycle stream announces status changes and deletions", "[ws]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  WsClient ws(server.port());
  REQUIRE(ws.Connect("/api/stream") == 101);
  HttpClient client(server.port());
  auto r = client.Post("/api/runs", R"({"scenario":"ball_plate.position","duration":0.5})");
  REQUIRE(r.status == 202);
  const std::string id = r.json().at("id");
  WaitFinished(client, id);
  REQUIRE(client.Delete("/api/runs/" + id).status == 204);
  std::vector<std::string> statuses;
  bool deleted = false;
  while (!deleted) {
    auto msg = ws.ReadJson(std::chrono::seconds(20));
    REQUIRE(msg);
    if (msg->at("type") == "run" && msg->at("run").at("id") == id) {
      statuses.push_back(msg->at("run").at("status"));
    }
    if (msg->at("type") == "deleted" && msg->at("id") == id) deleted = true;
  }
  REQUIRE(!statuses.empty());
  CHECK(statuses.back() == "succeeded");
}
