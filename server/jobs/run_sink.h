#pragma once
// The sink of a run in the service (ARCHITECTURE.md data flow): rows and events are gathered in
// batches; each batch is written to the store in one transaction and THEN published to the
// stream hub (the order the hub's no-gap guarantee needs). Live runs are paced here. Runs on the
// worker thread only; never blocks on a subscriber.
#include <chrono>
#include <cstdint>
#include <vector>

#include "rollout/core/sink.h"
#include "server/jobs/active_run.h"
#include "server/jobs/run_service.h"

namespace rollout::server {

class RunSink final : public core::Sink {
 public:
  RunSink(RunStore& store, StreamHub& hub, ActiveRun& run, const RunServiceOptions& options);

  void OnStart(const core::RunLayout& layout) override;
  void OnSample(const Eigen::Ref<const Eigen::VectorXd>& row) override;
  void OnEvent(const core::Event& event) override;
  // Keeps the last batch for the final record's transaction (PendingBatch) instead of
  // writing it alone.
  void OnFinish(const core::SimStatus& status, const core::Summary& summary) override;

  // A batch run records its start with its first batch (SampleBatch::started_ms) rather than
  // in a commit of its own. A run that stores no rows (a study member that keeps only its
  // summary) writes a batch of progress alone once its first flush period has passed, so a run
  // longer than that is seen running in the store; a shorter one is stored once, at its end.
  void StartWithFirstBatch(std::int64_t started_ms);
  // The batch not yet written (rows, events, or the start still to record), ready for the
  // store, or nullptr when there is none or the store already failed. After the store took it
  // in the final record's transaction, BatchStored publishes it; if the store refused it, Flush
  // writes it alone as any other batch.
  const SampleBatch* PendingBatch();
  void BatchStored();
  void Flush();

  const core::SimStatus& status() const { return status_; }
  const core::Summary& summary() const { return summary_; }
  bool finished() const { return finished_; }
  std::int64_t rows_stored() const { return next_index_; }
  double t() const { return t_; }

 private:
  using Clock = std::chrono::steady_clock;
  bool HasPending() const;
  void MaybePublishStatus(bool force);

  RunStore& store_;
  StreamHub& hub_;
  ActiveRun& run_;
  const RunServiceOptions& options_;
  const bool live_;
  const std::size_t rows_per_batch_;  // batch_rows (live) or stored_batch_rows (batch runs)
  int width_ = 0;
  double t_end_ = 0.0;
  double t_ = 0.0;
  SampleBatch batch_;
  std::int64_t next_index_ = 0;
  std::int64_t next_event_ = 0;
  Clock::time_point start_;       // origin of the flush grid
  Clock::time_point next_flush_;  // time-based flush due at (a point of the grid)
  Clock::time_point last_status_;
  Clock::duration flush_period_;
  core::SimStatus status_;
  core::Summary summary_;
  bool finished_ = false;
  // A study member's row bound (RunRecord::keep_rows): -1 store every row, 0 none, N > 0 every
  // k-th row (k = ceil(planned rows / N)) and at most N. The summarizer sees every row anyway.
  std::int64_t keep_rows_ = -1;
  std::int64_t keep_every_ = 1;
  std::int64_t rows_seen_ = 0;
};

}  // namespace rollout::server
