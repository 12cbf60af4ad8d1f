// What only the PostgreSQL store has to show, against a real server (tests/support/pg_temp.sh):
// migrations of replicas starting at once, bit-exact doubles through bytea and float8, refused
// connections that never print the password, damaged chunks, the size bound.
#include <catch2/catch.hpp>

#include <pqxx/pqxx>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <future>
#include <limits>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "postgres_server.h"
#include "server/store/postgres_ping.h"
#include "server/store/postgres_run_notices.h"
#include "server/store/postgres_run_store.h"
#include "server/store/sample_chunk.h"

namespace {

using namespace rollout::server;
using rollout::test::TempDatabase;

std::unique_ptr<PostgresRunStore> OpenPostgresStore(const std::string& uri,
                                                    PostgresStoreOptions options = {}) {
  auto s = PostgresRunStore::Open(uri, options);
  if (!s.ok()) throw std::runtime_error(s.error().message);
  return std::move(s).value();
}

RunRecord PostgresRun(const std::string& id) {
  RunRecord r;
  r.id = id;
  r.scenario = "unicycle.straight";
  r.system = "unicycle";
  r.params.Set("k", -0.0);
  r.params.Set("q0", std::vector<double>{0.1, 5e-324});
  r.status = RunStatus::kRunning;
  r.created_ms = 1714564800123;
  r.layout.channels = {{"t", "s", "time"}, {"x", "m", "x"}, {"y", "m", "y"}};
  r.layout.t_end = 1.0;
  return r;
}

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

std::int64_t CountOf(const std::string& uri, const std::string& sql) {
  pqxx::connection c(uri);
  pqxx::nontransaction q(c);
  return q.exec1(sql)[0].as<std::int64_t>();
}

}  // namespace

TEST_CASE("postgres store: replicas starting at once migrate the schema exactly once",
          "[store][postgres]") {
  TempDatabase db;
  // Eight stores opening one fresh database at the same moment: without the advisory lock two
  // would both see version 0 and one CREATE TABLE would fail (or versions be recorded twice).
  constexpr int kReplicas = 8;
  std::vector<std::future<ServiceResult<std::unique_ptr<PostgresRunStore>>>> opening;
  std::promise<void> go;
  std::shared_future<void> start = go.get_future().share();
  for (int i = 0; i < kReplicas; ++i) {
    opening.push_back(std::async(std::launch::async, [&, start] {
      start.wait();
      return PostgresRunStore::Open(db.uri());
    }));
  }
  go.set_value();
  int opened = 0;
  for (auto& f : opening) {
    auto store = f.get();
    INFO((store.ok() ? std::string() : store.error().message));
    CHECK(store.ok());
    if (store.ok()) {
      CHECK(store.value()->schema_version() == PostgresRunStore::LatestSchemaVersion());
      ++opened;
    }
  }
  CHECK(opened == kReplicas);
  CHECK(CountOf(db.uri(), "SELECT COUNT(*) FROM schema_version") ==
        PostgresRunStore::LatestSchemaVersion());
  CHECK(CountOf(db.uri(), "SELECT COUNT(DISTINCT version) FROM schema_version") ==
        PostgresRunStore::LatestSchemaVersion());
  // Reopening an up-to-date database adds nothing.
  OpenPostgresStore(db.uri());
  CHECK(CountOf(db.uri(), "SELECT COUNT(*) FROM schema_version") ==
        PostgresRunStore::LatestSchemaVersion());
}

