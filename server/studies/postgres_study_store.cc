#include "server/studies/postgres_study_store.h"

#include <pqxx/pqxx>

#include <algorithm>

#include <utility>

#include "server/store/postgres_errors.h"
#include "server/store/run_columns.h"

namespace rollout::server {
namespace {

constexpr const char* kPgStudyColumns =
    "seq, id, scenario, label, spec, status, members, created_ms, finished_ms";

StudyRecord ReadPgStudy(const pqxx::row& row) {
  StudyRecord s;
  s.seq = row[0].as<std::int64_t>();
  s.id = row[1].as<std::string>();
  s.scenario = row[2].as<std::string>();
  s.label = row[3].as<std::string>();
  s.spec_text = row[4].as<std::string>();
  // A status this build does not know reads as failed: the study is not resumed.
  s.status = ParseStudyStatus(row[5].as<std::string>()).value_or(StudyStatus::kFailed);
  s.members = row[6].as<std::int64_t>();
  s.created_ms = row[7].as<std::int64_t>();
  s.finished_ms = row[8].as<std::int64_t>();
  return s;
}

ServiceError UnknownStudyId(const std::string& id) {
  return ServiceError::NotFound("no study with id '" + id + "'");
}

// Studies are few and small: two idle connections serve the scheduler and an I/O thread.
constexpr int kStudyConnections = 2;

}  // namespace

template <class F>
auto PostgresStudyStore::Guarded(const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (...) {
    return CurrentPostgresFailure(what, uri_).error;
  }
}

PostgresStudyStore::PostgresStudyStore(DbUri uri, std::string owner)
    : uri_(std::move(uri)), owner_(std::move(owner)), connections_(uri_.target, kStudyConnections) {}

PostgresStudyStore::~PostgresStudyStore() = default;

ServiceResult<std::unique_ptr<PostgresStudyStore>> PostgresStudyStore::Open(
    const std::string& uri, std::string owner) {
  auto parsed = ParseDbUri(uri, "database URI");
  if (!parsed.ok()) return parsed.error();
  if (parsed->kind != DbUri::Kind::kPostgres) {
    return ServiceError::Invalid("not a PostgreSQL URI: " + parsed->display);
  }
  std::unique_ptr<PostgresStudyStore> store(new PostgresStudyStore(*parsed, std::move(owner)));
  auto checked = store->Guarded("study store", [&]() -> ServiceResult<Done> {
    auto lease = store->connections_.Acquire();
    pqxx::read_transaction tx(lease.get());
    if (tx.exec1("SELECT to_regclass('studies') IS NOT NULL")[0].as<bool>()) return Done{};
    return ServiceError::Unavailable("database " + store->uri_.display + " has no studies table");
  });
  if (!checked.ok()) return ServiceError::Unavailable(checked.error().message);
  return store;
}

ServiceResult<Done> PostgresStudyStore::Insert(StudyRecord& s) {
  return Guarded("storing study " + s.id, [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    const pqxx::row r = tx.exec_params1(
        "INSERT INTO studies (id, scenario, label, spec, status, members, created_ms, "
        "finished_ms, owner) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9) RETURNING seq",
        s.id, s.scenario, s.label, s.spec_text, ToString(s.status), s.members, s.created_ms,
        s.finished_ms, owner_.empty() ? nullptr : owner_.c_str());
    tx.commit();
    s.seq = r[0].as<std::int64_t>();
    return Done{};
  });
}

ServiceResult<Done> PostgresStudyStore::UpdateStatus(const std::string& id, StudyStatus status,
                                                     std::int64_t finished_ms) {
  return Guarded("updating study " + id, [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    const pqxx::result r = tx.exec_params(
        "UPDATE studies SET status = $1, finished_ms = $2 WHERE id = $3", ToString(status),
        finished_ms, id);
    if (r.affected_rows() == 0) return UnknownStudyId(id);
    tx.commit();
    return Done{};
  });
}

ServiceResult<StudyRecord> PostgresStudyStore::Get(const std::string& id) {
  return Guarded("reading study " + id, [&]() -> ServiceResult<StudyRecord> {
    auto lease = connections_.Acquire();
    pqxx::read_transaction tx(lease.get());
    const pqxx::result r = tx.exec_params(
        std::string("SELECT ") + kPgStudyColumns + " FROM studies WHERE id = $1", id);
    if (r.empty()) return UnknownStudyId(id);
    return ReadPgStudy(r[0]);
  });
}

ServiceResult<StudyPage> PostgresStudyStore::List(const StudyFilter& f) {
  if (auto refused = RefusedStudyFilter(f)) return *refused;
  return Guarded("listing studies", [&]() -> ServiceResult<StudyPage> {
    std::vector<std::string> params;
    auto param = [&](std::string value) {
      params.push_back(std::move(value));
      return "$" + std::to_string(params.size());
    };
    std::string sql = std::string("SELECT ") + kPgStudyColumns + " FROM studies WHERE TRUE";
    if (f.scenario) sql += " AND scenario = " + param(*f.scenario);
    if (f.label) sql += " AND label = " + param(*f.label);
    if (f.before_seq) sql += " AND seq < " + param(std::to_string(*f.before_seq)) + "::bigint";
    if (!f.statuses.empty()) {
      sql += " AND status IN (";
      for (size_t i = 0; i < f.statuses.size(); ++i) {
        sql += (i ? "," : "") + param(ToString(f.statuses[i]));
      }
      sql += ")";
    }
    sql += " ORDER BY seq DESC LIMIT " + param(std::to_string(f.limit + 1)) + "::bigint";
    auto lease = connections_.Acquire();
    pqxx::read_transaction tx(lease.get());
    const pqxx::result r = tx.exec_params(sql, pqxx::prepare::make_dynamic_params(params));
    StudyPage page;
    for (const auto& row : r) page.studies.push_back(ReadPgStudy(row));
    if (static_cast<int>(page.studies.size()) > f.limit) {
      page.studies.pop_back();
      page.next_before_seq = page.studies.back().seq;
    }
    return page;
  });
}

ServiceResult<std::vector<StudyRecord>> PostgresStudyStore::Unfinished() {
  return Guarded("reading unfinished studies", [&]() -> ServiceResult<std::vector<StudyRecord>> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    const pqxx::result r =
        owner_.empty()
            ? tx.exec(std::string("SELECT ") + kPgStudyColumns +
                      " FROM studies WHERE status IN ('queued', 'running') ORDER BY seq")
            : tx.exec_params(std::string("UPDATE studies SET owner = $1 WHERE status IN "
                                         "('queued', 'running') AND (owner IS NULL OR owner = "
                                         "$1) RETURNING ") + kPgStudyColumns,
                             owner_);
    std::vector<StudyRecord> out;
    for (const auto& row : r) out.push_back(ReadPgStudy(row));
    std::sort(out.begin(), out.end(),
              [](const StudyRecord& a, const StudyRecord& b) { return a.seq < b.seq; });
    tx.commit();
    return out;
  });
}

