#include "server/store/postgres_run_claims.h"

#include <pqxx/pqxx>

#include <utility>

#include "server/store/postgres_errors.h"
#include "server/store/postgres_rows.h"
#include "server/store/postgres_run_notices.h"
#include "server/store/run_columns.h"

namespace rollout::server {
namespace {

// "sweep\0\0\0" as a big-endian integer: one sweeper at a time, so that the replicas found
// expired are decided once and their runs are handed back once.
constexpr long long kSweepLock = 0x7377656570000000LL;

// The runs a sweep takes from expired owners: unfinished, and owned by a replica whose lease ran
// out ($1 now, $2 this replica), by this replica's previous life ($3, at start-up), by a replica
// that has no row (it left, or never registered), or running with no owner at all (written by a
// server of schema version 3, before there were claims).
constexpr const char* kOrphaned =
    "status IN ('queued', 'running') AND ("
    " owner IN (SELECT id FROM replicas WHERE lease_until_ms < $1 AND id <> $2)"
    " OR ($3 AND owner = $2)"
    " OR (owner IS NOT NULL AND owner NOT IN (SELECT id FROM replicas))"
    " OR (owner IS NULL AND status = 'running'))";

// The runs `which` selects (a condition on runs.seq, with the parameters `params`) go back to
// the queue unowned, to run again from the start: their partial rows and events are deleted,
// and each change is noticed by the other replicas when the transaction commits. Returns how
// many.
template <class... Params>
std::int64_t HandBack(pqxx::transaction_base& tx, const std::string& from,
                      const std::string& which, const Params&... params) {
  tx.exec_params0("DELETE FROM sample_chunks WHERE run_" + which, params...);
  tx.exec_params0("DELETE FROM events WHERE run_" + which, params...);
  const pqxx::result back = tx.exec_params(
      "UPDATE runs SET status = 'queued', owner = NULL, started_ms = 0, t = 0, progress = 0, "
      "num_samples = 0, num_events = 0, summary = NULL, error = NULL, end_status = NULL "
      "WHERE " + which + " RETURNING id, COALESCE(study_id, '')", params...);
  for (const auto& row : back) {
    NotifyRunIn(tx, RunNotice::Of(RunNotice::Kind::kChanged, from, row[0].as<std::string>(),
                                  RunStatus::kQueued, row[1].as<std::string>()));
  }
  return static_cast<std::int64_t>(back.size());
}

}  // namespace

template <class F>
auto PostgresRunClaims::Guarded(const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (...) {
    return CurrentPostgresFailure(what, uri_).error;
  }
}

PostgresRunClaims::PostgresRunClaims(DbUri uri, std::string replica, std::int64_t lease_ms)
    : uri_(std::move(uri)),
      replica_(std::move(replica)),
      lease_ms_(lease_ms),
      // Every worker claims while idle, and the heartbeat renews: kept open, not reconnected.
      connections_(uri_.target, 16) {}

ServiceResult<std::unique_ptr<PostgresRunClaims>> PostgresRunClaims::Open(const std::string& uri,
                                                                        std::string replica,
                                                                        std::int64_t lease_ms) {
  if (replica.empty()) return ServiceError::Invalid("a replica needs a non-empty replica id");
  if (lease_ms < 100 || lease_ms > 3'600'000) {
    return ServiceError::Invalid("the lease must be in [0.1, 3600] s, got " +
                                 std::to_string(lease_ms) + " ms");
  }
  auto parsed = ParseDbUri(uri, "database URI");
  if (!parsed.ok()) return parsed.error();
  if (parsed->kind != DbUri::Kind::kPostgres) {
    return ServiceError::Invalid("not a PostgreSQL URI: " + parsed->display);
  }
  return std::unique_ptr<PostgresRunClaims>(
      new PostgresRunClaims(*parsed, std::move(replica), lease_ms));
}

ServiceResult<Done> PostgresRunClaims::Renew(std::int64_t now_ms) {
  return Guarded("replica " + replica_ + ": lease renewal", [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    tx.exec_params0(
        "INSERT INTO replicas (id, started_ms, lease_until_ms) VALUES ($1, $2, $3) "
        "ON CONFLICT (id) DO UPDATE SET lease_until_ms = EXCLUDED.lease_until_ms",
        replica_, now_ms, now_ms + lease_ms_);
    tx.commit();
    return Done{};
  });
}

ServiceResult<std::optional<RunRecord>> PostgresRunClaims::ClaimNext(RunMode mode,
                                                                     std::int64_t now_ms) {
  return Guarded("replica " + replica_ + ": claim",
                 [&]() -> ServiceResult<std::optional<RunRecord>> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    // The inner SELECT matches runs_claimable (postgres_schema.cc) and locks one row; rows
    // other replicas hold locked are skipped, not waited for.
    const pqxx::result r = tx.exec_params(
        std::string("UPDATE runs SET owner = $1 WHERE seq = (SELECT seq FROM runs "
                    "WHERE status = 'queued' AND owner IS NULL AND mode = $2 "
                    "ORDER BY (study_id IS NOT NULL), seq LIMIT 1 FOR UPDATE SKIP LOCKED) "
                    "RETURNING ") + pg::kRunColumns,
        replica_, ToString(mode));
    if (r.empty()) return std::optional<RunRecord>();
    RunRecord run = pg::ReadRun(r[0]);
    tx.exec_params0("INSERT INTO run_claims (run_seq, owner, claimed_ms) VALUES ($1, $2, $3)",
                    run.seq, replica_, now_ms);
    tx.commit();
    return std::optional<RunRecord>(std::move(run));
  });
}

