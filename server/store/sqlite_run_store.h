#pragma once
// RunStore on one SQLite file (SQLiteCpp), API.md Storage.
//
// - WAL journal, synchronous=NORMAL (a committed batch survives a process crash; a power loss
//   may lose the last transactions, never corrupt the file), foreign keys on, busy timeout.
// - Schema versioned in table schema_version; migrations run in order at Open, each in its own
//   transaction, so an older file is upgraded in place (see sqlite_schema.cc for the list).
// - Samples are stored in chunks, one row per appended batch: (run_id, first_idx, n_rows, width,
//   t_first, t_last, data BLOB of n_rows*width native doubles, crc). Bit-exact and fast: a 30 s
//   run at 1 kHz is ~60 inserts, not 30000. crc is the CRC-32 (zlib, ISO 3309) of the blob's
//   bytes, checked on every read: SQLite's integrity_check verifies its b-trees but not the
//   bytes of a payload, so a flipped bit inside a blob would otherwise be served as a wrong
//   number.
// - Threads: one writer connection behind a mutex (writes are serialised anyway by SQLite; one
//   connection avoids lock-upgrade BUSY errors), and a small pool of reader connections (WAL lets
//   them read while the writer writes). Any method may be called from any thread.
#include <memory>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "server/store/database_lock.h"
#include "server/store/run_store.h"

struct sqlite3;
namespace SQLite {
class Database;
}

namespace rollout::server {

class StatementCache;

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
  // SERVER-WIDE SIZE BOUND: the database (its pages, WAL included) may hold at most this many
  // bytes (PRAGMA max_page_count). A write past it fails like a full disk, with the message
  // "database size limit of N bytes reached"; a run's final record and a delete may still use
  // a reserve of kFinalRecordReserveBytes above it, so a run stopped by the limit is stored
  // `failed` and space can be freed. >= 1 MiB. An existing file already larger keeps its size
  // (SQLite never lowers the page limit below the pages in use) and takes no new data.
  std::int64_t max_db_bytes = std::int64_t{10} << 30;  // 10 GiB
  // Checkpoints off the committing thread: the writer runs with wal_autocheckpoint = 0 and a
  // store-owned thread makes passive checkpoints (Checkpoint()) once the WAL has grown by
  // checkpoint_wal_pages pages since the last one, or every checkpoint_period_ms if anything was
  // committed. A simulation worker's commit then never pays for copying the WAL into the file
  // and fsyncing it (BENCHMARKS.md, Store). false: SQLite's automatic checkpoint at commit.
  bool background_checkpoints = true;
  int checkpoint_wal_pages = 1000;  // SQLite's own autocheckpoint threshold
  int checkpoint_period_ms = 1000;
  // Take the file's DatabaseLock (database_lock.h) for the store's lifetime: Open refuses a
  // file another process (a second server) holds, naming its PID. The server sets it; tests
  // that reopen one file from several stores leave it off.
  bool exclusive = false;
  // The SQLite VFS of every connection (empty: SQLite's default). Tests pass a fault-injecting
  // shim registered under a name (tests/support/fault_vfs.h).
  std::string vfs;
};

class SqliteRunStore final : public RunStore {
 public:
  static constexpr std::int64_t kFinalRecordReserveBytes = 1 << 20;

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
  ServiceResult<Done> InsertMany(std::vector<RunRecord>& runs) override;
  ServiceResult<Done> Update(const RunRecord& run) override;
  ServiceResult<RunRecord> Get(const std::string& id) override;
  ServiceResult<RunPage> List(const RunFilter& filter) override;
  ServiceResult<Done> Delete(const std::string& id) override;
  ServiceResult<Done> AppendBatch(const SampleBatch& batch) override;
  ServiceResult<Done> Finish(const SampleBatch& last, const RunRecord& final_record) override;
  ServiceResult<SampleRows> ReadSamples(const std::string& id, const SampleRange& range) override;
  ServiceResult<std::vector<core::Event>> ReadEvents(const std::string& id, std::int64_t begin,
                                                     std::int64_t end) override;
  ServiceResult<std::vector<RunRecord>> Recover(std::int64_t now_ms) override;
  ServiceResult<std::string> IntegrityCheck() override;
  ServiceResult<Done> Ping() override;
  // A passive WAL checkpoint (PRAGMA wal_checkpoint(PASSIVE)) on a connection of its own: copies
  // committed WAL frames into the database file and fsyncs it, never waiting for a writer or a
  // reader. Returns the WAL frames still not copied.
  ServiceResult<std::int64_t> Checkpoint();

  // Cheap (no I/O): what reads so far found. A corrupt chunk is refused with kInternal, "sample
  // chunk N of run X failed its checksum (...)", never served as numbers.
  StoreHealth Health() override;

 private:
  SqliteRunStore(std::string path, SqliteStoreOptions options);
  class ReaderLease;
  ServiceResult<Done> UpdateOnce(const RunRecord& run);
  // The statements of AppendBatch and Update on the writer (writer_mutex_ held), inside the
  // caller's transaction (AppendBatch's own, or Finish's).
  ServiceResult<Done> AppendBatchIn(StatementCache& writer, const SampleBatch& b);
  ServiceResult<Done> InsertIn(StatementCache& writer, RunRecord& run);
  ServiceResult<Done> UpdateIn(StatementCache& writer, const RunRecord& run);
  // Runs `f` on the writer (writer_mutex_ held) with the page limit raised by the reserve.
  template <class F>
  void WithReserve(F&& f);
  // Rewrites a SQLITE_FULL error as "database size limit of N bytes reached" when the limit,
  // not the disk, was hit.
  ServiceError ExplainFull(ServiceError error);
  std::int64_t limit_pages_ = 0;    // PRAGMA max_page_count of the writer
  std::int64_t page_bytes_ = 0;     // the file's page size
  std::unique_ptr<SQLite::Database> OpenConnection(bool writer) const;
  ReaderLease AcquireReader();
  void ReleaseReader(std::unique_ptr<SQLite::Database> db);

  // First member: released after every connection below is closed.
  std::optional<DatabaseLock> lock_;
  std::string path_;
  SqliteStoreOptions options_;
  int schema_version_ = 0;
  std::mutex writer_mutex_;
  std::unique_ptr<SQLite::Database> writer_;
  // The writer's prepared statements (under writer_mutex_); destroyed before writer_.
  std::unique_ptr<StatementCache> writer_statements_;
  std::mutex checkpoint_mutex_;
  std::unique_ptr<SQLite::Database> checkpointer_;
  // The checkpoint thread (background_checkpoints): woken by commits that grew the WAL past
  // checkpoint_wal_pages, or by its period.
  void CheckpointLoop();
  static int OnWalCommit(void* store, sqlite3* db, const char* name, int wal_frames);
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool stop_checkpoints_ = false;
  std::int64_t commits_ = 0;       // under wake_mutex_
  std::int64_t wal_frames_ = 0;    // frames in the WAL after the last commit
  std::thread checkpoint_thread_;
  std::mutex health_mutex_;
  StoreHealth health_;
  void NoteDamage(const std::string& problem);
  template <class F>
  auto Guarded(const std::string& what, F&& f) -> decltype(f());
  std::mutex readers_mutex_;
  std::vector<std::unique_ptr<SQLite::Database>> idle_readers_;
};

}  // namespace rollout::server
