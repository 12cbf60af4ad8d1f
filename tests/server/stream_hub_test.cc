// The stream hub: bounded subscriber queues, history replay for late joiners (API.md WebSocket).
#include <catch2/catch.hpp>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <set>
#include <thread>

#include "rollout/api/codec.h"
#include "domain_test_support.h"
#include "synthetic_run.h"
#include "server/stream/stream_hub.h"

namespace {

using namespace rollout::server;
using rollout::api::Json;
using rollout::test::SyntheticRunRecord;
using rollout::test::OpenStore;
using rollout::test::TempDir;

Json Parse(const Message& m) { return Json::parse(*m); }

// Drains a subscription on its own thread, as a WebSocket session would (notify -> wake).
class Consumer {
 public:
  explicit Consumer(std::shared_ptr<Subscription> sub) : sub_(std::move(sub)) {
    sub_->SetNotify([this] {
      std::lock_guard lock(mutex_);
      woken_ = true;
      cv_.notify_one();
    });
    thread_ = std::thread([this] { Loop(); });
  }
  ~Consumer() { Join(); }
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  std::vector<Json> messages;

 private:
  void Loop() {
    for (;;) {
      while (Message m = sub_->TryPop()) messages.push_back(Parse(m));
      if (sub_->finished()) return;
      std::unique_lock lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(50), [&] { return woken_; });
      woken_ = false;
    }
  }
  std::shared_ptr<Subscription> sub_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool woken_ = false;
  std::thread thread_;
};

// Row i of the synthetic run: [t, x] = [0.01 i, i^2 / 7].
double X(std::int64_t i) { return static_cast<double>(i * i) / 7.0; }

// Checks that `messages` is meta, then frames covering rows 0..n-1 exactly once in order (with
// the expected values), with events and statuses interleaved, then `end`.
void CheckStream(const std::vector<Json>& messages, std::int64_t n, std::int64_t n_events) {
  REQUIRE(!messages.empty());
  CHECK(messages.front()["type"] == "meta");
  CHECK(messages.front()["channels"].size() == 2);
  CHECK(messages.back()["type"] == "end");
  std::int64_t next = 0;
  std::set<std::int64_t> events;
  for (const Json& m : messages) {
    if (m["type"] == "frames") {
      REQUIRE(m["first_index"].get<std::int64_t>() == next);  // no gap, no duplicate
      for (const Json& row : m["rows"]) {
        REQUIRE(row[1].get<double>() == X(next));  // bit-exact through the text
        ++next;
      }
    } else if (m["type"] == "event") {
      CHECK(events.insert(m["index"].get<std::int64_t>()).second);
    }
  }
  CHECK(next == n);
  CHECK(static_cast<std::int64_t>(events.size()) == n_events);
}

}  // namespace

TEST_CASE("stream: a subscriber that does not keep up is dropped and told", "[stream]") {
  Subscription sub(4);
  int notified = 0;
  sub.SetNotify([&] { ++notified; });
  for (int i = 0; i < 4; ++i) CHECK(sub.Push(std::make_shared<const std::string>("m")));
  CHECK(notified == 1);  // empty -> non-empty only
  CHECK(sub.drop_reason() == DropReason::kNone);
  CHECK_FALSE(sub.Push(std::make_shared<const std::string>("one too many")));
  CHECK(sub.drop_reason() == DropReason::kQueueFull);
  CHECK(notified == 2);
  Message last = sub.TryPop();
  REQUIRE(last);
  CHECK(Parse(last)["type"] == "dropped");
  CHECK(!sub.TryPop());
  CHECK(sub.finished());
  CHECK_FALSE(sub.Push(std::make_shared<const std::string>("late")));  // closed for good
}

