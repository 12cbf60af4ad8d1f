// The SQLite run store against a real file (STYLE.md 13, 14): what is particular to it (its
// migrations, crash safety, open errors, the rows of its file); what every store must do is the
// contract suite, store_contract_test.cc.
#include <catch2/catch.hpp>

#include <SQLiteCpp/SQLiteCpp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>

#include "rollout/api/codec.h"
#include "domain_test_support.h"
#include "server/codec/run_json.h"
#include "server/handlers/run_requests.h"
#include "server/store/sqlite_run_store.h"

namespace {

using namespace rollout::server;
using rollout::api::Json;
using namespace rollout::server::handlers;
using rollout::test::OpenStore;
using rollout::test::TempDir;

RunRecord MakeRun(const std::string& id, std::int64_t created_ms) {
  RunRecord r;
  r.id = id;
  r.scenario = "unicycle.straight";
  r.system = "unicycle";
  r.params.Set("k", 1.5);
  r.params.Set("gamma_mode", std::string("exact"));
  r.params.Set("q0", std::vector<double>{0.1, 0.2});
  r.seed = 42;
  r.mode = rollout::server::RunMode::kLive;
  r.speed = 2.5;
  r.label = "bench \xce\xbb";  // UTF-8 survives
  r.created_ms = created_ms;
  r.layout.channels = {{"t", "s", "time"}, {"x", "m", "x"}, {"y", "m", "y"}};
  r.layout.settable_states = {"x", "y"};
  r.layout.output_dt = 0.001;
  r.layout.t_end = 1.0;
  return r;
}

// Rows [t, x, y] with awkward doubles: they must come back bit for bit.
std::vector<double> Rows(std::int64_t first, std::int64_t n) {
  std::vector<double> v;
  for (std::int64_t i = first; i < first + n; ++i) {
    v.push_back(static_cast<double>(i) * 1e-3);
    v.push_back(std::sin(static_cast<double>(i)) / 3.0);
    v.push_back(i % 3 == 0 ? -0.0 : (i % 3 == 1 ? 5e-324 : 1.7976931348623157e308));
  }
  return v;
}

SampleBatch StoredBatch(const std::string& id, std::int64_t first, std::int64_t n,
                  std::vector<rollout::core::Event> events = {}) {
  SampleBatch b;
  b.run_id = id;
  b.first_index = first;
  b.width = 3;
  b.values = Rows(first, n);
  b.events = std::move(events);
  b.t = static_cast<double>(first + n - 1) * 1e-3;
  b.progress = b.t;
  return b;
}

std::int64_t CountRows(const std::string& path, const std::string& sql) {
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  return db.execAndGet(sql).getInt64();
}

}  // namespace

TEST_CASE("store: an older schema is migrated in place at open", "[store]") {
  TempDir dir;
  const std::string path = dir.file("old.db");
  {
    SqliteStoreOptions v1;
    v1.migrate_to = 1;  // what the first release wrote
    auto store = OpenStore(path, v1);
    REQUIRE(store->schema_version() == 1);
    RunRecord r = MakeRun("r_old", 5);
    REQUIRE(store->Insert(r).ok());
    REQUIRE(store->AppendBatch(StoredBatch("r_old", 0, 20)).ok());
  }
  CHECK(CountRows(path, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'index' AND name LIKE "
                        "'runs_by_%'") == 0);
  auto store = OpenStore(path);
  CHECK(store->schema_version() == SqliteRunStore::LatestSchemaVersion());
  CHECK(SqliteRunStore::LatestSchemaVersion() >= 2);
  CHECK(CountRows(path, "SELECT MAX(version) FROM schema_version") ==
        SqliteRunStore::LatestSchemaVersion());
  CHECK(CountRows(path, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'index' AND name LIKE "
                        "'runs_by_%'") == 5);
  auto r = store->Get("r_old");
  REQUIRE(r.ok());
  CHECK(r->num_samples == 20);
  auto rows = store->ReadSamples("r_old", {});
  REQUIRE(rows.ok());
  const std::vector<double> expected = Rows(0, 20);
  CHECK(std::memcmp(rows->values.data(), expected.data(), expected.size() * sizeof(double)) == 0);
  // Opening again is a no-op (migrations are not re-applied).
  store.reset();
  auto again = OpenStore(path);
  CHECK(CountRows(path, "SELECT COUNT(*) FROM schema_version") ==
        SqliteRunStore::LatestSchemaVersion());
  CHECK(*again->IntegrityCheck() == "ok");
}

