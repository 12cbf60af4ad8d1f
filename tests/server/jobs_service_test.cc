// The job runner behind RunService: lifecycle, bounded queue, cancellation, live pacing, pause,
// disturbances, recovery, all against a real SQLite file and the registry's scenarios.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <thread>

#include "rollout/api/codec.h"
#include "domain_test_support.h"
#include "run_service_test_support.h"
#include "recording_sink.h"
#include "server/handlers/run_requests.h"
#include "server/jobs/run_service.h"
#include "server/handlers/samples_format.h"

namespace {

using namespace rollout::server;
using namespace rollout::server::handlers;
using rollout::api::Json;
using rollout::test::FastScenario;
using rollout::test::MakeRequest;
using rollout::test::OpenStore;
using rollout::test::TempDir;
using rollout::test::WaitFinished;
using rollout::test::WaitFor;
using rollout::test::SendLiveCommand;
using Clock = std::chrono::steady_clock;

bool WaitRunningAt(RunService& service, const std::string& id, double t) {
  return WaitFor([&] {
    auto r = service.Get(id);
    return r.ok() && r->status == RunStatus::kRunning && r->t >= t;
  });
}

// The samples a direct core::Simulate of the run's stored request produces.
rollout::test::RecordingSink SimulateDirectly(const RunRecord& run) {
  const rollout::core::Scenario* scenario = rollout::core::FindScenario(run.scenario);
  REQUIRE(scenario != nullptr);
  auto model = rollout::core::BuildScenario(run.scenario, run.params.values());
  REQUIRE(model.ok());
  rollout::test::RecordingSink sink;
  rollout::core::Simulate(*model, sink);
  return sink;
}

// FastScenario REQUIREs the scenario to be registered.
#define REQUIRE_SCENARIO(id) const std::string id = FastScenario()

}  // namespace

