// The job runner's limits (jobs/run_service.h, RunServiceOptions): live runs never starve batch
// runs, the wall-clock limit and the per-run row cap end runs `failed` with their reason, the
// pending live disturbances are bounded, and pacing survives any speed > 0. Real SQLite files,
// the registry's unicycle.straight.
#include <catch2/catch.hpp>

#include <chrono>
#include <future>
#include <thread>

#include "domain_test_support.h"
#include "run_service_test_support.h"
#include "server/jobs/active_run.h"
#include "server/jobs/run_service.h"

namespace {

using namespace rollout::server;
using rollout::test::OpenStore;
using rollout::test::TempDir;
using rollout::test::WaitFinished;
using rollout::test::WaitFor;
using LimitsClock = std::chrono::steady_clock;

std::unique_ptr<RunService> LimitsService(const std::shared_ptr<RunStore>& store,
                                          RunServiceOptions o = {}) {
  auto s = RunService::Create(store, o);
  if (!s.ok()) throw std::runtime_error(s.error().message);
  return std::move(*s);
}

rollout::server::SubmitRequest UnicycleRequest(double t_f, double output_dt, double duration = 0) {
  rollout::server::SubmitRequest r;
  r.scenario = "unicycle.straight";
  r.params["t_f"] = t_f;
  r.params["output_dt"] = output_dt;
  r.params["duration"] = duration;
  return r;
}

rollout::server::SubmitRequest LiveUnicycle(double speed) {
  rollout::server::SubmitRequest r = UnicycleRequest(4, 0);
  r.mode = rollout::server::RunMode::kLive;
  r.speed = speed;
  return r;
}

bool WaitRunStatusIs(RunService& service, const std::string& id, RunStatus status) {
  return WaitFor([&] {
    auto r = service.Get(id);
    return r.ok() && r->status == status;
  }, 20);
}

}  // namespace

TEST_CASE("jobs: two slow or paused live runs do not starve batch runs", "[jobs][limits]") {
  REQUIRE(rollout::core::FindScenario("unicycle.straight") != nullptr);
  TempDir dir;
  auto store = OpenStore(dir.file("starve.db"));
  RunServiceOptions o;
  o.workers = 2;  // as many batch workers as there are live runs below
  auto service = LimitsService(store, o);
  auto slow = service->Submit(LiveUnicycle(0.001));
  auto paused = service->Submit(LiveUnicycle(1));
  REQUIRE(slow.ok());
  REQUIRE(paused.ok());
  REQUIRE(service->Pause(paused->id).ok());
  REQUIRE(WaitRunStatusIs(*service, slow->id, RunStatus::kRunning));
  REQUIRE(WaitRunStatusIs(*service, paused->id, RunStatus::kRunning));
  // Both live runs hold a thread; two batch runs still start and finish at once.
  const auto t0 = LimitsClock::now();
  auto b1 = service->Submit(UnicycleRequest(4, 0));
  auto b2 = service->Submit(UnicycleRequest(4, 0));
  REQUIRE(b1.ok());
  REQUIRE(b2.ok());
  CHECK(WaitFinished(*service, b1->id, 20).status == RunStatus::kSucceeded);
  CHECK(WaitFinished(*service, b2->id, 20).status == RunStatus::kSucceeded);
  CHECK(std::chrono::duration<double>(LimitsClock::now() - t0).count() < 20);
  CHECK(service->Get(slow->id)->status == RunStatus::kRunning);
  CHECK(service->Get(paused->id)->status == RunStatus::kRunning);
  REQUIRE(service->Cancel(slow->id).ok());
  REQUIRE(service->Cancel(paused->id).ok());
  CHECK(WaitFinished(*service, slow->id).status == RunStatus::kCancelled);
  CHECK(WaitFinished(*service, paused->id).status == RunStatus::kCancelled);
}

TEST_CASE("jobs: a run stops at the wall-clock limit and keeps its rows", "[jobs][limits]") {
  REQUIRE(rollout::core::FindScenario("unicycle.straight") != nullptr);
  TempDir dir;
  auto store = OpenStore(dir.file("wall.db"));
  RunServiceOptions o;
  o.max_run_wall_s = 0.4;
  auto service = LimitsService(store, o);

  auto check_limited = [&](const std::string& id) {
    const auto t0 = LimitsClock::now();
    const RunRecord done = WaitFinished(*service, id, 20);
    CHECK(std::chrono::duration<double>(LimitsClock::now() - t0).count() < 5);
    CHECK(done.status == RunStatus::kFailed);
    CHECK(done.error->code == "limit");
    CHECK(done.error->message == "wall-clock limit of 0.4 s reached");
    CHECK(done.finished_ms - done.started_ms >= 390);  // not before the limit (1 ms clock)
    SampleRange all;
    all.max_values = std::int64_t{1} << 40;  // a long batch run keeps millions of rows
    auto rows = store->ReadSamples(id, all);
    REQUIRE(rows.ok());
    CHECK(rows->rows() == done.num_samples);
    return done;
  };
  SECTION("a paused live run") {
    auto paused = service->Submit(LiveUnicycle(1));
    REQUIRE(paused.ok());
    REQUIRE(service->Pause(paused->id).ok());
    check_limited(paused->id);
  }
  SECTION("a slow live run") {
    auto slow = service->Submit(LiveUnicycle(0.01));
    REQUIRE(slow.ok());
    const RunRecord done = check_limited(slow->id);
    CHECK(done.t < 0.1);  // 0.4 s of wall time at 0.01x is 4 ms of simulated time
  }
  SECTION("a long batch run") {
    // 10 000 s of simulated time at 2.5 ms, 4e6 rows (under the 5e6 cap): seconds of work
    // (1e6 rows took 0.28 s on SQLite).
    auto batch = service->Submit(UnicycleRequest(100, 0.0025, 1e4));
    REQUIRE(batch.ok());
    const RunRecord done = check_limited(batch->id);
    CHECK(done.num_samples > 0);
    CHECK(done.num_samples < 4'000'001);
  }
}

