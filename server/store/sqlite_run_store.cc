#include "server/store/sqlite_run_store.h"
#include "server/store/transient_retry.h"
#include "server/store/sqlite_errors.h"

#include <sqlite3.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <optional>
#include <system_error>
#include <thread>
#include <utility>

#include "server/store/run_columns.h"
#include "server/store/sample_chunk.h"
#include "server/store/statement_cache.h"
#include "server/store/store_arguments.h"

namespace rollout::server {
namespace {

// Migrations, applied in order; migration i brings the file to schema version i + 1. Never edit
// a published one: add a new one.
const std::vector<const char*>& Migrations() {
  static const std::vector<const char*> m = {
      // 1: runs, sample chunks, events.
      R"sql(
        CREATE TABLE runs (
          seq         INTEGER PRIMARY KEY AUTOINCREMENT,
          id          TEXT NOT NULL UNIQUE,
          scenario    TEXT NOT NULL,
          system      TEXT NOT NULL,
          params      TEXT NOT NULL,
          seed        INTEGER NOT NULL,
          mode        TEXT NOT NULL,
          speed       REAL NOT NULL,
          status      TEXT NOT NULL,
          label       TEXT NOT NULL DEFAULT '',
          created_ms  INTEGER NOT NULL,
          started_ms  INTEGER NOT NULL DEFAULT 0,
          finished_ms INTEGER NOT NULL DEFAULT 0,
          t           REAL NOT NULL DEFAULT 0,
          progress    REAL NOT NULL DEFAULT 0,
          num_samples INTEGER NOT NULL DEFAULT 0,
          num_events  INTEGER NOT NULL DEFAULT 0,
          layout      TEXT NOT NULL,
          summary     TEXT,
          error       TEXT,
          end_status  TEXT);
        CREATE TABLE sample_chunks (
          run_seq   INTEGER NOT NULL REFERENCES runs(seq) ON DELETE CASCADE,
          first_idx INTEGER NOT NULL,
          n_rows    INTEGER NOT NULL,
          width     INTEGER NOT NULL,
          t_first   REAL NOT NULL,
          t_last    REAL NOT NULL,
          data      BLOB NOT NULL,
          PRIMARY KEY (run_seq, first_idx)) WITHOUT ROWID;
        CREATE TABLE events (
          run_seq INTEGER NOT NULL REFERENCES runs(seq) ON DELETE CASCADE,
          idx     INTEGER NOT NULL,
          t       REAL NOT NULL,
          type    TEXT NOT NULL,
          detail  TEXT NOT NULL,
          vals    TEXT NOT NULL,
          PRIMARY KEY (run_seq, idx)) WITHOUT ROWID;
      )sql",
      // 2: indices for the list filters (newest first within each).
      R"sql(
        CREATE INDEX runs_by_status   ON runs(status, seq);
        CREATE INDEX runs_by_scenario ON runs(scenario, seq);
        CREATE INDEX runs_by_system   ON runs(system, seq);
        CREATE INDEX runs_by_label    ON runs(label, seq);
        CREATE INDEX runs_by_created  ON runs(created_ms);
      )sql",
      // 3: a CRC-32 of every sample chunk's blob, checked on read; older chunks get theirs now
      // (rollout_crc32 is registered on the writer connection: ChunkCrc of sample_chunk.h).
      R"sql(
        ALTER TABLE sample_chunks ADD COLUMN crc INTEGER;
        UPDATE sample_chunks SET crc = rollout_crc32(data);
      )sql",
      // 4: run_summaries, for people who open the file with sqlite3 or Python (README, "The
      // database file"): one row per (run, summary figure). Long rather than one column per
      // figure because the figures differ per scenario (arrival_error, final_error, ...): a
      // wide view would freeze today's keys into a migration; this one shows any key.
      R"sql(
        CREATE VIEW run_summaries AS
          SELECT r.id AS run_id, r.scenario, r.system, r.status, r.label, r.seed,
                 r.created_ms, r.finished_ms, s.key AS key, s.value AS value
          FROM runs AS r, json_each(r.summary) AS s
          WHERE json_type(r.summary) = 'object';
      )sql",
      // 5: studies (server/studies/study_store.h). A member run names its study and member
      // index; keep_rows bounds the sample rows it stores (-1 all, 0 none: keep = summary).
      R"sql(
        ALTER TABLE runs ADD COLUMN study_id TEXT;
        ALTER TABLE runs ADD COLUMN member_idx INTEGER;
        ALTER TABLE runs ADD COLUMN keep_rows INTEGER NOT NULL DEFAULT -1;
        CREATE INDEX study_member_runs ON runs(study_id, member_idx) WHERE study_id IS NOT NULL;
        CREATE TABLE studies (
          seq         INTEGER PRIMARY KEY AUTOINCREMENT,
          id          TEXT NOT NULL UNIQUE,
          scenario    TEXT NOT NULL,
          label       TEXT NOT NULL DEFAULT '',
          spec        TEXT NOT NULL,
          status      TEXT NOT NULL,
          members     INTEGER NOT NULL,
          created_ms  INTEGER NOT NULL,
          finished_ms INTEGER NOT NULL DEFAULT 0);
        CREATE INDEX studies_by_status ON studies(status, seq);
      )sql",
  };
  return m;
}