TEST_CASE("postgres store: a store opening waits for the migration advisory lock",
          "[store][postgres]") {
  TempDatabase db;
  // The key of postgres_schema.cc ("rollout\0" as a big-endian integer), held by another
  // session as a replica in the middle of its migrations would hold it.
  const std::string key = std::to_string(0x726f6c6c6f757400LL);
  pqxx::connection holder(db.uri());
  pqxx::nontransaction hold(holder);
  hold.exec("SELECT pg_advisory_lock(" + key + ")");
  auto opening = std::async(std::launch::async, [&] { return PostgresRunStore::Open(db.uri()); });
  // 300 ms: ample for an open of an empty local database (a few ms) that did not wait.
  CHECK(opening.wait_for(std::chrono::milliseconds(300)) == std::future_status::timeout);
  CHECK(CountOf(db.uri(),
                "SELECT COUNT(*) FROM pg_locks WHERE locktype = 'advisory' AND NOT granted") == 1);
  hold.exec("SELECT pg_advisory_unlock(" + key + ")");
  REQUIRE(opening.wait_for(std::chrono::seconds(20)) == std::future_status::ready);
  auto store = opening.get();
  INFO((store.ok() ? std::string() : store.error().message));
  REQUIRE(store.ok());
  CHECK(store.value()->schema_version() == PostgresRunStore::LatestSchemaVersion());
}

TEST_CASE("postgres store: samples, times and parameters come back bit for bit",
          "[store][postgres]") {
  TempDatabase db;
  auto store = OpenPostgresStore(db.uri());
  RunRecord r = PostgresRun("r_bits");
  r.speed = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  REQUIRE(store->Insert(r).ok());

  // A quiet NaN with a payload, a signalling-pattern NaN, -0.0, the smallest denormal, the
  // largest finite, infinities, and 0.1 (not a binary fraction).
  const std::vector<double> awkward = {
      std::bit_cast<double>(std::uint64_t{0x7ff8000000123456}),
      std::bit_cast<double>(std::uint64_t{0xfff4000000000001}),
      -0.0, 5e-324, -2.2250738585072009e-308, 1.7976931348623157e308,
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 0.1};
  SampleBatch b;
  b.run_id = r.id;
  b.width = 3;
  for (std::size_t i = 0; i < awkward.size(); ++i) {
    b.values.push_back(static_cast<double>(i) / 3.0);  // t
    b.values.push_back(awkward[i]);
    b.values.push_back(awkward[awkward.size() - 1 - i]);
  }
  b.t = 1.0 / 3.0;
  b.progress = -0.0;
  b.events = {{0.1 + 0.2, "switch", "phase 2", {{"k", 5e-324}}}};
  REQUIRE(store->AppendBatch(b).ok());

  auto rows = store->ReadSamples(r.id, {});
  REQUIRE(rows.ok());
  REQUIRE(rows->values.size() == b.values.size());
  for (std::size_t i = 0; i < b.values.size(); ++i) {
    INFO("value " << i);
    CHECK(Bits(rows->values[i]) == Bits(b.values[i]));
  }
  auto got = store->Get(r.id);
  REQUIRE(got.ok());
  CHECK(Bits(got->speed) == Bits(0.1 + 0.2));
  CHECK(Bits(got->t) == Bits(1.0 / 3.0));
  CHECK(Bits(got->progress) == Bits(-0.0));
  CHECK(Bits(got->params.number("k")) == Bits(-0.0));
  REQUIRE(got->params.vector("q0").size() == 2);
  CHECK(Bits(got->params.vector("q0")[1]) == Bits(5e-324));
  auto events = store->ReadEvents(r.id, 0, 10);
  REQUIRE(events.ok());
  REQUIRE(events->size() == 1);
  CHECK(Bits((*events)[0].t) == Bits(0.1 + 0.2));
  CHECK(Bits((*events)[0].values.at(0).second) == Bits(5e-324));

  // The stored bytes are the native doubles and their CRC-32 (sample_chunk.h), as in SQLite.
  pqxx::connection c(db.uri());
  pqxx::nontransaction q(c);
  const pqxx::row chunk = q.exec1("SELECT data, crc FROM sample_chunks");
  const pqxx::binarystring data(chunk[0]);
  REQUIRE(data.size() == b.values.size() * sizeof(double));
  CHECK(std::memcmp(data.data(), b.values.data(), data.size()) == 0);
  CHECK(chunk[1].as<std::int64_t>() == ChunkCrc(b.values.data(), data.size()));
}