TEST_CASE("jobs: the per-run row cap refuses at submit with the cap and the field",
          "[jobs][limits]") {
  REQUIRE(rollout::core::FindScenario("unicycle.straight") != nullptr);
  TempDir dir;
  auto store = OpenStore(dir.file("cap.db"));
  RunServiceOptions o;
  o.max_run_rows = 1000;
  auto service = LimitsService(store, o);
  // 4.8 s / 1e-3 s + 1 = 4801 rows.
  auto refused = service->Submit(UnicycleRequest(4, 1e-3));
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().kind == ServiceError::Kind::kInvalid);
  REQUIRE(refused.error().errors.size() == 1);
  CHECK(refused.error().errors[0].pointer == "/params/output_dt");
  const std::string message = refused.error().errors[0].message;
  CHECK(message.find("4801 sample rows") != std::string::npos);
  CHECK(message.find("per-run cap of 1000 rows") != std::string::npos);
  CHECK(store->List({})->runs.empty());  // nothing stored
  // 4.8 s / 5e-3 s + 1 = 961 rows fit.
  auto fits = service->Submit(UnicycleRequest(4, 5e-3));
  REQUIRE(fits.ok());
  const RunRecord done = WaitFinished(*service, fits->id);
  CHECK(done.status == RunStatus::kSucceeded);
  CHECK(done.num_samples == 961);
}

TEST_CASE("jobs: a run that reaches the row cap ends failed with exactly the cap stored",
          "[jobs][limits]") {
  REQUIRE(rollout::core::FindScenario("unicycle.straight") != nullptr);
  TempDir dir;
  const std::string path = dir.file("cap_run.db");
  std::string id;
  {
    // Accepted under a larger cap and still queued when that server stopped (the only live
    // worker is busy with a slow run).
    auto store = OpenStore(path);
    RunServiceOptions o;
    o.live_workers = 1;
    auto service = LimitsService(store, o);
    auto busy = service->Submit(LiveUnicycle(0.01));
    REQUIRE(busy.ok());
    REQUIRE(WaitRunStatusIs(*service, busy->id, RunStatus::kRunning));
    rollout::server::SubmitRequest big = UnicycleRequest(4, 1e-3);  // 4801 rows
    big.mode = rollout::server::RunMode::kLive;
    big.speed = 1000;
    auto queued = service->Submit(big);
    REQUIRE(queued.ok());
    id = queued->id;
    service->Shutdown();
  }
  auto store = OpenStore(path);
  REQUIRE(store->Get(id)->status == RunStatus::kQueued);
  RunServiceOptions o;
  o.max_run_rows = 1000;
  o.batch_rows = 300;  // the cap falls inside a batch
  auto service = LimitsService(store, o);
  const RunRecord done = WaitFinished(*service, id);
  CHECK(done.status == RunStatus::kFailed);
  CHECK(done.error->code == "limit");
  CHECK(done.error->message == "row cap of 1000 rows reached");
  CHECK(done.num_samples == 1000);
  auto rows = store->ReadSamples(id, {});
  REQUIRE(rows.ok());
  REQUIRE(rows->rows() == 1000);
  CHECK(rows->indices.back() == 999);
  CHECK(done.t == rows->values[999 * static_cast<size_t>(rows->width)]);  // t of the last row
  CHECK(*store->IntegrityCheck() == "ok");
}

TEST_CASE("jobs: a disturb flood keeps the latest value per state", "[jobs][limits]") {
  RunRecord record;
  record.id = "r_flood";
  record.mode = rollout::server::RunMode::kLive;
  ActiveRun run(record, rollout::core::SimulationModel{});  // no model needed: nothing is simulated
  for (int i = 0; i < 100'000; ++i) {
    run.AddResets({{"x", static_cast<double>(i)}});
    if (i % 2 == 0) run.AddResets({{"y", -static_cast<double>(i)}, {"x", i + 0.5}});
  }
  CHECK(run.pending_resets() == 2);
  const auto taken = run.TakeResets(0.0);
  REQUIRE(taken.size() == 2);
  CHECK(taken[0] == std::pair<std::string, double>{"x", 99'999.0});
  CHECK(taken[1] == std::pair<std::string, double>{"y", -99'998.0});
  CHECK(run.pending_resets() == 0);
}

TEST_CASE("jobs: pacing at a speed of 1e-13 waits, and stops on cancel", "[jobs][limits]") {
  RunRecord record;
  record.id = "r_tiny_speed";
  record.mode = rollout::server::RunMode::kLive;
  record.speed = 1e-13;  // 1 ms of simulated time is due after 1e10 s: 1e19 ns > 2^63 ns
  ActiveRun run(record, rollout::core::SimulationModel{});  // no model needed: nothing is simulated
  run.Pace(0.0, {});  // anchors
  auto paced = std::async(std::launch::async, [&] { run.Pace(1e-3, {}); });
  CHECK(paced.wait_for(std::chrono::milliseconds(200)) == std::future_status::timeout);
  run.RequestCancel();
  CHECK(paced.wait_for(std::chrono::seconds(5)) == std::future_status::ready);
}
