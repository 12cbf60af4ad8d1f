#pragma once
// Prepared statements of one SQLite connection, kept for reuse: preparing a statement (parsing
// and planning its SQL) cost about as much as executing the small writes of a run's lifecycle
// (insert, status updates, a batch), ~10 % of a short study member's server CPU. The caller holds
// the connection's lock; the cache must be destroyed before its connection (declare it after).
#include <memory>
#include <string>
#include <unordered_map>

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>

namespace rollout::server {

class StatementCache {
 public:
  explicit StatementCache(SQLite::Database& db) : db_(db) {}

  // One use of a cached statement. It is reset when the use ends, however it ends: a statement
  // left stepping would keep its read transaction open on the connection.
  class Use {
   public:
    explicit Use(SQLite::Statement& q) : q_(q) {}
    ~Use() { q_.tryReset(); }
    Use(const Use&) = delete;
    Use& operator=(const Use&) = delete;
    SQLite::Statement* operator->() { return &q_; }
    SQLite::Statement& operator*() { return q_; }

   private:
    SQLite::Statement& q_;
  };

  // The statement of `sql` with its bindings cleared, ready to bind and run.
  Use Prepare(const std::string& sql);

 private:
  SQLite::Database& db_;
  std::unordered_map<std::string, std::unique_ptr<SQLite::Statement>> statements_;
};

// BEGIN IMMEDIATE ... COMMIT through cached statements (SQLite::Transaction runs its SQL through
// sqlite3_exec, which prepares it every time). Rolls back when it ends uncommitted.
class CachedTransaction {
 public:
  explicit CachedTransaction(StatementCache& cache);
  ~CachedTransaction();
  CachedTransaction(const CachedTransaction&) = delete;
  CachedTransaction& operator=(const CachedTransaction&) = delete;
  void commit();

 private:
  StatementCache& cache_;
  bool done_ = false;
};

}  // namespace rollout::server