TEST_CASE("store: a crash mid-run leaves an interrupted run with its committed samples",
          "[store]") {
  TempDir dir;
  const std::string path = dir.file("crash.db");
  OpenStore(path);  // create the schema before forking
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // The child: a running run with two committed batches, then a third batch whose transaction
    // is open when the process dies without any cleanup (no destructors, no checkpoint).
    int code = 0;
    try {
      auto store = SqliteRunStore::Open(path);
      if (!store.ok()) _exit(10);
      RunRecord r = MakeRun("r_crash", 7);
      if (!(*store)->Insert(r).ok()) _exit(11);
      r.status = RunStatus::kRunning;
      r.started_ms = 8;
      if (!(*store)->Update(r).ok()) _exit(12);
      if (!(*store)->AppendBatch(StoredBatch("r_crash", 0, 300)).ok()) _exit(13);
      if (!(*store)->AppendBatch(StoredBatch("r_crash", 300, 300)).ok()) _exit(14);
      auto* raw = new SQLite::Database(path, SQLite::OPEN_READWRITE);  // leaked on purpose
      raw->exec("BEGIN IMMEDIATE");
      raw->exec("INSERT INTO sample_chunks (run_seq, first_idx, n_rows, width, t_first, "
                "t_last, data) VALUES (1, 600, 1, 3, 0.6, 0.6, x'00')");
      raw->exec("UPDATE runs SET num_samples = 601");
      (*store).release();  // never closed
    } catch (...) {
      code = 20;
    }
    _exit(code);
  }
  int wstatus = 0;
  REQUIRE(waitpid(pid, &wstatus, 0) == pid);
  REQUIRE(WIFEXITED(wstatus));
  REQUIRE(WEXITSTATUS(wstatus) == 0);

  auto store = OpenStore(path);
  CHECK(*store->IntegrityCheck() == "ok");
  auto queued = store->Recover(12345);
  REQUIRE(queued.ok());
  CHECK(queued->empty());
  auto r = store->Get("r_crash");
  REQUIRE(r.ok());
  CHECK(r->status == RunStatus::kInterrupted);
  CHECK(r->finished_ms == 12345);
  CHECK(r->error->code == "interrupted");
  CHECK(r->num_samples == 600);  // the uncommitted third batch is gone, the two others kept
  auto rows = store->ReadSamples("r_crash", {});
  REQUIRE(rows.ok());
  REQUIRE(rows->rows() == 600);
  const std::vector<double> expected = Rows(0, 600);
  CHECK(std::memcmp(rows->values.data(), expected.data(), expected.size() * sizeof(double)) == 0);
  CHECK(*store->IntegrityCheck() == "ok");
}

TEST_CASE("store: a failed open says which path and why", "[store]") {
  TempDir dir;
  {
    std::ofstream(dir.file("not_a_dir")) << "x";
  }
  // A parent that is a regular file (fails even for root).
  auto under_file = SqliteRunStore::Open(dir.file("not_a_dir") + "/rollout.db");
  REQUIRE_FALSE(under_file.ok());
  CHECK(under_file.error().kind == ServiceError::Kind::kUnavailable);
  CHECK_THAT(under_file.error().message, Catch::Contains("not_a_dir/rollout.db"));

  // A file that is not a database.
  {
    std::ofstream(dir.file("garbage.db")) << std::string(4096, 'z');
  }
  auto garbage = SqliteRunStore::Open(dir.file("garbage.db"));
  REQUIRE_FALSE(garbage.ok());
  CHECK(garbage.error().kind == ServiceError::Kind::kUnavailable);
  CHECK_THAT(garbage.error().message, Catch::Contains("garbage.db"));

  auto memory = SqliteRunStore::Open(":memory:");
  REQUIRE_FALSE(memory.ok());
  CHECK(memory.error().kind == ServiceError::Kind::kInvalid);
}

TEST_CASE("store: delete removes the run, its samples and its events", "[store]") {
  TempDir dir;
  const std::string path = dir.file("del.db");
  auto store = OpenStore(path);
  RunRecord keep = MakeRun("r_keep", 1);
  RunRecord gone = MakeRun("r_gone", 2);
  REQUIRE(store->Insert(keep).ok());
  REQUIRE(store->Insert(gone).ok());
  rollout::core::Event e{0.1, "stop", "", {}};
  REQUIRE(store->AppendBatch(StoredBatch("r_keep", 0, 100, {e})).ok());
  REQUIRE(store->AppendBatch(StoredBatch("r_gone", 0, 100, {e})).ok());
  REQUIRE(store->AppendBatch(StoredBatch("r_gone", 100, 100)).ok());
  REQUIRE(store->Delete("r_gone").ok());
  CHECK(store->Get("r_gone").error().kind == ServiceError::Kind::kNotFound);
  CHECK(store->ReadSamples("r_gone", {}).error().kind == ServiceError::Kind::kNotFound);
  CHECK(store->Delete("r_gone").error().kind == ServiceError::Kind::kNotFound);
  CHECK(CountRows(path, "SELECT COUNT(*) FROM sample_chunks WHERE run_seq = " +
                            std::to_string(gone.seq)) == 0);
  CHECK(CountRows(path, "SELECT COUNT(*) FROM events WHERE run_seq = " +
                            std::to_string(gone.seq)) == 0);
  CHECK(store->ReadSamples("r_keep", {})->rows() == 100);
  CHECK(store->ReadEvents("r_keep", 0, 10)->size() == 1);
}
