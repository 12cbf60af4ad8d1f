#pragma once
// A bounded multi-producer multi-consumer queue for the job runner (STYLE.md 10).
// BOUND AND OVERFLOW POLICY: at most `capacity` items (counting reserved slots); TryReserve
// fails when full and the caller refuses the job (kQueueFull) BEFORE doing anything with it.
// A reservation is then either Push-ed or Release-d. PushUnbounded is for start-up recovery.
// ORDER: two lanes, each FIFO. Pop takes a kForeground item (a run a person submitted) before
// any kBackground one (a study member), so a study's queued members never delay a person's run
// beyond the run a worker is finishing; the bound counts both lanes.
#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

namespace rollout::server {

enum class QueueLane { kForeground, kBackground };

template <class T>
class JobQueue {
 public:
  explicit JobQueue(std::size_t capacity) : capacity_(capacity) {}

  bool TryReserve() {
    std::lock_guard lock(mutex_);
    if (closed_ || items_.size() + background_.size() + reserved_ >= capacity_) return false;
    ++reserved_;
    return true;
  }
  void Release() {
    std::lock_guard lock(mutex_);
    --reserved_;
  }
  // Fills a reserved slot.
  void Push(T item, QueueLane lane = QueueLane::kForeground) {
    {
      std::lock_guard lock(mutex_);
      --reserved_;
      Lane(lane).push_back(std::move(item));
    }
    cv_.notify_one();
  }
  void PushUnbounded(T item, QueueLane lane = QueueLane::kForeground) {
    {
      std::lock_guard lock(mutex_);
      Lane(lane).push_back(std::move(item));
    }
    cv_.notify_one();
  }
  // Blocks until an item is available or the queue is closed (then nullopt).
  std::optional<T> Pop() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return closed_ || !items_.empty() || !background_.empty(); });
    if (closed_) return std::nullopt;
    std::deque<T>& from = items_.empty() ? background_ : items_;
    T item = std::move(from.front());
    from.pop_front();
    return item;
  }
  // Pop for replicas (store/run_claims.h): waits at most `wait`, or until Wake; nullopt then
  // (or when closed: see closed()), and the worker looks for a run to claim in the database.
  template <class Duration>
  std::optional<T> PopFor(Duration wait) {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, wait, [&] {
      return closed_ || !items_.empty() || !background_.empty() || wakes_ > 0;
    });
    if (closed_) return std::nullopt;
    if (items_.empty() && background_.empty()) {
      if (wakes_ > 0) --wakes_;
      return std::nullopt;
    }
    std::deque<T>& from = items_.empty() ? background_ : items_;
    T item = std::move(from.front());
    from.pop_front();
    return item;
  }
  // Ends up to n PopFor waits early (runs to claim were stored). A wake nobody waits for is
  // kept for the next PopFor, at most `n` of them.
  void Wake(std::size_t n) {
    {
      std::lock_guard lock(mutex_);
      wakes_ = std::max(wakes_, n);
    }
    cv_.notify_all();
  }
  bool closed() const {
    std::lock_guard lock(mutex_);
    return closed_;
  }
  // Removes the first item for which pred is true (a cancelled queued run).
  template <class Pred>
  bool RemoveIf(Pred pred) {
    std::lock_guard lock(mutex_);
    for (std::deque<T>* lane : {&items_, &background_}) {
      for (auto it = lane->begin(); it != lane->end(); ++it) {
        if (pred(*it)) {
          lane->erase(it);
          return true;
        }
      }
    }
    return false;
  }
  // Wakes every Pop with nullopt; later TryReserve fails. Items left stay (unused).
  void Close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size() + background_.size();
  }
  std::size_t capacity() const { return capacity_; }

 private:
  std::deque<T>& Lane(QueueLane lane) {
    return lane == QueueLane::kBackground ? background_ : items_;
  }
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<T> items_;       // kForeground
  std::deque<T> background_;  // kBackground
  std::size_t reserved_ = 0;
  std::size_t wakes_ = 0;  // Wake calls not yet consumed by a PopFor
  bool closed_ = false;
};

}  // namespace rollout::server
