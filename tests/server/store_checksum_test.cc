// Sample chunk checksums (defect 11): bytes overwritten inside a stored chunk pass SQLite's
// integrity_check, so without a checksum they were served as wrong values. Every read now
// checks the chunk's CRC-32 and refuses a damaged one with a clear error, /api/health says the
// database is damaged, and files of schema 2 get their checksums at open.
#include <catch2/catch.hpp>

#include <sqlite3.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "domain_test_support.h"
#include "http_client.h"
#include "server/store/sqlite_run_store.h"
#include "test_server.h"

namespace {

using namespace rollout::server;
using rollout::test::OpenStore;
using rollout::test::TempDir;

// A finished run of 3 chunks x 100 rows x 3 values, value(i, c) = i + c / 8 (exact in binary).
RunRecord StoreChecksumRun(SqliteRunStore& store, const std::string& id) {
  RunRecord r;
  r.id = id;
  r.scenario = "unicycle.straight";
  r.system = "unicycle";
  r.status = RunStatus::kRunning;
  r.created_ms = 1;
  r.layout.channels = {{"t", "", ""}, {"x", "", ""}, {"y", "", ""}};
  REQUIRE(store.Insert(r).ok());
  for (int chunk = 0; chunk < 3; ++chunk) {
    SampleBatch b;
    b.run_id = id;
    b.first_index = chunk * 100;
    b.width = 3;
    for (int i = chunk * 100; i < chunk * 100 + 100; ++i) {
      for (int c = 0; c < 3; ++c) b.values.push_back(i + c / 8.0);
    }
    REQUIRE(store.AppendBatch(b).ok());
  }
  r.status = RunStatus::kSucceeded;
  REQUIRE(store.Update(r).ok());
  return r;
}

// Overwrites 8 bytes at `offset` of the blob of the chunk starting at `first_idx`, through a raw
// sqlite3 connection that knows nothing of checksums (a bug, a tool, a bad sector: the same).
void OverwriteChunkBytes(const std::string& path, const std::string& id, int first_idx,
                         std::size_t offset) {
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK);
  sqlite3_stmt* read = nullptr;
  REQUIRE(sqlite3_prepare_v2(db,
                             "SELECT data FROM sample_chunks WHERE run_seq = (SELECT seq FROM "
                             "runs WHERE id = ?1) AND first_idx = ?2",
                             -1, &read, nullptr) == SQLITE_OK);
  sqlite3_bind_text(read, 1, id.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int(read, 2, first_idx);
  REQUIRE(sqlite3_step(read) == SQLITE_ROW);
  const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(read, 0));
  std::vector<unsigned char> blob(p, p + sqlite3_column_bytes(read, 0));
  sqlite3_finalize(read);
  REQUIRE(offset + 8 <= blob.size());
  const double wrong = 1234.5;
  std::memcpy(blob.data() + offset, &wrong, 8);
  sqlite3_stmt* write = nullptr;
  REQUIRE(sqlite3_prepare_v2(db,
                             "UPDATE sample_chunks SET data = ?3 WHERE run_seq = (SELECT seq "
                             "FROM runs WHERE id = ?1) AND first_idx = ?2",
                             -1, &write, nullptr) == SQLITE_OK);
  sqlite3_bind_text(write, 1, id.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int(write, 2, first_idx);
  sqlite3_bind_blob(write, 3, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
  REQUIRE(sqlite3_step(write) == SQLITE_DONE);
  REQUIRE(sqlite3_changes(db) == 1);
  sqlite3_finalize(write);
  sqlite3_close(db);
}

}  // namespace

TEST_CASE("regression: a sample chunk with overwritten bytes is an error, never wrong numbers",
          "[store][checksum]") {
  TempDir dir;
  const std::string path = dir.file("crc.db");
  auto store = OpenStore(path);
  StoreChecksumRun(*store, "r_crc");
  REQUIRE(store->ReadSamples("r_crc", {}).ok());
  CHECK_FALSE(store->Health().damaged);

  // Row 150, column 1 of the second chunk (rows 100..199).
  OverwriteChunkBytes(path, "r_crc", 100, (50 * 3 + 1) * sizeof(double));
  // What the checksum adds: SQLite's own check finds nothing wrong with the file.
  auto integrity = store->IntegrityCheck();
  REQUIRE(integrity.ok());
  CHECK(*integrity == "ok");

  auto all = store->ReadSamples("r_crc", {});
  REQUIRE_FALSE(all.ok());
  CHECK(all.error().kind == ServiceError::Kind::kInternal);
  CHECK(all.error().message ==
        "sample chunk 100 of run r_crc failed its checksum (rows 100..199; the database file is "
        "damaged)");
  // Every read path that touches the chunk refuses it: decimated, one column, a time window.
  SampleRange decimated;
  decimated.every = 7;
  decimated.columns = {0, 1};
  CHECK_FALSE(store->ReadSamples("r_crc", decimated).ok());
  SampleRange window;
  window.t_from = 120;
  window.t_to = 130;
  CHECK_FALSE(store->ReadSamples("r_crc", window).ok());
  // Undamaged chunks still read, bit-exact.
  SampleRange first;
  first.end_index = 100;
  auto ok = store->ReadSamples("r_crc", first);
  REQUIRE(ok.ok());
  REQUIRE(ok->rows() == 100);
  CHECK(ok->values[99 * 3 + 2] == 99.25);

  const StoreHealth health = store->Health();
  CHECK(health.damaged);
  CHECK(health.damaged_reads == 3);
  CHECK_THAT(health.problem, Catch::Contains("sample chunk 100 of run r_crc failed its checksum"));
}

TEST_CASE("store: a schema 2 file gets the checksums of its chunks at open", "[store][checksum]") {
  TempDir dir;
  const std::string path = dir.file("old.db");
  {
    SqliteStoreOptions v2;
    v2.migrate_to = 2;
    auto old = OpenStore(path, v2);
    REQUIRE(old->schema_version() == 2);
    StoreChecksumRun(*old, "r_old");
  }
  auto store = OpenStore(path);
  CHECK(store->schema_version() == SqliteRunStore::LatestSchemaVersion());
  CHECK(store->schema_version() >= 3);
  auto rows = store->ReadSamples("r_old", {});
  REQUIRE(rows.ok());
  REQUIRE(rows->rows() == 300);
  for (int i = 0; i < 300; ++i) {
    REQUIRE(rows->values[static_cast<size_t>(i) * 3 + 1] == i + 0.125);
  }
  // The backfilled checksums are real ones: damage in an old chunk is found too.
  OverwriteChunkBytes(path, "r_old", 200, 0);
  auto damaged = store->ReadSamples("r_old", {});
  REQUIRE_FALSE(damaged.ok());
  CHECK_THAT(damaged.error().message,
             Catch::StartsWith("sample chunk 200 of run r_old failed its checksum"));
}

TEST_CASE("http: a damaged chunk is a 500 problem and /api/health reports the damage",
          "[store][checksum][http]") {
  TempDir dir;
  auto config = rollout::testing::TestConfig(dir);
  rollout::testing::TestServer server(config);
  rollout::testing::HttpClient client(server.port());
  auto healthy = client.Get("/api/health").json();
  CHECK(healthy.at("status") == "ok");
  CHECK(healthy.at("database").at("status") == "ok");

  auto posted = client.Post("/api/runs", R"({"scenario":"arm3.no_subtask","params":{"duration":1,"output_dt":1e-3}})");
  REQUIRE(posted.status == 202);
  const std::string id = posted.json().at("id");
  for (int i = 0; i < 3000; ++i) {
    const auto run = client.Get("/api/runs/" + id).json();
    if (run.at("status") != "queued" && run.at("status") != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(client.Get("/api/runs/" + id).json().at("status") == "succeeded");
  REQUIRE(client.Get("/api/runs/" + id + "/samples").status == 200);

  OverwriteChunkBytes(config.db, id, 0, 0);
  auto samples = client.Get("/api/runs/" + id + "/samples");
  CHECK(samples.status == 500);
  CHECK_THAT(samples.json().at("detail").get<std::string>(),
             Catch::StartsWith("sample chunk 0 of run " + id + " failed its checksum"));
  auto csv = client.Get("/api/runs/" + id + "/samples?format=csv");
  CHECK(csv.status == 500);
  auto health = client.Get("/api/health");
  CHECK(health.status == 200);
  CHECK(health.json().at("status") == "degraded");
  CHECK(health.json().at("database").at("status") == "damaged");
  CHECK_THAT(health.json().at("database").at("problem").get<std::string>(),
             Catch::Contains("failed its checksum"));
}