TEST_CASE("jobs: a submitted run succeeds and stores exactly what Simulate produces", "[jobs]") {
  REQUIRE_SCENARIO(scenario);
  TempDir dir;
  auto store = OpenStore(dir.file("jobs.db"));
  auto service = rollout::test::MakeRunService(store);
  auto submitted = service->Submit(MakeRequest(scenario, 1.0));
  REQUIRE(submitted.ok());
  CHECK(submitted->status == RunStatus::kQueued);
  CHECK(submitted->id.rfind("r_", 0) == 0);
  CHECK(store->Get(submitted->id).ok());  // stored before it is queued

  const RunRecord done = WaitFinished(*service, submitted->id);
  REQUIRE(done.status == RunStatus::kSucceeded);
  CHECK(done.started_ms >= done.created_ms);
  CHECK(done.finished_ms >= done.started_ms);
  CHECK(done.progress == Approx(1.0).margin(0.02));  // the last sample is within one output_dt
  REQUIRE(done.end.has_value());
  CHECK(done.end->reason == rollout::core::EndReason::kReachedEnd);
  CHECK(done.summary.has_value());

  const rollout::test::RecordingSink direct = SimulateDirectly(done);
  auto rows = store->ReadSamples(done.id, {});
  REQUIRE(rows.ok());
  REQUIRE(rows->rows() == static_cast<std::int64_t>(direct.rows.size()));
  REQUIRE(rows->width == static_cast<int>(direct.rows.front().size()));
  for (size_t i = 0; i < direct.rows.size(); ++i) {
    // Determinism (STYLE.md 5): the same request gives the same samples, bit for bit.
    REQUIRE(std::memcmp(rows->values.data() + i * static_cast<size_t>(rows->width),
                        direct.rows[i].data(), direct.rows[i].size() * sizeof(double)) == 0);
  }
  auto events = service->Events(done.id);
  REQUIRE(events.ok());
  REQUIRE(events->size() == direct.events.size());
  for (size_t i = 0; i < events->size(); ++i) {
    CHECK((*events)[i].t == direct.events[i].t);
    CHECK((*events)[i].type == direct.events[i].type);
  }
  // The store keeps the figures by name (a JSON object): compare them as a map.
  using SummaryByKey = std::map<std::string, double>;
  CHECK(SummaryByKey(done.summary->begin(), done.summary->end()) ==
        SummaryByKey(direct.summary.begin(), direct.summary.end()));

  // Samples as CSV: metadata, header (first column t), rows that re-read to the same doubles.
  auto query = ParseSamplesQuery({{"every", "10"}, {"format", "csv"}});
  REQUIRE(query.ok());
  auto table = service->Samples(done.id, *query);
  REQUIRE(table.ok());
  const std::string csv = SamplesToCsv(*table);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  CHECK(line.rfind("# rollout ", 0) == 0);
  bool saw_params = false, saw_seed = false;
  while (std::getline(in, line) && line.rfind("#", 0) == 0) {
    saw_params = saw_params || line.rfind("# params: {", 0) == 0;
    saw_seed = saw_seed || line.rfind("# seed: ", 0) == 0;
  }
  CHECK(saw_params);
  CHECK(saw_seed);
  CHECK(line.rfind("t,", 0) == 0);
  std::getline(in, line);  // row of index 0
  CHECK(std::stod(line.substr(line.find(',') + 1)) == direct.rows[0][1]);
  std::getline(in, line);  // row of index 10 (every=10)
  CHECK(std::stod(line.substr(0, line.find(','))) == direct.rows[10][0]);

  // JSON with a channel subset.
  const std::string second = table->channels.at(1).name;
  auto subset = service->Samples(done.id, {{second}, 1, std::nullopt, std::nullopt});
  REQUIRE(subset.ok());
  CHECK(subset->rows.width == 2);
  const Json body = Json::parse(SamplesToJson(*subset));
  CHECK(body["channels"][0]["name"] == "t");
  CHECK(body["channels"][1]["name"] == second);
  CHECK(body["rows"].size() == direct.rows.size());
  CHECK(body["rows"][5][1].get<double>() == direct.rows[5][1]);
  auto unknown = service->Samples(done.id, {{"no_such_channel"}, 1, std::nullopt, std::nullopt});
  REQUIRE_FALSE(unknown.ok());
  CHECK(unknown.error().errors.at(0).pointer == "/channels");
  CHECK(ParseSamplesQuery({{"every", "0"}}).error().errors.at(0).pointer == "/every");
  CHECK(ParseSamplesQuery({{"from", "2"}, {"to", "1"}}).error().errors.at(0).pointer == "/from");

  // Finished: cancel conflicts, delete works and removes it.
  CHECK(service->Cancel(done.id).error().kind == ServiceError::Kind::kConflict);
  CHECK(service->Pause(done.id).error().kind == ServiceError::Kind::kConflict);
  REQUIRE(service->Delete(done.id).ok());
  CHECK(service->Get(done.id).error().kind == ServiceError::Kind::kNotFound);
  CHECK(store->ReadSamples(done.id, {}).error().kind == ServiceError::Kind::kNotFound);
  CHECK(*store->IntegrityCheck() == "ok");
}

TEST_CASE("jobs: invalid requests name the field and store nothing", "[jobs]") {
  REQUIRE_SCENARIO(scenario);
  TempDir dir;
  auto store = OpenStore(dir.file("invalid.db"));
  auto service = rollout::test::MakeRunService(store);
  rollout::server::SubmitRequest bad = MakeRequest(scenario, 1.0);
  bad.scenario = "no.such";
  auto r = service->Submit(bad);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().kind == ServiceError::Kind::kInvalid);
  CHECK(r.error().errors.at(0).pointer == "/scenario");
  bad = MakeRequest(scenario, 1.0);
  bad.params["no_such_param"] = 1.0;
  r = service->Submit(bad);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().errors.at(0).pointer == "/params/no_such_param");
  bad = MakeRequest(scenario, 1.0);
  bad.speed = 0;
  CHECK(service->Submit(bad).error().errors.at(0).pointer == "/speed");
  CHECK(store->List({})->runs.empty());
}

