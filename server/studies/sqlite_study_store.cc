#include "server/studies/sqlite_study_store.h"

#include <SQLiteCpp/SQLiteCpp.h>
#include <sqlite3.h>

#include "server/store/run_columns.h"
#include "server/store/sqlite_errors.h"

namespace rollout::server {
namespace {

// The SQLite error classes every SQLite store uses (server/store/sqlite_errors.h).
ServiceError StudyStoreError(const SQLite::Exception& e, const std::string& what) {
  std::string message = what + ": " + e.what();
  if (IsPassingSqliteError(e.getErrorCode())) {
    return ServiceError::Unavailable(std::move(message));
  }
  return ServiceError::Internal(std::move(message));
}

template <class F>
auto StudyGuard(const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const SQLite::Exception& e) {
    return StudyStoreError(e, what);
  } catch (const std::exception& e) {
    return ServiceError::Internal(what + ": " + e.what());
  }
}

StudyRecord ReadStudy(SQLite::Statement& q) {
  StudyRecord s;
  s.seq = q.getColumn(0).getInt64();
  s.id = q.getColumn(1).getString();
  s.scenario = q.getColumn(2).getString();
  s.label = q.getColumn(3).getString();
  s.spec_text = q.getColumn(4).getString();
  // A status this build does not know reads as failed: the study is not resumed.
  s.status = ParseStudyStatus(q.getColumn(5).getString()).value_or(StudyStatus::kFailed);
  s.members = q.getColumn(6).getInt64();
  s.created_ms = q.getColumn(7).getInt64();
  s.finished_ms = q.getColumn(8).getInt64();
  return s;
}

constexpr const char* kStudyColumns =
    "seq, id, scenario, label, spec, status, members, created_ms, finished_ms";

}  // namespace

SqliteStudyStore::~SqliteStudyStore() = default;

ServiceResult<std::unique_ptr<SqliteStudyStore>> SqliteStudyStore::Open(const std::string& path,
                                                                        int busy_timeout_ms) {
  return StudyGuard("study store '" + path + "'",
                    [&]() -> ServiceResult<std::unique_ptr<SqliteStudyStore>> {
    std::unique_ptr<SqliteStudyStore> store(new SqliteStudyStore());
    store->db_ = std::make_unique<SQLite::Database>(path, SQLite::OPEN_READWRITE);
    store->db_->setBusyTimeout(busy_timeout_ms);
    // Deleting a member run deletes its sample chunks and events (ON DELETE CASCADE).
    store->db_->exec("PRAGMA foreign_keys = ON");
    // The run store has migrated the file; a missing table means an older build's file.
    SQLite::Statement q(*store->db_,
                        "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = 'studies'");
    if (!q.executeStep() || q.getColumn(0).getInt() != 1) {
      return ServiceError::Unavailable("database '" + path + "' has no studies table");
    }
    return store;
  });
}

