// The stream hub fed by real runs of the job runner: late joiners and slow subscribers.
#include <catch2/catch.hpp>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>

#include "rollout/api/codec.h"
#include "domain_test_support.h"
#include "server/jobs/run_service.h"

namespace {

using namespace rollout::server;
using rollout::api::Json;
using rollout::test::FastScenario;
using rollout::test::MakeRequest;
using rollout::test::OpenStore;
using rollout::test::TempDir;
using rollout::test::WaitFor;

class Drain {
 public:
  explicit Drain(std::shared_ptr<Subscription> sub) : sub_(std::move(sub)) {
    sub_->SetNotify([this] {
      std::lock_guard lock(mutex_);
      woken_ = true;
      cv_.notify_one();
    });
    thread_ = std::thread([this] {
      for (;;) {
        while (Message m = sub_->TryPop()) messages.push_back(Json::parse(*m));
        if (sub_->finished()) return;
        std::unique_lock lock(mutex_);
        cv_.wait_for(lock, std::chrono::milliseconds(50), [&] { return woken_; });
        woken_ = false;
      }
    });
  }
  ~Drain() { Join(); }
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  std::vector<Json> messages;

 private:
  std::shared_ptr<Subscription> sub_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool woken_ = false;
  std::thread thread_;
};

// The rows of all frames messages, checked for order (no gap, no duplicate).
std::vector<Json> Rows(const std::vector<Json>& messages) {
  std::vector<Json> rows;
  for (const Json& m : messages) {
    if (m["type"] != "frames") continue;
    REQUIRE(m["first_index"].get<size_t>() == rows.size());
    for (const Json& r : m["rows"]) rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST_CASE("stream: a live run's viewers, early and late, see every stored sample once",
          "[stream]") {
  const std::string scenario = FastScenario();  // REQUIREs it to be registered
  TempDir dir;
  auto store = OpenStore(dir.file("live_stream.db"));
  auto service = RunService::Create(store).value();
  rollout::server::SubmitRequest req = MakeRequest(scenario, 1.0, /*dense=*/true);
  req.mode = rollout::server::RunMode::kLive;
  req.speed = 2;
  auto run = service->Submit(req);
  REQUIRE(run.ok());
  Drain early(*service->SubscribeRun(run->id));
  REQUIRE(WaitFor([&] { return service->Get(run->id)->t >= 0.25; }));
  Drain late(*service->SubscribeRun(run->id));
  REQUIRE(WaitFor([&] { return IsFinished(service->Get(run->id)->status); }, 60));
  early.Join();
  late.Join();
  Drain after(*service->SubscribeRun(run->id));
  after.Join();

  auto stored = store->ReadSamples(run->id, {});
  REQUIRE(stored.ok());
  REQUIRE(stored->rows() > 100);
  for (const auto* d : {&early, &late, &after}) {
    REQUIRE(d->messages.front()["type"] == "meta");
    CHECK(d->messages.front()["run"]["id"] == run->id);
    CHECK(d->messages.back()["type"] == "end");
    CHECK(d->messages.back()["status"] == "succeeded");
    const std::vector<Json> rows = Rows(d->messages);
    REQUIRE(static_cast<std::int64_t>(rows.size()) == stored->rows());
    const auto w = static_cast<size_t>(stored->width);
    for (size_t i = 0; i < rows.size(); i += 7) {
      for (size_t c = 0; c < w; ++c) {
        // Shortest round-trip text: the stream and /samples agree bit for bit.
        REQUIRE(rows[i][c].get<double>() == stored->values[i * w + c]);
      }
    }
  }
  bool saw_status = false;
  for (const Json& m : early.messages) saw_status = saw_status || m["type"] == "status";
  CHECK(saw_status);
}

TEST_CASE("stream: a stalled viewer of a real run is dropped and the run and others go on",
          "[stream]") {
  const std::string scenario = FastScenario();  // REQUIREs it to be registered
  TempDir dir;
  auto store = OpenStore(dir.file("stalled.db"));
  RunServiceOptions o;
  o.hub.subscriber_capacity = 16;  // ~0.25 s of 60 Hz frames: the stalled one overflows soon
  auto service = RunService::Create(store, o).value();
  rollout::server::SubmitRequest req = MakeRequest(scenario, 1.0, /*dense=*/true);
  req.mode = rollout::server::RunMode::kLive;
  req.speed = 1;
  auto run = service->Submit(req);
  REQUIRE(run.ok());
  auto stalled = *service->SubscribeRun(run->id);
  Drain healthy(*service->SubscribeRun(run->id));
  REQUIRE(WaitFor([&] { return IsFinished(service->Get(run->id)->status); }, 60));
  healthy.Join();
  const RunRecord done = *service->Get(run->id);
  CHECK(done.status == RunStatus::kSucceeded);
  CHECK(stalled->drop_reason() == DropReason::kQueueFull);
  Message last = stalled->TryPop();
  REQUIRE(last);
  CHECK(Json::parse(*last)["type"] == "dropped");
  CHECK(Rows(healthy.messages).size() == static_cast<size_t>(done.num_samples));
  // The simulation never waited for the stalled viewer: a 1 s run at 1x takes 1 s of wall
  // time, plus scheduling slack on a shared machine.
  const double wall_s = static_cast<double>(done.finished_ms - done.started_ms) / 1e3;
  CHECK(wall_s >= 0.99 - 0.02);
  CHECK(wall_s < 1.5);
}

TEST_CASE("stream: /api/stream announces every status change", "[stream]") {
  const std::string scenario = FastScenario();  // REQUIREs it to be registered
  TempDir dir;
  auto store = OpenStore(dir.file("lifecycle.db"));
  auto service = RunService::Create(store).value();
  auto sub = *service->SubscribeLifecycle();
  auto run = service->Submit(MakeRequest(scenario, 0.5));
  REQUIRE(run.ok());
  REQUIRE(WaitFor([&] { return IsFinished(service->Get(run->id)->status); }, 60));
  REQUIRE(service->Delete(run->id).ok());
  std::vector<std::string> seen;
  while (Message m = sub->TryPop()) {
    const Json j = Json::parse(*m);
    seen.push_back(j["type"] == "run" ? j["run"]["status"].get<std::string>() : "deleted");
  }
  CHECK(seen == std::vector<std::string>{"queued", "running", "succeeded", "deleted"});
}
