#include "server/store/postgres_schema.h"

#include <pqxx/pqxx>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace rollout::server {
namespace {

// "rollout\0" as a big-endian integer: the advisory lock key of the migrations (advisory locks
// are per database, so other applications on the server do not share it).
constexpr long long kMigrationLock = 0x726f6c6c6f757400LL;

// Migrations, applied in order; migration i brings the database to schema version i + 1. Never
// edit a published one: add a new one.
//
// The JSON columns are text, as in SQLite: the documents are kept as written (jsonb would turn
// -0.0 into 0 and reformat numbers); the summary filter and the view parse them with ::jsonb.
// Sample chunk data is stored uncompressed out of line (STORAGE EXTERNAL): doubles do not
// compress, and PostgreSQL would try for every chunk.
const std::vector<const char*>& PostgresMigrations() {
  static const std::vector<const char*> m = {
      // 1: runs, sample chunks, events, the list filters' indices, the run_summaries view.
      R"sql(
        CREATE TABLE runs (
          seq         BIGSERIAL PRIMARY KEY,
          id          TEXT NOT NULL UNIQUE,
          scenario    TEXT NOT NULL,
          system      TEXT NOT NULL,
          params      TEXT NOT NULL,
          seed        BIGINT NOT NULL,
          mode        TEXT NOT NULL,
          speed       DOUBLE PRECISION NOT NULL,
          status      TEXT NOT NULL,
          label       TEXT NOT NULL DEFAULT '',
          created_ms  BIGINT NOT NULL,
          started_ms  BIGINT NOT NULL DEFAULT 0,
          finished_ms BIGINT NOT NULL DEFAULT 0,
          t           DOUBLE PRECISION NOT NULL DEFAULT 0,
          progress    DOUBLE PRECISION NOT NULL DEFAULT 0,
          num_samples BIGINT NOT NULL DEFAULT 0,
          num_events  BIGINT NOT NULL DEFAULT 0,
          layout      TEXT NOT NULL,
          summary     TEXT,
          error       TEXT,
          end_status  TEXT);
        CREATE TABLE sample_chunks (
          run_seq   BIGINT NOT NULL REFERENCES runs(seq) ON DELETE CASCADE,
          first_idx BIGINT NOT NULL,
          n_rows    BIGINT NOT NULL,
          width     INTEGER NOT NULL,
          t_first   DOUBLE PRECISION NOT NULL,
          t_last    DOUBLE PRECISION NOT NULL,
          data      BYTEA NOT NULL,
          crc       BIGINT NOT NULL,
          PRIMARY KEY (run_seq, first_idx));
        ALTER TABLE sample_chunks ALTER COLUMN data SET STORAGE EXTERNAL;
        CREATE TABLE events (
          run_seq BIGINT NOT NULL REFERENCES runs(seq) ON DELETE CASCADE,
          idx     BIGINT NOT NULL,
          t       DOUBLE PRECISION NOT NULL,
          type    TEXT NOT NULL,
          detail  TEXT NOT NULL,
          vals    TEXT NOT NULL,
          PRIMARY KEY (run_seq, idx));
        CREATE INDEX runs_by_status   ON runs(status, seq);
        CREATE INDEX runs_by_scenario ON runs(scenario, seq);
        CREATE INDEX runs_by_system   ON runs(system, seq);
        CREATE INDEX runs_by_label    ON runs(label, seq);
        CREATE INDEX runs_by_created  ON runs(created_ms);
        CREATE VIEW run_summaries AS
          SELECT r.id AS run_id, r.scenario, r.system, r.status, r.label, r.seed,
                 r.created_ms, r.finished_ms, s.key AS key, s.value AS value
          FROM runs AS r, jsonb_each(r.summary::jsonb) AS s
          WHERE r.summary IS NOT NULL AND jsonb_typeof(r.summary::jsonb) = 'object';
      )sql",
      // 2: run_summaries' value as a number (double precision), NULL for a figure that was not
      // finite (the codec writes those as JSON null), as SQLite's json_each gives them; version
      // 1 showed the jsonb value itself, which a reader cannot compare or average.
      R"sql(
        DROP VIEW run_summaries;
        CREATE VIEW run_summaries AS
          SELECT r.id AS run_id, r.scenario, r.system, r.status, r.label, r.seed,
                 r.created_ms, r.finished_ms, s.key AS key,
                 CASE WHEN jsonb_typeof(s.value) = 'number' THEN (s.value #>> '{}')::float8
                 END AS value
          FROM runs AS r, jsonb_each(r.summary::jsonb) AS s
          WHERE r.summary IS NOT NULL AND jsonb_typeof(r.summary::jsonb) = 'object';
      )sql",
      // 3: studies (server/studies/study_store.h), as migration 5 of the SQLite store: a member
      // run names its study and member index and the rows it keeps (-1 every row); deleting a
      // study's runs deletes their chunks and events (ON DELETE CASCADE above).
      R"sql(
        ALTER TABLE runs ADD COLUMN study_id TEXT;
        ALTER TABLE runs ADD COLUMN member_idx BIGINT;
        ALTER TABLE runs ADD COLUMN keep_rows BIGINT NOT NULL DEFAULT -1;
        CREATE INDEX study_member_runs ON runs(study_id, member_idx) WHERE study_id IS NOT NULL;
        CREATE TABLE studies (
          seq         BIGSERIAL PRIMARY KEY,
          id          TEXT NOT NULL UNIQUE,
          scenario    TEXT NOT NULL,
          label       TEXT NOT NULL DEFAULT '',
          spec        TEXT NOT NULL,
          status      TEXT NOT NULL,
          members     BIGINT NOT NULL,
          created_ms  BIGINT NOT NULL,
          finished_ms BIGINT NOT NULL DEFAULT 0);
        CREATE INDEX studies_by_status   ON studies(status, seq);
        CREATE INDEX studies_by_scenario ON studies(scenario, seq);
        CREATE INDEX studies_by_label    ON studies(label, seq);
      )sql",
      // 4: replicas on one database (run_claims.h). A replica names itself in `replicas` and
      // renews its lease there; a run's `owner` is the replica that claimed it, a study's the
      // replica that schedules its members. run_claims keeps every claim, for the audit of "one
      // execution per run". The partial index serves the claim query (queued, unowned).
      R"sql(
        CREATE TABLE replicas (
          id             TEXT PRIMARY KEY,
          started_ms     BIGINT NOT NULL,
          lease_until_ms BIGINT NOT NULL);
        ALTER TABLE runs ADD COLUMN owner TEXT;
        ALTER TABLE studies ADD COLUMN owner TEXT;
        CREATE INDEX runs_claimable ON runs(mode, (study_id IS NOT NULL), seq)
          WHERE status = 'queued' AND owner IS NULL;
        CREATE INDEX runs_by_owner ON runs(owner) WHERE owner IS NOT NULL;
        CREATE TABLE run_claims (
          run_seq    BIGINT NOT NULL REFERENCES runs(seq) ON DELETE CASCADE,
          owner      TEXT NOT NULL,
          claimed_ms BIGINT NOT NULL);
        CREATE INDEX run_claims_by_run ON run_claims(run_seq);
      )sql",
      // 5: sample chunks compressed with LZ4 when that makes them smaller (lossless, so the
      // round trip stays bit-exact). A run's stationary stretch (a robot at rest after t_f)
      // repeats its rows, and each chunk is out of line in ~2 KB TOAST rows, each a heap and an
      // index insert: a 30 s unicycle run stores ~10x fewer of them. Moving data compresses by
      // ~15 % and costs LZ4's fast give-up. A server built without LZ4 keeps the chunks as
      // they were (the block rolls back to its start, manual 43.6.8).
      R"sql(
        DO $$
        BEGIN
          ALTER TABLE sample_chunks ALTER COLUMN data SET COMPRESSION lz4;
          ALTER TABLE sample_chunks ALTER COLUMN data SET STORAGE EXTENDED;
        EXCEPTION WHEN feature_not_supported THEN
          RAISE NOTICE 'no LZ4 in this PostgreSQL server: sample chunks stay uncompressed';
        END $$;
      )sql",
  };
  return m;
}

}  // namespace

int LatestPostgresSchemaVersion() { return static_cast<int>(PostgresMigrations().size()); }

int MigratePostgres(pqxx::connection& connection, int target) {
  const int latest = LatestPostgresSchemaVersion();
  target = target > 0 ? std::min(target, latest) : latest;
  pqxx::work tx(connection);
  tx.exec("SELECT pg_advisory_xact_lock(" + std::to_string(kMigrationLock) + ")");
  tx.exec("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL)");
  const int version = tx.exec1("SELECT COALESCE(MAX(version), 0) FROM schema_version")[0].as<int>();
  if (version > latest) {
    throw std::runtime_error("the database has schema version " + std::to_string(version) +
                             ", newer than this build's " + std::to_string(latest));
  }
  for (int v = version; v < target; ++v) {
    tx.exec(PostgresMigrations()[static_cast<std::size_t>(v)]);
    tx.exec_params0("INSERT INTO schema_version (version) VALUES ($1)", v + 1);
  }
  tx.commit();
  return std::max(version, target);
}

}  // namespace rollout::server
