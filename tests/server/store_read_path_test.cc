// The store's page size (new files 16 KB, old files keep theirs) and its two sample read paths:
// the block copy used when no filter applies must give exactly what the row-by-row path gives.
#include <catch2/catch.hpp>

#include <SQLiteCpp/SQLiteCpp.h>

#include <cstring>

#include "domain_test_support.h"
#include "server/store/sqlite_run_store.h"

namespace {

using namespace rollout::server;
using rollout::test::TempDir;

constexpr int kReadPathWidth = 4;

RunRecord ReadPathRun(const std::string& id) {
  RunRecord r;
  r.id = id;
  r.scenario = "test";
  r.system = "test";
  r.created_ms = 1;
  return r;
}

// Rows [first, first + rows): t = index * 1e-3, then distinct values that show a misplaced
// column or row.
SampleBatch ReadPathBatch(const std::string& id, std::int64_t first, std::int64_t rows) {
  SampleBatch b;
  b.run_id = id;
  b.first_index = first;
  b.width = kReadPathWidth;
  for (std::int64_t i = first; i < first + rows; ++i) {
    b.values.push_back(static_cast<double>(i) * 1e-3);
    for (int c = 1; c < kReadPathWidth; ++c) b.values.push_back(static_cast<double>(i) + 0.1 * c);
  }
  b.t = static_cast<double>(first + rows - 1) * 1e-3;
  return b;
}

int FilePageSize(const std::string& path) {
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  return db.execAndGet("PRAGMA page_size").getInt();
}

std::unique_ptr<SqliteRunStore> OpenWithPages(const std::string& path, int page_size) {
  SqliteStoreOptions o;
  o.page_size = page_size;
  auto s = SqliteRunStore::Open(path, o);
  if (!s.ok()) throw std::runtime_error(s.error().message);
  return std::move(*s);
}

}  // namespace

TEST_CASE("store: new files get the configured page size, old files keep theirs", "[store]") {
  TempDir dir;
  const std::string fresh = dir.file("fresh.db");
  { auto store = OpenWithPages(fresh, SqliteStoreOptions{}.page_size); }
  CHECK(FilePageSize(fresh) == 16384);

  // A file created with 4 KB pages (as before the default changed) stays at 4 KB when it is
  // reopened with the new default, and its data is intact.
  const std::string old = dir.file("old.db");
  {
    auto store = OpenWithPages(old, 4096);
    RunRecord r = ReadPathRun("r_old");
    REQUIRE(store->Insert(r).ok());
    REQUIRE(store->AppendBatch(ReadPathBatch("r_old", 0, 300)).ok());
  }
  {
    auto store = OpenWithPages(old, 16384);
    CHECK(FilePageSize(old) == 4096);
    auto rows = store->ReadSamples("r_old", {});
    REQUIRE(rows.ok());
    CHECK(rows->rows() == 300);
    CHECK(store->IntegrityCheck().value() == "ok");
  }

  for (int bad : {0, 1000, 131072}) {
    SqliteStoreOptions o;
    o.page_size = bad;
    auto refused = SqliteRunStore::Open(dir.file("bad.db"), o);
    REQUIRE(!refused.ok());
    CHECK(refused.error().kind == ServiceError::Kind::kInvalid);
  }
}

TEST_CASE("store: the block copy read equals the row-by-row read", "[store]") {
  TempDir dir;
  auto store = OpenWithPages(dir.file("runs.db"), 16384);
  RunRecord r = ReadPathRun("r_1");
  REQUIRE(store->Insert(r).ok());
  // Uneven chunks, so index ranges start and end inside chunks.
  std::int64_t first = 0;
  for (std::int64_t n : {500, 7, 1, 333, 500, 159}) {
    REQUIRE(store->AppendBatch(ReadPathBatch("r_1", first, n)).ok());
    first += n;
  }
  const std::int64_t total = first;  // 1500

  struct Case {
    std::int64_t begin, end;
  };
  for (const Case c : {Case{0, total}, Case{0, 1}, Case{499, 501}, Case{505, 508},
                       Case{1000, 5000}, Case{1499, 1500}, Case{1500, 2000}, Case{3, 3}}) {
    INFO("rows [" << c.begin << ", " << c.end << ")");
    SampleRange block;  // no filter: the block copy
    block.begin_index = c.begin;
    block.end_index = c.end;
    SampleRange by_row = block;  // every column named: the row-by-row path
    for (int col = 0; col < kReadPathWidth; ++col) by_row.columns.push_back(col);
    auto a = store->ReadSamples("r_1", block);
    auto b = store->ReadSamples("r_1", by_row);
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    const std::int64_t expected = std::max<std::int64_t>(
        0, std::min(c.end, total) - std::min(c.begin, total));
    CHECK(a->rows() == expected);
    CHECK(a->indices == b->indices);
    // (An empty selection that touches no chunk has width 0: nothing tells the store the width.)
    if (expected > 0) CHECK(a->width == kReadPathWidth);
    REQUIRE(a->values.size() == b->values.size());
    // Bit for bit: the stored doubles, not a re-formatting of them.
    // (memcmp of an empty selection would be handed null pointers: undefined, UBSan says so.)
    CHECK((a->values.empty() ||
           std::memcmp(a->values.data(), b->values.data(), a->values.size() * sizeof(double)) == 0));
    if (expected > 0) {
      CHECK(a->indices.front() == c.begin);
      CHECK(a->values[1] == static_cast<double>(c.begin) + 0.1);
    }
  }

  // The value bound holds on the block path too.
  SampleRange capped;
  capped.max_values = 100 * kReadPathWidth;
  auto refused = store->ReadSamples("r_1", capped);
  REQUIRE(!refused.ok());
  CHECK(refused.error().kind == ServiceError::Kind::kInvalid);
  CHECK(refused.error().argument == "max_values");
}
