#pragma once
// StudyStore in the run store's SQLite file (migration 5 of sqlite_run_store.cc), on a
// connection of its own: study writes are rare (one per submit and per status change), and WAL
// lets this connection read while the run store's writer writes. Every write is one IMMEDIATE
// transaction (no lock upgrade, so BUSY only waits, up to the busy timeout).
#include <memory>
#include <mutex>
#include <string>

#include "server/studies/study_store.h"

namespace SQLite {
class Database;
}

namespace rollout::server {

class SqliteStudyStore final : public StudyStore {
 public:
  // The file must have been opened (and so migrated) by SqliteRunStore first.
  static ServiceResult<std::unique_ptr<SqliteStudyStore>> Open(const std::string& path,
                                                               int busy_timeout_ms = 5000);
  ~SqliteStudyStore() override;

  ServiceResult<Done> Insert(StudyRecord& study) override;
  ServiceResult<Done> UpdateStatus(const std::string& id, StudyStatus status,
                                   std::int64_t finished_ms) override;
  ServiceResult<StudyRecord> Get(const std::string& id) override;
  ServiceResult<StudyPage> List(const StudyFilter& filter) override;
  ServiceResult<std::vector<StudyRecord>> Unfinished() override;
  ServiceResult<std::vector<StudyMemberRun>> Members(const std::string& id) override;
  ServiceResult<Done> Delete(const std::string& id) override;

 private:
  SqliteStudyStore() = default;
  std::mutex mutex_;
  std::unique_ptr<SQLite::Database> db_;
};

}  // namespace rollout::server
