// Store faults through the real RunService and a real SQLite file: an SQLite VFS shim
// (fault_vfs.h) makes chosen writes, fsyncs or reads fail with SQLITE_FULL / SQLITE_IOERR /
// SQLITE_CORRUPT at chosen moments of a run's life. Each case asserts what a user relies on:
// the affected run (or call) ends with a clear status, nothing hangs, the service keeps
// serving, other runs are intact, the file passes integrity_check, nothing accepted is lost.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "domain_test_support.h"
#include "fault_vfs.h"
#include "run_service_test_support.h"
#include "server/codec/run_json.h"
#include "server/jobs/run_service.h"
#include "watchdog.h"

namespace {

using namespace rollout::server;
using rollout::test::FaultFile;
using rollout::test::FaultOp;
using rollout::test::FaultVfs;
using rollout::test::TempDir;
using rollout::test::Watchdog;
using rollout::test::WaitFinished;

// Where a fault hits: the I/O of exactly one store call of the run under test.
enum class FaultMoment { kInsert, kFirstBatch, kMidBatch, kFinalUpdate, kDelete, kRecover };

const char* MomentName(FaultMoment m) {
  switch (m) {
    case FaultMoment::kInsert: return "submit (Insert)";
    case FaultMoment::kFirstBatch: return "first batch";
    case FaultMoment::kMidBatch: return "mid-run batch";
    case FaultMoment::kFinalUpdate: return "final Update";
    case FaultMoment::kDelete: return "Delete";
    case FaultMoment::kRecover: return "Recover at start-up";
  }
  return "?";
}

struct FaultKind {
  FaultOp op;
  int code;
  const char* name;
  const char* reason;  // what SQLite's message says (sqlite3_errstr of the primary code)
};

// A real store whose calls are passed through unchanged, except that the VFS fault is armed just
// before the one call `moment` names (the first matching one), so that call's own I/O fails.
class FaultAtMomentStore final : public RunStore {
 public:
  FaultAtMomentStore(std::shared_ptr<SqliteRunStore> inner, FaultMoment moment, FaultKind kind)
      : inner_(std::move(inner)), moment_(moment), kind_(kind) {}

  // From now on, the run inserted next is the target, and the moment's call is hit once.
  void Enable() { enabled_ = true; }
  // The fault, once armed by the moment's call, stays for every thread until FaultVfs::Disarm
  // (a disk that stays full).
  void Persist() { persistent_ = true; }
  std::string target() const {
    std::lock_guard lock(mutex_);
    return target_;
  }
  bool fired() const { return fired_; }
  std::int64_t injected() const { return injected_; }

  ServiceResult<Done> Insert(RunRecord& run) override {
    if (enabled_) {
      std::lock_guard lock(mutex_);
      if (target_.empty()) target_ = run.id;
    }
    return At(FaultMoment::kInsert, [&] { return inner_->Insert(run); });
  }
  ServiceResult<Done> InsertMany(std::vector<RunRecord>& runs) override {
    for (RunRecord& run : runs) {
      if (auto inserted = Insert(run); !inserted.ok()) return inserted;
    }
    return Done{};
  }
  ServiceResult<Done> Update(const RunRecord& run) override {
    if (IsFinished(run.status) && run.id == target()) {
      return At(FaultMoment::kFinalUpdate, [&] { return inner_->Update(run); });
    }
    return inner_->Update(run);
  }
  // The final record's write, with the run's last batch in one transaction.
  ServiceResult<Done> Finish(const SampleBatch& last, const RunRecord& run) override {
    if (run.id == target()) {
      return At(FaultMoment::kFinalUpdate, [&] { return inner_->Finish(last, run); });
    }
    return inner_->Finish(last, run);
  }
  ServiceResult<RunRecord> Get(const std::string& id) override { return inner_->Get(id); }
  ServiceResult<RunPage> List(const RunFilter& f) override { return inner_->List(f); }
  ServiceResult<Done> Delete(const std::string& id) override {
    return At(FaultMoment::kDelete, [&] { return inner_->Delete(id); });
  }
  ServiceResult<Done> AppendBatch(const SampleBatch& b) override {
    if (b.run_id != target()) return inner_->AppendBatch(b);
    const int n = batches_++;
    if (n == 0) return At(FaultMoment::kFirstBatch, [&] { return inner_->AppendBatch(b); });
    if (n == 3) return At(FaultMoment::kMidBatch, [&] { return inner_->AppendBatch(b); });
    return inner_->AppendBatch(b);
  }
  ServiceResult<SampleRows> ReadSamples(const std::string& id, const SampleRange& r) override {
    return inner_->ReadSamples(id, r);
  }
  ServiceResult<std::vector<rollout::core::Event>> ReadEvents(const std::string& id,
                                                              std::int64_t begin,
                                                              std::int64_t end) override {
    return inner_->ReadEvents(id, begin, end);
  }
  ServiceResult<std::vector<RunRecord>> Recover(std::int64_t now_ms) override {
    return At(FaultMoment::kRecover, [&] { return inner_->Recover(now_ms); });
  }
  ServiceResult<std::string> IntegrityCheck() override { return inner_->IntegrityCheck(); }
  ServiceResult<Done> Ping() override { return inner_->Ping(); }
  StoreHealth Health() override { return inner_->Health(); }

