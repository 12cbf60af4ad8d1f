// The run_summaries view (migration 4), queried from a real file with the SQLite API as a
// person with sqlite3 or Python would (README, "The database file").
#include <catch2/catch.hpp>

#include <SQLiteCpp/SQLiteCpp.h>

#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "domain_test_support.h"
#include "server/store/sqlite_run_store.h"

namespace {

using namespace rollout::server;

RunRecord SummaryRun(const std::string& id, const std::string& scenario, std::int64_t created_ms,
                     std::optional<rollout::core::Summary> summary) {
  RunRecord r;
  r.id = id;
  r.scenario = scenario;
  r.system = scenario.substr(0, scenario.find('.'));
  r.seed = 7;
  r.created_ms = created_ms;
  r.summary = std::move(summary);
  return r;
}

}  // namespace

TEST_CASE("store: run_summaries lists each run's summary figures, one row per key", "[store]") {
  rollout::test::TempDir dir;
  const std::string path = dir.file("rollout.db");
  auto store = rollout::test::OpenStore(path);
  REQUIRE(store->schema_version() >= 4);
  using rollout::core::Summary;
  auto a = SummaryRun("r_a", "unicycle.straight", 10,
                      Summary{{"arrival_error", 1.5e-11}, {"peak_v", 24.8}});
  // A non-finite figure is stored as JSON null.
  auto b = SummaryRun("r_b", "ball_plate.position", 20,
                      Summary{{"final_error", 0.002},
                              {"reversals", 3},
                              {"overshoot", std::numeric_limits<double>::quiet_NaN()}});
  auto queued = SummaryRun("r_q", "unicycle.straight", 30, std::nullopt);  // no summary yet
  for (RunRecord* r : {&a, &b, &queued}) REQUIRE(store->Insert(*r).ok());
  a.status = RunStatus::kSucceeded;
  a.summary = Summary{{"arrival_error", 1.5e-11}, {"peak_v", 24.8}};
  REQUIRE(store->Update(a).ok());
  store.reset();

  SQLite::Database db(path, SQLite::OPEN_READONLY);
  SQLite::Statement q(db,
                      "SELECT run_id, scenario, system, status, key, value, typeof(value) "
                      "FROM run_summaries ORDER BY run_id, key");
  std::vector<std::tuple<std::string, std::string, std::string, std::string>> rows;
  std::map<std::string, double> values;
  while (q.executeStep()) {
    const std::string run = q.getColumn(0).getString(), key = q.getColumn(4).getString();
    rows.emplace_back(run, q.getColumn(1).getString(), q.getColumn(3).getString(), key);
    if (q.getColumn(6).getString() != "null") values[run + "." + key] = q.getColumn(5).getDouble();
  }
  using Row = std::tuple<std::string, std::string, std::string, std::string>;
  CHECK(rows == std::vector<Row>{{"r_a", "unicycle.straight", "succeeded", "arrival_error"},
                                 {"r_a", "unicycle.straight", "succeeded", "peak_v"},
                                 {"r_b", "ball_plate.position", "queued", "final_error"},
                                 {"r_b", "ball_plate.position", "queued", "overshoot"},
                                 {"r_b", "ball_plate.position", "queued", "reversals"}});
  CHECK(values.at("r_a.arrival_error") == 1.5e-11);  // REAL, bit for bit through JSON text
  CHECK(values.at("r_b.reversals") == 3.0);
  CHECK(values.count("r_b.overshoot") == 0);  // a non-finite figure is JSON null: SQL NULL

  // The README's pivot: one column per figure for one scenario.
  SQLite::Statement pivot(db,
                          "SELECT run_id, MAX(CASE key WHEN 'arrival_error' THEN value END), "
                          "MAX(CASE key WHEN 'peak_v' THEN value END) FROM run_summaries "
                          "WHERE scenario = 'unicycle.straight' GROUP BY run_id");
  REQUIRE(pivot.executeStep());
  CHECK(pivot.getColumn(0).getString() == "r_a");
  CHECK(pivot.getColumn(1).getDouble() == 1.5e-11);
  CHECK(pivot.getColumn(2).getDouble() == 24.8);
  CHECK_FALSE(pivot.executeStep());
}

TEST_CASE("store: a version-2 file gets the run_summaries view when opened", "[store]") {
  rollout::test::TempDir dir;
  const std::string path = dir.file("v2.db");
  {
    SqliteStoreOptions v2;
    v2.migrate_to = 2;
    auto store = rollout::test::OpenStore(path, v2);
    auto r = SummaryRun("r_old", "arm3.no_subtask", 5, rollout::core::Summary{{"final_error", 0.25}});
    REQUIRE(store->Insert(r).ok());
  }
  auto count = [&](const std::string& sql) {
    SQLite::Database db(path, SQLite::OPEN_READONLY);
    return db.execAndGet(sql).getInt64();
  };
  CHECK(count("SELECT COUNT(*) FROM sqlite_master WHERE type = 'view' AND name = 'run_summaries'") == 0);
  rollout::test::OpenStore(path);
  CHECK(count("SELECT COUNT(*) FROM sqlite_master WHERE type = 'view' AND name = 'run_summaries'") == 1);
  CHECK(count("SELECT COUNT(*) FROM run_summaries WHERE run_id = 'r_old' AND key = 'final_error' "
              "AND value = 0.25") == 1);
}