TEST_CASE("jobs: a full queue refuses before storing and queued or running runs can be cancelled", "[jobs]") {
  REQUIRE_SCENARIO(scenario);
  TempDir dir;
  auto store = OpenStore(dir.file("queue.db"));
  RunServiceOptions o;
  o.live_workers = 1;
  o.queue_capacity = 2;
  auto service = rollout::test::MakeRunService(store, o);
  // A slow live run occupies the only live worker; live runs queue behind it.
  rollout::server::SubmitRequest slow = MakeRequest(scenario, 1.0);
  slow.mode = rollout::server::RunMode::kLive;
  slow.speed = 0.5;  // 2 s of wall time
  rollout::server::SubmitRequest fast = MakeRequest(scenario, 1.0);
  fast.mode = rollout::server::RunMode::kLive;
  fast.speed = 1000;
  auto running = service->Submit(slow);
  REQUIRE(running.ok());
  REQUIRE(WaitRunningAt(*service, running->id, 0.05));
  auto q1 = service->Submit(fast);
  auto q2 = service->Submit(fast);
  REQUIRE(q1.ok());
  REQUIRE(q2.ok());
  CHECK(service->queued() == 2);
  auto full = service->Submit(fast);
  REQUIRE_FALSE(full.ok());
  CHECK(full.error().kind == ServiceError::Kind::kQueueFull);
  CHECK(store->List({})->runs.size() == 3);  // the refused run was never stored

  // Delete of an unfinished run conflicts.
  CHECK(service->Delete(q1->id).error().kind == ServiceError::Kind::kConflict);
  CHECK(service->Delete(running->id).error().kind == ServiceError::Kind::kConflict);

  // Cancel a queued run: cancelled at once, never started, no samples.
  auto c1 = service->Cancel(q1->id);
  REQUIRE(c1.ok());
  CHECK(c1->status == RunStatus::kCancelled);
  RunRecord s1 = *store->Get(q1->id);
  CHECK(s1.status == RunStatus::kCancelled);
  CHECK(s1.started_ms == 0);
  CHECK(s1.num_samples == 0);
  CHECK(service->queued() == 1);
  CHECK(service->Submit(fast).ok());  // the slot is free again

  // Cancel the running run: it stops within a step and keeps its partial samples.
  const auto t0 = Clock::now();
  REQUIRE(service->Cancel(running->id).ok());
  const RunRecord cancelled = WaitFinished(*service, running->id);
  CHECK(std::chrono::duration<double>(Clock::now() - t0).count() < 1.0);
  CHECK(cancelled.status == RunStatus::kCancelled);
  REQUIRE(cancelled.end.has_value());
  CHECK(cancelled.end->reason == rollout::core::EndReason::kCancelled);
  CHECK(cancelled.num_samples > 0);
  CHECK(cancelled.t < 0.9);  // stopped well before the 1 s end (it was at ~0.05 s at 0.5x)
  auto kept = store->ReadSamples(running->id, {});
  REQUIRE(kept.ok());
  CHECK(kept->rows() == cancelled.num_samples);
  CHECK(service->Cancel(running->id).error().kind == ServiceError::Kind::kConflict);

  // The queued ones now run to the end.
  CHECK(WaitFinished(*service, q2->id).status == RunStatus::kSucceeded);
  CHECK(*store->IntegrityCheck() == "ok");
}

