#pragma once
// RunStore on one SQLite file (SQLiteCpp), API.md Storage.
//
// - WAL journal, synchronous=NORMAL (a committed batch survives a process crash; a power loss
//   may lose the last transactions, never corrupt the file), foreign keys on, busy timeout.
// - Schema versioned in table schema_version; migrations run in order at Open, each in its own
//   transaction, so an older file is upgraded in place (see sqlite_schema.cc for the list).
// - Samples are stored in chunks, one row per appended batch: (run_id, first_idx, n_rows, width,
//   t_first, t_last, data BLOB of n_rows*width native doubles). Bit-exact and fast: a 30 s run at
//   1 kHz is ~60 inserts, not 30000.
// - Threads: one writer connection behind a mutex (writes are serialised anyway by SQLite; one
//   connection avoids lock-upgrade BUSY errors), and a small pool of reader connections (WAL lets
//   them read while the writer writes). Any method may be called from any thread.
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/store/run_store.h"

namespace SQLite {
class Database;
}

namespace rollout::server {

struct SqliteStoreOptions {
  int busy_timeout_ms = 5000;
  int max_readers = 4;  // idle reader connections kept open (more are opened on demand)
  int migrate_to = 0;   // 0: latest schema; tests may stop at an older version
  // Page size of a NEW file (an existing file keeps its own; SQLite ignores the pragma once a
  // table exists). Sample chunks are ~64 KB blobs (500 rows x 16 doubles): with 4 KB pages one
  // is a chain of 16 overflow pages, i.e. 16 WAL frames of two pwrite()s each and, at the
  // checkpoint, 16 reads and 16 writes more. 16 KB pages cut those system calls 3-4x (a 30 s
  // run at 1 kHz: ingest CPU ~1.5x lower, BENCHMARKS.md, Store) at the price of writing a whole
  // 16 KB page for a small change (a run's status). A power of two in 512..65536.
  int page_size = 16384;
};

class SqliteRunStore final : public RunStore {
 public:
  // Opens (creating the file and its parent directory if needed) and migrates. A path that
  // cannot be opened or written gives kUnavailable with a message naming the path and SQLite's
  // reason. ":memory:" is refused (readers need a shared file).
  static ServiceResult<std::unique_ptr<SqliteRunStore>> Open(const std::string& path,
                                                             SqliteStoreOptions options = {});
  ~SqliteRunStore() override;

  // The schema version this build writes (the number of migrations).
  static int LatestSchemaVersion();
  int schema_version() const { return schema_version_; }
  const std::string& path() const { return path_; }

  ServiceResult<Done> Insert(RunRecord& run) override;
  ServiceResult<Done> Update(const RunRecord& run) override;
  ServiceResult<RunRecord> Get(const std::string& id) override;
  ServiceResult<RunPage> List(const RunFilter& filter) override;
  ServiceResult<Done> Delete(const std::string& id) override;
  ServiceResult<Done> AppendBatch(const SampleBatch& batch) override;
  ServiceResult<SampleRows> ReadSamples(const std::string& id, const SampleRange& range) override;
  ServiceResult<std::vector<core::Event>> ReadEvents(const std::string& id, std::int64_t begin,
                                                     std::int64_t end) override;
  ServiceResult<std::vector<RunRecord>> Recover(std::int64_t now_ms) override;
  ServiceResult<std::string> IntegrityCheck() override;

 private:
  SqliteRunStore(std::string path, SqliteStoreOptions options);
  class ReaderLease;
  std::unique_ptr<SQLite::Database> OpenConnection(bool writer) const;
  ReaderLease AcquireReader();
  void ReleaseReader(std::unique_ptr<SQLite::Database> db);

  std::string path_;
  SqliteStoreOptions options_;
  int schema_version_ = 0;
  std::mutex writer_mutex_;
  std::unique_ptr<SQLite::Database> writer_;
  std::mutex readers_mutex_;
  std::vector<std::unique_ptr<SQLite::Database>> idle_readers_;
};

}  // namespace rollout::server
