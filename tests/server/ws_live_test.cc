// A live run steered over its WebSocket: pause stops simulated time, resume restarts it, pace
// changes its rate, disturb shows in the samples (and as an event), cancel keeps the partial
// samples; the streamed rows equal the stored ones throughout.
#include <catch2/catch.hpp>

#include <cmath>

#include "http_client.h"
#include "stream_reader.h"
#include "test_server.h"

using namespace rollout::testing;
using Clock = std::chrono::steady_clock;

namespace {

// Accumulates a live stream while the test steers it.
struct LiveLog {
  StreamLog log;
  std::vector<nlohmann::json> acks;
  double last_t() const { return log.rows.empty() ? 0.0 : log.rows.back()[0]; }

  void Take(const nlohmann::json& msg) {
    const std::string type = msg.at("type");
    if (type == "meta") log.meta = msg;
    if (type == "frames") {
      if (msg.at("first_index").get<size_t>() != log.rows.size()) log.contiguous = false;
      for (const auto& row : msg.at("rows")) log.rows.push_back(RowOf(row));
    }
    if (type == "event") log.events.push_back(msg);
    if (type == "end") log.end = msg;
    if (type == "ack" || type == "error") acks.push_back(msg);
  }
  // Reads for `duration` of wall time.
  void ReadFor(WsClient& ws, std::chrono::milliseconds duration) {
    const auto until = Clock::now() + duration;
    std::string text;
    while (Clock::now() < until && !ws.closed()) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
      if (ws.TryRead(std::max(left, std::chrono::milliseconds(1)), text)) {
        Take(nlohmann::json::parse(text));
      }
    }
  }
  // Reads until an ack (or error) for the command just sent.
  nlohmann::json Command(WsClient& ws, const std::string& text) {
    const size_t before = acks.size();
    ws.Write(text);
    const auto until = Clock::now() + std::chrono::seconds(20);
    std::string msg;
    while (acks.size() == before && Clock::now() < until && !ws.closed()) {
      if (ws.TryRead(std::chrono::milliseconds(100), msg)) Take(nlohmann::json::parse(msg));
    }
    REQUIRE(acks.size() > before);
    return acks.back();
  }
  // Simulated seconds per wall second over `duration`.
  double MeasureRate(WsClient& ws, std::chrono::milliseconds duration) {
    ReadFor(ws, std::chrono::milliseconds(150));  // let the new pace settle
    const double t0 = last_t();
    const auto w0 = Clock::now();
    ReadFor(ws, duration);
    return (last_t() - t0) / std::chrono::duration<double>(Clock::now() - w0).count();
  }
};

size_t ChannelIndex(const nlohmann::json& meta, const std::string& name) {
  const auto& channels = meta.at("channels");
  for (size_t i = 0; i < channels.size(); ++i) {
    if (channels[i].at("name") == name) return i;
  }
  FAIL("no channel " << name);
  return 0;
}

}  // namespace

