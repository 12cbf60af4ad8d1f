#pragma once
// A bounded multi-producer multi-consumer FIFO for the job runner (STYLE.md 10).
// BOUND AND OVERFLOW POLICY: at most `capacity` items (counting reserved slots); TryReserve
// fails when full and the caller refuses the job (kQueueFull) BEFORE doing anything with it.
// A reservation is then either Push-ed or Release-d. PushUnbounded is for start-up recovery.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

namespace rollout::server {

template <class T>
class JobQueue {
 public:
  explicit JobQueue(std::size_t capacity) : capacity_(capacity) {}

  bool TryReserve() {
    std::lock_guard lock(mutex_);
    if (closed_ || items_.size() + reserved_ >= capacity_) return false;
    ++reserved_;
    return true;
  }
  void Release() {
    std::lock_guard lock(mutex_);
    --reserved_;
  }
  // Fills a reserved slot.
  void Push(T item) {
    {
      std::lock_guard lock(mutex_);
      --reserved_;
      items_.push_back(std::move(item));
    }
    cv_.notify_one();
  }
  void PushUnbounded(T item) {
    {
      std::lock_guard lock(mutex_);
      items_.push_back(std::move(item));
    }
    cv_.notify_one();
  }
  // Blocks until an item is available or the queue is closed (then nullopt).
  std::optional<T> Pop() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (closed_) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    return item;
  }
  // Removes the first item for which pred is true (a cancelled queued run).
  template <class Pred>
  bool RemoveIf(Pred pred) {
    std::lock_guard lock(mutex_);
    for (auto it = items_.begin(); it != items_.end(); ++it) {
      if (pred(*it)) {
        items_.erase(it);
        return true;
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
    return items_.size();
  }
  std::size_t capacity() const { return capacity_; }

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<T> items_;
  std::size_t reserved_ = 0;
  bool closed_ = false;
};

}  // namespace rollout::server