// SQL function rollout_crc32(blob) for migration 3's backfill.
void Crc32Sql(sqlite3_context* ctx, int, sqlite3_value** argv) {
  const void* data = sqlite3_value_blob(argv[0]);
  const int bytes = sqlite3_value_bytes(argv[0]);
  const bool empty = bytes <= 0 || data == nullptr;
  sqlite3_result_int64(ctx, ChunkCrc(data, empty ? 0 : static_cast<std::size_t>(bytes)));
}

// SQLite's reason first ("database or disk is full (store: append samples to run r_...)"):
// a run that fails on it reports "storage failed: <reason> (...)".
ServiceError FromSqlite(const SQLite::Exception& e, const std::string& what) {
  std::string msg = std::string(e.what()) + " (" + what + ")";
  if (IsPassingSqliteError(e.getErrorCode())) return ServiceError::Unavailable(std::move(msg));
  return ServiceError::Internal(std::move(msg));
}

// The columns ReadRun reads. A file of schema version < 5 (SqliteStoreOptions::migrate_to) has
// no study columns: they read as "not a study member, every row kept".
std::string RunColumns(int schema_version) {
  return std::string(
             "seq, id, scenario, system, params, seed, mode, speed, status, label, created_ms, "
             "started_ms, finished_ms, t, progress, num_samples, num_events, layout, summary, "
             "error, end_status, ") +
         (schema_version >= 5 ? "study_id, member_idx, keep_rows" : "NULL, NULL, -1");
}

// A column's text; nullopt for SQL NULL.
std::optional<std::string> SqliteText(const SQLite::Column& column) {
  if (column.isNull()) return std::nullopt;
  return column.getString();
}

RunRecord ReadRun(SQLite::Statement& q) {
  RunRecord r;
  r.seq = q.getColumn(0).getInt64();
  r.id = q.getColumn(1).getString();
  r.scenario = q.getColumn(2).getString();
  r.system = q.getColumn(3).getString();
  r.seed = static_cast<std::uint64_t>(q.getColumn(5).getInt64());
  r.mode = ParseRunMode(q.getColumn(6).getString()).value_or(RunMode::kBatch);
  r.speed = q.getColumn(7).getDouble();
  r.status = ParseRunStatus(q.getColumn(8).getString()).value_or(RunStatus::kFailed);
  r.label = q.getColumn(9).getString();
  r.created_ms = q.getColumn(10).getInt64();
  r.started_ms = q.getColumn(11).getInt64();
  r.finished_ms = q.getColumn(12).getInt64();
  r.t = q.getColumn(13).getDouble();
  r.progress = q.getColumn(14).getDouble();
  r.num_samples = q.getColumn(15).getInt64();
  r.num_events = q.getColumn(16).getInt64();
  ReadDocuments(r, SqliteText(q.getColumn(4)), SqliteText(q.getColumn(17)),
                SqliteText(q.getColumn(18)), SqliteText(q.getColumn(19)),
                SqliteText(q.getColumn(20)));
  if (!q.getColumn(21).isNull()) {
    r.study = StudyMembership{q.getColumn(21).getString(), q.getColumn(22).getInt64()};
  }
  r.keep_rows = q.getColumn(23).getInt64();
  return r;
}

// The three nullable columns (summary, error, end_status): SQL NULL while unset.
void BindFinalColumns(SQLite::Statement& q, int first, const RunDocuments& docs) {
  int index = first;
  for (const std::optional<std::string>* column : {&docs.summary, &docs.error, &docs.end}) {
    if (*column) {
      q.bind(index, **column);
    } else {
      q.bind(index);
    }
    ++index;
  }
}

// (seq, num_samples, num_events) of a run, or nullopt.
struct RunCounters {
  std::int64_t seq, num_samples, num_events;
};
std::optional<RunCounters> FindCounters(StatementCache& writer, const std::string& id) {
  auto q = writer.Prepare("SELECT seq, num_samples, num_events FROM runs WHERE id = ?");
  q->bind(1, id);
  if (!q->executeStep()) return std::nullopt;
  return RunCounters{q->getColumn(0).getInt64(), q->getColumn(1).getInt64(),
                     q->getColumn(2).getInt64()};
}

// The row number (runs.seq) a run's chunks and events refer to; nullopt for an unknown id.
std::optional<std::int64_t> SqliteRunSeq(SQLite::Database& db, const std::string& id) {
  SQLite::Statement q(db, "SELECT seq FROM runs WHERE id = ?");
  q.bind(1, id);
  if (!q.executeStep()) return std::nullopt;
  return q.getColumn(0).getInt64();
}

}  // namespace