TEST_CASE("postgres store: run_summaries lists each figure as a number, NULL if not finite",
          "[store][postgres]") {
  TempDatabase db;
  // A database left at schema 1 (the view's value as jsonb) is brought to the latest at open.
  PostgresStoreOptions old;
  old.migrate_to = 1;
  CHECK(OpenPostgresStore(db.uri(), old)->schema_version() == 1);
  auto store = OpenPostgresStore(db.uri());
  CHECK(store->schema_version() == PostgresRunStore::LatestSchemaVersion());
  RunRecord a = PostgresRun("r_a");
  a.summary = rollout::core::Summary{{"arrival_error", 1.5e-11}, {"peak_v", 24.8}};
  RunRecord b = PostgresRun("r_b");
  b.summary = rollout::core::Summary{{"overshoot", std::numeric_limits<double>::quiet_NaN()},
                                     {"reversals", 3}};
  RunRecord queued = PostgresRun("r_q");  // no summary yet: no rows
  for (RunRecord* r : {&a, &b, &queued}) REQUIRE(store->Insert(*r).ok());

  pqxx::connection c(db.uri());
  pqxx::nontransaction q(c);
  const pqxx::result rows = q.exec(
      "SELECT run_id, key, value, pg_typeof(value)::text FROM run_summaries ORDER BY run_id, key");
  REQUIRE(rows.size() == 4);
  CHECK(rows[0][0].as<std::string>() == "r_a");
  CHECK(rows[0][1].as<std::string>() == "arrival_error");
  CHECK(rows[0][2].as<double>() == 1.5e-11);
  CHECK(rows[0][3].as<std::string>() == "double precision");
  CHECK(rows[1][2].as<double>() == 24.8);
  CHECK(rows[2][1].as<std::string>() == "overshoot");
  CHECK(rows[2][2].is_null());
  CHECK(rows[3][2].as<double>() == 3.0);
  // A GROUP BY over the figures, as the README shows for SQLite.
  CHECK(q.exec1("SELECT AVG(value) FROM run_summaries WHERE key = 'peak_v'")[0].as<double>() ==
        24.8);
}

TEST_CASE("postgres store: a damaged chunk is refused and found by the integrity check",
          "[store][postgres]") {
  TempDatabase db;
  auto store = OpenPostgresStore(db.uri());
  RunRecord r = PostgresRun("r_damaged");
  REQUIRE(store->Insert(r).ok());
  SampleBatch b;
  b.run_id = r.id;
  b.width = 2;
  b.values = {0.0, 1.0, 0.5, 2.0};
  REQUIRE(store->AppendBatch(b).ok());
  CHECK(store->IntegrityCheck().value() == "ok");
  {
    pqxx::connection c(db.uri());
    pqxx::nontransaction q(c);
    // One flipped bit in the first byte of the chunk.
    q.exec("UPDATE sample_chunks SET data = set_byte(data, 0, get_byte(data, 0) # 1)");
  }
  auto rows = store->ReadSamples(r.id, {});
  REQUIRE_FALSE(rows.ok());
  CHECK(rows.error().kind == ServiceError::Kind::kInternal);
  CHECK(rows.error().message ==
        "sample chunk 0 of run r_damaged failed its checksum (rows 0..1; the database file is "
        "damaged)");
  CHECK(store->IntegrityCheck().value() == rows.error().message);
  const StoreHealth health = store->Health();
  CHECK(health.damaged);
  CHECK(health.damaged_reads == 1);
  CHECK(health.problem == rows.error().message);
  {
    pqxx::connection c(db.uri());
    pqxx::nontransaction q(c);
    q.exec("UPDATE runs SET num_samples = 7");
  }
  CHECK(store->IntegrityCheck().value() ==
        "run r_damaged counts 7 samples but its chunks hold 2 rows");
}

