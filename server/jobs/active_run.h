#pragma once
// A queued or running run as the job runner holds it: its model, its record and its live
// control. It is the core's RunControl (cancel, live resets through TakeResets) and paces live
// runs at speed x wall clock (jobs/run_service.h). Shared between a worker and the request
// threads; every member is const, guarded by `mutex` or atomic.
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

  // `model` is the run's, built from `record.params` when the run was accepted (or recovered).
  ActiveRun(RunRecord record, core::SimulationModel model);

  const core::SimulationModel& model() const { return model_; }

  // --- core::RunControl (worker thread) ---
  bool cancel_requested() const override;
  std::vector<std::pair<std::string, double>> TakeResets(double t) override;

  // Live pacing (worker thread): returns once wall time has reached the moment simulated time
  // `t` is due at the current speed, blocking while paused; returns at once when stopping.
  // `before_block` (no lock held) is called once before a wait longer than a frame (1/60 s) or
  // a pause, so the viewer gets everything simulated so far before the run sleeps. A wait is
  // at most a day at a time, so any speed > 0 converts to clock ticks without overflow (speed
  // 1e-13 makes 1 s of simulated time 1e13 s = 1e22 ns, beyond the 2^63 ns of a time_point).
  void Pace(double t, const std::function<void()>& before_block);

  // --- limits (worker thread) ---
  // Starts the wall-clock limit: from now the run may take `max_wall_s` seconds (paused or not);
  // then it stops, as with a cancel, and limit_reached() says why.
  void StartWallClock(double max_wall_s);
  // Stops the run for a limit (the first reason given is kept): "row cap of N rows reached".
  void MarkLimitReached(std::string message);
  bool limit_reached() const { return limit_reached_.load(); }
  std::string limit_message() const;

  // --- request threads ---
  void RequestCancel();    // the user's cancel
  void RequestShutdown();  // server stopping: the run ends as interrupted
  void SetSpeed(double speed);
  void SetPaused(bool paused);
  void AddResets(const std::vector<std::pair<std::string, double>>& set);
  std::size_t pending_resets() const;  // tests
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
  bool stopping() const { return cancel_ || shutdown_ || store_failed_ || limit_reached_; }
  // True (and the limit marked) once the wall-clock deadline has passed. Lock held or not.
  bool WallClockExpired() const;

  const std::string id_;
  const bool live_;
  const core::SimulationModel model_;  // immutable: read by the worker without the lock
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> shutdown_{false};
  std::atomic<bool> store_failed_{false};
  mutable std::atomic<bool> limit_reached_{false};
  mutable std::string limit_message_;  // set once, under limit_mutex_, before limit_reached_
  mutable std::mutex limit_mutex_;
  // Wall-clock limit (StartWallClock); written before the simulation starts, then read only.
  bool has_deadline_ = false;
  Clock::time_point deadline_;
  double max_wall_s_ = 0.0;
  RunRecord record_;
  ServiceError store_error_;
  double speed_ = 1.0;
  bool paused_ = false;
  // LIVE COMMAND BOUND AND OVERFLOW POLICY: pending disturbances keep the LATEST value per
  // state. All pending resets are applied together at the next step, where setting x to 1 and
  // then to 2 is the same as setting it to 2, so nothing observable is lost; the list is
  // bounded by the number of settable states (a disturb flood on a paused run cannot grow it).
  // Pace, pause and resume are states (the last one wins), not queued.
  std::vector<std::pair<std::string, double>> resets_;
  // Pacing: simulated time anchor_t_ is due at wall time anchor_wall_.
  bool anchored_ = false;
  Clock::time_point anchor_wall_;
  double anchor_t_ = 0.0;
  double last_t_ = 0.0;
};

}  // namespace rollout::server
