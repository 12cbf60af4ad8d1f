#include "server/jobs/run_sink.h"

#include <algorithm>

namespace rollout::server {

RunSink::RunSink(RunStore& store, StreamHub& hub, ActiveRun& run,
                 const RunServiceOptions& options)
    : store_(store),
      hub_(hub),
      run_(run),
      options_(options),
      live_(run.live()),
      flush_period_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
          live_ ? 1.0 / options.live_publish_hz : options.batch_wall_s))) {
  batch_.run_id = run.id();
  last_flush_ = last_status_ = Clock::now();
}

void RunSink::OnStart(const core::RunLayout& layout) {
  width_ = static_cast<int>(layout.channels.size());
  t_end_ = layout.t_end;
  batch_.width = width_;
  batch_.values.reserve(options_.batch_rows * static_cast<size_t>(width_));
}

void RunSink::Flush() {
  if (batch_.values.empty() && batch_.events.empty()) return;
  if (run_.store_failed()) return;
  batch_.first_index = next_index_;
  batch_.t = t_;
  batch_.progress = t_end_ > 0 ? std::clamp(t_ / t_end_, 0.0, 1.0) : 0.0;
  auto stored = store_.AppendBatch(batch_);
  if (!stored.ok()) {
    // The simulation stops at its next step; the run is stored as failed if the store lets us.
    run_.MarkStoreFailed(stored.error());
    batch_.values.clear();
    batch_.events.clear();
    return;
  }
  const std::int64_t rows = batch_.rows();
  hub_.PublishBatch(batch_.run_id, next_index_, width_, batch_.values.data(), rows, next_event_,
                    batch_.events);
  next_index_ += rows;
  next_event_ += static_cast<std::int64_t>(batch_.events.size());
  run_.set_progress(batch_.t, batch_.progress, next_index_, next_event_);
  batch_.values.clear();
  batch_.events.clear();
  last_flush_ = Clock::now();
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
  const double t = row[0];
  if (live_) run_.Pace(t, [this] { Flush(); });
  batch_.values.insert(batch_.values.end(), row.data(), row.data() + row.size());
  t_ = t;
  if (batch_.values.size() >= options_.batch_rows * static_cast<size_t>(width_) ||
      Clock::now() - last_flush_ >= flush_period_) {
    Flush();
  }
}

void RunSink::OnEvent(const core::Event& event) {
  // Cut the batch so that, within every batch, the events precede the rows.
  if (!batch_.values.empty()) Flush();
  batch_.events.push_back(event);
}

void RunSink::OnFinish(const core::SimStatus& status, const core::Summary& summary) {
  Flush();
  status_ = status;
  summary_ = summary;
  finished_ = true;
}

}  // namespace rollout::server
