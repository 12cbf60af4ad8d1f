// Viewer slots and the end of a stream (stream/stream_hub.h, stream/subscription.h): a closed
// viewer frees its slot at once whatever the run's state, and a subscription to a finished run
// says it is finished once its last message was popped.
#include <catch2/catch.hpp>

#include "rollout/api/codec.h"
#include "domain_test_support.h"
#include "synthetic_run.h"
#include "http_client.h"
#include "server/stream/stream_hub.h"
#include "test_server.h"

namespace {

using namespace rollout::server;
using rollout::api::Json;
using rollout::test::SyntheticRunRecord;
using rollout::test::OpenStore;
using rollout::test::TempDir;

}  // namespace

TEST_CASE("stream: closed viewers of a run that publishes nothing free their slots at once",
          "[stream]") {
  TempDir dir;
  auto store = OpenStore(dir.file("viewers.db"));
  StreamHubOptions options;
  options.max_subscribers_per_run = 4;
  StreamHub hub(store, options);
  // A queued (or paused) run: open, and nothing is ever broadcast to it.
  RunRecord run = SyntheticRunRecord("r_quiet", "test.viewers");
  hub.OpenRun(run);
  REQUIRE(store->Insert(run).ok());
  std::vector<std::shared_ptr<Subscription>> kept;
  for (int i = 0; i < 3; ++i) kept.push_back(*hub.SubscribeRun("r_quiet"));
  // 100 connect / close cycles through the one free slot (16 x more than the bound).
  for (int cycle = 0; cycle < 100; ++cycle) {
    auto sub = hub.SubscribeRun("r_quiet");
    REQUIRE(sub.ok());
    CHECK(hub.subscriber_count("r_quiet") == 4);
    (*sub)->Close();
    REQUIRE(hub.subscriber_count("r_quiet") == 3);
  }
  // The bound itself still holds.
  auto fifth = hub.SubscribeRun("r_quiet");
  REQUIRE(fifth.ok());
  auto refused = hub.SubscribeRun("r_quiet");
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().kind == ServiceError::Kind::kUnavailable);
  // Closing after the run ended (its channel is gone) is harmless.
  RunRecord final_run = run;
  final_run.status = RunStatus::kCancelled;
  REQUIRE(store->Update(final_run).ok());
  hub.CloseRun(final_run);
  for (auto& s : kept) s->Close();
  (*fifth)->Close();
  CHECK(hub.open_runs() == 0);
}

TEST_CASE("stream: a subscription to a finished run is finished once drained", "[stream]") {
  TempDir dir;
  auto store = OpenStore(dir.file("finished.db"));
  StreamHubOptions options;
  options.history_rows = 7;
  StreamHub hub(store, options);
  RunRecord run = SyntheticRunRecord("r_done", "test.viewers");
  REQUIRE(store->Insert(run).ok());
  SampleBatch batch;
  batch.run_id = run.id;
  batch.width = 2;
  for (int i = 0; i < 20; ++i) {
    batch.values.push_back(0.01 * i);
    batch.values.push_back(i);
  }
  batch.events.push_back({0.05, "reversal", "", {}});
  REQUIRE(store->AppendBatch(batch).ok());
  RunRecord final_run = *store->Get(run.id);
  final_run.status = RunStatus::kSucceeded;
  REQUIRE(store->Update(final_run).ok());

  auto sub = hub.SubscribeRun(run.id);
  REQUIRE(sub.ok());
  CHECK_FALSE((*sub)->finished());
  std::vector<std::string> types;
  std::int64_t rows = 0;
  while (Message m = (*sub)->TryPop()) {
    const Json j = Json::parse(*m);
    types.push_back(j.at("type"));
    if (types.back() == "frames") rows += static_cast<std::int64_t>(j.at("rows").size());
    REQUIRE(types.size() < 100);
  }
  // meta, 3 frames messages (7 + 7 + 6 rows), the event, end: then nothing, and finished.
  REQUIRE(types.size() == 6);
  CHECK(types.front() == "meta");
  CHECK(types[4] == "event");
  CHECK(types.back() == "end");
  CHECK(rows == 20);
  CHECK((*sub)->finished());
  CHECK((*sub)->TryPop() == nullptr);
  CHECK((*sub)->drop_reason() == DropReason::kNone);
}

TEST_CASE("stream: 100 viewers come and go on a paused live run, the next one is admitted",
          "[stream][ws]") {
  TempDir dir;
  auto config = rollout::testing::TestConfig(dir);
  config.max_subscribers_per_run = 8;
  rollout::testing::TestServer server(config);
  rollout::testing::HttpClient client(server.port());
  auto submitted = client.Post("/api/runs", R"({"scenario":"unicycle.straight","mode":"live",
                                                "speed":1,"params":{"t_f":4}})");
  REQUIRE(submitted.status == 202);
  const std::string id = submitted.json().at("id");
  const std::string stream = "/api/runs/" + id + "/stream";
  {
    rollout::testing::WsClient ws(server.port());
    REQUIRE(ws.Connect(stream) == 101);
    ws.Write(R"({"type":"pause"})");
    bool paused = false;
    for (int i = 0; i < 200 && !paused; ++i) {
      auto m = ws.ReadJson();
      REQUIRE(m.has_value());
      paused = m->at("type") == "ack" && m->at("paused") == true;
    }
    REQUIRE(paused);
  }
  for (int cycle = 0; cycle < 100; ++cycle) {
    rollout::testing::WsClient ws(server.port());
    REQUIRE(ws.Connect(stream) == 101);
    REQUIRE(ws.ReadJson().value().at("type") == "meta");
    ws.Close();
  }
  // The run is still paused and can be resumed by a new viewer.
  rollout::testing::WsClient ws(server.port());
  REQUIRE(ws.Connect(stream) == 101);
  ws.Write(R"({"type":"resume"})");
  bool resumed = false;
  for (int i = 0; i < 200 && !resumed; ++i) {
    auto m = ws.ReadJson();
    REQUIRE(m.has_value());
    resumed = m->at("type") == "ack" && m->at("paused") == false;
  }
  CHECK(resumed);
  CHECK(client.Post("/api/runs/" + id + "/cancel", "").status < 300);
}
