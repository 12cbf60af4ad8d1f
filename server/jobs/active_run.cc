#include "server/jobs/active_run.h"

namespace rollout::server {

namespace {
constexpr std::chrono::duration<double> kFrame(1.0 / 60.0);
}

ActiveRun::ActiveRun(RunRecord record)
    : id_(record.id), live_(record.mode == api::RunMode::kLive), record_(std::move(record)) {
  speed_ = record_.speed;
}

bool ActiveRun::cancel_requested() const { return stopping(); }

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
    if (stopping()) break;
    if (paused_) {
      if (!flushed) {
        flush_once();
        continue;
      }
      cv_.wait(lock);
      continue;
    }
    const Clock::time_point now = Clock::now();
    if (!anchored_) {
      anchored_ = true;
      anchor_wall_ = now;
      anchor_t_ = t;
    }
    const auto due = anchor_wall_ + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>((t - anchor_t_) / speed_));
    if (now >= due) break;
    if (!flushed && due - now > kFrame) {
      flush_once();
      continue;
    }
    cv_.wait_until(lock, due);
  }
  last_t_ = t;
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
  resets_.insert(resets_.end(), set.begin(), set.end());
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