TEST_CASE("postgres store: a wrong password or an absent server is named, the password never",
          "[store][postgres]") {
  TempDatabase db;
  {
    pqxx::connection c(db.uri());
    pqxx::nontransaction q(c);
    q.exec("CREATE ROLE tester LOGIN PASSWORD 'right-horse'");
  }
  const std::string host = db.uri().substr(db.uri().find("?host=") + 6);
  const std::string wrong =
      "postgresql://tester:Wrong-Battery-9@/" + db.name() + "?host=" + host;
  auto refused = PostgresRunStore::Open(wrong);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().kind == ServiceError::Kind::kUnavailable);
  const std::string& message = refused.error().message;
  INFO(message);
  CHECK(message.find("cannot open PostgreSQL database postgresql://tester:***@/" + db.name()) == 0);
  CHECK(message.find("password authentication failed for user \"tester\"") != std::string::npos);
  CHECK(message.find("Wrong-Battery-9") == std::string::npos);

  const std::string right = "postgresql://tester:right-horse@/" + db.name() + "?host=" + host;
  // The right password, but PostgreSQL 15 lets only the owner create tables in schema public.
  auto no_rights = PostgresRunStore::Open(right);
  REQUIRE_FALSE(no_rights.ok());
  CHECK(no_rights.error().message.find("permission denied for schema public") != std::string::npos);
  CHECK(no_rights.error().message.find("right-horse") == std::string::npos);

  auto absent = PostgresRunStore::Open("postgresql://rollout:pw-42@/x?host=" + host + "/no-such-dir");
  REQUIRE_FALSE(absent.ok());
  CHECK(absent.error().kind == ServiceError::Kind::kUnavailable);
  CHECK(absent.error().message.find("No such file or directory") != std::string::npos);
  CHECK(absent.error().message.find("pw-42") == std::string::npos);
}

TEST_CASE("postgres store: batches past max_db_bytes fail with the limit, final records fit",
          "[store][postgres][limit]") {
  TempDatabase db;
  PostgresStoreOptions o;
  o.max_db_bytes = 1 << 20;  // an empty PostgreSQL database is already ~7 MB: over at once
  o.size_check_period_ms = 0;
  auto store = OpenPostgresStore(db.uri(), o);
  RunRecord r = PostgresRun("r_full");
  REQUIRE(store->Insert(r).ok());
  SampleBatch b;
  b.run_id = r.id;
  b.width = 1;
  b.values = {0.0};
  auto refused = store->AppendBatch(b);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().kind == ServiceError::Kind::kUnavailable);
  CHECK(refused.error().message ==
        "database size limit of 1048576 bytes reached (store: append samples to run r_full)");
  r.status = RunStatus::kFailed;
  r.error = RunError{"store", refused.error().message};
  CHECK(store->Update(r).ok());
  CHECK(store->Get(r.id)->status == RunStatus::kFailed);
  CHECK(store->Delete(r.id).ok());

  o.max_db_bytes = std::int64_t{1} << 40;
  auto roomy = OpenPostgresStore(db.uri(), o);
  RunRecord r2 = PostgresRun("r_fits");
  REQUIRE(roomy->Insert(r2).ok());
  b.run_id = r2.id;
  CHECK(roomy->AppendBatch(b).ok());
}

