#pragma once
// One server per database file (API.md Storage): a second rollout-server on the same file would
// mark the first one's running runs `interrupted` at its recovery, and both writing one file
// through separate caches breaks the store's counters. SQLite's own locks only serialise single
// transactions, so the server holds an exclusive flock(2) on "<db>.lock" for its lifetime and
// writes its PID into it, for the refusal message of the next one. The kernel drops the lock
// when the process ends however it ends (kill -9 included), so there is no stale lock to clean.
#include <string>

#include "server/store/service_result.h"

namespace rollout::server {

class DatabaseLock {
 public:
  // Takes the lock of database `db_path` (creating "<db_path>.lock"). If another process holds
  // it: kUnavailable, "database 'x.db' is in use by another rollout-server (pid 1234; lock file
  // x.db.lock)". Call before opening the store.
  static ServiceResult<DatabaseLock> Acquire(const std::string& db_path);

  DatabaseLock(DatabaseLock&& other) noexcept;
  DatabaseLock& operator=(DatabaseLock&& other) noexcept;
  DatabaseLock(const DatabaseLock&) = delete;
  DatabaseLock& operator=(const DatabaseLock&) = delete;
  ~DatabaseLock();

  const std::string& path() const { return path_; }

 private:
  DatabaseLock(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  std::string path_;
  int fd_ = -1;
};

}  // namespace rollout::server
