#include "server/jobs/run_sink.h"

#include <algorithm>
#include <cmath>

namespace rollout::server {

RunSink::RunSink(RunStore& store, StreamHub& hub, ActiveRun& run,
                 const RunServiceOptions& options)
    : store_(store),
      hub_(hub),
      run_(run),
      options_(options),
      live_(run.live()),
      rows_per_batch_(live_ ? options.batch_rows : options.stored_batch_rows),
      flush_period_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
          live_ ? 1.0 / options.live_publish_hz : options.batch_wall_s))) {
  batch_.run_id = run.id();
  keep_rows_ = run.record().keep_rows;
  start_ = next_flush_ = last_status_ = Clock::now();
}

void RunSink::OnStart(const core::RunLayout& layout) {
  width_ = static_cast<int>(layout.channels.size());
  t_end_ = layout.t_end;
  batch_.width = width_;
  batch_.values.reserve(rows_per_batch_ * static_cast<size_t>(width_));
  if (keep_rows_ > 0 && layout.output_dt > 0 && layout.t_end >= 0) {
    const double planned = std::floor(layout.t_end / layout.output_dt + 1e-9) + 1;
    keep_every_ = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(std::ceil(planned / static_cast<double>(keep_rows_))));
  }
}

void RunSink::StartWithFirstBatch(std::int64_t started_ms) { batch_.started_ms = started_ms; }

bool RunSink::HasPending() const {
  // Without a layout (the run failed before its first step) there is no batch: the final
  // record alone says everything, its start included.
  if (width_ == 0 || run_.store_failed()) return false;
  return !batch_.values.empty() || !batch_.events.empty() || batch_.started_ms.has_value();
}

const SampleBatch* RunSink::PendingBatch() {
  if (!HasPending()) return nullptr;
  batch_.first_index = next_index_;
  batch_.t = t_;
  batch_.progress = t_end_ > 0 ? std::clamp(t_ / t_end_, 0.0, 1.0) : 0.0;
  return &batch_;
}

void RunSink::Flush() {
  if (PendingBatch() == nullptr) return;
  auto stored = store_.AppendBatch(batch_);
  if (!stored.ok()) {
    // The simulation stops at its next step; the run is stored as failed if the store lets us.
    run_.MarkStoreFailed(stored.error());
    batch_.values.clear();
    batch_.events.clear();
    return;
  }
  BatchStored();
}

void RunSink::BatchStored() {
  batch_.started_ms.reset();
  const std::int64_t rows = batch_.rows();
  // (A batch of progress alone has nothing to show.) Frames messages of at most batch_rows
  // rows, whatever the stored batch's size; the events go with the first.
  const auto piece = static_cast<std::int64_t>(options_.batch_rows);
  for (std::int64_t first = 0; first < rows || (first == 0 && !batch_.events.empty());
       first += piece) {
    const std::int64_t n = std::min(piece, rows - first);
    static const std::vector<core::Event> kNone;
    hub_.PublishBatch(batch_.run_id, next_index_ + first, width_,
                      batch_.values.data() + first * width_, n,
                      first == 0 ? next_event_ : next_event_ + std::ssize(batch_.events),
                      first == 0 ? batch_.events : kNone);
  }
  next_index_ += rows;
  next_event_ += static_cast<std::int64_t>(batch_.events.size());
  run_.set_progress(batch_.t, batch_.progress, next_index_, next_event_);
  batch_.values.clear();
  batch_.events.clear();
  // The next time-based flush is the next point of a grid of flush_period_ steps from the
  // start, not "one period after this flush": rows due every 10 ms (a 100 Hz output) then give
  // 60 frames messages per second at 60 Hz (flushing 1 or 2 rows), where "a period since the
  // last flush" waited for every second row (50 Hz). A run that fell behind (a pause, a slow
  // store) resumes on the grid without a burst of catch-up flushes.
  const Clock::time_point now = Clock::now();
  next_flush_ = start_ + flush_period_ * ((now - start_) / flush_period_ + 1);
  MaybePublishStatus(false);
}

void RunSink::MaybePublishStatus(bool force) {
  const Clock::time_point now = Clock::now();
  if (!force && now - last_status_ < std::chrono::duration<double>(options_.status_period_s)) {
    return;
  }
  last_status_ = now;
  hub_.PublishStatus(batch_.run_id, run_.state());
}

void RunSink::OnSample(const Eigen::Ref<const Eigen::VectorXd>& row) {
  if (keep_rows_ >= 0) {
    // A study member's keep (summary: no rows; decimated: every k-th, at most keep_rows_).
    const std::int64_t in_batch_rows =
        width_ > 0 ? static_cast<std::int64_t>(batch_.values.size()) / width_ : 0;
    const bool keep = keep_rows_ > 0 && rows_seen_ % keep_every_ == 0 &&
                      next_index_ + in_batch_rows < keep_rows_;
    ++rows_seen_;
    if (!keep) {
      t_ = row[0];
      // (Not at the first rows: next_flush_ starts at the start, and a short member would pay a
      // commit for a start its final record writes anyway.)
      if (batch_.started_ms && Clock::now() >= start_ + flush_period_) Flush();
      return;
    }
  }
  // THE PER-RUN ROW CAP (RunServiceOptions::max_run_rows): a row beyond it is not stored; the
  // run stops at its next step and ends failed, keeping exactly the rows up to the cap.
  const std::int64_t in_batch =
      width_ > 0 ? static_cast<std::int64_t>(batch_.values.size()) / width_ : 0;
  if (next_index_ + in_batch >= options_.max_run_rows) {
    run_.MarkLimitReached("row cap of " + std::to_string(options_.max_run_rows) +
                          " rows reached");
    return;
  }
  const double t = row[0];
  if (live_) run_.Pace(t, [this] { Flush(); });
  batch_.values.insert(batch_.values.end(), row.data(), row.data() + row.size());
  t_ = t;
  // The first row is written and published alone, at once: a viewer's first frame then waits
  // for one small commit instead of a whole batch (batch_rows rows or flush_period_ of wall
  // time, i.e. the whole of a short run). It costs one transaction per run.
  const bool full = batch_.values.size() >= rows_per_batch_ * static_cast<size_t>(width_);
  if (next_index_ == 0 || full || Clock::now() >= next_flush_) {
    Flush();
  }
}

void RunSink::OnEvent(const core::Event& event) {
  // Cut the batch so that, within every batch, the events precede the rows.
  if (!batch_.values.empty()) Flush();
  batch_.events.push_back(event);
}

void RunSink::OnFinish(const core::SimStatus& status, const core::Summary& summary) {
  status_ = status;
  summary_ = summary;
  finished_ = true;
}

}  // namespace rollout::server