ServiceResult<std::vector<StudyMemberRun>> PostgresStudyStore::Members(const std::string& id) {
  return Guarded("reading the members of study " + id,
                 [&]() -> ServiceResult<std::vector<StudyMemberRun>> {
    auto lease = connections_.Acquire();
    pqxx::read_transaction tx(lease.get());
    const pqxx::result r = tx.exec_params(
        "SELECT member_idx, id, status, summary FROM runs WHERE study_id = $1 "
        "ORDER BY member_idx, seq",
        id);
    std::vector<StudyMemberRun> out;
    out.reserve(r.size());
    for (const auto& row : r) {
      StudyMemberRun m;
      m.member = row[0].as<std::int64_t>();
      m.run_id = row[1].as<std::string>();
      // A status this build does not know counts as failed (never deleted and run again).
      m.status = ParseRunStatus(row[2].as<std::string>()).value_or(RunStatus::kFailed);
      if (!row[3].is_null()) m.summary = ReadSummaryDocument(row[3].as<std::string>());
      out.push_back(std::move(m));
    }
    return out;
  });
}

ServiceResult<Done> PostgresStudyStore::Delete(const std::string& id) {
  return Guarded("deleting study " + id, [&]() -> ServiceResult<Done> {
    auto lease = connections_.Acquire();
    pqxx::work tx(lease.get());
    tx.exec_params0("DELETE FROM runs WHERE study_id = $1", id);
    const pqxx::result r = tx.exec_params("DELETE FROM studies WHERE id = $1", id);
    if (r.affected_rows() == 0) return UnknownStudyId(id);
    tx.commit();
    return Done{};
  });
}

}  // namespace rollout::server