TEST_CASE("stream: late joiners get the stored history, then live frames, no gap", "[stream]") {
  TempDir dir;
  auto store = OpenStore(dir.file("hub.db"));
  StreamHubOptions options;
  options.history_rows = 37;  // several history messages, not aligned with the batches
  options.subscriber_capacity = 100000;
  StreamHub hub(store, options);
  RunRecord run = SyntheticRunRecord("r_live", "test.synthetic");
  hub.OpenRun(run);
  REQUIRE(store->Insert(run).ok());

  constexpr std::int64_t kBatches = 200, kRows = 10;
  std::vector<std::unique_ptr<Consumer>> consumers;
  consumers.push_back(std::make_unique<Consumer>(*hub.SubscribeRun("r_live")));  // before start
  std::atomic<std::int64_t> published{0};
  std::thread publisher([&] {
    std::int64_t n_events = 0;
    for (std::int64_t b = 0; b < kBatches; ++b) {
      SampleBatch batch;
      batch.run_id = "r_live";
      batch.first_index = b * kRows;
      batch.width = 2;
      for (std::int64_t i = b * kRows; i < (b + 1) * kRows; ++i) {
        batch.values.push_back(0.01 * static_cast<double>(i));
        batch.values.push_back(X(i));
      }
      if (b % 50 == 0) batch.events.push_back({0.01 * static_cast<double>(b * kRows), "reversal", "", {}});
      REQUIRE(store->AppendBatch(batch).ok());  // stored first, then published
      hub.PublishBatch("r_live", batch.first_index, 2, batch.values.data(), kRows, n_events,
                       batch.events);
      n_events += static_cast<std::int64_t>(batch.events.size());
      if (b % 20 == 0) {
        LiveState s;
        s.status = RunStatus::kRunning;
        s.t = 0.01 * static_cast<double>(b * kRows);
        hub.PublishStatus("r_live", s);
      }
      published = b + 1;
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
  });
  // Joiners at different moments of the run.
  for (std::int64_t at : {1, 37, 100, 150, 199}) {
    REQUIRE(rollout::test::WaitFor([&] { return published >= at; }));
    consumers.push_back(std::make_unique<Consumer>(*hub.SubscribeRun("r_live")));
  }
  publisher.join();
  RunRecord final_run = *store->Get("r_live");
  final_run.status = RunStatus::kSucceeded;
  final_run.summary = rollout::core::Summary{{"final_error", 0.0}};
  REQUIRE(store->Update(final_run).ok());
  hub.CloseRun(final_run);
  CHECK(hub.open_runs() == 0);

  for (auto& c : consumers) {
    c->Join();
    CheckStream(c->messages, kBatches * kRows, 4);
    CHECK(c->messages.back()["status"] == "succeeded");
  }
  // After the end: a viewer of the finished run gets everything from the store.
  Consumer after(*hub.SubscribeRun("r_live"));
  after.Join();
  CheckStream(after.messages, kBatches * kRows, 4);
  CHECK(after.messages.back()["summary"]["final_error"] == 0.0);

  auto missing = hub.SubscribeRun("r_missing");
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().kind == ServiceError::Kind::kNotFound);
}

TEST_CASE("stream: a stalled subscriber is dropped, the others get everything", "[stream]") {
  TempDir dir;
  auto store = OpenStore(dir.file("stall.db"));
  StreamHubOptions options;
  options.subscriber_capacity = 100;
  StreamHub hub(store, options);
  RunRecord run = SyntheticRunRecord("r_s", "test.synthetic");
  hub.OpenRun(run);
  REQUIRE(store->Insert(run).ok());
  auto stalled = *hub.SubscribeRun("r_s");  // never popped
  Consumer healthy(*hub.SubscribeRun("r_s"));
  constexpr std::int64_t kBatches = 300;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t b = 0; b < kBatches; ++b) {
    const double row[2] = {0.01 * static_cast<double>(b), X(b)};
    REQUIRE(store->AppendBatch({"r_s", b, 2, {row[0], row[1]}, {}, row[0], 0.0, std::nullopt}).ok());
    hub.PublishBatch("r_s", b, 2, row, 1, 0, {});
    // Pace the publisher so that a healthy consumer has 100 ms of slack (100 messages at 1 ms)
    // even on a loaded machine.
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double publish_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RunRecord final_run = *store->Get("r_s");
  final_run.status = RunStatus::kSucceeded;
  hub.CloseRun(final_run);
  healthy.Join();
  CheckStream(healthy.messages, kBatches, 0);
  CHECK(stalled->drop_reason() == DropReason::kQueueFull);
  CHECK(Parse(stalled->TryPop())["type"] == "dropped");  // its only message, then closed
  CHECK(!stalled->TryPop());
  CHECK(stalled->finished());
  // The publisher never waited: 300 publishes with 1 ms sleeps take ~0.3 s plus the store
  // writes; a publisher blocked by the stalled queue would never have finished.
  CHECK(publish_s < 5.0);
}