TEST_CASE("live run: pause, resume, pace, disturb and cancel take effect", "[ws][live]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  auto submitted = client.Post("/api/runs", R"({"scenario":"ball_plate.position","mode":"live",
                                                "speed":1,"duration":60})");
  REQUIRE(submitted.status == 202);
  const std::string id = submitted.json().at("id");
  WsClient ws(server.port());
  REQUIRE(ws.Connect("/api/runs/" + id + "/stream") == 101);
  LiveLog live;
  // Let it run ~0.5 s of simulated time.
  for (int i = 0; i < 100 && live.last_t() < 0.5; ++i) live.ReadFor(ws, std::chrono::milliseconds(50));
  REQUIRE(live.last_t() >= 0.5);

  SECTION("pause stops simulated time; resume and pace restart it at the new rate") {
    auto ack = live.Command(ws, R"({"type":"pause"})");
    CHECK(ack.at("type") == "ack");
    CHECK(ack.at("paused") == true);
    live.ReadFor(ws, std::chrono::milliseconds(200));  // batches simulated before the pause
    const double t_paused = live.last_t();
    live.ReadFor(ws, std::chrono::milliseconds(600));
    CHECK(live.last_t() == t_paused);
    CHECK(client.Get("/api/runs/" + id).json().at("status") == "running");

    ack = live.Command(ws, R"({"type":"resume"})");
    CHECK(ack.at("paused") == false);
    const double rate1 = live.MeasureRate(ws, std::chrono::milliseconds(800));
    // Paced at 1 simulated s per wall s; generous bounds for a loaded machine.
    CHECK(rate1 > 0.5);
    CHECK(rate1 < 1.5);
    ack = live.Command(ws, R"({"type":"pace","speed":4})");
    CHECK(ack.at("speed") == 4.0);
    const double rate4 = live.MeasureRate(ws, std::chrono::milliseconds(800));
    CHECK(rate4 > 2.0 * rate1);  // 4x nominally
    CHECK(client.Get("/api/runs/" + id).json().at("speed") == 4.0);
  }

  SECTION("a disturbance shows in the samples and as an event") {
    const size_t xb = ChannelIndex(live.log.meta, "xb");
    const double target = live.log.rows.back()[xb] + 0.5;  // a 0.5 m jump of the ball
    auto ack = live.Command(ws, nlohmann::json{{"type", "disturb"}, {"set", {{"xb", target}}}}.dump());
    CHECK(ack.at("type") == "ack");
    live.ReadFor(ws, std::chrono::milliseconds(500));
    REQUIRE(!live.log.events.empty());
    const auto& ev = live.log.events.back().at("event");
    CHECK(ev.at("type") == "disturbance");
    const double t_d = ev.at("t");
    // The first sample at or after the disturbance is near the new value; the last one before
    // it is near the old one. Within one 10 ms output step the ball moves by far less than the
    // 0.5 m jump: its speed is half the plate's relative motion, a few m/s at most here (the
    // undisturbed run peaks at 1.6 m/s), i.e. < 0.05 m per step.
    // (A sample exactly at t_d may be either side of the reset, so it is not used.)
    size_t after = 0;
    while (after < live.log.rows.size() && live.log.rows[after][0] <= t_d) ++after;
    size_t before = after;
    while (before > 0 && live.log.rows[before - 1][0] >= t_d) --before;
    REQUIRE(before > 0);
    REQUIRE(after < live.log.rows.size());
    CHECK(std::abs(live.log.rows[after][xb] - target) < 0.05);
    CHECK(std::abs(live.log.rows[before - 1][xb] - target) > 0.4);
    const size_t k = after;
    // The stored samples agree.
    auto stored = RowsOf(client.Get("/api/runs/" + id + "/samples").json());
    REQUIRE(stored.size() > k);
    CHECK(stored[k] == live.log.rows[k]);
  }

  // Cancel: the stream ends cancelled and the partial samples are kept, equal to the stream.
  auto ack = live.Command(ws, R"({"type":"cancel"})");
  CHECK(ack.at("type") == "ack");
  for (int i = 0; i < 100 && !live.log.end.is_object(); ++i) {
    live.ReadFor(ws, std::chrono::milliseconds(100));
  }
  REQUIRE(live.log.end.is_object());
  CHECK(live.log.end.at("status") == "cancelled");
  CHECK(live.log.contiguous);
  auto run = client.Get("/api/runs/" + id).json();
  CHECK(run.at("status") == "cancelled");
  CHECK(run.at("t").get<double>() < 60.0);
  CHECK(run.at("samples").get<size_t>() == live.log.rows.size());
  CHECK(RowsOf(client.Get("/api/runs/" + id + "/samples").json()) == live.log.rows);
}

TEST_CASE("cancel over REST keeps the partial samples of a running run", "[http][live]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  auto submitted = client.Post(
      "/api/runs", R"({"scenario":"ball_plate.position","mode":"live","speed":2,"duration":60})");
  REQUIRE(submitted.status == 202);
  const std::string id = submitted.json().at("id");
  for (int i = 0; i < 200; ++i) {
    if (client.Get("/api/runs/" + id).json().at("samples").get<int>() > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  auto cancel = client.Post("/api/runs/" + id + "/cancel", "");
  CHECK((cancel.status == 202 || cancel.status == 200));
  const auto run = WaitFinished(client, id);
  CHECK(run.at("status") == "cancelled");
  CHECK(run.at("samples").get<int>() > 0);
  CHECK(RowsOf(client.Get("/api/runs/" + id + "/samples").json()).size() ==
        run.at("samples").get<size_t>());
  // Cancelling again is a conflict; deleting works.
  CHECK(client.Post("/api/runs/" + id + "/cancel", "").status == 409);
  CHECK(client.Delete("/api/runs/" + id).status == 204);
}
