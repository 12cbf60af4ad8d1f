#pragma once
// The run store seam (ARCHITECTURE.md, Seams): runs, their samples and their events, in the
// domain's types. It is storage only: it names no request, query parameter or JSON pointer (a
// refused argument is ServiceError::InvalidArgument naming the member), and what is above it
// (jobs/, stream/, handlers/) works with any implementation. The SQLite one is
// sqlite_run_store.h; every implementation passes the contract suite
// tests/server/store_contract_test.cc (STYLE.md 13), against a real database.
//
// Samples are rows [t, c1, c2, ...] in the order of the run's layout channels, numbered by a
// per-run index 0, 1, 2, ... They are appended in batches (one transaction per batch, with the
// run's progress), so a crash loses at most the batch being written, never part of one.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "rollout/core/channels.h"
#include "server/store/run_record.h"
#include "server/store/service_result.h"

namespace rollout::server {

// Which runs List returns (every member optional, combined with AND).
struct RunFilter {
  std::optional<std::string> scenario;
  std::optional<std::string> system;
  std::vector<RunStatus> statuses;            // any of these (empty: all)
  std::optional<std::string> label;           // exact match
  std::optional<std::string> study;           // members of this study
  std::optional<std::int64_t> created_from_ms;  // created_ms >= from
  std::optional<std::int64_t> created_to_ms;    // created_ms <  to
  std::optional<std::string> summary_key;     // [A-Za-z0-9_]+; with min and/or max
  std::optional<double> summary_min;          // summary[key] >= min
  std::optional<double> summary_max;          // summary[key] <= max
  int limit = 50;                             // 1..500 runs per page
  std::optional<std::int64_t> before_seq;     // only runs with seq < this (the next page)
};

struct RunPage {
  std::vector<RunRecord> runs;              // newest first, at most `limit`
  std::optional<std::int64_t> next_before_seq;  // the next page's before_seq; none: the last
};

// One batch the simulation produced since the previous one (written in one transaction).
struct SampleBatch {
  std::string run_id;
  std::int64_t first_index = 0;  // index of the first row; must equal the run's num_samples
  int width = 0;                 // values per row (channels incl. t)
  std::vector<double> values;    // row-major, values.size() = rows * width
  std::vector<core::Event> events;  // events since the previous batch, in time order
  double t = 0.0;                // run's simulated time after this batch [s]
  double progress = 0.0;
  // Set: the run starts running with this batch (status running, started_ms this). A batch run
  // records its start with its first batch instead of a commit of its own (RunService).
  std::optional<std::int64_t> started_ms;
  std::int64_t rows() const { return width > 0 ? static_cast<std::int64_t>(values.size()) / width : 0; }
};

// Which samples to read. Rows are selected by index range, then by time range, then every
// `every`-th by global index (index % every == 0, so a decimated view is stable while a run
// grows). `columns` are indices into a row (0 = t); empty = all.
struct SampleRange {
  std::int64_t begin_index = 0;
  std::int64_t end_index = std::numeric_limits<std::int64_t>::max();  // exclusive
  std::optional<double> t_from;  // t >= from
  std::optional<double> t_to;    // t <= to
  std::int64_t every = 1;        // >= 1
  std::vector<int> columns;
  // Refuse (InvalidArgument "max_values") rather than build a result larger than this many
  // values: the caller should decimate or narrow the time range.
  std::int64_t max_values = 20'000'000;
};

struct SampleRows {
  int width = 0;                      // values per row in `values` (selected columns)
  std::vector<std::int64_t> indices;  // the global index of each returned row
  std::vector<double> values;         // row-major, bit-exact as stored
  std::int64_t rows() const { return static_cast<std::int64_t>(indices.size()); }
};

// What the store knows of its data's soundness (GET /api/health). `damaged` once any read found
// stored data it could not trust (a sample chunk whose checksum does not match, a corrupt
// database); `problem` is the first such finding.
struct StoreHealth {
  bool damaged = false;
  std::int64_t damaged_reads = 0;  // reads refused for damage since start-up
  std::string problem;
};

// Thread-safe: any method may be called from any thread at any time (see the implementation
// for how). Every failure is a ServiceError: kInvalid (InvalidArgument) for an argument out of
// its documented range, kNotFound for an unknown id, kConflict for an insert of an existing id,
// kUnavailable when the database cannot be written (disk full, busy beyond the timeout,
// read-only), kInternal for a corrupt store.
class RunStore {
 public:
  virtual ~RunStore() = default;

  // Stores a new run (status queued). Fills `run.seq`.
  virtual ServiceResult<Done> Insert(RunRecord& run) = 0;
  // Insert of every run in one transaction, in order: all are stored or none (kConflict when
  // any id exists). A study submits its members in groups so: one commit for many.
  virtual ServiceResult<Done> InsertMany(std::vector<RunRecord>& runs) = 0;
  // Replaces the mutable fields of a stored run: status, speed, started/finished_ms, t,
  // progress, summary, error, end. (Not samples/events counts: AppendBatch owns those.)
  virtual ServiceResult<Done> Update(const RunRecord& run) = 0;
  virtual ServiceResult<RunRecord> Get(const std::string& id) = 0;
  virtual ServiceResult<RunPage> List(const RunFilter& filter) = 0;
  // Deletes the run, its samples and its events in one transaction.
  virtual ServiceResult<Done> Delete(const std::string& id) = 0;

  // Appends one batch (samples, events, t, progress, counts) in one transaction. A batch whose
  // first_index is not the run's num_samples is refused (kInternal: the writer broke the
  // append-only invariant) and changes nothing.
  virtual ServiceResult<Done> AppendBatch(const SampleBatch& batch) = 0;
  // The run's last batch and then its final record (Update's fields), in one transaction: both
  // are stored or neither is, so a run's end costs one commit instead of two. Refusals are
  // AppendBatch's and Update's. Unlike Update it takes no reserve above the size limit and makes
  // no retry: a caller whose Finish is refused stores the two apart (RunService::Conclude).
  virtual ServiceResult<Done> Finish(const SampleBatch& last, const RunRecord& final_record) = 0;
  virtual ServiceResult<SampleRows> ReadSamples(const std::string& id, const SampleRange& range) = 0;
  // Events with per-run index in [begin, end).
  virtual ServiceResult<std::vector<core::Event>> ReadEvents(
      const std::string& id, std::int64_t begin = 0,
      std::int64_t end = std::numeric_limits<std::int64_t>::max()) = 0;

  // Start-up recovery: every run left `running` becomes `interrupted` (finished_ms = now_ms,
  // error {code:"interrupted"}), its samples kept. Returns the runs still `queued`, oldest
  // first, for the job runner to re-queue.
  virtual ServiceResult<std::vector<RunRecord>> Recover(std::int64_t now_ms) = 0;

  // One trivial query (SELECT 1) on a connection of the store: Done when the database can be
  // reached and read now, else kUnavailable with the reason (GET /api/health's readiness).
  virtual ServiceResult<Done> Ping() = 0;
  // A full check of the stored data: "ok" or the first problem found.
  virtual ServiceResult<std::string> IntegrityCheck() = 0;
  // What reads so far found, without I/O (GET /api/health).
  virtual StoreHealth Health() = 0;
};

}  // namespace rollout::server
