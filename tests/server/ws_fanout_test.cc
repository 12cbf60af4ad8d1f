// Fan-out under load: 50 concurrent runs with several subscribers each all complete with every
// frame delivered exactly once, in order; a subscriber that never reads is dropped without
// stalling the run or the other subscribers.
#include <catch2/catch.hpp>

#include <atomic>
#include <thread>

#include "http_client.h"
#include "stream_reader.h"
#include "test_server.h"

using namespace rollout::testing;

TEST_CASE("50 concurrent runs x 3 subscribers: every run completes, no frame lost", "[ws][load]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.io_threads = 2;
  config.workers = 2;
  TestServer server(config);
  HttpClient client(server.port());
  constexpr int kRuns = 50;
  constexpr int kSubscribers = 3;
  std::vector<std::string> ids;
  for (int i = 0; i < kRuns; ++i) {
    // Alternate systems so the fan-out carries different layouts.
    const char* body = i % 2 ? R"({"scenario":"ball_plate.position","duration":1})"
                             : R"({"scenario":"arm3.no_subtask","duration":1})";
    auto r = client.Post("/api/runs", body);
    REQUIRE(r.status == 202);
    ids.push_back(r.json().at("id"));
  }
  std::vector<StreamLog> logs(kRuns * kSubscribers);
  std::vector<int> connect_status(kRuns * kSubscribers, 0);
  std::vector<std::string> failures(kRuns * kSubscribers);  // exceptions inside the threads
  std::vector<std::thread> threads;
  for (int i = 0; i < kRuns * kSubscribers; ++i) {
    threads.emplace_back([&, i] {
      WsClient ws(server.port());
      connect_status[i] = static_cast<int>(ws.Connect("/api/runs/" + ids[i / kSubscribers] + "/stream"));
      if (connect_status[i] != 101) return;
      // Catch assertions are not thread-safe: collect here, check on the main thread.
      StreamLog log;
      bool first = true;
      std::string last_type;
      try {
        while (auto msg = ws.ReadJson(std::chrono::seconds(60))) {
          const std::string type = msg->at("type");
          last_type = type;
          if (first && type != "meta") log.contiguous = false;
          first = false;
          if (type == "meta") log.meta = *msg;
          if (type == "frames") {
            if (msg->at("first_index").get<size_t>() != log.rows.size()) log.contiguous = false;
            for (const auto& row : msg->at("rows")) log.rows.push_back(RowOf(row));
          }
          if (type == "end") log.end = *msg;
          if (type == "dropped") log.dropped = true;
        }
      } catch (const std::exception& e) {
        failures[i] = std::string(e.what()) + " after " + std::to_string(log.rows.size()) +
                      " rows, last message " + last_type;
      }
      log.close_code = ws.raw_close_code();
      logs[i] = std::move(log);
    });
  }
  for (auto& t : threads) t.join();
  HttpClient after(server.port());  // the first connection may have idled out meanwhile
  for (int r = 0; r < kRuns; ++r) {
    INFO("run " << ids[r]);
    const auto run = after.Get("/api/runs/" + ids[r]).json();
    CHECK(run.at("status") == "succeeded");
    const auto stored = RowsOf(after.Get("/api/runs/" + ids[r] + "/samples").json());
    CHECK(stored.size() == run.at("samples").get<size_t>());
    for (int s = 0; s < kSubscribers; ++s) {
      const StreamLog& log = logs[r * kSubscribers + s];
      INFO("subscriber " << s);
      REQUIRE(connect_status[r * kSubscribers + s] == 101);
      CHECK(failures[r * kSubscribers + s] == "");
      CHECK(log.contiguous);
      CHECK(!log.dropped);
      REQUIRE(log.end.is_object());
      CHECK(log.end.at("status") == "succeeded");
      CHECK(log.close_code == 1000);
      CHECK(log.rows == stored);
    }
  }
}

TEST_CASE("a subscriber that never reads is dropped and the others are unaffected", "[ws][load]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.subscriber_queue = 16;               // small bound for the test
  config.limits.ws_send_buffer_bytes = 4096;  // and little kernel buffering in front of it
  config.limits.ws_drop_grace = std::chrono::milliseconds(200);
  TestServer server(config);
  HttpClient client(server.port());
  // A live run: ~4 s of frames at the live publish rate, which healthy readers easily follow.
  auto r = client.Post("/api/runs",
                       R"({"scenario":"ball_plate.position","mode":"live","speed":1,"duration":4})");
  REQUIRE(r.status == 202);
  const std::string id = r.json().at("id");

  WsClient stalled(server.port());
  stalled.UseSmallReceiveBuffer();
  REQUIRE(stalled.Connect("/api/runs/" + id + "/stream") == 101);

  constexpr int kHealthy = 3;
  std::vector<StreamLog> logs(kHealthy);
  std::vector<std::thread> threads;
  for (int i = 0; i < kHealthy; ++i) {
    threads.emplace_back([&, i] {
      WsClient ws(server.port());
      if (ws.Connect("/api/runs/" + id + "/stream") != 101) return;
      StreamLog log;
      while (auto msg = ws.ReadJson(std::chrono::seconds(60))) {
        const std::string type = msg->at("type");
        if (type == "frames") {
          if (msg->at("first_index").get<size_t>() != log.rows.size()) log.contiguous = false;
          for (const auto& row : msg->at("rows")) log.rows.push_back(RowOf(row));
        }
        if (type == "end") log.end = *msg;
        if (type == "dropped") log.dropped = true;
      }
      log.close_code = ws.raw_close_code();
      logs[i] = std::move(log);
    });
  }
  for (auto& t : threads) t.join();

  const auto run = WaitFinished(client, id);
  CHECK(run.at("status") == "succeeded");
  const auto stored = RowsOf(client.Get("/api/runs/" + id + "/samples").json());
  for (int i = 0; i < kHealthy; ++i) {
    INFO("healthy subscriber " << i);
    CHECK(!logs[i].dropped);
    CHECK(logs[i].contiguous);
    REQUIRE(logs[i].end.is_object());
    CHECK(logs[i].end.at("status") == "succeeded");
    CHECK(logs[i].rows == stored);
  }
  // The stalled one now reads what reached its socket: it never got to the end of the run; it
  // was told it was dropped (if that message fit) and closed.
  bool got_end = false;
  size_t stalled_rows = 0;
  try {
    while (auto msg = stalled.ReadJson(std::chrono::seconds(10))) {
      if (msg->at("type") == "end") got_end = true;
      if (msg->at("type") == "frames") stalled_rows += msg->at("rows").size();
    }
  } catch (const std::exception&) {
    // A reset connection: also closed.
  }
  CHECK(!got_end);
  CHECK(stalled_rows < stored.size());
  CHECK(server.server().service().hub().subscriber_count(id) == 0);
}
