#include "server/store/postgres_run_store.h"
#include "server/store/transient_retry.h"

#include <pqxx/pqxx>

#include <charconv>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <utility>

#include "server/store/postgres_errors.h"
#include "server/store/postgres_run_notices.h"
#include "server/store/postgres_ping.h"
#include "server/store/postgres_rows.h"
#include "server/store/postgres_schema.h"
#include "server/store/run_columns.h"
#include "server/store/sample_chunk.h"
#include "server/store/store_arguments.h"

namespace rollout::server {
namespace {

using pg::Num;
using pg::NullIfEmpty;
using pg::NullOr;
using pg::ReadRun;
using pg::ReadDouble;
using pg::TextOrNull;
using pg::kRunColumns;


// A write of a run this replica does not hold (PostgresStoreOptions::owner).
ServiceError LostClaim(const std::string& id, const std::optional<std::string>& holder) {
  return ServiceError::Conflict("run " + id + " is " +
                                (holder ? "claimed by replica " + *holder : "no longer claimed") +
                                ": this replica's claim was lost (its lease ran out)");
}

struct PgRunCounters {
  std::int64_t seq, num_samples, num_events;
};

// The row number (runs.seq) a run's chunks and events refer to; nullopt for an unknown id.
std::optional<std::int64_t> PostgresRunSeq(pqxx::transaction_base& tx, const std::string& id) {
  const pqxx::result s = tx.exec_params("SELECT seq FROM runs WHERE id = $1", id);
  if (s.empty()) return std::nullopt;
  return s[0][0].as<std::int64_t>();
}

}  // namespace

template <class F>
auto PostgresRunStore::Guarded(const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (...) {
    PostgresFailure failure = CurrentPostgresFailure(what, uri_);
    if (failure.damaged) NoteDamage(failure.error.message);
    return std::move(failure.error);
  }
}

PostgresRunStore::PostgresRunStore(DbUri uri, PostgresStoreOptions options)
    : uri_(std::move(uri)),
      options_(options),
      connections_(uri_.target, options.max_idle_connections) {}

PostgresRunStore::~PostgresRunStore() = default;

void PostgresRunStore::NoteDamage(const std::string& problem) {
  std::lock_guard lock(health_mutex_);
  if (!health_.damaged) health_.problem = problem;
  health_.damaged = true;
  ++health_.damaged_reads;
}

StoreHealth PostgresRunStore::Health() {
  std::lock_guard lock(health_mutex_);
  return health_;
}

int PostgresRunStore::LatestSchemaVersion() { return LatestPostgresSchemaVersion(); }

ServiceResult<std::unique_ptr<PostgresRunStore>> PostgresRunStore::Open(
    const std::string& uri, PostgresStoreOptions options) {
  if (options.max_db_bytes < (std::int64_t{1} << 20)) {
    return ServiceError::Invalid("max_db_bytes must be at least 1 MiB (1048576), got " +
                                 std::to_string(options.max_db_bytes));
  }
  auto parsed = ParseDbUri(uri, "database URI");
  if (!parsed.ok()) return parsed.error();
  if (parsed->kind != DbUri::Kind::kPostgres) {
    return ServiceError::Invalid("not a PostgreSQL URI: " + parsed->display);
  }
  std::unique_ptr<PostgresRunStore> store(new PostgresRunStore(*parsed, options));
  const std::string where = "cannot open PostgreSQL database " + parsed->display + ": ";
  try {
    auto lease = store->connections_.Acquire();
    store->schema_version_ = MigratePostgres(lease.get(), options.migrate_to);
  } catch (const std::exception& e) {
    std::string reason = e.what();
    while (!reason.empty() && (reason.back() == '\n' || reason.back() == ' ')) reason.pop_back();
    return ServiceError::Unavailable(store->uri_.Scrub(where + reason));
  }
  return store;
}

void PostgresRunStore::NotifyIn(pqxx::transaction_base& tx, RunNotice notice) {
  if (options_.owner.empty()) return;
  NotifyRunIn(tx, notice);
}

std::optional<ServiceError> PostgresRunStore::CheckSize(pqxx::connection& connection) {
  const std::int64_t now = NowUnixMs();
  std::lock_guard lock(size_mutex_);
  if (size_checked_ms_ == 0 || now - size_checked_ms_ >= options_.size_check_period_ms) {
    pqxx::nontransaction q(connection);
    size_bytes_ = q.exec1("SELECT pg_database_size(current_database())")[0].as<std::int64_t>();
    size_checked_ms_ = now;
  }
  if (size_bytes_ <= options_.max_db_bytes) return std::nullopt;
  return ServiceError::Unavailable("database size limit of " +
                                   std::to_string(options_.max_db_bytes) + " bytes reached");
}

ServiceResult<Done> PostgresRunStore::Insert(RunRecord& run) {
  return Guarded("store: insert run " + run.id, [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    auto inserted = InsertIn(tx, run);
    if (inserted.ok()) tx.commit();
    return inserted;
  });
}

ServiceResult<Done> PostgresRunStore::InsertMany(std::vector<RunRecord>& runs) {
  if (runs.empty()) return Done{};
  return Guarded("store: insert " + std::to_string(runs.size()) + " runs from " + runs.front().id,
                 [&]() -> ServiceResult<Done> {
                   auto lease = connections_.Acquire();
                   pqxx::work tx(lease.get());
                   for (RunRecord& run : runs) {
                     if (auto inserted = InsertIn(tx, run); !inserted.ok()) return inserted;
                   }
                   tx.commit();
                   return Done{};
                 });
}

ServiceResult<Done> PostgresRunStore::InsertIn(pqxx::transaction_base& tx, RunRecord& run) {
  const RunDocuments docs = DocumentsOf(run);
  const pqxx::result r = tx.exec_params(
      "INSERT INTO runs (id, scenario, system, params, seed, mode, speed, status, label, "
      "created_ms, started_ms, finished_ms, t, progress, num_samples, num_events, layout, "
      "summary, error, end_status, study_id, member_idx, keep_rows, owner) VALUES ($1,$2,$3,$4,"
      "$5,$6,$7::float8,$8,$9,$10,$11,$12,$13::float8,$14::float8,$15,$16,$17,$18,$19,$20,$21,"
      "$22,$23,$24) ON CONFLICT (id) DO NOTHING RETURNING seq",
      run.id, run.scenario, run.system, docs.params, static_cast<std::int64_t>(run.seed),
      ToString(run.mode), Num(run.speed), ToString(run.status), run.label, run.created_ms,
      run.started_ms, run.finished_ms, Num(run.t), Num(run.progress), run.num_samples,
      run.num_events, docs.layout, NullOr(docs.summary), NullOr(docs.error), NullOr(docs.end),
      run.study ? run.study->study.c_str() : nullptr,
      run.study ? std::optional<std::int64_t>(run.study->member) : std::nullopt, run.keep_rows,
      NullIfEmpty(run.owner));
  if (r.empty()) return ServiceError::Conflict("run '" + run.id + "' already exists");
  run.seq = r[0][0].as<std::int64_t>();
  NotifyIn(tx, RunNotice::Of(RunNotice::Kind::kStored, options_.owner, run.id, run.status,
                run.study ? run.study->study : std::string()));
  // A claim at submission (the submitting replica runs it) is a claim like any other.
  if (!run.owner.empty()) {
    tx.exec_params0("INSERT INTO run_claims (run_seq, owner, claimed_ms) VALUES ($1, $2, $3)",
                    run.seq, run.owner, run.created_ms);
  }
  return Done{};
}

ServiceResult<Done> PostgresRunStore::Update(const RunRecord& run) {
  // Passing failures get two more tries (transient_retry.h): the final record matters most.
  return WithTransientRetries([&] { return UpdateOnce(run); });
}

ServiceResult<Done> PostgresRunStore::UpdateOnce(const RunRecord& run) {
  return Guarded("store: update run " + run.id, [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    auto updated = UpdateIn(tx, run);
    if (updated.ok()) tx.commit();
    return updated;
  });
}

ServiceResult<Done> PostgresRunStore::UpdateIn(pqxx::transaction_base& tx, const RunRecord& run) {
  const RunDocuments docs = FinalDocumentsOf(run);
  const pqxx::result r = tx.exec_params(
      "UPDATE runs SET status = $1, speed = $2::float8, started_ms = $3, finished_ms = $4, "
      "t = $5::float8, progress = $6::float8, summary = $7, error = $8, end_status = $9 "
      "WHERE id = $10 AND ($11::text IS NULL OR owner = $11 OR "
      "(owner IS NULL AND status = 'queued'))",
      ToString(run.status), Num(run.speed), run.started_ms, run.finished_ms, Num(run.t),
      Num(run.progress), NullOr(docs.summary), NullOr(docs.error), NullOr(docs.end), run.id,
      NullIfEmpty(options_.owner));
  if (r.affected_rows() == 0) {
    const pqxx::result o = tx.exec_params("SELECT owner FROM runs WHERE id = $1", run.id);
    if (o.empty()) return UnknownRunId(run.id);
    return LostClaim(run.id, TextOrNull(o[0][0]));
  }
  NotifyIn(tx, RunNotice::Of(RunNotice::Kind::kChanged, options_.owner, run.id, run.status,
                run.study ? run.study->study : std::string()));
  return Done{};
}

ServiceResult<RunRecord> PostgresRunStore::Get(const std::string& id) {
  return Guarded("store: get run " + id, [&]() -> ServiceResult<RunRecord> {
    auto lease = connections_.Acquire();
    pqxx::read_transaction tx(lease.get());
    const pqxx::result r =
        tx.exec_params(std::string("SELECT ") + kRunColumns + " FROM runs WHERE id = $1", id);
    if (r.empty()) return UnknownRunId(id);
    return ReadRun(r[0]);
  });
}

ServiceResult<RunPage> PostgresRunStore::List(const RunFilter& f) {
  if (auto refused = RefusedFilter(f)) return *refused;
  return Guarded("store: list runs", [&]() -> ServiceResult<RunPage> {
    std::vector<std::string> params;
    auto param = [&](std::string value) {
      params.push_back(std::move(value));
      return "$" + std::to_string(params.size());
    };
    std::string sql = std::string("SELECT ") + kRunColumns + " FROM runs WHERE TRUE";
    if (f.scenario) sql += " AND scenario = " + param(*f.scenario);
    if (f.system) sql += " AND system = " + param(*f.system);
    if (f.label) sql += " AND label = " + param(*f.label);
    if (f.study) sql += " AND study_id = " + param(*f.study);
    if (!f.statuses.empty()) {
      sql += " AND status IN (";
      for (size_t i = 0; i < f.statuses.size(); ++i) {
        sql += (i ? "," : "") + param(ToString(f.statuses[i]));
      }
      sql += ")";
    }
    if (f.created_from_ms) sql += " AND created_ms >= " + param(std::to_string(*f.created_from_ms)) + "::bigint";
    if (f.created_to_ms) sql += " AND created_ms < " + param(std::to_string(*f.created_to_ms)) + "::bigint";
    if (f.summary_key) {
      // The SQLite store's json_type(...) IN ('real', 'integer') and json_extract comparisons:
      // only runs whose summary has the key as a number.
      const std::string value = "(summary::jsonb -> " + param(*f.summary_key) + "::text)";
      sql += " AND summary IS NOT NULL AND jsonb_typeof" + value + " = 'number'";
      if (f.summary_min) sql += " AND " + value + "::float8 >= " + param(Num(*f.summary_min)) + "::float8";
      if (f.summary_max) sql += " AND " + value + "::float8 <= " + param(Num(*f.summary_max)) + "::float8";
    }
    if (f.before_seq) sql += " AND seq < " + param(std::to_string(*f.before_seq)) + "::bigint";
    sql += " ORDER BY seq DESC LIMIT " + param(std::to_string(f.limit + 1)) + "::bigint";

    auto lease = connections_.Acquire();
    pqxx::read_transaction tx(lease.get());
    const pqxx::result r = tx.exec_params(sql, pqxx::prepare::make_dynamic_params(params));
    RunPage page;
    for (const auto& row : r) page.runs.push_back(ReadRun(row));
    if (page.runs.size() > static_cast<size_t>(f.limit)) {
      page.runs.pop_back();
      page.next_before_seq = page.runs.back().seq;
    }
    return page;
  });
}

ServiceResult<Done> PostgresRunStore::Delete(const std::string& id) {
  return Guarded("store: delete run " + id, [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    // The run's chunks and events go with it (ON DELETE CASCADE), in this transaction.
    const pqxx::result r = tx.exec_params("DELETE FROM runs WHERE id = $1", id);
    if (r.affected_rows() == 0) return UnknownRunId(id);
    NotifyIn(tx, RunNotice::Of(RunNotice::Kind::kDeleted, options_.owner, id));
    tx.commit();
    return Done{};
  });
}

ServiceResult<Done> PostgresRunStore::AppendBatch(const SampleBatch& b) {
  if (auto malformed = MalformedBatch(b)) return *malformed;
  return Guarded("store: append samples to run " + b.run_id, [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    if (auto full = SizeRefusal(lease.get(), b)) return *full;
    // Most batches: rows and no events. Six round trips (begin, lock, chunk, counters, notice,
    // commit) were half of a long run's write time; one statement is its own transaction.
    if (b.events.empty() && b.rows() > 0) return AppendSamplesAlone(lease.get(), b);
    pqxx::work tx(lease.get());
    auto appended = AppendBatchIn(tx, b);
    if (appended.ok()) tx.commit();
    return appended;
  });
}

ServiceResult<Done> PostgresRunStore::Finish(const SampleBatch& last,
                                             const RunRecord& final_record) {
  if (auto refused = MismatchedFinish(last, final_record)) return *refused;
  return Guarded("store: finish run " + final_record.id, [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    if (auto full = SizeRefusal(lease.get(), last)) return *full;
    pqxx::work tx(lease.get());
    auto appended = AppendBatchIn(tx, last);
    if (!appended.ok()) return appended;
    auto updated = UpdateIn(tx, final_record);
    if (updated.ok()) tx.commit();
    return updated;
  });
}

std::optional<ServiceError> PostgresRunStore::SizeRefusal(pqxx::connection& connection,
                                                          const SampleBatch& b) {
  if (b.rows() == 0) return std::nullopt;
  auto full = CheckSize(connection);
  if (full) full->message += " (store: append samples to run " + b.run_id + ")";
  return full;
}

ServiceResult<Done> PostgresRunStore::AppendBatchIn(pqxx::transaction_base& tx, const SampleBatch& b) {
  const std::int64_t rows = b.rows();
  // FOR UPDATE: two writers of one run serialise here, so the index check below holds.
  const pqxx::result c = tx.exec_params(
      "SELECT seq, num_samples, num_events, owner FROM runs WHERE id = $1 FOR UPDATE", b.run_id);
  if (c.empty()) return UnknownRunId(b.run_id);
  if (!options_.owner.empty() && c[0][3].c_str() != options_.owner) {
    return LostClaim(b.run_id, TextOrNull(c[0][3]));
  }
  const PgRunCounters counters{c[0][0].as<std::int64_t>(), c[0][1].as<std::int64_t>(),
                             c[0][2].as<std::int64_t>()};
  if (counters.num_samples != b.first_index) {
    return ServiceError::Internal("store: run " + b.run_id + " has " +
                                  std::to_string(counters.num_samples) +
                                  " samples, batch starts at " + std::to_string(b.first_index));
  }
  if (rows > 0) {
    const std::size_t bytes = b.values.size() * sizeof(double);
    tx.exec_params0(
        "INSERT INTO sample_chunks (run_seq, first_idx, n_rows, width, t_first, t_last, data, "
        "crc) VALUES ($1, $2, $3, $4, $5::float8, $6::float8, $7, $8)",
        counters.seq, b.first_index, rows, b.width, Num(b.values.front()),
        Num(b.values[static_cast<size_t>((rows - 1) * b.width)]),
        pqxx::binarystring(b.values.data(), bytes), ChunkCrc(b.values.data(), bytes));
  }
  std::int64_t idx = counters.num_events;
  for (const core::Event& e : b.events) {
    tx.exec_params0(
        "INSERT INTO events (run_seq, idx, t, type, detail, vals) VALUES "
        "($1, $2, $3::float8, $4, $5, $6)",
        counters.seq, idx++, Num(e.t), e.type, e.detail, EventValuesDocument(e));
  }
  tx.exec_params0(
      "UPDATE runs SET t = $1::float8, progress = $2::float8, num_samples = $3, "
      "num_events = $4 WHERE seq = $5",
      Num(b.t), Num(b.progress), counters.num_samples + rows,
      counters.num_events + static_cast<std::int64_t>(b.events.size()), counters.seq);
  if (b.started_ms) {
    tx.exec_params0("UPDATE runs SET status = $1, started_ms = $2 WHERE seq = $3",
                    ToString(RunStatus::kRunning), *b.started_ms, counters.seq);
    NotifyIn(tx, RunNotice::Of(RunNotice::Kind::kChanged, options_.owner, b.run_id, RunStatus::kRunning));
  }
  RunNotice stored =
      RunNotice::Of(RunNotice::Kind::kBatch, options_.owner, b.run_id, RunStatus::kRunning);
  stored.samples = counters.num_samples + rows;
  stored.events = counters.num_events + static_cast<std::int64_t>(b.events.size());
  NotifyIn(tx, std::move(stored));
  return Done{};
}

// AppendBatchIn as one statement. `run` locks the row as AppendBatchIn's SELECT does;
// `writable` is it when the batch continues the run's rows and (with an owner) the run is this
// replica's; the chunk, the counters and the notices are written only then (a data-modifying
// WITH runs once whether or not it is read, manual 7.8.4). The final row gives the refusals
// their numbers. The notices go in VALUES order: `changed` (the first batch) before `batch`.
constexpr const char* kAppendSamplesAlone = "rollout_append_samples_alone";
const std::string kAppendSamplesAloneSql =
    "WITH run AS (SELECT seq, num_samples, num_events, owner FROM runs WHERE id = $1 "
    "               FOR UPDATE), "
    "writable AS (SELECT * FROM run WHERE num_samples = $2 AND ($9 = '' OR owner = $9)), "
    "chunk AS (INSERT INTO sample_chunks (run_seq, first_idx, n_rows, width, t_first, t_last, "
    "            data, crc) "
    "          SELECT seq, $2, $3, $4, $5::float8, $6::float8, $7, $8 FROM writable), "
    "counters AS (UPDATE runs SET t = $10::float8, progress = $11::float8, "
    "               num_samples = $2::bigint + $3::bigint, "
    "               status = CASE WHEN $12::bigint IS NULL THEN runs.status ELSE $13 END, "
    "               started_ms = COALESCE($12::bigint, runs.started_ms) "
    "             FROM writable WHERE runs.seq = writable.seq), "
    "notices AS (SELECT pg_notify($14, n.payload) FROM writable, "
    "              LATERAL (VALUES (1, $15::text), "
    "                              (2, $16::text || writable.num_events || $17::text)) "
    "                AS n(k, payload) "
    "            WHERE $9 <> '' AND n.payload IS NOT NULL) "
    "SELECT run.num_samples, run.owner, (SELECT count(*) FROM notices) FROM run";

ServiceResult<Done> PostgresRunStore::AppendSamplesAlone(pqxx::connection& connection,
                                                         const SampleBatch& b) {
  const std::int64_t rows = b.rows();
  const std::size_t bytes = b.values.size() * sizeof(double);
  std::optional<std::string> changed;
  if (b.started_ms) {
    changed = FormatRunNotice(
        RunNotice::Of(RunNotice::Kind::kChanged, options_.owner, b.run_id, RunStatus::kRunning));
  }
  RunNotice stored =
      RunNotice::Of(RunNotice::Kind::kBatch, options_.owner, b.run_id, RunStatus::kRunning);
  stored.samples = b.first_index + rows;
  const RunNoticeAroundEvents batch = FormatRunNoticeAroundEvents(stored);
  // Prepared once per connection (libpqxx prepares on first use, again after a reconnect):
  // the plan of this statement was a third of its time when made for every batch.
  connection.prepare(kAppendSamplesAlone, kAppendSamplesAloneSql);
  pqxx::nontransaction q(connection);
  const pqxx::result r = q.exec_prepared(
      kAppendSamplesAlone,
      b.run_id, b.first_index, rows, b.width, Num(b.values.front()),
      Num(b.values[static_cast<size_t>((rows - 1) * b.width)]),
      pqxx::binarystring(b.values.data(), bytes), ChunkCrc(b.values.data(), bytes),
      options_.owner, Num(b.t), Num(b.progress), b.started_ms, ToString(RunStatus::kRunning),
      kRunNoticeChannel, NullOr(changed), batch.head, batch.tail);
  if (r.empty()) return UnknownRunId(b.run_id);
  if (!options_.owner.empty() && r[0][1].c_str() != options_.owner) {
    return LostClaim(b.run_id, TextOrNull(r[0][1]));
  }
  const auto num_samples = r[0][0].as<std::int64_t>();
  if (num_samples != b.first_index) {
    return ServiceError::Internal("store: run " + b.run_id + " has " +
                                  std::to_string(num_samples) + " samples, batch starts at " +
                                  std::to_string(b.first_index));
  }
  return Done{};
}

ServiceResult<SampleRows> PostgresRunStore::ReadSamples(const std::string& id,
                                                        const SampleRange& range) {
  if (auto refused = RefusedRange(range)) return *refused;
  return Guarded("store: read samples of run " + id, [&]() -> ServiceResult<SampleRows> {
    auto lease = connections_.Acquire();
    pqxx::read_transaction tx(lease.get());
    const std::optional<std::int64_t> seq = PostgresRunSeq(tx, id);
    if (!seq) return UnknownRunId(id);
    // ChunkRangeCondition's names in PostgreSQL's numbered syntax.
    std::string condition = ChunkRangeCondition(range);
    std::vector<std::string> params = {std::to_string(*seq), std::to_string(range.end_index),
                                       std::to_string(range.begin_index)};
    auto rename = [&](const std::string& name, const std::string& numbered) {
      if (auto at = condition.find(name); at != std::string::npos) {
        condition.replace(at, name.size(), numbered);
      }
    };
    rename(":end", "$2::bigint");
    rename(":begin", "$3::bigint");
    if (range.t_from) {
      params.push_back(Num(*range.t_from));
      rename(":from", "$" + std::to_string(params.size()) + "::float8");
    }
    if (range.t_to) {
      params.push_back(Num(*range.t_to));
      rename(":to", "$" + std::to_string(params.size()) + "::float8");
    }
    const pqxx::result r = tx.exec_params(
        "SELECT first_idx, n_rows, width, data, crc FROM sample_chunks WHERE run_seq = "
        "$1::bigint AND " + condition + " ORDER BY first_idx",
        pqxx::prepare::make_dynamic_params(params));
    SampleRows out;
    out.width = range.columns.empty() ? 0 : static_cast<int>(range.columns.size());
    std::vector<double> scratch;
    for (const auto& row : r) {
      const pqxx::binarystring data(row[3]);
      StoredChunk chunk;
      chunk.first = row[0].as<std::int64_t>();
      chunk.rows = row[1].as<std::int64_t>();
      chunk.width = row[2].as<int>();
      chunk.data = data.data();
      chunk.bytes = data.size();
      if (!row[4].is_null()) chunk.crc = row[4].as<std::int64_t>();
      if (auto problem = SelectChunkRows(chunk, range, id, out, scratch)) {
        if (problem->damage) NoteDamage(problem->error.message);
        return problem->error;
      }
    }
    return out;
  });
}

ServiceResult<std::vector<core::Event>> PostgresRunStore::ReadEvents(const std::string& id,
                                                                     std::int64_t begin,
                                                                     std::int64_t end) {
  return Guarded("store: read events of run " + id,
                 [&]() -> ServiceResult<std::vector<core::Event>> {
                   auto lease = connections_.Acquire();
                   pqxx::read_transaction tx(lease.get());
                   const std::optional<std::int64_t> seq = PostgresRunSeq(tx, id);
                   if (!seq) return UnknownRunId(id);
                   const pqxx::result r = tx.exec_params(
                       "SELECT t, type, detail, vals FROM events WHERE run_seq = $1 AND "
                       "idx >= $2 AND idx < $3 ORDER BY idx",
                       *seq, begin, end);
                   std::vector<core::Event> out;
                   for (const auto& row : r) {
                     core::Event e;
                     e.t = ReadDouble(row[0]);
                     e.type = row[1].as<std::string>();
                     e.detail = row[2].as<std::string>();
                     ReadEventValues(e, TextOrNull(row[3]));
                     out.push_back(std::move(e));
                   }
                   return out;
                 });
}

ServiceResult<std::vector<RunRecord>> PostgresRunStore::Recover(std::int64_t now_ms) {
  return Guarded("store: recovery", [&]() -> ServiceResult<std::vector<RunRecord>> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    tx.exec_params0(
        "UPDATE runs SET status = 'interrupted', finished_ms = $1, error = $2 "
        "WHERE status = 'running'",
        now_ms, InterruptedErrorDocument());
    const pqxx::result r = tx.exec(std::string("SELECT ") + kRunColumns +
                                   " FROM runs WHERE status = 'queued' ORDER BY seq");
    std::vector<RunRecord> queued;
    for (const auto& row : r) queued.push_back(ReadRun(row));
    tx.commit();
    return queued;
  });
}