TEST_CASE("postgres store: a run at rest is stored compressed, a moving one as it is, both bit "
          "for bit",
          "[store][postgres]") {
  TempDatabase db;
  auto store = OpenPostgresStore(db.uri());
  RunRecord r = PostgresRun("r_rest");
  REQUIRE(store->Insert(r).ok());
  // 500 rows at rest (only t moves; the state holds awkward values), then 500 rows of random
  // bit patterns (NaN payloads included), which no compressor can shrink.
  const double payload_nan = std::bit_cast<double>(std::uint64_t{0x7ff8000000123456});
  SampleBatch rest;
  rest.run_id = r.id;
  rest.width = 3;
  for (int i = 0; i < 500; ++i) rest.values.insert(rest.values.end(), {i * 1e-3, payload_nan, -0.0});
  rest.t = 0.499;
  REQUIRE(store->AppendBatch(rest).ok());
  SampleBatch moving;
  moving.run_id = r.id;
  moving.first_index = 500;
  moving.width = 3;
  std::mt19937_64 bits(7);
  for (int i = 0; i < 1500; ++i) moving.values.push_back(std::bit_cast<double>(bits()));
  moving.t = 1.0;
  REQUIRE(store->AppendBatch(moving).ok());

  auto rows = store->ReadSamples(r.id, {});
  REQUIRE(rows.ok());
  std::vector<double> all = rest.values;
  all.insert(all.end(), moving.values.begin(), moving.values.end());
  REQUIRE(rows->values.size() == all.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < all.size(); ++i) differing += Bits(rows->values[i]) != Bits(all[i]);
  CHECK(differing == 0);
  CHECK(store->IntegrityCheck().ok());

  // 12 000 bytes each: the resting chunk is held in well under half of that (its t column
  // still moves: a third of the bytes), the other whole.
  CHECK(CountOf(db.uri(), "SELECT octet_length(data) FROM sample_chunks WHERE first_idx = 0") ==
        12000);
  CHECK(CountOf(db.uri(), "SELECT pg_column_size(data) FROM sample_chunks WHERE first_idx = 0") <
        12000 / 2);
  CHECK(CountOf(db.uri(), "SELECT pg_column_size(data) FROM sample_chunks WHERE first_idx = 500") >=
        12000);
  CHECK(CountOf(db.uri(), "SELECT count(*) FROM pg_attribute WHERE attrelid = "
                          "'sample_chunks'::regclass AND attname = 'data' AND attcompression = 'l'") ==
        1);
}

