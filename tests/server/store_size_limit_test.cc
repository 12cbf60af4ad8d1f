// The server-wide database size bound (defect 3, --max-db-bytes): a write past it fails like a
// full disk but says which limit, the run it stops is stored `failed` with that reason, and
// deleting runs makes room again.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "domain_test_support.h"
#include "run_service_test_support.h"
#include "server/app/config.h"
#include "server/jobs/run_service.h"
#include "server/store/sqlite_run_store.h"

#include <SQLiteCpp/SQLiteCpp.h>

namespace {

using namespace rollout::server;
using rollout::test::OpenStore;
using rollout::test::TempDir;
using rollout::test::WaitFinished;

constexpr std::int64_t kTwoMiB = 2 << 20;

// 500 rows x 16 values: one 64 KB chunk per batch (4 pages of 16 KB).
SampleBatch SizeLimitBatch(const std::string& id, std::int64_t first) {
  SampleBatch b;
  b.run_id = id;
  b.first_index = first;
  b.width = 16;
  for (std::int64_t i = 0; i < 500 * 16; ++i) b.values.push_back(static_cast<double>(first * 16 + i));
  return b;
}

RunRecord SizeLimitRun(const std::string& id) {
  RunRecord r;
  r.id = id;
  r.scenario = "unicycle.straight";
  r.system = "unicycle";
  r.status = RunStatus::kRunning;
  r.created_ms = 1;
  return r;
}

}  // namespace

TEST_CASE("store: writes past max_db_bytes fail with the limit, and the final record still fits",
          "[store][limit]") {
  TempDir dir;
  const std::string path = dir.file("limit.db");
  SqliteStoreOptions o;
  o.max_db_bytes = kTwoMiB;
  auto store = OpenStore(path, o);
  RunRecord run = SizeLimitRun("r_big");
  REQUIRE(store->Insert(run).ok());
  std::int64_t rows = 0;
  ServiceResult<Done> appended = Done{};
  for (int i = 0; i < 100 && appended.ok(); ++i) {
    appended = store->AppendBatch(SizeLimitBatch(run.id, rows));
    if (appended.ok()) rows += 500;
  }
  REQUIRE_FALSE(appended.ok());
  CHECK(appended.error().kind == ServiceError::Kind::kUnavailable);
  CHECK_THAT(appended.error().message,
             Catch::StartsWith("database size limit of 2097152 bytes reached"));
  // 2 MiB hold 29..32 chunks of 64 KB (plus the tables' own pages).
  CHECK(rows >= 25 * 500);
  CHECK(rows <= 32 * 500);
  // Nothing half-written: exactly the accepted batches are there.
  auto stored = store->Get(run.id);
  REQUIRE(stored.ok());
  CHECK(stored->num_samples == rows);
  auto read = store->ReadSamples(run.id, {});
  REQUIRE(read.ok());
  CHECK(read->rows() == rows);

  // A new run cannot be added, but the stopped one's final status can.
  RunRecord other = SizeLimitRun("r_other");
  CHECK_FALSE(store->AppendBatch(SizeLimitBatch(run.id, rows)).ok());
  run.status = RunStatus::kFailed;
  run.error = RunError{"store", appended.error().message};
  REQUIRE(store->Update(run).ok());
  CHECK(store->Get(run.id)->status == RunStatus::kFailed);

  // The logical size (the pages, those still in the WAL included) stays within the limit plus
  // the final-record reserve.
  {
    SQLite::Database raw(path, SQLite::OPEN_READONLY);
    const std::int64_t bytes =
        raw.execAndGet("SELECT page_count * page_size FROM pragma_page_count, pragma_page_size")
            .getInt64();
    CHECK(bytes <= kTwoMiB + SqliteRunStore::kFinalRecordReserveBytes);
    CHECK(bytes > kTwoMiB - (1 << 20));
  }

  // Deleting frees room: a new run fits again.
  REQUIRE(store->Delete(run.id).ok());
  REQUIRE(store->Insert(other).ok());
  CHECK(store->AppendBatch(SizeLimitBatch(other.id, 0)).ok());
  auto integrity = store->IntegrityCheck();
  REQUIRE(integrity.ok());
  CHECK(*integrity == "ok");
}

TEST_CASE("jobs: a run stopped by the database size limit ends failed with the limit",
          "[store][limit]") {
  TempDir dir;
  SqliteStoreOptions o;
  o.max_db_bytes = kTwoMiB;
  auto store = OpenStore(dir.file("limit_service.db"), o);
  auto created = RunService::Create(store, {});
  REQUIRE(created.ok());
  auto& service = **created;
  rollout::server::SubmitRequest big;
  big.scenario = "arm3.no_subtask";
  big.params["duration"] = 100.0;
  big.params["output_dt"] = 1e-4;
  auto submitted = service.Submit(big);
  REQUIRE(submitted.ok());
  const RunRecord failed = WaitFinished(service, submitted->id, 60);
  CHECK(failed.status == RunStatus::kFailed);
  CHECK(failed.error->code == "store");
  CHECK_THAT(failed.error->message,
             Catch::StartsWith("storage failed: database size limit of 2097152 bytes reached"));
  CHECK(failed.num_samples > 0);
  REQUIRE(service.Delete(failed.id).ok());
  rollout::server::SubmitRequest small = big;
  small.params["duration"] = 1.0;
  small.params["output_dt"] = 1e-3;
  auto next = service.Submit(small);
  REQUIRE(next.ok());
  const RunRecord done = WaitFinished(service, next->id, 60);
  CHECK(done.status == RunStatus::kSucceeded);
  CHECK(done.num_samples == 1001);
}

TEST_CASE("configuration: --max-db-bytes and ROLLOUT_MAX_DB_BYTES, at least 1 MiB",
          "[store][limit]") {
  using rollout::server::app::Config;
  using rollout::server::app::ParseCommandLine;
  CHECK(Config{}.max_db_bytes == std::int64_t{10} << 30);
  setenv("ROLLOUT_MAX_DB_BYTES", "5000000", 1);
  Config from_env;
  const char* plain[] = {"rollout-server"};
  CHECK(ParseCommandLine(1, plain, from_env) == -1);
  CHECK(from_env.max_db_bytes == 5000000);
  unsetenv("ROLLOUT_MAX_DB_BYTES");
  Config from_cli;
  const char* argv[] = {"rollout-server", "--max-db-bytes", "3000000"};
  CHECK(ParseCommandLine(3, argv, from_cli) == -1);
  CHECK(from_cli.max_db_bytes == 3000000);
  Config tiny;
  const char* argv2[] = {"rollout-server", "--max-db-bytes", "1000"};
  CHECK(ParseCommandLine(3, argv2, tiny) == 2);
  tiny.max_db_bytes = 1000;
  CHECK(rollout::server::app::OptionProblem(tiny.Validate()) ==
        "--max-db-bytes must be >= 1048576 (1 MiB)");
  SqliteStoreOptions o;
  o.max_db_bytes = 1000;
  TempDir dir;
  auto refused = SqliteRunStore::Open(dir.file("tiny.db"), o);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().kind == ServiceError::Kind::kInvalid);
}
