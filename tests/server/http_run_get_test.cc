// GET /api/runs/{id} over real HTTP with the finished-run cache in front of the store: repeated
// reads are identical and equal the run that was stored, a DELETE makes the next GET a 404; and
// HEAD on the GET routes answers the same status and headers with no body.
#include <catch2/catch.hpp>

#include <thread>

#include "http_client.h"
#include "rollout/core/scenario.h"
#include "test_server.h"

using namespace rollout::testing;

namespace {

struct HeadReply {
  unsigned status = 0;
  std::map<std::string, std::string> headers;  // lower-case names
  std::size_t body_bytes = 0;                  // bytes after the header (must be 0)
};

// One HEAD request on its own connection. The parser is told not to expect a body (a HEAD
// response's Content-Length describes the GET body); the connection is then read to its end
// (Connection: close) so any body bytes the server wrongly sent are counted.
HeadReply HeadRequest(unsigned short port, const std::string& target) {
  asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(10));
  stream.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> req{http::verb::head, target, 11};
  req.set(http::field::host, "127.0.0.1");
  req.set(http::field::connection, "close");
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response_parser<http::empty_body> parser;
  parser.skip(true);
  http::read(stream, buffer, parser);
  HeadReply out;
  out.status = parser.get().result_int();
  for (const auto& f : parser.get()) {
    out.headers[ToLower(std::string(f.name_string()))] = std::string(f.value());
  }
  out.body_bytes = buffer.size();
  beast::error_code ec;
  char sink[4096];
  for (;;) {
    const std::size_t n = stream.socket().read_some(asio::buffer(sink), ec);
    out.body_bytes += n;
    if (ec) break;
  }
  return out;
}

std::string SubmitFinishedRun(HttpClient& client, const std::string& scenario) {
  nlohmann::json body = {{"scenario", scenario}};
  if (rollout::core::FindScenario(scenario)->info.FindParam("duration") != nullptr) {
    body["duration"] = 0.5;
  }
  auto submitted = client.Post("/api/runs", body.dump());
  REQUIRE(submitted.status == 202);
  const std::string id = submitted.json().at("id");
  for (int i = 0; i < 3000; ++i) {
    const std::string status = client.Get("/api/runs/" + id).json().at("status");
    if (status != "queued" && status != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return id;
}

// REQUIREd to be registered: a renamed scenario fails the tests instead of skipping them.
std::string HeadTestScenario() {
  const std::string id = "unicycle.straight";
  REQUIRE(rollout::core::FindScenario(id) != nullptr);
  return id;
}

}  // namespace

TEST_CASE("GET run: repeated reads of a finished run are identical, DELETE makes it 404",
          "[http]") {
  const std::string scenario = HeadTestScenario();
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  const std::string id = SubmitFinishedRun(client, scenario);

  auto first = client.Get("/api/runs/" + id);
  REQUIRE(first.status == 200);
  CHECK(first.json().at("status") == "succeeded");
  CHECK(first.header("content-type") == "application/json");
  // The first read after the end may have built the text, the next ones come from the cache:
  // all equal, byte for byte, and equal to the run as the store holds it (the list reads the
  // store directly, never the cache).
  auto second = client.Get("/api/runs/" + id);
  auto third = client.Get("/api/runs/" + id);
  CHECK(second.body == first.body);
  CHECK(third.body == first.body);
  auto listed = client.Get("/api/runs?limit=1");
  REQUIRE(listed.status == 200);
  CHECK(listed.json().at("runs").at(0) == first.json());

  auto deleted = client.Delete("/api/runs/" + id);
  CHECK(deleted.status == 204);
  auto gone = client.Get("/api/runs/" + id);
  CHECK(gone.status == 404);
  CHECK(gone.header("content-type") == "application/problem+json");
}

TEST_CASE("HEAD on the GET routes: same status and headers, no body", "[http]") {
  const std::string scenario = HeadTestScenario();
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  const std::string id = SubmitFinishedRun(client, scenario);

  for (const std::string& target :
       {std::string("/api/health"), std::string("/api/scenarios"),
        "/api/scenarios/" + scenario, std::string("/api/runs"), "/api/runs/" + id,
        "/api/runs/" + id + "/samples?format=csv", "/api/runs/" + id + "/events",
        std::string("/api/runs/r_0000000000000_000000"), std::string("/api/no-such-thing")}) {
    INFO(target);
    auto get = client.Get(target);
    HeadReply head = HeadRequest(server.port(), target);
    CHECK(head.status == get.status);
    CHECK(head.body_bytes == 0);
    CHECK(head.headers["content-type"] == get.header("content-type"));
    // A streamed body's length is known only by producing it: neither GET nor HEAD states it.
    const bool streamed = get.header("transfer-encoding") == "chunked";
    CHECK(head.headers["content-length"] ==
          (streamed ? std::string() : std::to_string(get.body.size())));
    CHECK(!get.body.empty());
  }
  // HEAD is allowed wherever GET is, and says so.
  auto put = client.Request(http::verb::put, "/api/health", "{}");
  CHECK(put.status == 405);
  CHECK(put.header("allow") == "GET, HEAD");
}
