// WebSocket bounds over real sockets on 127.0.0.1: a viewer that sends but never reads is dropped
// within the write timeout (its frames used to keep it "active" forever), and a fragmented
// client message over the limit closes with 1009 like an unfragmented one.
#include <catch2/catch.hpp>

#include <thread>

#include "http_client.h"
#include "test_server.h"

using namespace rollout::testing;
using WsLimitClock = std::chrono::steady_clock;

namespace {

// Submits a batch run with a long history and waits until it succeeded.
std::string FinishedRunWithHistory(HttpClient& client) {
  auto r = client.Post("/api/runs",
                       R"({"scenario":"unicycle.straight","params":{"t_f":4,"output_dt":0.001}})");
  REQUIRE(r.status == 202);
  const std::string id = r.json().at("id");
  for (int i = 0; i < 1000; ++i) {
    if (client.Get("/api/runs/" + id).json().at("status") == "succeeded") return id;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  FAIL("run " << id << " did not succeed");
  return id;
}

}  // namespace

TEST_CASE("WebSocket: a viewer that sends every 300 ms and never reads is closed at the write timeout",
          "[ws][limits]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.limits.ws_write_timeout = std::chrono::milliseconds(1500);
  config.limits.ws_send_buffer_bytes = 4096;
  TestServer server(config);
  std::string id;
  {
    HttpClient client(server.port());
    id = FinishedRunWithHistory(client);
  }
  WsClient viewer(server.port());
  viewer.UseSmallReceiveBuffer();
  REQUIRE(viewer.Connect("/api/runs/" + id + "/stream") == 101);
  const auto start = WsLimitClock::now();
  bool dropped = false;
  // Bounded: 1.5 s of write timeout plus a generous margin for a loaded machine.
  while (WsLimitClock::now() - start < std::chrono::seconds(8)) {
    try {
      viewer.Write(R"({"type":"pause"})", std::chrono::milliseconds(500));
    } catch (const std::exception&) {
      // The socket is gone (reset) or full: either way, look at the server's count.
    }
    if (server.server().open_connections() == 0) {
      dropped = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  CHECK(dropped);
  CHECK(WsLimitClock::now() - start < std::chrono::seconds(6));
  // The server still serves others.
  HttpClient after(server.port());
  CHECK(after.Get("/api/health").status == 200);
}

TEST_CASE("WebSocket: a fragmented client message over the limit closes with 1009",
          "[ws][limits]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.limits.ws_max_message_bytes = 1024;
  TestServer server(config);
  WsClient ws(server.port());
  REQUIRE(ws.Connect("/api/stream") == 101);
  try {
    ws.WriteFragmented(std::string(8192, 'x'), 256);
  } catch (const std::exception&) {
    // The server may fail the connection before the last fragment is written.
  }
  while (ws.Read(std::chrono::seconds(10))) {
  }
  CHECK(ws.raw_close_code() == 1009);
}