TEST_CASE("jobs: live runs are paced at speed x wall clock, pause holds them", "[jobs]") {
  REQUIRE_SCENARIO(scenario);
  TempDir dir;
  auto store = OpenStore(dir.file("live.db"));
  auto service = rollout::test::MakeRunService(store);

  // Unpaced reference: the same run in batch mode.
  auto batch = service->Submit(MakeRequest(scenario, 1.0));
  REQUIRE(batch.ok());
  const RunRecord batch_done = WaitFinished(*service, batch->id);
  REQUIRE(batch_done.status == RunStatus::kSucceeded);
  const double batch_s = static_cast<double>(batch_done.finished_ms - batch_done.started_ms) / 1e3;

  SECTION("speed 10 on a 1 s run takes ~0.1 s") {
    rollout::server::SubmitRequest req = MakeRequest(scenario, 1.0);
    req.mode = rollout::server::RunMode::kLive;
    req.speed = 10;
    auto live = service->Submit(req);
    REQUIRE(live.ok());
    const RunRecord done = WaitFinished(*service, live->id);
    REQUIRE(done.status == RunStatus::kSucceeded);
    const double wall_s = static_cast<double>(done.finished_ms - done.started_ms) / 1e3;
    // Pacing never runs ahead: 1 s of simulated time at 10x is at least 0.1 s (less the
    // clock's 1 ms resolution). Above: 0.1 s plus the unpaced cost plus scheduling slack on a
    // shared machine.
    CHECK(wall_s >= 0.099 - 0.002);
    CHECK(wall_s < 0.1 + batch_s + 0.4);
  }

  SECTION("pause holds the simulated time, resume continues, pace changes speed") {
    rollout::server::SubmitRequest req = MakeRequest(scenario, 1.0);
    req.mode = rollout::server::RunMode::kLive;
    req.speed = 2;
    auto live = service->Submit(req);
    REQUIRE(live.ok());
    REQUIRE(WaitRunningAt(*service, live->id, 0.1));
    auto paused = service->Pause(live->id);
    REQUIRE(paused.ok());
    CHECK(paused->paused);
    std::this_thread::sleep_for(std::chrono::milliseconds(60));  // let the last row land
    const double t_paused = service->Get(live->id)->t;
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    // Nothing advances while paused (at 2x, 0.4 s of wall would be 0.8 s of simulation).
    CHECK(service->Get(live->id)->t == t_paused);
    CHECK(service->Get(live->id)->status == RunStatus::kRunning);
    auto paced = SendLiveCommand(*service, live->id, R"({"type":"pace","speed":20})");
    REQUIRE(paced.ok());
    CHECK(paced->speed == 20);
    const auto resumed_at = Clock::now();
    REQUIRE(SendLiveCommand(*service, live->id, R"({"type":"resume"})").ok());
    const RunRecord done = WaitFinished(*service, live->id);
    REQUIRE(done.status == RunStatus::kSucceeded);
    // The rest (<= 0.9 s of simulation) at 20x takes <= 45 ms plus slack.
    CHECK(std::chrono::duration<double>(Clock::now() - resumed_at).count() < 0.045 + batch_s + 0.5);
    CHECK(done.speed == 20);
    // The pause cost wall time: started -> finished >= pause + the paced part.
    CHECK(static_cast<double>(done.finished_ms - done.started_ms) / 1e3 >= 0.4 + 0.05);
  }

  SECTION("cancel works while paused") {
    rollout::server::SubmitRequest req = MakeRequest(scenario, 1.0);
    req.mode = rollout::server::RunMode::kLive;
    auto live = service->Submit(req);
    REQUIRE(live.ok());
    REQUIRE(WaitRunningAt(*service, live->id, 0.02));
    REQUIRE(service->Pause(live->id).ok());
    const auto t0 = Clock::now();
    REQUIRE(SendLiveCommand(*service, live->id, R"({"type":"cancel"})").ok());
    const RunRecord done = WaitFinished(*service, live->id);
    CHECK(done.status == RunStatus::kCancelled);
    CHECK(std::chrono::duration<double>(Clock::now() - t0).count() < 1.0);
  }
}