// Runs `f`, turning the exceptions of SQLiteCpp and nlohmann into ServiceErrors; a corrupt-file
// error is also remembered for Health().
template <class F>
auto SqliteRunStore::Guarded(const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const SQLite::Exception& e) {
    ServiceError err = FromSqlite(e, what);
    const int code = e.getErrorCode() & 0xff;
    if (code == SQLITE_CORRUPT || code == SQLITE_NOTADB) NoteDamage(err.message);
    if (code == SQLITE_FULL) return ExplainFull(std::move(err));
    return err;
  } catch (const std::exception& e) {
    return ServiceError::Internal(what + ": " + e.what());
  }
}

ServiceError SqliteRunStore::ExplainFull(ServiceError error) {
  std::int64_t pages = 0;
  try {
    std::lock_guard lock(writer_mutex_);
    pages = writer_->execAndGet("PRAGMA page_count").getInt64();
  } catch (const SQLite::Exception&) {
    return error;
  }
  // SQLite says "database or disk is full" for both. The limit it is when less than 1 MiB (a
  // few sample chunks) was left under it; otherwise the disk ran out first.
  if ((limit_pages_ - pages) * page_bytes_ >= (std::int64_t{1} << 20)) return error;
  const auto reason = error.message.find(" (");
  error.message = "database size limit of " + std::to_string(options_.max_db_bytes) +
                  " bytes reached" +
                  (reason == std::string::npos ? std::string() : error.message.substr(reason));
  return error;
}

template <class F>
void SqliteRunStore::WithReserve(F&& f) {
  std::lock_guard lock(writer_mutex_);
  SQLite::Database& db = *writer_;
  const std::int64_t raised = limit_pages_ + kFinalRecordReserveBytes / page_bytes_;
  writer_statements_->Prepare("PRAGMA max_page_count = " + std::to_string(raised))->executeStep();
  const std::string lower = "PRAGMA max_page_count = " + std::to_string(limit_pages_);
  try {
    f(db);
  } catch (...) {
    writer_statements_->Prepare(lower)->executeStep();
    throw;
  }
  writer_statements_->Prepare(lower)->executeStep();
}

void SqliteRunStore::NoteDamage(const std::string& problem) {
  std::lock_guard lock(health_mutex_);
  if (!health_.damaged) health_.problem = problem;
  health_.damaged = true;
  ++health_.damaged_reads;
}

StoreHealth SqliteRunStore::Health() {
  std::lock_guard lock(health_mutex_);
  return health_;
}

// A reader connection borrowed from the pool for one call.
class SqliteRunStore::ReaderLease {
 public:
  ReaderLease(SqliteRunStore* store, std::unique_ptr<SQLite::Database> db)
      : store_(store), db_(std::move(db)) {}
  ReaderLease(ReaderLease&& other) noexcept = default;
  ~ReaderLease() {
    if (db_) store_->ReleaseReader(std::move(db_));
  }
  SQLite::Database& db() { return *db_; }

 private:
  SqliteRunStore* store_;
  std::unique_ptr<SQLite::Database> db_;
};

SqliteRunStore::SqliteRunStore(std::string path, SqliteStoreOptions options)
    : path_(std::move(path)), options_(options) {}

SqliteRunStore::~SqliteRunStore() {
  if (checkpoint_thread_.joinable()) {
    {
      std::lock_guard lock(wake_mutex_);
      stop_checkpoints_ = true;
    }
    wake_.notify_all();
    checkpoint_thread_.join();
  }
}

// SQLite calls this on the writer's thread after each commit, with the frames now in the WAL.
int SqliteRunStore::OnWalCommit(void* store, sqlite3*, const char*, int wal_frames) {
  auto* self = static_cast<SqliteRunStore*>(store);
  bool wake = false;
  {
    std::lock_guard lock(self->wake_mutex_);
    ++self->commits_;
    self->wal_frames_ = wal_frames;
    wake = wal_frames >= self->options_.checkpoint_wal_pages;
  }
  if (wake) self->wake_.notify_one();
  return SQLITE_OK;
}

void SqliteRunStore::CheckpointLoop() {
  std::int64_t checkpointed_commits = 0;
  std::unique_lock lock(wake_mutex_);
  while (!stop_checkpoints_) {
    wake_.wait_for(lock, std::chrono::milliseconds(options_.checkpoint_period_ms), [&] {
      return stop_checkpoints_ || (commits_ != checkpointed_commits &&
                                   wal_frames_ >= options_.checkpoint_wal_pages);
    });
    if (stop_checkpoints_) break;
    if (commits_ == checkpointed_commits) continue;
    checkpointed_commits = commits_;
    lock.unlock();
    // A failure (a full disk, an I/O error) leaves the frames in the WAL, where readers still
    // find them; the next round tries again. Nothing to report here: the writes that need the
    // space fail on their own and say why.
    (void)Checkpoint();
    lock.lock();
  }
}

