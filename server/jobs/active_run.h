#pragma once
// A queued or running run as the job runner holds it: its record and its live control. It is the
// core's RunControl (cancel, live resets through TakeResets) and paces live runs at speed x wall
// clock (jobs/run_service.h). Shared between a worker and the request threads; every member is
// guarded by `mutex` or atomic.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "rollout/core/simulate.h"
#include "server/store/run_record.h"
#include "server/stream/stream_messages.h"

namespace rollout::server {

class ActiveRun final : public core::RunControl {
 public:
  using Clock = std::chrono::steady_clock;

  explicit ActiveRun(RunRecord record);

  // --- core::RunControl (worker thread) ---
  bool cancel_requested() const override;
  std::vector<std::pair<std::string, double>> TakeResets(double t) override;

  // Live pacing (worker thread): returns once wall time has reached the moment simulated time
  // `t` is due at the current speed, blocking while paused; returns at once when stopping.
  // `before_block` (no lock held) is called once before a wait longer than a frame (1/60 s) or
  // a pause, so the viewer gets everything simulated so far before the run sleeps.
  void Pace(double t, const std::function<void()>& before_block);

  // --- request threads ---
  void RequestCancel();    // the user's cancel
  void RequestShutdown();  // server stopping: the run ends as interrupted
  void SetSpeed(double speed);
  void SetPaused(bool paused);
  void AddResets(const std::vector<std::pair<std::string, double>>& set);
  void MarkStoreFailed(ServiceError error);  // worker: the store refused a batch

  bool cancelled() const { return cancel_.load(); }
  bool shutting_down() const { return shutdown_.load(); }
  bool store_failed() const { return store_failed_.load(); }
  ServiceError store_error() const;

  RunRecord record() const;
  void set_record(RunRecord record);
  // Applies `f` to the record under the lock and returns the result (no lost updates).
  RunRecord Mutate(const std::function<void(RunRecord&)>& f);
  LiveState state() const;
  void set_progress(double t, double progress, std::int64_t num_samples, std::int64_t num_events);
  const std::string& id() const { return id_; }
  bool live() const { return live_; }

 private:
  bool stopping() const { return cancel_ || shutdown_ || store_failed_; }

  const std::string id_;
  const bool live_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> shutdown_{false};
  std::atomic<bool> store_failed_{false};
  RunRecord record_;
  ServiceError store_error_;
  double speed_ = 1.0;
  bool paused_ = false;
  std::vector<std::pair<std::string, double>> resets_;
  // Pacing: simulated time anchor_t_ is due at wall time anchor_wall_.
  bool anchored_ = false;
  Clock::time_point anchor_wall_;
  double anchor_t_ = 0.0;
  double last_t_ = 0.0;
};

}  // namespace rollout::server
