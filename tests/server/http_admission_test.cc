// Browser-side attacks and request smuggling, over real HTTP and WebSocket on 127.0.0.1:
// DNS rebinding (a foreign Host is refused, 421), cross-site requests (a foreign Origin on a
// state-changing request is refused, 403; a body that is not application/json, 415), and a
// Transfer-Encoding other than chunked (501, connection closed, the smuggled request never runs).
#include <catch2/catch.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "http_client.h"
#include "test_server.h"

using namespace rollout::testing;

namespace {

std::string RawRequest(const std::string& head, const std::string& body = "") {
  return head + "\r\n\r\n" + body;
}

size_t StoredRuns(HttpClient& client) { return client.Get("/api/runs").json().at("runs").size(); }

}  // namespace

TEST_CASE("admission: a foreign Host is refused with 421, loopback names and the list pass",
          "[http][admission]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.allowed_hosts = {"rollout.lan", "fd00::7"};
  TestServer server(config);
  const std::string port = std::to_string(server.port());
  HttpClient client(server.port());
  for (const std::string& host : std::vector<std::string>{
           "evil.example:" + port, "evil.example", "localhost.evil.example:" + port,
        "127.0.0.1.evil.example", "rollout.lan.evil.example", "[fd00::8]:" + port, "",
        "local host", "localhost:80x"}) {
    INFO("Host: " << host);
    auto r = client.Request(http::verb::get, "/api/health", "", {{"Host", host}});
    CHECK(r.status == 421);
    CHECK(r.json().at("type") == "urn:rollout:problem:misdirected");
  }
  for (const std::string& host :
       std::vector<std::string>{"127.0.0.1:" + port, "localhost:" + port, "LocalHost.",
                                "[::1]:" + port, "rollout.lan:" + port, "[fd00::7]"}) {
    INFO("Host: " << host);
    CHECK(client.Request(http::verb::get, "/api/health", "", {{"Host", host}}).status == 200);
  }
  // A rebinding page can neither start runs nor read the viewer's files.
  auto post = client.Request(http::verb::post, "/api/runs", R"({"scenario":"unicycle.straight"})",
                             {{"Host", "evil.example:" + port}});
  CHECK(post.status == 421);
  CHECK(client.Request(http::verb::get, "/", "", {{"Host", "evil.example:" + port}}).status ==
        421);
  CHECK(StoredRuns(client) == 0);
}

TEST_CASE("admission: a DNS-rebinding WebSocket (foreign Host and Origin) is refused",
          "[ws][admission]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  const std::string port = std::to_string(server.port());
  {
    WsClient ws(server.port());
    CHECK(ws.Connect("/api/stream", {{"Host", "evil.example:" + port},
                                     {"Origin", "http://evil.example:" + port}}) == 421);
  }
  {
    WsClient ws(server.port());  // same origin as its Host, but the Host is foreign
    CHECK(ws.Connect("/api/stream", {{"Host", "evil.example:" + port}}) == 421);
  }
  {
    WsClient ws(server.port());
    CHECK(ws.Connect("/api/stream", {{"Host", "localhost:" + port},
                                     {"Origin", "http://localhost:" + port}}) == 101);
  }
}