int SqliteRunStore::LatestSchemaVersion() { return static_cast<int>(Migrations().size()); }

std::unique_ptr<SQLite::Database> SqliteRunStore::OpenConnection(bool writer) const {
  auto db = std::make_unique<SQLite::Database>(
      path_, SQLite::OPEN_READWRITE | (writer ? SQLite::OPEN_CREATE : 0) | SQLITE_OPEN_NOMUTEX,
      options_.busy_timeout_ms, options_.vfs);
  if (writer) {
    sqlite3_create_function_v2(db->getHandle(), "rollout_crc32", 1,
                               SQLITE_UTF8 | SQLITE_DETERMINISTIC, nullptr, &Crc32Sql, nullptr,
                               nullptr, nullptr);
  }
  db->exec("PRAGMA foreign_keys = ON");
  db->exec("PRAGMA synchronous = NORMAL");
  return db;
}

ServiceResult<std::unique_ptr<SqliteRunStore>> SqliteRunStore::Open(const std::string& path,
                                                                    SqliteStoreOptions options) {
  if (options.page_size < 512 || options.page_size > 65536 ||
      (options.page_size & (options.page_size - 1)) != 0) {
    return ServiceError::Invalid("page_size must be a power of two in 512..65536");
  }
  if (options.max_db_bytes < (std::int64_t{1} << 20)) {
    return ServiceError::Invalid("max_db_bytes must be at least 1 MiB (1048576), got " +
                                 std::to_string(options.max_db_bytes));
  }
  if (path.empty() || path == ":memory:" || path.rfind("file:", 0) == 0) {
    return ServiceError::Invalid("database path must be a file path, got '" + path + "'");
  }
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) {
      return ServiceError::Unavailable("cannot create the directory of database '" + path +
                                       "': " + ec.message());
    }
  }
  std::optional<DatabaseLock> lock;
  if (options.exclusive) {
    auto taken = DatabaseLock::Acquire(path);
    if (!taken.ok()) return taken.error();
    lock.emplace(std::move(taken).value());
  }
  std::unique_ptr<SqliteRunStore> store(new SqliteRunStore(path, options));
  store->lock_ = std::move(lock);
  try {
    store->writer_ = store->OpenConnection(/*writer=*/true);
    store->writer_statements_ = std::make_unique<StatementCache>(*store->writer_);
    SQLite::Database& db = *store->writer_;
    // Before WAL and before any table: only then does a new file take the page size.
    db.exec("PRAGMA page_size = " + std::to_string(options.page_size));
    // WAL needs a writable directory for its -wal and -shm files; asking for it also proves
    // the file is a database.
    const std::string mode = db.execAndGet("PRAGMA journal_mode = WAL").getString();
    if (mode != "wal") {
      return ServiceError::Unavailable("database '" + path + "' cannot use WAL (journal_mode " +
                                       mode + ")");
    }
    db.exec("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL)");
    int version = 0;
    {
      SQLite::Statement q(db, "SELECT MAX(version) FROM schema_version");
      if (q.executeStep() && !q.getColumn(0).isNull()) version = q.getColumn(0).getInt();
    }
    const int latest = LatestSchemaVersion();
    const int target = options.migrate_to > 0 ? std::min(options.migrate_to, latest) : latest;
    if (version > latest) {
      return ServiceError::Unavailable("database '" + path + "' has schema version " +
                                       std::to_string(version) + ", newer than this build's " +
                                       std::to_string(latest));
    }
    for (int v = version; v < target; ++v) {
      SQLite::Transaction tx(db, SQLite::TransactionBehavior::IMMEDIATE);
      db.exec(Migrations()[static_cast<size_t>(v)]);
      SQLite::Statement ins(db, "INSERT INTO schema_version (version) VALUES (?)");
      ins.bind(1, v + 1);
      ins.exec();
      tx.commit();
    }
    store->schema_version_ = std::max(version, target);
    store->page_bytes_ = db.execAndGet("PRAGMA page_size").getInt64();
    store->limit_pages_ = options.max_db_bytes / store->page_bytes_;
    store->limit_pages_ =
        db.execAndGet("PRAGMA max_page_count = " + std::to_string(store->limit_pages_)).getInt64();
    if (options.background_checkpoints) {
      // Off SQLite's own hook (the autocheckpoint at commit), onto ours (after it: the pragma
      // replaces the connection's WAL hook).
      db.exec("PRAGMA wal_autocheckpoint = 0");
      sqlite3_wal_hook(db.getHandle(), &SqliteRunStore::OnWalCommit, store.get());
      store->checkpoint_thread_ = std::thread([s = store.get()] { s->CheckpointLoop(); });
    }
  } catch (const SQLite::Exception& e) {
    ServiceError err = FromSqlite(e, "cannot open database '" + path + "'");
    err.message = "cannot open database '" + path + "': " + e.what();
    if (err.kind == ServiceError::Kind::kInternal) err.kind = ServiceError::Kind::kUnavailable;
    return err;
  }
  return store;
}

