#include "server/jobs/active_run.h"

#include <algorithm>
#include <cmath>

#include "rollout/api/codec.h"

namespace rollout::server {

namespace {
constexpr double kFrameS = 1.0 / 60.0;
// The longest single wait of Pace [s]; longer ones are waited in pieces (see the header).
constexpr double kMaxWaitS = 86400.0;

ActiveRun::Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<ActiveRun::Clock::duration>(std::chrono::duration<double>(s));
}
}  // namespace

ActiveRun::ActiveRun(RunRecord record, core::SimulationModel model)
    : id_(record.id),
      live_(record.mode == RunMode::kLive),
      model_(std::move(model)),
      record_(std::move(record)) {
  speed_ = record_.speed;
}

bool ActiveRun::cancel_requested() const { return stopping() || WallClockExpired(); }

std::vector<std::pair<std::string, double>> ActiveRun::TakeResets(double /*t*/) {
  std::lock_guard lock(mutex_);
  std::vector<std::pair<std::string, double>> out;
  out.swap(resets_);
  return out;
}

void ActiveRun::Pace(double t, const std::function<void()>& before_block) {
  std::unique_lock lock(mutex_);
  bool flushed = false;
  auto flush_once = [&] {
    flushed = true;
    lock.unlock();
    if (before_block) before_block();
    lock.lock();
  };
  for (;;) {
    if (stopping() || WallClockExpired()) break;
    // The longest this wait may last: a day, or what is left of the wall-clock limit.
    double cap_s = kMaxWaitS;
    if (has_deadline_) {
      cap_s = std::min(cap_s, std::chrono::duration<double>(deadline_ - Clock::now()).count());
    }
    if (paused_) {
      if (!flushed) {
        flush_once();
        continue;
      }
      cv_.wait_for(lock, Seconds(std::max(cap_s, 0.0)));
      continue;
    }
    const Clock::time_point now = Clock::now();
    if (!anchored_) {
      anchored_ = true;
      anchor_wall_ = now;
      anchor_t_ = t;
    }
    // Seconds until t is due: (t - anchor_t) / speed after the anchor, computed in double
    // (finite or +inf for any speed > 0), never as clock ticks.
    const double due_s = (t - anchor_t_) / speed_;
    const double remaining_s = due_s - std::chrono::duration<double>(now - anchor_wall_).count();
    if (!(remaining_s > 0)) break;
    if (!flushed && remaining_s > kFrameS) {
      flush_once();
      continue;
    }
    cv_.wait_for(lock, Seconds(std::clamp(std::min(remaining_s, cap_s), 0.0, kMaxWaitS)));
  }
  last_t_ = t;
}

void ActiveRun::StartWallClock(double max_wall_s) {
  std::lock_guard lock(mutex_);
  has_deadline_ = true;
  max_wall_s_ = max_wall_s;
  deadline_ = Clock::now() + Seconds(std::min(max_wall_s, 10 * 365 * kMaxWaitS));
}

bool ActiveRun::WallClockExpired() const {
  if (!has_deadline_ || Clock::now() < deadline_) return false;
  std::lock_guard lock(limit_mutex_);
  if (!limit_reached_) {
    limit_message_ = "wall-clock limit of " + api::FormatDouble(max_wall_s_) + " s reached";
    limit_reached_ = true;
  }
  return true;
}

void ActiveRun::MarkLimitReached(std::string message) {
  {
    std::lock_guard lock(limit_mutex_);
    if (!limit_reached_) {
      limit_message_ = std::move(message);
      limit_reached_ = true;
    }
  }
  std::lock_guard lock(mutex_);
  cv_.notify_all();
}

std::string ActiveRun::limit_message() const {
  std::lock_guard lock(limit_mutex_);
  return limit_message_;
}

void ActiveRun::RequestCancel() {
  cancel_ = true;
  std::lock_guard lock(mutex_);
  cv_.notify_all();
}

void ActiveRun::RequestShutdown() {
  shutdown_ = true;
  std::lock_guard lock(mutex_);
  cv_.notify_all();
}

void ActiveRun::SetSpeed(double speed) {
  std::lock_guard lock(mutex_);
  speed_ = speed;
  record_.speed = speed;
  // Re-anchor at the last paced sample: the new speed applies from now on.
  if (anchored_) {
    anchor_wall_ = Clock::now();
    anchor_t_ = last_t_;
  }
  cv_.notify_all();
}

void ActiveRun::SetPaused(bool paused) {
  std::lock_guard lock(mutex_);
  if (paused_ == paused) return;
  paused_ = paused;
  if (!paused && anchored_) {
    anchor_wall_ = Clock::now();
    anchor_t_ = last_t_;
  }
  cv_.notify_all();
}

void ActiveRun::AddResets(const std::vector<std::pair<std::string, double>>& set) {
  std::lock_guard lock(mutex_);
  // The latest value per state (the policy at resets_).
  // Not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
  for (const auto& reset : set) {
    auto it = std::find_if(resets_.begin(), resets_.end(),
                           [&](const auto& r) { return r.first == reset.first; });
    if (it != resets_.end()) {
      it->second = reset.second;
    } else {
      resets_.push_back(reset);
    }
  }
}

std::size_t ActiveRun::pending_resets() const {
  std::lock_guard lock(mutex_);
  return resets_.size();
}

void ActiveRun::MarkStoreFailed(ServiceError error) {
  {
    std::lock_guard lock(mutex_);
    store_error_ = std::move(error);
    cv_.notify_all();
  }
  store_failed_ = true;
}

ServiceError ActiveRun::store_error() const {
  std::lock_guard lock(mutex_);
  return store_error_;
}

RunRecord ActiveRun::record() const {
  std::lock_guard lock(mutex_);
  return record_;
}

void ActiveRun::set_record(RunRecord record) {
  std::lock_guard lock(mutex_);
  record_ = std::move(record);
}

RunRecord ActiveRun::Mutate(const std::function<void(RunRecord&)>& f) {
  std::lock_guard lock(mutex_);
  f(record_);
  return record_;
}

LiveState ActiveRun::state() const {
  std::lock_guard lock(mutex_);
  LiveState s;
  s.status = record_.status;
  s.t = record_.t;
  s.progress = record_.progress;
  s.paused = paused_;
  s.speed = speed_;
  return s;
}

void ActiveRun::set_progress(double t, double progress, std::int64_t num_samples,
                             std::int64_t num_events) {
  std::lock_guard lock(mutex_);
  record_.num_samples = num_samples;
  record_.num_events = num_events;
  record_.t = t;
  record_.progress = progress;
}

}  // namespace rollout::server
