#pragma once
// The PostgreSQL store's schema and its migrations (the same tables and meaning as the SQLite
// store's, sqlite_run_store.cc: runs, sample_chunks in the sample_chunk.h format, events, the
// run_summaries view).
//
// Migrate() applies the missing migrations in ONE transaction that first takes a transaction-level
// advisory lock (pg_advisory_xact_lock, PostgreSQL manual 9.27.10): replicas starting at once
// queue on the lock, the first migrates, the others then find the schema current. DDL is
// transactional in PostgreSQL, so a failed migration leaves the database as it was.
#include <pqxx/connection>

namespace rollout::server {

// The schema version this build writes (the number of migrations).
int LatestPostgresSchemaVersion();

// Brings the database to version `target` (0: latest) and returns the version it is at. Throws
// pqxx exceptions; std::runtime_error if the database is newer than this build.
int MigratePostgres(pqxx::connection& connection, int target = 0);

}  // namespace rollout::server