SqliteRunStore::ReaderLease SqliteRunStore::AcquireReader() {
  {
    std::lock_guard lock(readers_mutex_);
    if (!idle_readers_.empty()) {
      auto db = std::move(idle_readers_.back());
      idle_readers_.pop_back();
      return ReaderLease(this, std::move(db));
    }
  }
  return ReaderLease(this, OpenConnection(/*writer=*/false));
}

void SqliteRunStore::ReleaseReader(std::unique_ptr<SQLite::Database> db) {
  std::lock_guard lock(readers_mutex_);
  if (idle_readers_.size() < static_cast<size_t>(std::max(0, options_.max_readers))) {
    idle_readers_.push_back(std::move(db));
  }
}

ServiceResult<Done> SqliteRunStore::Insert(RunRecord& run) {
  return Guarded("store: insert run " + run.id, [&]() -> ServiceResult<Done> {
    std::lock_guard lock(writer_mutex_);
    return InsertIn(*writer_statements_, run);
  });
}

ServiceResult<Done> SqliteRunStore::InsertMany(std::vector<RunRecord>& runs) {
  if (runs.empty()) return Done{};
  return Guarded("store: insert " + std::to_string(runs.size()) + " runs from " + runs.front().id,
                 [&]() -> ServiceResult<Done> {
                   std::lock_guard lock(writer_mutex_);
                   CachedTransaction tx(*writer_statements_);
                   for (RunRecord& run : runs) {
                     if (auto inserted = InsertIn(*writer_statements_, run); !inserted.ok()) {
                       return inserted;
                     }
                   }
                   tx.commit();
                   return Done{};
                 });
}

ServiceResult<Done> SqliteRunStore::InsertIn(StatementCache& writer, RunRecord& run) {
  const RunDocuments docs = DocumentsOf(run);
  const bool study_columns = schema_version_ >= 5;
  auto use = writer.Prepare(std::string("INSERT INTO runs (id, scenario, system, params, seed, "
                                      "mode, speed, status, label, created_ms, started_ms, "
                                      "finished_ms, t, progress, num_samples, num_events, "
                                      "layout, summary, error, end_status") +
                              (study_columns ? ", study_id, member_idx, keep_rows) VALUES "
                                               "(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)"
                                             : ") VALUES "
                                               "(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)"));
  SQLite::Statement& q = *use;
  q.bind(1, run.id);
  q.bind(2, run.scenario);
  q.bind(3, run.system);
  q.bind(4, docs.params);
  q.bind(5, static_cast<std::int64_t>(run.seed));
  q.bind(6, ToString(run.mode));
  q.bind(7, run.speed);
  q.bind(8, ToString(run.status));
  q.bind(9, run.label);
  q.bind(10, run.created_ms);
  q.bind(11, run.started_ms);
  q.bind(12, run.finished_ms);
  q.bind(13, run.t);
  q.bind(14, run.progress);
  q.bind(15, run.num_samples);
  q.bind(16, run.num_events);
  q.bind(17, docs.layout);
  BindFinalColumns(q, 18, docs);
  if (study_columns) {
    if (run.study) {
      q.bind(21, run.study->study);
      q.bind(22, run.study->member);
    } else {
      q.bind(21);
      q.bind(22);
    }
    q.bind(23, run.keep_rows);
  }
  try {
    q.exec();
  } catch (const SQLite::Exception& e) {
    // The id's UNIQUE constraint: the one conflict an insert can meet.
    if (e.getExtendedErrorCode() == SQLITE_CONSTRAINT_UNIQUE) {
      return ServiceError::Conflict("run '" + run.id + "' already exists");
    }
    throw;
  }
  run.seq = writer_->getLastInsertRowid();
  return Done{};
}

ServiceResult<Done> SqliteRunStore::Update(const RunRecord& run) {
  // Passing failures get two more tries (transient_retry.h): the final record matters most.
  return WithTransientRetries([&] { return UpdateOnce(run); });
}

ServiceResult<Done> SqliteRunStore::UpdateOnce(const RunRecord& run) {
  return Guarded("store: update run " + run.id, [&]() -> ServiceResult<Done> {
    ServiceResult<Done> updated = Done{};
    // A run's status change is small and must be storable at the size limit (a run stopped by
    // it is stored `failed`): it may use the reserve.
    WithReserve([&](SQLite::Database&) { updated = UpdateIn(*writer_statements_, run); });
    return updated;
  });
}