ServiceResult<Done> SqliteStudyStore::Insert(StudyRecord& s) {
  std::lock_guard lock(mutex_);
  return StudyGuard("storing study " + s.id, [&]() -> ServiceResult<Done> {
    SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement ins(*db_,
                          "INSERT INTO studies (id, scenario, label, spec, status, members, "
                          "created_ms, finished_ms) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    ins.bind(1, s.id);
    ins.bind(2, s.scenario);
    ins.bind(3, s.label);
    ins.bind(4, s.spec_text);
    ins.bind(5, ToString(s.status));
    ins.bind(6, static_cast<std::int64_t>(s.members));
    ins.bind(7, static_cast<std::int64_t>(s.created_ms));
    ins.bind(8, static_cast<std::int64_t>(s.finished_ms));
    ins.exec();
    s.seq = db_->getLastInsertRowid();
    tx.commit();
    return Done{};
  });
}

ServiceResult<Done> SqliteStudyStore::UpdateStatus(const std::string& id, StudyStatus status,
                                             std::int64_t finished_ms) {
  std::lock_guard lock(mutex_);
  return StudyGuard("updating study " + id, [&]() -> ServiceResult<Done> {
    SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement up(*db_, "UPDATE studies SET status = ?, finished_ms = ? WHERE id = ?");
    up.bind(1, ToString(status));
    up.bind(2, static_cast<std::int64_t>(finished_ms));
    up.bind(3, id);
    const int changed = up.exec();
    tx.commit();
    if (changed == 0) return ServiceError::NotFound("no study with id '" + id + "'");
    return Done{};
  });
}

ServiceResult<StudyRecord> SqliteStudyStore::Get(const std::string& id) {
  std::lock_guard lock(mutex_);
  return StudyGuard("reading study " + id, [&]() -> ServiceResult<StudyRecord> {
    SQLite::Statement q(*db_, std::string("SELECT ") + kStudyColumns + " FROM studies WHERE id = ?");
    q.bind(1, id);
    if (!q.executeStep()) return ServiceError::NotFound("no study with id '" + id + "'");
    return ReadStudy(q);
  });
}

ServiceResult<StudyPage> SqliteStudyStore::List(const StudyFilter& f) {
  if (auto refused = RefusedStudyFilter(f)) return *refused;
  std::lock_guard lock(mutex_);
  return StudyGuard("listing studies", [&]() -> ServiceResult<StudyPage> {
    std::string sql = std::string("SELECT ") + kStudyColumns + " FROM studies WHERE 1";
    if (f.scenario) sql += " AND scenario = :scenario";
    if (f.label) sql += " AND label = :label";
    if (f.before_seq) sql += " AND seq < :before";
    if (!f.statuses.empty()) {
      sql += " AND status IN (";
      for (size_t i = 0; i < f.statuses.size(); ++i) sql += (i ? ", :s" : ":s") + std::to_string(i);
      sql += ")";
    }
    sql += " ORDER BY seq DESC LIMIT :limit";
    SQLite::Statement q(*db_, sql);
    if (f.scenario) q.bind(":scenario", *f.scenario);
    if (f.label) q.bind(":label", *f.label);
    if (f.before_seq) q.bind(":before", static_cast<std::int64_t>(*f.before_seq));
    for (size_t i = 0; i < f.statuses.size(); ++i) {
      q.bind(":s" + std::to_string(i), ToString(f.statuses[i]));
    }
    q.bind(":limit", f.limit + 1);
    StudyPage page;
    while (q.executeStep()) page.studies.push_back(ReadStudy(q));
    if (static_cast<int>(page.studies.size()) > f.limit) {
      page.studies.pop_back();
      page.next_before_seq = page.studies.back().seq;
    }
    return page;
  });
}

ServiceResult<std::vector<StudyRecord>> SqliteStudyStore::Unfinished() {
  std::lock_guard lock(mutex_);
  return StudyGuard("reading unfinished studies", [&]() -> ServiceResult<std::vector<StudyRecord>> {
    SQLite::Statement q(*db_, std::string("SELECT ") + kStudyColumns +
                                  " FROM studies WHERE status IN ('queued', 'running') ORDER BY seq");
    std::vector<StudyRecord> out;
    while (q.executeStep()) out.push_back(ReadStudy(q));
    return out;
  });
}

ServiceResult<std::vector<StudyMemberRun>> SqliteStudyStore::Members(const std::string& id) {
  std::lock_guard lock(mutex_);
  return StudyGuard("reading the members of study " + id,
                    [&]() -> ServiceResult<std::vector<StudyMemberRun>> {
    SQLite::Statement q(*db_,
                        "SELECT member_idx, id, status, summary FROM runs WHERE study_id = ? "
                        "ORDER BY member_idx, seq");
    q.bind(1, id);
    std::vector<StudyMemberRun> out;
    while (q.executeStep()) {
      StudyMemberRun m;
      m.member = q.getColumn(0).getInt64();
      m.run_id = q.getColumn(1).getString();
      // A status this build does not know counts as failed (never deleted and run again).
      m.status = ParseRunStatus(q.getColumn(2).getString()).value_or(RunStatus::kFailed);
      if (!q.getColumn(3).isNull()) m.summary = ReadSummaryDocument(q.getColumn(3).getString());
      out.push_back(std::move(m));
    }
    return out;
  });
}

ServiceResult<Done> SqliteStudyStore::Delete(const std::string& id) {
  std::lock_guard lock(mutex_);
  return StudyGuard("deleting study " + id, [&]() -> ServiceResult<Done> {
    SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement runs(*db_, "DELETE FROM runs WHERE study_id = ?");
    runs.bind(1, id);
    runs.exec();
    SQLite::Statement st(*db_, "DELETE FROM studies WHERE id = ?");
    st.bind(1, id);
    const int changed = st.exec();
    tx.commit();
    if (changed == 0) return ServiceError::NotFound("no study with id '" + id + "'");
    return Done{};
  });
}

}  // namespace rollout::server
