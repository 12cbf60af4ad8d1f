#include "server/stream/subscription.h"

#include <algorithm>
#include <utility>

#include "server/stream/stream_messages.h"

namespace rollout::server {

namespace {
enum Stage { kMeta = 0, kFrames = 1, kEvents = 2, kSnapshot = 3, kDone = 4 };
}  // namespace

namespace {
// Process-wide, for GET /metrics: every subscription is one WebSocket stream's queue.
std::atomic<std::int64_t> g_open_subscriptions{0};
std::atomic<std::uint64_t> g_dropped_subscriptions{0};
}  // namespace

Subscription::Subscription(std::size_t capacity) : capacity_(std::max<std::size_t>(1, capacity)) {
  g_open_subscriptions.fetch_add(1, std::memory_order_relaxed);
}

Subscription::~Subscription() { g_open_subscriptions.fetch_sub(1, std::memory_order_relaxed); }

std::int64_t Subscription::open_count() {
  return g_open_subscriptions.load(std::memory_order_relaxed);
}

std::uint64_t Subscription::dropped_count() {
  return g_dropped_subscriptions.load(std::memory_order_relaxed);
}

void Subscription::SetHistory(History history) {
  std::lock_guard lock(mutex_);
  close_after_history_ = history.close_after;
  history_ = std::move(history);
  history_stage_ = kMeta;
  history_next_ = 0;
}

void Subscription::SetNotify(std::function<void()> notify) {
  bool ready = false;
  {
    std::lock_guard lock(mutex_);
    notify_ = notify;
    ready = !queue_.empty() || closed_ || (history_ && history_stage_ < kDone);
  }
  if (ready && notify) notify();
}

// Runs on the consumer's thread without the lock: only the consumer touches the history state,
// so publishers never wait for the store read.
Message Subscription::NextHistoryLocked() {
  History& h = *history_;
  while (history_stage_ < kDone) {
    switch (history_stage_) {
      case kMeta:
        history_stage_ = kFrames;
        if (h.meta) return h.meta;
        break;
      case kFrames: {
        if (h.store == nullptr || history_next_ >= h.frames_end) {
          history_stage_ = kEvents;
          break;
        }
        SampleRange range;
        range.begin_index = history_next_;
        range.end_index = std::min(h.frames_end, history_next_ + std::max(1, h.history_rows));
        auto rows = h.store->ReadSamples(h.run_id, range);
        if (!rows.ok() || rows->rows() == 0 || rows->indices.front() != history_next_) {
          // The run was deleted under us, or the store failed: end the history here rather than
          // send a gap.
          history_stage_ = kEvents;
          history_next_ = h.frames_end;
          break;
        }
        Message m = MakeFrames(history_next_, rows->width, rows->values.data(), rows->rows());
        history_next_ += rows->rows();
        return m;
      }
      case kEvents: {
        history_stage_ = kSnapshot;
        if (h.store == nullptr || h.events_end <= 0) break;
        auto events = h.store->ReadEvents(h.run_id, 0, h.events_end);
        if (!events.ok() || events->empty()) break;
        // Events are small and few: queue them in front of the live messages at once.
        std::vector<Message> ms;
        for (size_t i = 0; i < events->size(); ++i) {
          ms.push_back(MakeEvent(static_cast<std::int64_t>(i), (*events)[i]));
        }
        pending_history_.insert(pending_history_.end(), ms.begin(), ms.end());
        break;
      }
      case kSnapshot:
        if (!pending_history_.empty()) {
          Message m = pending_history_.front();
          pending_history_.pop_front();
          return m;
        }
        history_stage_ = kDone;
        if (h.snapshot) return h.snapshot;
        break;
      default:
        history_stage_ = kDone;
    }
  }
  return nullptr;
}

Message Subscription::TryPop() {
  bool in_history = false;
  {
    std::lock_guard lock(mutex_);
    if (drop_reason_.load() == DropReason::kNone && history_ && history_stage_ < kDone) {
      in_history = true;
    }
  }
  if (in_history) {
    Message m = NextHistoryLocked();
    if (history_stage_ >= kDone && close_after_history_) {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    if (m) return m;
  }
  std::lock_guard lock(mutex_);
  if (queue_.empty()) return nullptr;
  Message m = std::move(queue_.front());
  queue_.pop_front();
  return m;
}

bool Subscription::finished() {
  std::lock_guard lock(mutex_);
  const bool history_done = !history_ || history_stage_ >= kDone ||
                            drop_reason_.load() != DropReason::kNone;
  return closed_ && queue_.empty() && history_done;
}

std::size_t Subscription::queued() {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

void Subscription::Close() {
  std::function<void(const Subscription*)> on_close;
  {
    std::lock_guard lock(mutex_);
    if (!closed_) {
      closed_ = true;
      if (drop_reason_.load() == DropReason::kNone) drop_reason_ = DropReason::kClosedByConsumer;
    }
    queue_.clear();
    notify_ = nullptr;
    on_close.swap(on_close_);
  }
  if (on_close) on_close(this);
}

void Subscription::SetOnClose(std::function<void(const Subscription*)> on_close) {
  std::lock_guard lock(mutex_);
  on_close_ = std::move(on_close);
}

bool Subscription::Push(Message message) {
  std::function<void()> notify;
  bool accepted = true;
  {
    std::lock_guard lock(mutex_);
    if (closed_) return false;
    if (queue_.size() >= capacity_) {
      // The overflow policy (header): drop this subscriber, tell it why, never wait.
      queue_.clear();
      queue_.push_back(MakeDropped("send queue full (" + std::to_string(capacity_) +
                                   " messages): the client did not keep up"));
      closed_ = true;
      drop_reason_ = DropReason::kQueueFull;
      g_dropped_subscriptions.fetch_add(1, std::memory_order_relaxed);
      accepted = false;
      notify = notify_;
    } else {
      const bool was_empty = queue_.empty();
      queue_.push_back(std::move(message));
      if (was_empty) notify = notify_;
    }
  }
  if (notify) notify();
  return accepted;
}

void Subscription::PushAndClose(Message last) {
  std::function<void()> notify;
  {
    std::lock_guard lock(mutex_);
    if (closed_) return;
    if (last) queue_.push_back(std::move(last));
    closed_ = true;
    notify = notify_;
  }
  if (notify) notify();
}

}  // namespace rollout::server