ServiceResult<Done> SqliteRunStore::UpdateIn(StatementCache& writer, const RunRecord& run) {
  const RunDocuments docs = FinalDocumentsOf(run);
  auto use = writer.Prepare(
      "UPDATE runs SET status = ?, speed = ?, started_ms = ?, finished_ms = ?, t = ?, "
      "progress = ?, summary = ?, error = ?, end_status = ? WHERE id = ?");
  SQLite::Statement& q = *use;
  q.bind(1, ToString(run.status));
  q.bind(2, run.speed);
  q.bind(3, run.started_ms);
  q.bind(4, run.finished_ms);
  q.bind(5, run.t);
  q.bind(6, run.progress);
  BindFinalColumns(q, 7, docs);
  q.bind(10, run.id);
  if (q.exec() == 0) return UnknownRunId(run.id);
  return Done{};
}

ServiceResult<RunRecord> SqliteRunStore::Get(const std::string& id) {
  return Guarded("store: get run " + id, [&]() -> ServiceResult<RunRecord> {
    ReaderLease lease = AcquireReader();
    SQLite::Statement q(lease.db(),
                        "SELECT " + RunColumns(schema_version_) + " FROM runs WHERE id = ?");
    q.bind(1, id);
    if (!q.executeStep()) return UnknownRunId(id);
    return ReadRun(q);
  });
}

ServiceResult<RunPage> SqliteRunStore::List(const RunFilter& f) {
  if (auto refused = RefusedFilter(f)) return *refused;
  return Guarded("store: list runs", [&]() -> ServiceResult<RunPage> {
    std::string sql = "SELECT " + RunColumns(schema_version_) + " FROM runs WHERE 1";
    if (f.scenario) sql += " AND scenario = :scenario";
    if (f.system) sql += " AND system = :system";
    if (f.label) sql += " AND label = :label";
    // A file without study columns holds no study member.
    if (f.study) sql += schema_version_ >= 5 ? " AND study_id = :study" : " AND 0";
    if (!f.statuses.empty()) {
      sql += " AND status IN (";
      for (size_t i = 0; i < f.statuses.size(); ++i) {
        sql += (i ? ",:st" : ":st") + std::to_string(i);
      }
      sql += ")";
    }
    if (f.created_from_ms) sql += " AND created_ms >= :cfrom";
    if (f.created_to_ms) sql += " AND created_ms < :cto";
    if (f.summary_key && f.summary_min) sql += " AND json_extract(summary, :skey) >= :smin";
    if (f.summary_key && f.summary_max) sql += " AND json_extract(summary, :skey) <= :smax";
    if (f.summary_key && !f.summary_min && !f.summary_max) {
      sql += " AND json_type(summary, :skey) IN ('real', 'integer')";
    }
    if (f.before_seq) sql += " AND seq < :before";
    sql += " ORDER BY seq DESC LIMIT :limit";

    ReaderLease lease = AcquireReader();
    SQLite::Statement q(lease.db(), sql);
    if (f.scenario) q.bind(":scenario", *f.scenario);
    if (f.system) q.bind(":system", *f.system);
    if (f.label) q.bind(":label", *f.label);
    if (f.study && schema_version_ >= 5) q.bind(":study", *f.study);
    for (size_t i = 0; i < f.statuses.size(); ++i) {
      q.bind(":st" + std::to_string(i), ToString(f.statuses[i]));
    }
    if (f.created_from_ms) q.bind(":cfrom", *f.created_from_ms);
    if (f.created_to_ms) q.bind(":cto", *f.created_to_ms);
    if (f.summary_key) q.bind(":skey", "$." + *f.summary_key);
    if (f.summary_key && f.summary_min) q.bind(":smin", *f.summary_min);
    if (f.summary_key && f.summary_max) q.bind(":smax", *f.summary_max);
    if (f.before_seq) q.bind(":before", *f.before_seq);
    q.bind(":limit", f.limit + 1);
    RunPage page;
    while (q.executeStep()) page.runs.push_back(ReadRun(q));
    if (page.runs.size() > static_cast<size_t>(f.limit)) {
      page.runs.pop_back();
      page.next_before_seq = page.runs.back().seq;
    }
    return page;
  });
}

ServiceResult<Done> SqliteRunStore::Delete(const std::string& id) {
  return Guarded("store: delete run " + id, [&]() -> ServiceResult<Done> {
    bool found = false;
    // Deleting frees space, so it must work at the size limit (freelist pages may be new).
    WithReserve([&](SQLite::Database& db) {
      SQLite::Transaction tx(db, SQLite::TransactionBehavior::IMMEDIATE);
      const auto counters = FindCounters(*writer_statements_, id);
      if (!counters) return;
      found = true;
      for (const char* sql : {"DELETE FROM sample_chunks WHERE run_seq = ?",
                              "DELETE FROM events WHERE run_seq = ?",
                              "DELETE FROM runs WHERE seq = ?"}) {
        SQLite::Statement q(db, sql);
        q.bind(1, counters->seq);
        q.exec();
      }
      tx.commit();
    });
    if (!found) return UnknownRunId(id);
    return Done{};
  });
}