ServiceResult<Done> PostgresRunStore::Ping() {
  return PingPostgres(uri_, std::chrono::milliseconds(options_.ping_deadline_ms));
}

ServiceResult<std::string> PostgresRunStore::IntegrityCheck() {
  return Guarded("store: integrity check", [&]() -> ServiceResult<std::string> {
    auto lease = connections_.Acquire();
    pqxx::read_transaction tx(lease.get());
    const pqxx::result counts = tx.exec(
        "SELECT r.id, r.num_samples, COALESCE(SUM(c.n_rows), 0) FROM runs AS r "
        "LEFT JOIN sample_chunks AS c ON c.run_seq = r.seq GROUP BY r.seq, r.id, r.num_samples "
        "HAVING r.num_samples <> COALESCE(SUM(c.n_rows), 0) LIMIT 1");
    if (!counts.empty()) {
      return "run " + counts[0][0].as<std::string>() + " counts " + counts[0][1].as<std::string>() +
             " samples but its chunks hold " + counts[0][2].as<std::string>() + " rows";
    }
    // Every chunk's bytes against its checksum, a few at a time (keyset paging: bounded memory).
    std::string after_seq = "0";
    std::string after_first = "-1";
    while (true) {
      const pqxx::result r = tx.exec_params(
          "SELECT c.run_seq, c.first_idx, c.n_rows, c.width, c.data, c.crc, r.id "
          "FROM sample_chunks AS c JOIN runs AS r ON r.seq = c.run_seq "
          "WHERE (c.run_seq, c.first_idx) > ($1::bigint, $2::bigint) "
          "ORDER BY c.run_seq, c.first_idx LIMIT 64",
          after_seq, after_first);
      if (r.empty()) return std::string("ok");
      for (const auto& row : r) {
        const pqxx::binarystring data(row[4]);
        StoredChunk chunk;
        chunk.first = row[1].as<std::int64_t>();
        chunk.rows = row[2].as<std::int64_t>();
        chunk.width = row[3].as<int>();
        chunk.data = data.data();
        chunk.bytes = data.size();
        chunk.crc = row[5].as<std::int64_t>();
        // An empty selection: only the size and checksum are checked.
        SampleRange none;
        none.end_index = 0;
        SampleRows ignored;
        std::vector<double> scratch;
        if (auto problem = SelectChunkRows(chunk, none, row[6].as<std::string>(), ignored, scratch)) {
          return problem->error.message;
        }
        after_seq = row[0].as<std::string>();
        after_first = row[1].as<std::string>();
      }
    }
  });
}

}  // namespace rollout::server