 private:
  template <class F>
  auto At(FaultMoment m, F&& call) -> decltype(call()) {
    if (!enabled_ || m != moment_ || fired_) return call();
    fired_ = true;
    const std::int64_t before = FaultVfs::injected();
    // The first matching operation of this call (this thread) fails, once: "the Nth write"
    // with N counted from the start of the call.
    if (persistent_) {
      FaultVfs::Arm(kind_.op, 1, kind_.code, FaultVfs::kForever, FaultFile::kAny, false);
      return call();
    }
    FaultVfs::Arm(kind_.op, 1, kind_.code, 1, FaultFile::kAny, /*this_thread_only=*/true);
    auto result = call();
    FaultVfs::Disarm();
    injected_ = FaultVfs::injected() - before;
    return result;
  }

  std::shared_ptr<SqliteRunStore> inner_;
  FaultMoment moment_;
  FaultKind kind_;
  mutable std::mutex mutex_;
  std::string target_;
  std::atomic<bool> enabled_{false};
  std::atomic<bool> fired_{false};
  std::atomic<bool> persistent_{false};
  std::atomic<std::int64_t> injected_{0};
  std::atomic<int> batches_{0};
};

std::shared_ptr<SqliteRunStore> OpenFaultStore(const std::string& path,
                                               bool background_checkpoints = true) {
  SqliteStoreOptions o;
  o.vfs = FaultVfs::Name();
  o.background_checkpoints = background_checkpoints;
  return rollout::test::OpenStore(path, o);
}

std::unique_ptr<RunService> MakeFaultService(const std::shared_ptr<RunStore>& store) {
  RunServiceOptions o;
  o.batch_rows = 100;  // a 2 s run at 1 kHz: 21 batches, so "mid-run" is well inside it
  o.stored_batch_rows = 100;
  o.batch_wall_s = 60;  // batches cut by rows (and events), not by a slow machine's clock
  return rollout::test::MakeRunService(store, o);
}

// 2001 rows of arm3.no_subtask (2 s at 1 kHz output).
rollout::server::SubmitRequest FaultRunRequest() {
  rollout::server::SubmitRequest r;
  r.scenario = "arm3.no_subtask";
  r.params["duration"] = 2.0;
  r.params["output_dt"] = 1e-3;
  return r;
}

// The stored samples of `id`, checked against the counters of its record: a stored run's
// samples are exactly rows 0 .. num_samples-1 (nothing half-written).
SampleRows StoredRowsOf(RunStore& store, const std::string& id) {
  auto run = store.Get(id);
  REQUIRE(run.ok());
  auto rows = store.ReadSamples(id, {});
  REQUIRE(rows.ok());
  REQUIRE(rows->rows() == run->num_samples);
  for (std::int64_t i = 0; i < rows->rows(); ++i) REQUIRE(rows->indices[static_cast<size_t>(i)] == i);
  return std::move(*rows);
}

// `prefix` holds the first rows of `full`, bit for bit (the same request gives the same samples).
bool IsPrefixOf(const SampleRows& prefix, const SampleRows& full) {
  if (prefix.rows() > full.rows()) return false;
  if (prefix.rows() == 0) return true;
  if (prefix.width != full.width) return false;
  return std::memcmp(prefix.values.data(), full.values.data(),
                     prefix.values.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("regression: a failed batch write ends the run failed instead of deadlocking the worker",
          "[store][fault]") {
  TempDir dir;
  auto sqlite = OpenFaultStore(dir.file("fault.db"));
  auto store = std::make_shared<FaultAtMomentStore>(
      sqlite, FaultMoment::kMidBatch, FaultKind{FaultOp::kWrite, SQLITE_FULL, "", ""});
  auto service = MakeFaultService(store);
  store->Enable();
  // A deadlocked worker holds the run's mutex: Get and Shutdown would block forever.
  Watchdog watchdog(60, "a run whose batch write failed");
  auto submitted = service->Submit(FaultRunRequest());
  REQUIRE(submitted.ok());
  const RunRecord failed = WaitFinished(*service, submitted->id, 30);
  REQUIRE(store->fired());
  REQUIRE(store->injected() == 1);
  CHECK(failed.status == RunStatus::kFailed);
  CHECK(failed.error->code == "store");
  CHECK_THAT(failed.error->message,
             Catch::StartsWith("storage failed: database or disk is full"));
  CHECK(failed.num_samples > 0);  // the batches before the failed one are kept
  StoredRowsOf(*sqlite, failed.id);

  // The service keeps working: the same request now runs to the end.
  auto again = service->Submit(FaultRunRequest());
  REQUIRE(again.ok());
  CHECK(WaitFinished(*service, again->id, 30).status == RunStatus::kSucceeded);
  service->Shutdown();
  auto integrity = sqlite->IntegrityCheck();
  REQUIRE(integrity.ok());
  CHECK(*integrity == "ok");
}

TEST_CASE("regression: a refused final record is served from memory and stored once the disk recovers",
          "[store][fault]") {
  TempDir dir;
  auto sqlite = OpenFaultStore(dir.file("final.db"));
  auto store = std::make_shared<FaultAtMomentStore>(
      sqlite, FaultMoment::kFinalUpdate, FaultKind{FaultOp::kWrite, SQLITE_FULL, "", ""});
  store->Persist();
  auto service = MakeFaultService(store);
  store->Enable();
  Watchdog watchdog(60, "a run whose final record the store refuses");
  auto submitted = service->Submit(FaultRunRequest());
  REQUIRE(submitted.ok());
  const RunRecord done = WaitFinished(*service, submitted->id, 30);
  REQUIRE(store->fired());
  // The user sees the end that happened, though the store (full disk, its own three tries
  // failed) still holds `running`.
  CHECK(done.status == RunStatus::kSucceeded);
  CHECK(done.num_samples == 2001);
  CHECK(done.summary.has_value());
  CHECK(sqlite->Get(done.id)->status == RunStatus::kRunning);
  CHECK(service->unstored_finals() == 1);
  auto page = service->List(RunFilter{});
  REQUIRE(page.ok());
  REQUIRE(page->runs.size() == 1);
  CHECK(page->runs[0].status == RunStatus::kSucceeded);
  CHECK(page->runs[0].seq == sqlite->Get(done.id)->seq);
  auto early_delete = service->Delete(done.id);
  REQUIRE_FALSE(early_delete.ok());
  CHECK(early_delete.error().kind == ServiceError::Kind::kUnavailable);
  // While the disk stays full the record stays held through several retry periods.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  CHECK(service->unstored_finals() == 1);
  CHECK(sqlite->Get(done.id)->status == RunStatus::kRunning);
  // Space returns: the next retry stores exactly what the service showed.
  FaultVfs::Disarm();
  // (The retry lets go of a record after its write: wait for the release, then look.)
  REQUIRE(rollout::test::WaitFor([&] { return service->unstored_finals() == 0; }, 10));
  CHECK(sqlite->Get(done.id)->status == RunStatus::kSucceeded);
  const RunRecord stored = *sqlite->Get(done.id);
  CHECK(stored.num_samples == done.num_samples);
  CHECK(stored.finished_ms == done.finished_ms);
  // What users saw while it was held is what the store now answers (the run's JSON text).
  CHECK(DumpRunJson(stored) == DumpRunJson(done));
  CHECK(StoredRowsOf(*sqlite, done.id).rows() == 2001);
  CHECK(service->Delete(done.id).ok());
  service->Shutdown();
  auto integrity = sqlite->IntegrityCheck();
  REQUIRE(integrity.ok());
  CHECK(*integrity == "ok");
}

TEST_CASE("store faults: every fault at every moment leaves a clear status and a sound file",
          "[store][fault]") {
  const std::vector<FaultKind> faults = {
      {FaultOp::kWrite, SQLITE_FULL, "write fails SQLITE_FULL", "database or disk is full"},
      {FaultOp::kWrite, SQLITE_IOERR_WRITE, "write fails SQLITE_IOERR", "disk I/O error"},
      {FaultOp::kSync, SQLITE_IOERR_FSYNC, "fsync fails SQLITE_IOERR", "disk I/O error"},
      {FaultOp::kRead, SQLITE_IOERR_READ, "read fails SQLITE_IOERR", "disk I/O error"},
      {FaultOp::kRead, SQLITE_CORRUPT, "read fails SQLITE_CORRUPT",
       "database disk image is malformed"},
  };
  const std::vector<FaultMoment> moments = {
      FaultMoment::kInsert,      FaultMoment::kFirstBatch, FaultMoment::kMidBatch,
      FaultMoment::kFinalUpdate, FaultMoment::kDelete,     FaultMoment::kRecover};
  for (const FaultKind& fault : faults) {
    for (const FaultMoment moment : moments) {
      DYNAMIC_SECTION(fault.name << " at " << MomentName(moment)) {
        TempDir dir;
        const std::string path = dir.file("table.db");
        auto sqlite = OpenFaultStore(path);
        auto store = std::make_shared<FaultAtMomentStore>(sqlite, moment, fault);
        Watchdog watchdog(120, std::string(fault.name) + " at " + MomentName(moment));

        // A run that was running when the server stopped: what Recover at start-up rewrites.
        RunRecord left_running;
        left_running.id = "r_left_running";
        left_running.scenario = "arm3.no_subtask";
        left_running.system = "arm";
        left_running.status = RunStatus::kRunning;
        left_running.created_ms = 1;
        REQUIRE(sqlite->Insert(left_running).ok());
        SampleBatch first_rows;
        first_rows.run_id = left_running.id;
        first_rows.width = 2;
        first_rows.values = {0.0, 1.0, 0.5, 2.0};
        REQUIRE(sqlite->AppendBatch(first_rows).ok());

        std::unique_ptr<RunService> service;
        if (moment == FaultMoment::kRecover) {
          store->Enable();
          auto refused = RunService::Create(store, {});
          if (store->injected() > 0) {
            // A start-up that cannot recover says so and starts nothing.
            REQUIRE_FALSE(refused.ok());
            CHECK_THAT(refused.error().message, Catch::Contains(fault.reason));
          }
        }
        service = MakeFaultService(store);
        // Recovery (on the first or second start) kept the left run's samples.
        CHECK(sqlite->Get(left_running.id)->status == RunStatus::kInterrupted);
        CHECK(StoredRowsOf(*sqlite, left_running.id).rows() == 2);

        // A bystander, finished before the fault: it must come out unchanged.
        const std::string bystander =
            rollout::test::SubmitAndWaitFinished(*service, FaultRunRequest());
        const SampleRows reference = StoredRowsOf(*sqlite, bystander);
        REQUIRE(reference.rows() == 2001);

        std::vector<std::string> accepted = {left_running.id, bystander};
        if (moment != FaultMoment::kRecover) store->Enable();
        auto submitted = service->Submit(FaultRunRequest());
        if (!submitted.ok()) {
          // Only an Insert that met the fault may refuse, with the reason, storing nothing.
          REQUIRE(moment == FaultMoment::kInsert);
          REQUIRE(store->injected() > 0);
          CHECK_THAT(submitted.error().message, Catch::Contains(fault.reason));
          RunFilter all;
          CHECK(sqlite->List(all)->runs.size() == 2);
        } else {
          accepted.push_back(submitted->id);
          const RunRecord run = WaitFinished(*service, submitted->id, 60);
          REQUIRE(IsFinished(run.status));
          const SampleRows rows = StoredRowsOf(*sqlite, run.id);
          CHECK(IsPrefixOf(rows, reference));
          const bool batch_moment =
              moment == FaultMoment::kFirstBatch || moment == FaultMoment::kMidBatch;
          if (batch_moment && store->injected() > 0) {
            CHECK(run.status == RunStatus::kFailed);
            CHECK(run.error->code == "store");
            CHECK_THAT(run.error->message,
                       Catch::StartsWith(std::string("storage failed: ") + fault.reason));
            // The failed batch is not there, the ones before it are: none, or some (the first
            // row alone, then batches of at most 100).
            if (moment == FaultMoment::kFirstBatch) {
              CHECK(rows.rows() == 0);
            } else {
              CHECK(rows.rows() > 0);
              CHECK(rows.rows() <= 301);
            }
          } else {
            // Unhurt, or a final record that failed once and was stored by the retry.
            CHECK(run.status == RunStatus::kSucceeded);
            CHECK(rows.rows() == reference.rows());
          }
          if (moment == FaultMoment::kDelete) {
            auto deleted = service->Delete(run.id);
            if (store->injected() > 0) {
              REQUIRE_FALSE(deleted.ok());
              CHECK_THAT(deleted.error().message, Catch::Contains(fault.reason));
              // The run is whole (the delete's transaction rolled back) and a retry deletes it.
              CHECK(StoredRowsOf(*sqlite, run.id).rows() == rows.rows());
              deleted = service->Delete(run.id);
            }
            REQUIRE(deleted.ok());
            CHECK(sqlite->Get(run.id).error().kind == ServiceError::Kind::kNotFound);
            accepted.pop_back();
          }
        }
        REQUIRE(store->fired());
        if (fault.op == FaultOp::kWrite) {
          // Every moment writes, so a write fault always meets its call.
          CHECK(store->injected() == 1);
        }

        // The service keeps serving: a new run succeeds, bit for bit like the bystander.
        const std::string after =
            rollout::test::SubmitAndWaitFinished(*service, FaultRunRequest());
        CHECK(service->Get(after)->status == RunStatus::kSucceeded);
        accepted.push_back(after);
        const SampleRows again = StoredRowsOf(*sqlite, after);
        CHECK(again.rows() == reference.rows());
        CHECK(IsPrefixOf(reference, again));
        // Nothing accepted is lost: every accepted run is stored, finished, whole; the
        // bystander is unchanged.
        for (const std::string& id : accepted) {
          INFO(id);
          auto stored = sqlite->Get(id);
          REQUIRE(stored.ok());
          CHECK(IsFinished(stored->status));
          StoredRowsOf(*sqlite, id);
        }
        CHECK(IsPrefixOf(StoredRowsOf(*sqlite, bystander), reference));
        CHECK(StoredRowsOf(*sqlite, bystander).rows() == reference.rows());
        service->Shutdown();
        auto integrity = sqlite->IntegrityCheck();
        REQUIRE(integrity.ok());
        CHECK(*integrity == "ok");
      }
    }
  }
}

TEST_CASE("store faults: a checkpoint whose fsync or write fails keeps the file sound",
          "[store][fault]") {
  const std::vector<FaultKind> faults = {
      {FaultOp::kSync, SQLITE_IOERR_FSYNC, "fsync", "disk I/O error"},
      {FaultOp::kWrite, SQLITE_IOERR_WRITE, "write", "disk I/O error"},
      {FaultOp::kWrite, SQLITE_FULL, "write full", "database or disk is full"},
  };
  for (const FaultKind& fault : faults) {
    DYNAMIC_SECTION("checkpoint: " << fault.name) {
      TempDir dir;
      // No checkpoint thread: the committed frames wait in the WAL for this test's checkpoint.
      auto sqlite = OpenFaultStore(dir.file("checkpoint.db"), /*background_checkpoints=*/false);
      auto service = MakeFaultService(sqlite);
      const std::string id = rollout::test::SubmitAndWaitFinished(*service, FaultRunRequest());
      const SampleRows before = StoredRowsOf(*sqlite, id);
      const std::int64_t injected = FaultVfs::injected();
      // The checkpoint's writes and fsync go to the main database file.
      FaultVfs::Arm(fault.op, 1, fault.code, 1, FaultFile::kMainDb, /*this_thread_only=*/true);
      auto failed = sqlite->Checkpoint();
      FaultVfs::Disarm();
      REQUIRE(FaultVfs::injected() == injected + 1);
      REQUIRE_FALSE(failed.ok());
      CHECK(failed.error().kind == ServiceError::Kind::kUnavailable);
      CHECK_THAT(failed.error().message, Catch::StartsWith(fault.reason));
      // The WAL still holds every committed frame: nothing is lost, and the next checkpoint
      // copies it all.
      const SampleRows after_fault = StoredRowsOf(*sqlite, id);
      CHECK(after_fault.rows() == before.rows());
      CHECK(IsPrefixOf(before, after_fault));
      auto retried = sqlite->Checkpoint();
      REQUIRE(retried.ok());
      CHECK(*retried == 0);
      CHECK(rollout::test::SubmitAndWaitFinished(*service, FaultRunRequest()) != id);
      service->Shutdown();
      auto integrity = sqlite->IntegrityCheck();
      REQUIRE(integrity.ok());
      CHECK(*integrity == "ok");
    }
  }
}