ServiceResult<LeaseSweep> PostgresRunClaims::Sweep(std::int64_t now_ms, bool startup) {
  return Guarded("replica " + replica_ + ": lease sweep", [&]() -> ServiceResult<LeaseSweep> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    tx.exec("SELECT pg_advisory_xact_lock(" + std::to_string(kSweepLock) + ")");
    LeaseSweep sweep;
    const std::string orphaned = kOrphaned;
    // Live runs that were running cannot resume: interrupted, their samples kept.
    const pqxx::result live = tx.exec_params(
        "UPDATE runs SET status = 'interrupted', finished_ms = $4, error = $5 WHERE mode = "
        "'live' AND status = 'running' AND " + orphaned + " RETURNING " + pg::kRunColumns,
        now_ms, replica_, startup, now_ms, InterruptedErrorDocument());
    for (const auto& row : live) sweep.interrupted.push_back(pg::ReadRun(row));
    for (const RunRecord& r : sweep.interrupted) {
      NotifyRunIn(tx, RunNotice::Of(RunNotice::Kind::kChanged, replica_, r.id, r.status,
                               r.study ? r.study->study : std::string()));
    }
    // The rest run again from the start.
    sweep.requeued = HandBack(tx, replica_, "seq IN (SELECT seq FROM runs WHERE " + orphaned + ")",
                              now_ms, replica_, startup);
    sweep.orphaned_studies = tx.exec_params(
        "UPDATE studies SET owner = NULL WHERE status = 'running' AND owner IS NOT NULL AND ("
        "owner IN (SELECT id FROM replicas WHERE lease_until_ms < $1 AND id <> $2) OR ($3 AND "
        "owner = $2) OR owner NOT IN (SELECT id FROM replicas))",
        now_ms, replica_, startup).affected_rows();
    const pqxx::result gone = tx.exec_params(
        "DELETE FROM replicas WHERE lease_until_ms < $1 AND id <> $2 RETURNING id", now_ms,
        replica_);
    for (const auto& row : gone) sweep.expired.push_back(row[0].as<std::string>());
    tx.commit();
    return sweep;
  });
}

ServiceResult<std::int64_t> PostgresRunClaims::ReleaseUnknown(
    const std::vector<std::string>& known, std::int64_t claimed_before_ms) {
  return Guarded("replica " + replica_ + ": release", [&]() -> ServiceResult<std::int64_t> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    // Run ids are r_<digits>_<hex> (RunService): in an array literal they need no quoting.
    std::string ids = "{";
    for (const std::string& id : known) ids += (ids.size() > 1 ? "," : "") + id;
    ids += "}";
    const std::int64_t released = HandBack(
        tx, replica_,
        "seq IN (SELECT r.seq FROM runs r WHERE r.owner = $1 AND r.status IN ('queued', "
        "'running') AND NOT (r.id = ANY($2::text[])) AND (SELECT MAX(c.claimed_ms) FROM "
        "run_claims c WHERE c.run_seq = r.seq AND c.owner = $1) < $3)",
        replica_, ids, claimed_before_ms);
    tx.commit();
    return released;
  });
}

ServiceResult<std::vector<std::string>> PostgresRunClaims::Replicas() {
  return Guarded("replica " + replica_ + ": replicas",
                 [&]() -> ServiceResult<std::vector<std::string>> {
    auto lease = connections_.Acquire();
    pqxx::read_transaction tx(lease.get());
    std::vector<std::string> ids;
    for (const auto& row : tx.exec("SELECT id FROM replicas ORDER BY id")) {
      ids.push_back(row[0].as<std::string>());
    }
    return ids;
  });
}

ServiceResult<Done> PostgresRunClaims::Expire(const std::string& replica) {
  return Guarded("replica " + replica_ + ": expire " + replica, [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    tx.exec_params0("UPDATE replicas SET lease_until_ms = 0 WHERE id = $1", replica);
    tx.commit();
    return Done{};
  });
}

ServiceResult<Done> PostgresRunClaims::Leave() {
  return Guarded("replica " + replica_ + ": leave", [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    tx.exec_params0("UPDATE runs SET owner = NULL WHERE owner = $1 AND status = 'queued'",
                    replica_);
    tx.exec_params0("UPDATE studies SET owner = NULL WHERE owner = $1 AND status = 'running'",
                    replica_);
    tx.exec_params0("DELETE FROM replicas WHERE id = $1", replica_);
    tx.commit();
    return Done{};
  });
}

}  // namespace rollout::server