ServiceResult<Done> SqliteRunStore::AppendBatch(const SampleBatch& b) {
  if (auto malformed = MalformedBatch(b)) return *malformed;
  return Guarded("store: append samples to run " + b.run_id, [&]() -> ServiceResult<Done> {
    std::lock_guard lock(writer_mutex_);
    CachedTransaction tx(*writer_statements_);
    auto appended = AppendBatchIn(*writer_statements_, b);
    if (appended.ok()) tx.commit();
    return appended;
  });
}

ServiceResult<Done> SqliteRunStore::Finish(const SampleBatch& last, const RunRecord& final_record) {
  if (auto refused = MismatchedFinish(last, final_record)) return *refused;
  return Guarded("store: finish run " + final_record.id, [&]() -> ServiceResult<Done> {
    std::lock_guard lock(writer_mutex_);
    CachedTransaction tx(*writer_statements_);
    auto appended = AppendBatchIn(*writer_statements_, last);
    if (!appended.ok()) return appended;
    auto updated = UpdateIn(*writer_statements_, final_record);
    if (updated.ok()) tx.commit();
    return updated;
  });
}

ServiceResult<Done> SqliteRunStore::AppendBatchIn(StatementCache& writer, const SampleBatch& b) {
  const std::int64_t rows = b.rows();
  const auto counters = FindCounters(writer, b.run_id);
  if (!counters) return UnknownRunId(b.run_id);
  if (counters->num_samples != b.first_index) {
    return ServiceError::Internal("store: run " + b.run_id + " has " +
                                  std::to_string(counters->num_samples) +
                                  " samples, batch starts at " +
                                  std::to_string(b.first_index));
  }
  if (rows > 0) {
    // Schema 3 added the checksum; a store opened at an older version (tests) writes without.
    auto use = writer.Prepare(schema_version_ >= 3
                                  ? "INSERT INTO sample_chunks (run_seq, first_idx, n_rows, "
                                    "width, t_first, t_last, data, crc) VALUES (?,?,?,?,?,?,?,?)"
                                  : "INSERT INTO sample_chunks (run_seq, first_idx, n_rows, "
                                    "width, t_first, t_last, data) VALUES (?,?,?,?,?,?,?)");
    SQLite::Statement& q = *use;
    q.bind(1, counters->seq);
    q.bind(2, b.first_index);
    q.bind(3, rows);
    q.bind(4, b.width);
    q.bind(5, b.values.front());
    q.bind(6, b.values[static_cast<size_t>((rows - 1) * b.width)]);
    const std::size_t bytes = b.values.size() * sizeof(double);
    q.bindNoCopy(7, b.values.data(), static_cast<int>(bytes));
    if (schema_version_ >= 3) q.bind(8, ChunkCrc(b.values.data(), bytes));
    q.exec();
  }
  if (!b.events.empty()) {
    auto use = writer.Prepare(
        "INSERT INTO events (run_seq, idx, t, type, detail, vals) VALUES (?,?,?,?,?,?)");
    SQLite::Statement& q = *use;
    std::int64_t idx = counters->num_events;
    for (const core::Event& e : b.events) {
      q.bind(1, counters->seq);
      q.bind(2, idx++);
      q.bind(3, e.t);
      q.bind(4, e.type);
      q.bind(5, e.detail);
      q.bind(6, EventValuesDocument(e));
      q.exec();
      q.reset();
    }
  }
  auto update = writer.Prepare(
      "UPDATE runs SET t = ?, progress = ?, num_samples = ?, num_events = ? WHERE seq = ?");
  SQLite::Statement& u = *update;
  u.bind(1, b.t);
  u.bind(2, b.progress);
  u.bind(3, counters->num_samples + rows);
  u.bind(4, counters->num_events + static_cast<std::int64_t>(b.events.size()));
  u.bind(5, counters->seq);
  u.exec();
  if (b.started_ms) {
    auto start = writer.Prepare("UPDATE runs SET status = ?, started_ms = ? WHERE seq = ?");
    SQLite::Statement& r = *start;
    r.bind(1, ToString(RunStatus::kRunning));
    r.bind(2, *b.started_ms);
    r.bind(3, counters->seq);
    r.exec();
  }
  return Done{};
}

