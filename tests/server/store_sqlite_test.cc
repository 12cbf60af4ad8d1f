// The SQLite run store against a real file (STYLE.md 13, 14).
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
#include "server/jobs/run_query.h"
#include "server/store/sqlite_run_store.h"

namespace {

using namespace rollout::server;
using rollout::api::Json;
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

TEST_CASE("store: runs, samples and events round-trip exactly", "[store]") {
  TempDir dir;
  auto store = OpenStore(dir.file("rollout.db"));
  CHECK(store->schema_version() == SqliteRunStore::LatestSchemaVersion());

  RunRecord r = MakeRun("r_1", 1714564800123);
  REQUIRE(store->Insert(r).ok());
  CHECK(r.seq > 0);
  RunRecord dup = MakeRun("r_1", 1);
  auto again = store->Insert(dup);
  REQUIRE_FALSE(again.ok());
  CHECK(again.error().kind == ServiceError::Kind::kConflict);

  rollout::core::Event e1{0.25, "reversal", "time-scale reversal", {{"tau", 0.5}, {"k", 2}}};
  rollout::core::Event e2{0.75, "disturbance", "live state reset", {{"x", 8}}};
  REQUIRE(store->AppendBatch(StoredBatch("r_1", 0, 500, {e1})).ok());
  REQUIRE(store->AppendBatch(StoredBatch("r_1", 500, 500, {e2})).ok());
  REQUIRE(store->AppendBatch(StoredBatch("r_1", 1000, 1)).ok());
  // A batch that does not continue the run is refused and changes nothing.
  CHECK_FALSE(store->AppendBatch(StoredBatch("r_1", 2000, 10)).ok());
  CHECK(store->AppendBatch(StoredBatch("nope", 0, 10)).error().kind == ServiceError::Kind::kNotFound);

  r.status = RunStatus::kSucceeded;
  r.t = 1.0;  // Update replaces t and progress; the sample and event counters stay the store's
  r.progress = 1.0;
  r.started_ms = 1714564800200;
  r.finished_ms = 1714564801200;
  r.summary = rollout::core::Summary{{"final_error", 1e-9}, {"reversals", 2}};
  r.end = rollout::core::SimStatus{rollout::core::EndReason::kReachedEnd, 1.0, -1, "",
                                   "reached the end"};
  REQUIRE(store->Update(r).ok());

  auto got = store->Get("r_1");
  REQUIRE(got.ok());
  CHECK(got->seq == r.seq);
  CHECK(got->scenario == r.scenario);
  CHECK(got->system == r.system);
  // Core values compared through the API codec (the core types have no operator==).
  using rollout::api::ToJson;
  CHECK(ToJson(got->params) == ToJson(r.params));
  CHECK(got->seed == 42u);
  CHECK(got->mode == rollout::server::RunMode::kLive);
  CHECK(got->speed == 2.5);
  CHECK(got->label == r.label);
  CHECK(got->status == RunStatus::kSucceeded);
  CHECK(got->created_ms == r.created_ms);
  CHECK(got->started_ms == r.started_ms);
  CHECK(got->finished_ms == r.finished_ms);
  CHECK(got->num_samples == 1001);
  CHECK(got->num_events == 2);
  CHECK(got->t == 1.0);
  CHECK(ToJson(got->layout) == ToJson(r.layout));
  REQUIRE(got->summary.has_value());
  CHECK(ToJson(*got->summary) == ToJson(*r.summary));
  REQUIRE(got->end.has_value());
  CHECK(ToJson(*got->end) == ToJson(*r.end));
  CHECK_FALSE(got->error.has_value());
  const Json j = rollout::server::ToJson(*got);
  CHECK(j["created_at"] == "2024-05-01T12:00:00.123Z");
  CHECK(j["status"] == "succeeded");
  CHECK(j["channels"].size() == 3);
  CHECK(ParseTimestamp("2024-05-01T12:00:00.123Z") == std::optional<std::int64_t>(r.created_ms));

  auto all = store->ReadSamples("r_1", {});
  REQUIRE(all.ok());
  REQUIRE(all->rows() == 1001);
  REQUIRE(all->width == 3);
  const std::vector<double> expected = Rows(0, 1001);
  REQUIRE(all->values.size() == expected.size());
  // Bit-exact, including -0.0 and the smallest denormal.
  CHECK(std::memcmp(all->values.data(), expected.data(), expected.size() * sizeof(double)) == 0);
  for (std::int64_t i = 0; i < all->rows(); ++i) REQUIRE(all->indices[static_cast<size_t>(i)] == i);

  SampleRange sub;
  sub.t_from = 0.1;
  sub.t_to = 0.6;
  sub.every = 10;
  sub.columns = {0, 2};
  auto part = store->ReadSamples("r_1", sub);
  REQUIRE(part.ok());
  CHECK(part->width == 2);
  // Indices 100..600 that are multiples of 10: the bounds compare stored doubles, and
  // 100 * 1e-3 == 0.1 and 600 * 1e-3 == 0.6 in binary64, so both ends are included.
  REQUIRE(part->rows() == 51);
  CHECK(part->indices.front() == 100);
  CHECK(part->indices.back() == 600);
  CHECK(part->values[1] == expected[100 * 3 + 2]);

  SampleRange huge;
  huge.max_values = 100;
  auto refused = store->ReadSamples("r_1", huge);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().kind == ServiceError::Kind::kInvalid);
  CHECK(refused.error().errors.at(0).pointer == "/every");

