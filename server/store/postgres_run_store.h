#pragma once
// RunStore on a PostgreSQL database (libpqxx 6.4), chosen by --db postgresql://... (db_uri.h).
// The same tables, chunk format and meaning as the SQLite store (postgres_schema.h,
// sample_chunk.h); the store's tests are one suite run against both.
//
// - Migrations at Open under an advisory lock, so replicas starting at once do not race.
// - Every call borrows a connection from a pool (postgres_connections.h) and runs in one
//   transaction: a batch's samples, events and the run's counters commit together.
// - Doubles outside the sample chunks (t, progress, speed) travel as shortest round-trip text,
//   so they read back bit for bit as well (NaN payloads aside: PostgreSQL has one NaN).
// - Failures: a lost or refused connection, a full disk, a busy server (serialization failure,
//   deadlock, too many connections) are kUnavailable; no message contains the URI's password.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "server/store/db_uri.h"
#include "server/store/postgres_connections.h"
#include "server/store/run_notices.h"
#include "server/store/run_store.h"

namespace rollout::server {

struct PostgresStoreOptions {
  int max_idle_connections = 8;  // kept open between calls (more are opened while busy)
  int migrate_to = 0;            // 0: latest schema; tests may stop at an older version
  // SERVER-WIDE SIZE BOUND, as SqliteStoreOptions::max_db_bytes: once the database
  // (pg_database_size, read at most every size_check_period_ms) holds more than this many bytes,
  // sample batches are refused with "database size limit of N bytes reached"; a run's final
  // record, recovery and deletes still work, so a run stopped by it is stored `failed` and space
  // can be freed. >= 1 MiB.
  std::int64_t max_db_bytes = std::int64_t{10} << 30;  // 10 GiB
  int size_check_period_ms = 1000;
  // Ping (the readiness of /api/health) answers within this: a connection of its own, so a
  // black-holed network cannot hold the thread that asked (postgres_ping.h).
  int ping_deadline_ms = 2000;
  // FENCING (replicas, run_claims.h): set to the replica's id, the store refuses (kConflict) a
  // batch, an end or an update of a run that another replica has claimed since, so a replica
  // whose lease ran out while it was cut off cannot write into a run that is now someone
  // else's. An update of a queued run nobody has claimed (a cancel) is allowed to anyone.
  // Empty: no fencing (one server on the database). With an owner, every write also sends its
  // notice to the other replicas (run_notices.h).
  std::string owner;
};

class PostgresRunStore final : public RunStore {
 public:
  // Connects, migrates, and checks the connection. kInvalid for a URI that is not a PostgreSQL
  // one; kUnavailable if the server cannot be reached or refuses (a wrong password names the
  // user and the reason, never the password).
  static ServiceResult<std::unique_ptr<PostgresRunStore>> Open(const std::string& uri,
                                                               PostgresStoreOptions options = {});
  ~PostgresRunStore() override;

  static int LatestSchemaVersion();
  int schema_version() const { return schema_version_; }

  ServiceResult<Done> Insert(RunRecord& run) override;
  ServiceResult<Done> Update(const RunRecord& run) override;
  ServiceResult<RunRecord> Get(const std::string& id) override;
  ServiceResult<RunPage> List(const RunFilter& filter) override;
  ServiceResult<Done> Delete(const std::string& id) override;
  ServiceResult<Done> AppendBatch(const SampleBatch& batch) override;
  ServiceResult<Done> InsertMany(std::vector<RunRecord>& runs) override;
  ServiceResult<Done> Finish(const SampleBatch& last, const RunRecord& final_record) override;
  ServiceResult<SampleRows> ReadSamples(const std::string& id, const SampleRange& range) override;
  ServiceResult<std::vector<core::Event>> ReadEvents(const std::string& id, std::int64_t begin,
                                                     std::int64_t end) override;
  ServiceResult<std::vector<RunRecord>> Recover(std::int64_t now_ms) override;
  // PostgreSQL checks its own pages; this checks what it cannot: every sample chunk's size and
  // checksum, and that each run's sample count equals its chunks' rows. "ok" or the first problem.
  ServiceResult<std::string> IntegrityCheck() override;
  ServiceResult<Done> Ping() override;
  // Cheap (no I/O): what reads so far found (a chunk failing its checksum, a page PostgreSQL
  // reports corrupt).
  StoreHealth Health() override;

 private:
  PostgresRunStore(DbUri uri, PostgresStoreOptions options);
  template <class F>
  auto Guarded(const std::string& what, F&& f) -> decltype(f());
  ServiceResult<Done> UpdateOnce(const RunRecord& run);
  // The statements of AppendBatch and Update inside the caller's transaction.
  ServiceResult<Done> AppendBatchIn(pqxx::transaction_base& tx, const SampleBatch& b);
  // A batch of rows without events in one statement (one round trip): the checks, the chunk,
  // the counters and the notices of AppendBatchIn.
  ServiceResult<Done> AppendSamplesAlone(pqxx::connection& connection, const SampleBatch& b);
  ServiceResult<Done> UpdateIn(pqxx::transaction_base& tx, const RunRecord& run);
  ServiceResult<Done> InsertIn(pqxx::transaction_base& tx, RunRecord& run);
  // CheckSize for a batch that adds rows (a batch of events or progress only always fits).
  std::optional<ServiceError> SizeRefusal(pqxx::connection& connection, const SampleBatch& b);
  // kUnavailable once the database is larger than max_db_bytes.
  std::optional<ServiceError> CheckSize(pqxx::connection& connection);
  // With an owner (replicas): the notice of this write to the other replicas, sent when the
  // transaction commits (postgres_run_notices.h).
  void NotifyIn(pqxx::transaction_base& tx, RunNotice notice);
  void NoteDamage(const std::string& problem);

  DbUri uri_;
  PostgresStoreOptions options_;
  PostgresConnections connections_;
  int schema_version_ = 0;
  std::mutex size_mutex_;
  std::int64_t size_bytes_ = 0;
  std::int64_t size_checked_ms_ = 0;
  std::mutex health_mutex_;
  StoreHealth health_;
};

}  // namespace rollout::server
