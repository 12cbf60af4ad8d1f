#pragma once
// The run store seam (ARCHITECTURE.md, Seams): runs, their samples and their events. The SQLite
// implementation is sqlite_run_store.h; tests run against a real file (STYLE.md 13).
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

// Filters of GET /api/runs (all optional, combined with AND). See jobs/run_query.h for the
// query-string parser that builds one.
struct RunFilter {
  std::optional<std::string> scenario;
  std::optional<std::string> system;
  std::vector<RunStatus> statuses;            // any of these (empty: all)
  std::optional<std::string> label;           // exact match
  std::optional<std::int64_t> created_from_ms;  // created_ms >= from
  std::optional<std::int64_t> created_to_ms;    // created_ms <  to
  std::optional<std::string> summary_key;     // [A-Za-z0-9_]+; with min and/or max
  std::optional<double> summary_min;          // summary[key] >= min
  std::optional<double> summary_max;          // summary[key] <= max
  int limit = 50;                             // 1..500
  std::optional<std::int64_t> before_seq;     // the decoded cursor: only runs with seq < this
};

struct RunPage {
  std::vector<RunRecord> runs;   // newest first
  std::string next_cursor;       // empty: no more pages
};

// Opaque cursor text <-> the seq it continues after. DecodeCursor gives nullopt for anything
// EncodeCursor did not produce.
std::string EncodeCursor(std::int64_t before_seq);
std::optional<std::int64_t> DecodeCursor(const std::string& cursor);

// One batch the simulation produced since the previous one (written in one transaction).
struct SampleBatch {
  std::string run_id;
  std::int64_t first_index = 0;  // index of the first row; must equal the run's num_samples
  int width = 0;                 // values per row (channels incl. t)
  std::vector<double> values;    // row-major, values.size() = rows * width
  std::vector<core::Event> events;  // events since the previous batch, in time order
  double t = 0.0;                // run's simulated time after this batch [s]
  double progress = 0.0;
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
  // Refuse (kInvalid, pointer "/every") rather than build a response larger than this many
  // values: the caller should decimate or narrow the time range.
  std::int64_t max_values = 20'000'000;
};

struct SampleRows {
  int width = 0;                      // values per row in `values` (selected columns)
  std::vector<std::int64_t> indices;  // the global index of each returned row
  std::vector<double> values;         // row-major, bit-exact as stored
  std::int64_t rows() const { return static_cast<std::int64_t>(indices.size()); }
};

// Thread-safe: any method may be called from any thread at any time (see the implementation
// for how). Every failure is a ServiceError: kNotFound for an unknown id, kConflict for an
// insert of an existing id, kUnavailable when the database cannot be written (disk full, busy
// beyond the timeout, read-only), kInternal for a corrupt file.
class RunStore {
 public:
  virtual ~RunStore() = default;

  // Stores a new run (status queued). Fills `run.seq`.
  virtual ServiceResult<Done> Insert(RunRecord& run) = 0;
  // Replaces the mutable fields of a stored run: status, speed, started/finished_ms, t,
  // progress, summary, error, end. (Not samples/events counts: AppendBatch owns those.)
  virtual ServiceResult<Done> Update(const RunRecord& run) = 0;
  virtual ServiceResult<RunRecord> Get(const std::string& id) = 0;
  virtual ServiceResult<RunPage> List(const RunFilter& filter) = 0;
  // Deletes the run, its samples and its events in one transaction.
  virtual ServiceResult<Done> Delete(const std::string& id) = 0;

  // Appends one batch (samples, events, t, progress, counts) in one transaction.
  virtual ServiceResult<Done> AppendBatch(const SampleBatch& batch) = 0;
  virtual ServiceResult<SampleRows> ReadSamples(const std::string& id, const SampleRange& range) = 0;
  // Events with per-run index in [begin, end).
  virtual ServiceResult<std::vector<core::Event>> ReadEvents(
      const std::string& id, std::int64_t begin = 0,
      std::int64_t end = std::numeric_limits<std::int64_t>::max()) = 0;

  // Start-up recovery: every run left `running` becomes `interrupted` (finished_ms = now_ms,
  // error {code:"interrupted"}), its samples kept. Returns the runs still `queued`, oldest
  // first, for the job runner to re-queue.
  virtual ServiceResult<std::vector<RunRecord>> Recover(std::int64_t now_ms) = 0;

  // PRAGMA integrity_check: "ok" or the first problem found.
  virtual ServiceResult<std::string> IntegrityCheck() = 0;
};

}  // namespace rollout::server