TEST_CASE("jobs: a live disturbance sets the state now and shows in the samples", "[jobs]") {
  REQUIRE_SCENARIO(scenario);
  TempDir dir;
  auto store = OpenStore(dir.file("disturb.db"));
  auto service = rollout::test::MakeRunService(store);
  rollout::server::SubmitRequest req = MakeRequest(scenario, 1.0);
  req.mode = rollout::server::RunMode::kLive;
  req.speed = 1;
  auto live = service->Submit(req);
  REQUIRE(live.ok());
  const std::vector<std::string>& settable = live->layout.settable_states;
  REQUIRE(!settable.empty());
  const std::string state = settable[0];

  // Validation first: unknown names, non-numbers, batch runs.
  auto bad = SendLiveCommand(*service, live->id, R"({"type":"disturb","set":{"nope":1}})");
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().errors.at(0).pointer == "/set/nope");
  bad = SendLiveCommand(*service, live->id, R"({"type":"disturb","set":{")" + state + R"(":"x"}})");
  CHECK(bad.error().errors.at(0).pointer == "/set/" + state);
  CHECK(SendLiveCommand(*service, live->id, "{not json").error().kind ==
        ServiceError::Kind::kInvalid);
  CHECK(SendLiveCommand(*service, live->id, R"({"type":"jump"})").error().errors.at(0).pointer ==
        "/type");
  CHECK(SendLiveCommand(*service, live->id, R"({"type":"pace","speed":-1})")
            .error().errors.at(0).pointer == "/speed");

  REQUIRE(WaitRunningAt(*service, live->id, 0.2));
  const double value = 0.0123456;
  REQUIRE(service->Disturb(live->id, {{state, value}}).ok());
  const RunRecord done = WaitFinished(*service, live->id);
  REQUIRE(done.status == RunStatus::kSucceeded);

  auto events = service->Events(done.id);
  REQUIRE(events.ok());
  const rollout::core::Event* disturbance = nullptr;
  for (const auto& e : *events) {
    if (e.type == "disturbance" && e.detail == "live state reset") disturbance = &e;
  }
  REQUIRE(disturbance != nullptr);
  CHECK(disturbance->t >= 0.2);
  REQUIRE(disturbance->values.size() == 1);
  CHECK(disturbance->values[0].first == state);
  CHECK(disturbance->values[0].second == value);
  // If the state is also an output channel, the first sample at/after the reset shows it
  // (sampled controllers log right after the reset; continuous laws within one output step).
  auto table = service->Samples(done.id, {});
  REQUIRE(table.ok());
  int col = -1;
  for (size_t i = 0; i < table->channels.size(); ++i) {
    if (table->channels[i].name == state) col = static_cast<int>(i);
  }
  if (col >= 0) {
    const auto w = static_cast<size_t>(table->rows.width);
    for (size_t r = 0; r < table->rows.indices.size(); ++r) {
      const double t = table->rows.values[r * w];
      if (t + 1e-12 >= disturbance->t) {
        // The reset and the sample are at the same step boundary for a sampled controller:
        // exact. A continuous law's sample may lie up to one output step later: loose.
        CHECK(table->rows.values[r * w + static_cast<size_t>(col)] == Approx(value).margin(1e-3));
        break;
      }
    }
  }
  // A batch run refuses live controls.
  auto batch = service->Submit(MakeRequest(scenario, 1.0));
  REQUIRE(batch.ok());
  auto refused = service->Disturb(batch->id, {{state, 1.0}});
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().kind == ServiceError::Kind::kConflict);
}

TEST_CASE("jobs: start-up recovery marks running runs interrupted and re-runs queued ones",
          "[jobs]") {
  REQUIRE_SCENARIO(scenario);
  TempDir dir;
  const std::string path = dir.file("recover.db");
  std::string queued_id, running_id;
  {
    auto store = OpenStore(path);
    RunServiceOptions o;
    o.live_workers = 1;
    auto service = rollout::test::MakeRunService(store, o);
    rollout::server::SubmitRequest slow = MakeRequest(scenario, 1.0);
    slow.mode = rollout::server::RunMode::kLive;
    slow.speed = 0.25;
    rollout::server::SubmitRequest fast = slow;  // waits behind `slow` for the only live worker
    fast.speed = 1000;
    auto r1 = service->Submit(slow);
    auto r2 = service->Submit(fast);
    REQUIRE(r1.ok());
    REQUIRE(r2.ok());
    running_id = r1->id;
    queued_id = r2->id;
    REQUIRE(WaitRunningAt(*service, running_id, 0.05));
    service->Shutdown();  // like a crash for the running run
  }
  auto store = OpenStore(path);
  CHECK(store->Get(running_id)->status == RunStatus::kInterrupted);
  CHECK(store->Get(queued_id)->status == RunStatus::kQueued);
  const std::int64_t partial = store->Get(running_id)->num_samples;
  CHECK(partial > 0);
  auto service = rollout::test::MakeRunService(store);
  const RunRecord redone = WaitFinished(*service, queued_id);
  CHECK(redone.status == RunStatus::kSucceeded);
  const RunRecord interrupted = *store->Get(running_id);
  CHECK(interrupted.status == RunStatus::kInterrupted);
  CHECK(interrupted.num_samples == partial);
  CHECK(interrupted.error->code == "interrupted");
  CHECK(*store->IntegrityCheck() == "ok");
}