ServiceResult<SampleRows> SqliteRunStore::ReadSamples(const std::string& id,
                                                      const SampleRange& range) {
  if (auto refused = RefusedRange(range)) return *refused;
  return Guarded("store: read samples of run " + id, [&]() -> ServiceResult<SampleRows> {
    ReaderLease lease = AcquireReader();
    SQLite::Database& db = lease.db();
    const std::optional<std::int64_t> seq = SqliteRunSeq(db, id);
    if (!seq) return UnknownRunId(id);
    // Schema 3 added the checksum; a store opened at an older version (tests) reads without.
    const std::string sql = std::string("SELECT first_idx, n_rows, width, data, ") +
                            (schema_version_ >= 3 ? "crc" : "NULL") +
                            " FROM sample_chunks WHERE run_seq = :seq AND " +
                            ChunkRangeCondition(range) + " ORDER BY first_idx";
    SQLite::Statement q(db, sql);
    q.bind(":seq", *seq);
    q.bind(":end", range.end_index);
    q.bind(":begin", range.begin_index);
    if (range.t_from) q.bind(":from", *range.t_from);
    if (range.t_to) q.bind(":to", *range.t_to);

    SampleRows out;
    out.width = range.columns.empty() ? 0 : static_cast<int>(range.columns.size());
    std::vector<double> scratch;
    while (q.executeStep()) {
      const SQLite::Column data = q.getColumn(3);
      const SQLite::Column crc = q.getColumn(4);
      StoredChunk chunk;
      chunk.first = q.getColumn(0).getInt64();
      chunk.rows = q.getColumn(1).getInt64();
      chunk.width = q.getColumn(2).getInt();
      chunk.data = data.getBlob();
      chunk.bytes = static_cast<std::size_t>(std::max(0, data.getBytes()));
      if (!crc.isNull()) chunk.crc = crc.getInt64();
      chunk.checked = schema_version_ >= 3;
      if (auto problem = SelectChunkRows(chunk, range, id, out, scratch)) {
        if (problem->damage) NoteDamage(problem->error.message);
        return problem->error;
      }
    }
    return out;
  });
}

ServiceResult<std::vector<core::Event>> SqliteRunStore::ReadEvents(const std::string& id,
                                                                   std::int64_t begin,
                                                                   std::int64_t end) {
  return Guarded("store: read events of run " + id,
               [&]() -> ServiceResult<std::vector<core::Event>> {
                 ReaderLease lease = AcquireReader();
                 SQLite::Database& db = lease.db();
                 const std::optional<std::int64_t> seq = SqliteRunSeq(db, id);
                 if (!seq) return UnknownRunId(id);
                 SQLite::Statement q(db,
                                     "SELECT t, type, detail, vals FROM events WHERE run_seq = ? "
                                     "AND idx >= ? AND idx < ? ORDER BY idx");
                 q.bind(1, *seq);
                 q.bind(2, begin);
                 q.bind(3, end);
                 std::vector<core::Event> out;
                 while (q.executeStep()) {
                   core::Event e;
                   e.t = q.getColumn(0).getDouble();
                   e.type = q.getColumn(1).getString();
                   e.detail = q.getColumn(2).getString();
                   ReadEventValues(e, SqliteText(q.getColumn(3)));
                   out.push_back(std::move(e));
                 }
                 return out;
               });
}

ServiceResult<std::vector<RunRecord>> SqliteRunStore::Recover(std::int64_t now_ms) {
  return Guarded("store: recovery", [&]() -> ServiceResult<std::vector<RunRecord>> {
    std::vector<RunRecord> queued;
    // Status changes only: allowed into the reserve like Update.
    WithReserve([&](SQLite::Database& db) {
      SQLite::Transaction tx(db, SQLite::TransactionBehavior::IMMEDIATE);
      SQLite::Statement u(db,
                          "UPDATE runs SET status = 'interrupted', finished_ms = ?, error = ? "
                          "WHERE status = 'running'");
      u.bind(1, now_ms);
      u.bind(2, InterruptedErrorDocument());
      u.exec();
      SQLite::Statement q(db, "SELECT " + RunColumns(schema_version_) +
                                  " FROM runs WHERE status = 'queued' ORDER BY seq");
      while (q.executeStep()) queued.push_back(ReadRun(q));
      tx.commit();
    });
    return queued;
  });
}

ServiceResult<std::int64_t> SqliteRunStore::Checkpoint() {
  return Guarded("store: checkpoint", [&]() -> ServiceResult<std::int64_t> {
    std::lock_guard lock(checkpoint_mutex_);
    if (!checkpointer_) checkpointer_ = OpenConnection(/*writer=*/false);
    int wal_frames = 0;
    int copied = 0;
    const int rc = sqlite3_wal_checkpoint_v2(checkpointer_->getHandle(), nullptr,
                                             SQLITE_CHECKPOINT_PASSIVE, &wal_frames, &copied);
    if (rc != SQLITE_OK) throw SQLite::Exception(checkpointer_->getHandle(), rc);
    return static_cast<std::int64_t>(wal_frames - copied);
  });
}

ServiceResult<Done> SqliteRunStore::Ping() {
  return Guarded("store: ping", [&]() -> ServiceResult<Done> {
    ReaderLease lease = AcquireReader();
    // A read of the file itself (one page), not only of the connection.
    lease.db().execAndGet("SELECT count(*) FROM schema_version");
    return Done{};
  });
}

ServiceResult<std::string> SqliteRunStore::IntegrityCheck() {
  return Guarded("store: integrity check", [&]() -> ServiceResult<std::string> {
    ReaderLease lease = AcquireReader();
    return lease.db().execAndGet("PRAGMA integrity_check").getString();
  });
}

}  // namespace rollout::server