TEST_CASE("admission: state-changing requests need a JSON body type and a same-origin Origin",
          "[http][admission]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.allowed_origins = {"http://viewer.example:5173"};
  TestServer server(config);
  const std::string host = "127.0.0.1:" + std::to_string(server.port());
  HttpClient client(server.port());
  const std::string body = R"({"scenario":"unicycle.straight"})";

  // The CSRF shapes a browser sends cross-site without a preflight.
  for (const std::string type : {"text/plain", "text/plain;charset=UTF-8",
                                 "application/x-www-form-urlencoded", "multipart/form-data",
                                 "application/jsonx", "application/json-seq"}) {
    INFO(type);
    auto r = client.Post("/api/runs", body, {{"Content-Type", type}});
    CHECK(r.status == 415);
    CHECK(r.json().at("type") == "urn:rollout:problem:unsupported-media-type");
  }
  {
    HttpClient raw(server.port());  // a body without any Content-Type
    auto r = raw.SendBytes(RawRequest("POST /api/runs HTTP/1.1\r\nHost: " + host +
                                          "\r\nContent-Length: " + std::to_string(body.size()),
                                      body));
    CHECK(r.status == 415);
  }
  CHECK(StoredRuns(client) == 0);

  // A foreign Origin is refused whatever the type; same origin and listed origins pass.
  auto foreign = client.Post("/api/runs", body, {{"Origin", "http://evil.example"}});
  CHECK(foreign.status == 403);
  CHECK(client.Post("/api/runs", body, {{"Origin", "null"}}).status == 403);
  CHECK(client.Request(http::verb::delete_, "/api/runs/r_0000000000000_000000", "",
                       {{"Origin", "http://evil.example"}})
            .status == 403);
  CHECK(StoredRuns(client) == 0);
  auto same = client.Post("/api/runs", body,
                          {{"Origin", "http://" + host},
                           {"Content-Type", "application/json; charset=utf-8"}});
  REQUIRE(same.status == 202);
  const std::string id = same.json().at("id");
  CHECK(client.Post("/api/runs", body, {{"Origin", "http://viewer.example:5173"}}).status == 202);
  CHECK(client.Post("/api/runs", body, {{"Content-Type", "application/merge-patch+json"}})
            .status == 202);
  // GET is not state-changing: a foreign Origin may read (the browser's CORS keeps the body
  // from a foreign page, since no Access-Control-Allow-Origin is sent).
  CHECK(client.Request(http::verb::get, "/api/runs", "", {{"Origin", "http://evil.example"}})
            .status == 200);

  // Bodiless commands as the viewer's fetch sends them: no Content-Type, Content-Length 0, the
  // same Origin.
  HttpClient raw(server.port());
  auto cancel = raw.SendBytes(RawRequest("POST /api/runs/" + id + "/cancel HTTP/1.1\r\nHost: " +
                                         host + "\r\nOrigin: http://" + host +
                                         "\r\nContent-Length: 0"));
  CHECK((cancel.status == 200 || cancel.status == 202 || cancel.status == 409));
  auto del = raw.SendBytes(RawRequest("DELETE /api/runs/" + id + " HTTP/1.1\r\nHost: " + host +
                                      "\r\nOrigin: http://" + host));
  CHECK((del.status == 204 || del.status == 200 || del.status == 409));
}

TEST_CASE("admission: a Transfer-Encoding other than chunked gets 501 and the connection closes",
          "[http][admission]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  const std::string host = "127.0.0.1:" + std::to_string(server.port());
  HttpClient check(server.port());
  // The smuggled request: a run submission hidden in the "body" of the first.
  const std::string smuggled_body = R"({"scenario":"unicycle.straight","label":"smuggled"})";
  const std::string smuggled = "POST /api/runs HTTP/1.1\r\nHost: " + host +
                               "\r\nContent-Type: application/json\r\nContent-Length: " +
                               std::to_string(smuggled_body.size()) + "\r\n\r\n" + smuggled_body;
  for (const std::string coding :
       {"identity", "gzip", "gzip, chunked", "chunked, gzip", "deflate", "x-custom"}) {
    INFO("Transfer-Encoding: " << coding);
    HttpClient client(server.port());
    std::string framed = smuggled;
    if (coding.ends_with("chunked")) {  // a well-formed chunked body that hides the request
      std::stringstream hex;
      hex << std::hex << smuggled.size();
      framed = hex.str() + "\r\n" + smuggled + "\r\n0\r\n\r\n";
    }
    auto r = client.SendBytes(RawRequest("POST /api/runs/r_0000000000000_000000/cancel HTTP/1.1"
                                         "\r\nHost: " + host + "\r\nTransfer-Encoding: " + coding,
                                         framed));
    CHECK((r.status == 501 || r.status == 400));
    CHECK(r.header("connection") == "close");
    CHECK(client.ServerClosed());
  }
  {
    HttpClient client(server.port());  // two Transfer-Encoding fields
    auto r = client.SendBytes(
        RawRequest("POST /api/runs HTTP/1.1\r\nHost: " + host +
                       "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked"
                       "\r\nTransfer-Encoding: chunked",
                   "2\r\n{}\r\n0\r\n\r\n"));
    CHECK((r.status == 501 || r.status == 400));
    CHECK(client.ServerClosed());
  }
  {
    HttpClient client(server.port());  // HTTP/1.0 has no transfer codings
    auto r = client.SendBytes(RawRequest(
        "POST /api/runs HTTP/1.0\r\nHost: " + host +
            "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked",
        "2\r\n{}\r\n0\r\n\r\n"));
    CHECK(r.status == 400);
    CHECK(client.ServerClosed());
  }
  CHECK(StoredRuns(check) == 0);
  // Plain chunked still works (and is one request).
  HttpClient client(server.port());
  std::stringstream hex;
  hex << std::hex << smuggled_body.size();
  auto ok = client.SendBytes(RawRequest("POST /api/runs HTTP/1.1\r\nHost: " + host +
                                            "\r\nContent-Type: application/json"
                                            "\r\nTransfer-Encoding: chunked",
                                        hex.str() + "\r\n" + smuggled_body + "\r\n0\r\n\r\n"));
  CHECK(ok.status == 202);
  CHECK(StoredRuns(check) == 1);
}