  auto events = store->ReadEvents("r_1", 0, std::numeric_limits<std::int64_t>::max());
  REQUIRE(events.ok());
  REQUIRE(events->size() == 2);
  CHECK((*events)[0].t == 0.25);
  CHECK((*events)[0].type == "reversal");
  CHECK((*events)[0].detail == "time-scale reversal");
  CHECK((*events)[0].values == e1.values);
  CHECK((*events)[1].values == e2.values);
  auto tail = store->ReadEvents("r_1", 1, 2);
  REQUIRE(tail.ok());
  REQUIRE(tail->size() == 1);
  CHECK(tail->front().type == "disturbance");

  CHECK(store->Get("nope").error().kind == ServiceError::Kind::kNotFound);
  CHECK(*store->IntegrityCheck() == "ok");
}

TEST_CASE("store: list filters and cursor pages, newest first, no gaps", "[store]") {
  TempDir dir;
  auto store = OpenStore(dir.file("list.db"));
  const std::vector<std::string> scenarios = {"a.one", "b.two", "a.three"};
  for (int i = 0; i < 37; ++i) {
    RunRecord r = MakeRun("r_" + std::to_string(i), 1000 + i * 10);
    r.scenario = scenarios[static_cast<size_t>(i % 3)];
    r.system = r.scenario.substr(0, 1);
    r.label = i % 2 ? "odd" : "even";
    REQUIRE(store->Insert(r).ok());
    r.status = i % 4 == 0 ? RunStatus::kSucceeded : (i % 4 == 1 ? RunStatus::kFailed : RunStatus::kCancelled);
    r.summary = rollout::core::Summary{{"final_error", i * 0.1}};
    REQUIRE(store->Update(r).ok());
  }

  for (int limit : {1, 5, 36, 37, 50}) {
    RunFilter f;
    f.limit = limit;
    std::vector<std::int64_t> seqs;
    std::set<std::string> ids;
    for (int page = 0; page < 100; ++page) {
      auto p = store->List(f);
      REQUIRE(p.ok());
      CHECK(p->runs.size() <= static_cast<size_t>(limit));
      for (const auto& r : p->runs) {
        seqs.push_back(r.seq);
        ids.insert(r.id);
      }
      if (p->next_cursor.empty()) break;
      f.before_seq = DecodeCursor(p->next_cursor);
      REQUIRE(f.before_seq);
    }
    CHECK(ids.size() == 37);   // no duplicate, no gap
    REQUIRE(seqs.size() == 37);
    for (size_t i = 1; i < seqs.size(); ++i) CHECK(seqs[i] < seqs[i - 1]);  // newest first
  }

  auto count = [&](RunFilter f) {
    f.limit = 500;
    auto p = store->List(f);
    REQUIRE(p.ok());
    return p->runs.size();
  };
  RunFilter f;
  f.scenario = "b.two";
  CHECK(count(f) == 12);  // i = 1, 4, ..., 34
  f = {};
  f.system = "a";
  CHECK(count(f) == 25);
  f = {};
  f.statuses = {RunStatus::kSucceeded, RunStatus::kFailed};
  CHECK(count(f) == 19);  // i % 4 in {0, 1}: 10 + 9
  f = {};
  f.label = "odd";
  CHECK(count(f) == 18);
  f = {};
  f.created_from_ms = 1100;  // i >= 10
  f.created_to_ms = 1200;    // i < 20
  CHECK(count(f) == 10);
  f = {};
  f.summary_key = "final_error";
  f.summary_min = 1.0;   // i * 0.1 >= 1.0 -> i >= 10 (0.1 * 10 == 1.0 exactly in doubles)
  f.summary_max = 2.05;  // i <= 20
  CHECK(count(f) == 11);
  f = {};
  f.summary_key = "no_such_figure";
  CHECK(count(f) == 0);

  // The query-string parser names the offending parameter.
  auto bad = ParseRunFilter({{"cursor", "garbage"}});
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().kind == ServiceError::Kind::kInvalid);
  CHECK(bad.error().errors.at(0).pointer == "/cursor");
  CHECK(ParseRunFilter({{"limit", "0"}}).error().errors.at(0).pointer == "/limit");
  CHECK(ParseRunFilter({{"limit", "501"}}).error().errors.at(0).pointer == "/limit");
  CHECK(ParseRunFilter({{"limit", "5x"}}).error().errors.at(0).pointer == "/limit");
  CHECK(ParseRunFilter({{"status", "done"}}).error().errors.at(0).pointer == "/status");
  CHECK(ParseRunFilter({{"created_from", "yesterday"}}).error().errors.at(0).pointer ==
        "/created_from");
  CHECK(ParseRunFilter({{"summary_key", "a'b"}}).error().errors.at(0).pointer == "/summary_key");
  CHECK(ParseRunFilter({{"bogus", "1"}}).error().errors.at(0).pointer == "/bogus");
  auto good = ParseRunFilter({{"scenario", "b.two"}, {"status", "failed,cancelled"},
                              {"limit", "7"}, {"created_from", "1970-01-01T00:00:01.100Z"},
                              {"cursor", EncodeCursor(30)}});
  REQUIRE(good.ok());
  CHECK(good->limit == 7);
  CHECK(good->statuses.size() == 2);
  CHECK(good->created_from_ms == std::optional<std::int64_t>(1100));
  CHECK(good->before_seq == std::optional<std::int64_t>(30));
  CHECK_FALSE(DecodeCursor("c1.-5"));
  CHECK_FALSE(DecodeCursor("c1.99999999999999999999"));
}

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

TEST_CASE("store: recovery re-queues queued runs oldest first", "[store]") {
  TempDir dir;
  auto store = OpenStore(dir.file("q.db"));
  for (const char* id : {"r_a", "r_b", "r_c"}) {
    RunRecord r = MakeRun(id, 1);
    REQUIRE(store->Insert(r).ok());
  }
  RunRecord b = *store->Get("r_b");
  b.status = RunStatus::kRunning;
  REQUIRE(store->Update(b).ok());
  auto queued = store->Recover(99);
  REQUIRE(queued.ok());
  REQUIRE(queued->size() == 2);
  CHECK((*queued)[0].id == "r_a");
  CHECK((*queued)[1].id == "r_c");
  CHECK(store->Get("r_b")->status == RunStatus::kInterrupted);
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
