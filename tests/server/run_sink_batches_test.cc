// How the run sink cuts batches (run_service.h, RunServiceOptions): the first row is a batch of
// its own, and a live run with rows every 10 ms publishes on a 60 Hz grid (60 batches per
// second, not the 50 that "a period since the last flush" gave). Counted in the stored chunks:
// one chunk per batch.
#include <catch2/catch.hpp>

#include <cmath>

#include <SQLiteCpp/SQLiteCpp.h>

#include "domain_test_support.h"
#include "run_service_test_support.h"
#include "server/jobs/run_service.h"

namespace {

using namespace rollout::server;
using rollout::test::OpenStore;
using rollout::test::TempDir;
using rollout::test::WaitFor;

std::vector<std::int64_t> StoredChunkSizes(const std::string& db_path) {
  SQLite::Database db(db_path, SQLite::OPEN_READONLY);
  SQLite::Statement q(db, "SELECT n_rows FROM sample_chunks ORDER BY first_idx");
  std::vector<std::int64_t> sizes;
  while (q.executeStep()) sizes.push_back(q.getColumn(0).getInt64());
  return sizes;
}

std::string SinkRunToEnd(RunService& service, const rollout::server::SubmitRequest& request) {
  const std::string id = rollout::test::SubmitAndWaitFinished(service, request);
  REQUIRE(service.Get(id)->status == RunStatus::kSucceeded);
  return id;
}

}  // namespace

TEST_CASE("run sink: the first row is stored and published alone", "[sink]") {
  REQUIRE(rollout::core::FindScenario("ball_plate.position") != nullptr);
  TempDir dir;
  auto store = OpenStore(dir.file("runs.db"));
  auto service = RunService::Create(store).value();
  rollout::server::SubmitRequest request;
  request.scenario = "ball_plate.position";
  request.params["duration"] = 20.0;  // 2001 rows at the default 10 ms output
  const std::string id = SinkRunToEnd(*service, request);
  const RunRecord run = *service->Get(id);
  const auto sizes = StoredChunkSizes(dir.file("runs.db"));
  REQUIRE(sizes.size() >= 2);
  CHECK(sizes.front() == 1);
  std::int64_t total = 0;
  for (auto n : sizes) total += n;
  CHECK(total == 2001);
  // Only one extra transaction: the rest are full batches of batch_rows (500) but the last,
  // plus at most one cut per 100 ms of the run's wall time (a Release build takes < 0.1 s here,
  // a sanitizer build several seconds: the bound follows the run's own duration).
  const double wall_s = static_cast<double>(run.finished_ms - run.started_ms) / 1000.0;
  INFO("batches: " << sizes.size() << ", wall time " << wall_s << " s");
  CHECK(sizes.size() <= 1 + 4 + 1 + static_cast<std::size_t>(std::ceil(wall_s / 0.1)));
}

TEST_CASE("run sink: a live run with 100 Hz rows publishes 60 batches per second", "[sink]") {
  REQUIRE(rollout::core::FindScenario("ball_plate.position") != nullptr);
  TempDir dir;
  auto store = OpenStore(dir.file("runs.db"));
  auto service = RunService::Create(store).value();
  rollout::server::SubmitRequest request;
  request.scenario = "ball_plate.position";
  request.params["duration"] = 2.0;  // rows every 10 ms for 2 s of wall time at speed 1
  request.mode = rollout::server::RunMode::kLive;
  request.speed = 1.0;
  SinkRunToEnd(*service, request);
  const auto sizes = StoredChunkSizes(dir.file("runs.db"));
  INFO("batches: " << sizes.size());
  // 2 s on a 60 Hz grid: 120 slots, plus the first row and the final flush. The old rule gave
  // 100 (every second row). A loaded machine can only miss slots (a late worker handles several
  // rows at once), so the lower bound leaves room for ~8 % of them; the upper bound is the grid.
  CHECK(sizes.size() >= 110);
  CHECK(sizes.size() <= 123);
}
