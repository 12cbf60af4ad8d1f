#pragma once
// StudyStore in the run store's PostgreSQL database (migration 3 of postgres_schema.cc), through
// a small connection pool of its own (postgres_connections.h): study writes are rare (one per
// submit and per status change). Every call is one transaction; a study's deletion removes its
// member runs, their sample chunks and events (ON DELETE CASCADE) and the study together.
#include <memory>
#include <string>

#include "server/store/db_uri.h"
#include "server/store/postgres_connections.h"
#include "server/studies/study_store.h"

namespace rollout::server {

class PostgresStudyStore final : public StudyStore {
 public:
  // The database must have been opened (and so migrated) by PostgresRunStore first: kUnavailable
  // when it has no studies table (or cannot be reached).
  // `owner`: the replica's id (store/run_claims.h): a study is stored owned by the replica that
  // accepted it, and Unfinished returns only the unfinished studies it owns or that have no
  // owner, claiming those (one replica's study service schedules a study's members). Empty:
  // one server on the database, every unfinished study.
  static ServiceResult<std::unique_ptr<PostgresStudyStore>> Open(const std::string& uri,
                                                                 std::string owner = {});
  ~PostgresStudyStore() override;

  ServiceResult<Done> Insert(StudyRecord& study) override;
  ServiceResult<Done> UpdateStatus(const std::string& id, StudyStatus status,
                                   std::int64_t finished_ms) override;
  ServiceResult<StudyRecord> Get(const std::string& id) override;
  ServiceResult<StudyPage> List(const StudyFilter& filter) override;
  ServiceResult<std::vector<StudyRecord>> Unfinished() override;
  ServiceResult<std::vector<StudyMemberRun>> Members(const std::string& id) override;
  ServiceResult<Done> Delete(const std::string& id) override;

 private:
  PostgresStudyStore(DbUri uri, std::string owner);
  template <class F>
  auto Guarded(const std::string& what, F&& f) -> decltype(f());

  DbUri uri_;
  std::string owner_;
  PostgresConnections connections_;
};

}  // namespace rollout::server