TEST_CASE("postgres store: a replica's batches send their notices in commit order, with the "
          "database's counts",
          "[store][postgres][replicas]") {
  TempDatabase db;
  PostgresStoreOptions a;
  a.owner = "a";
  auto store = OpenPostgresStore(db.uri(), a);
  std::mutex m;
  std::vector<RunNotice> got;
  auto listening = PostgresRunNotices::Open(db.uri(), [&](const RunNotice& n) {
    std::lock_guard lock(m);
    got.push_back(n);
  });
  REQUIRE(listening.ok());
  RunRecord r = PostgresRun("r_noticed");
  r.status = RunStatus::kQueued;
  r.owner = "a";
  REQUIRE(store->Insert(r).ok());

  auto batch = [&](std::int64_t first, int rows, std::vector<rollout::core::Event> events) {
    SampleBatch b;
    b.run_id = r.id;
    b.first_index = first;
    b.width = 1;
    for (int i = 0; i < rows; ++i) b.values.push_back(static_cast<double>(first + i));
    b.t = b.values.back();
    b.events = std::move(events);
    return b;
  };
  SampleBatch first = batch(0, 10, {});  // the run starts: `changed` before `batch`
  first.started_ms = 5;
  REQUIRE(store->AppendBatch(first).ok());
  REQUIRE(store->AppendBatch(batch(10, 5, {{1.0, "switch", "a", {}}, {2.0, "switch", "b", {}}})).ok());
  REQUIRE(store->AppendBatch(batch(15, 5, {})).ok());

  // Refused batches write nothing and send nothing: a gap, an unknown run, another replica.
  auto gap = store->AppendBatch(batch(7, 5, {}));
  REQUIRE_FALSE(gap.ok());
  CHECK(gap.error().message == "store: run r_noticed has 20 samples, batch starts at 7");
  SampleBatch unknown = batch(20, 5, {});
  unknown.run_id = "r_nobody";
  CHECK(store->AppendBatch(unknown).error().kind == ServiceError::Kind::kNotFound);
  PostgresStoreOptions b_options;
  b_options.owner = "b";
  auto other = OpenPostgresStore(db.uri(), b_options);
  auto fenced = other->AppendBatch(batch(20, 5, {}));
  REQUIRE_FALSE(fenced.ok());
  CHECK(fenced.error().kind == ServiceError::Kind::kConflict);
  CHECK(fenced.error().message.find("claimed by replica a") != std::string::npos);

  // The last one, so that every notice before it has arrived when it has.
  REQUIRE(store->AppendBatch(batch(20, 1, {})).ok());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (;;) {
    {
      std::lock_guard lock(m);
      if (got.size() >= 6 || std::chrono::steady_clock::now() > deadline) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  (*listening)->StopListening();
  REQUIRE(got.size() == 6);
  using Kind = RunNotice::Kind;
  const std::vector<std::tuple<Kind, RunStatus, std::int64_t, std::int64_t>> expected = {
      {Kind::kStored, RunStatus::kQueued, 0, 0},   {Kind::kChanged, RunStatus::kRunning, 0, 0},
      {Kind::kBatch, RunStatus::kRunning, 10, 0},  {Kind::kBatch, RunStatus::kRunning, 15, 2},
      {Kind::kBatch, RunStatus::kRunning, 20, 2},  {Kind::kBatch, RunStatus::kRunning, 21, 2}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    INFO("notice " << i << ": " << FormatRunNotice(got[i]));
    CHECK(got[i].kind == std::get<0>(expected[i]));
    CHECK(got[i].status == std::get<1>(expected[i]));
    CHECK(got[i].samples == std::get<2>(expected[i]));
    CHECK(got[i].events == std::get<3>(expected[i]));
    CHECK(got[i].from == "a");
    CHECK(got[i].run_id == r.id);
  }
  auto stored = store->Get(r.id);
  REQUIRE(stored.ok());
  CHECK(stored->status == RunStatus::kRunning);
  CHECK(stored->started_ms == 5);
  CHECK(stored->num_samples == 21);
  CHECK(stored->num_events == 2);
  CHECK(stored->t == 20.0);
}

TEST_CASE("postgres store: the readiness ping answers within its deadline when the network "
          "swallows the connection",
          "[store][postgres][health]") {
  TempDatabase db;
  auto reached = PingPostgres(ParseDbUri(db.uri()).value(), std::chrono::milliseconds(2000));
  CHECK(reached.ok());

  // A listening socket nobody accepts from: the kernel completes the handshake and then nothing
  // ever answers, as with a database behind a black-holing firewall.
  const int hole = socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(hole >= 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(bind(hole, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  REQUIRE(listen(hole, 4) == 0);
  socklen_t len = sizeof a;
  REQUIRE(getsockname(hole, reinterpret_cast<sockaddr*>(&a), &len) == 0);
  const std::string port = std::to_string(ntohs(a.sin_port));
  const auto uri = ParseDbUri("postgresql://rollout:pw-77@127.0.0.1:" + port + "/x").value();
  const auto start = std::chrono::steady_clock::now();
  auto swallowed = PingPostgres(uri, std::chrono::milliseconds(300));
  const auto took = std::chrono::steady_clock::now() - start;
  close(hole);
  REQUIRE_FALSE(swallowed.ok());
  CHECK(swallowed.error().kind == ServiceError::Kind::kUnavailable);
  CHECK(swallowed.error().message ==
        "store: ping: the database did not answer within 300 ms");
  CHECK(took >= std::chrono::milliseconds(290));
  CHECK(took < std::chrono::milliseconds(1500));

  // Nothing listens there now: refused at once, libpq's reason named, the password not.
  auto refused = PingPostgres(uri, std::chrono::milliseconds(2000));
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("Connection refused") != std::string::npos);
  CHECK(refused.error().message.find("pw-77") == std::string::npos);
}
