#pragma once
// Reading the samples of GET /api/runs/{id}/samples a page at a time, so a response of any size
// is produced with bounded memory (handlers/samples_stream.h formats the pages as they come).
//
// A SamplesPlan is decided before any sample row is read (RunService::PlanSamples): which
// columns, and exactly which rows. Rows are the run's rows [0, num_samples) as stored when the
// plan was made (rows are append-only, so a running run's later rows are simply not part of
// this response), narrowed to t in [from, to], then every `every`-th by global index
// (index % every == 0). Because t increases with the index (core/sink.h), the time range is an
// index range found by binary search, and the selected indices are first_index + k * every,
// k < rows: the value cap (rows x columns) is checked before reading, and formats that write
// the indices ahead of the rows (JSON) can do so without reading them.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rollout/core/channels.h"
#include "server/store/run_record.h"
#include "server/store/run_store.h"

namespace rollout::server {

struct SamplesPlan {
  RunRecord run;                            // as stored when the plan was made
  std::vector<core::ChannelInfo> channels;  // selected columns; channels[0] is t
  std::vector<int> columns;                 // their positions in a stored row (empty: all)
  std::int64_t every = 1;
  std::optional<double> from;  // t >= from [s]
  std::optional<double> to;    // t <= to [s]
  std::int64_t begin_index = 0;  // every selected row lies in [begin_index, end_index)
  std::int64_t end_index = 0;
  std::int64_t first_index = 0;  // the first selected index (meaningless when rows == 0)
  std::int64_t rows = 0;         // selected rows: first_index + k * every, 0 <= k < rows

  int width() const { return static_cast<int>(channels.size()); }
  std::int64_t IndexAt(std::int64_t k) const { return first_index + k * every; }
};

// The rows of a plan, in pages of at most about `page_values` values. Single consumer.
class SamplePager {
 public:
  SamplePager(std::shared_ptr<RunStore> store, SamplesPlan plan, std::int64_t page_values);

  const SamplesPlan& plan() const { return plan_; }
  // The next page (non-empty), or false after the last one. An error if the store fails or the
  // run is gone (deleted while it was read): the response must then be cut short.
  ServiceResult<bool> Next(SampleRows& page);
  // Reads the first page ahead (Next then returns it first), so that a failure there (a
  // damaged chunk, a store that cannot be read) is known before a response's status line is
  // sent and can still become a problem+json with its own status. Later failures can only cut
  // a streamed response short.
  ServiceResult<Done> Prime();
  std::int64_t rows_read() const { return next_k_; }

 private:
  std::shared_ptr<RunStore> store_;
  SamplesPlan plan_;
  std::int64_t page_rows_;  // selected rows per page
  std::int64_t next_k_ = 0;  // the next selected row (IndexAt(next_k_))
  bool primed_ = false;      // primed_page_ holds the page Next returns first
  bool primed_more_ = false;
  SampleRows primed_page_;
};

}  // namespace rollout::server
