#pragma once
// One WebSocket subscriber's outgoing messages (API.md WebSocket; STYLE.md 10).
//
// QUEUE BOUND AND OVERFLOW POLICY: at most `capacity` live messages (default 1024: at <= 60
// frame batches per second that is > 15 s of slack) wait in the queue. When a publisher would
// push one more, the subscriber is DROPPED: its pending messages are discarded, it receives one
// final {"type":"dropped","reason":"..."} message, and it is closed. The publisher (a simulation
// worker) never waits for a subscriber, and the other subscribers are unaffected.
//
// History of a late joiner (meta, stored frames, stored events, a status snapshot) is NOT held in
// the queue: TryPop produces it lazily from the store, <= `history_rows` rows per frames message,
// before any live message, so a long run's history costs no memory here. TryPop may therefore
// read the store (a few ms at most per call).
//
// Threads: publishers call Push from any thread; ONE consumer (the WS session) calls TryPop /
// SetNotify / Close, possibly from different threads but not concurrently.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "server/store/run_store.h"

namespace rollout::server {

using Message = std::shared_ptr<const std::string>;  // one JSON text message, shared by all

enum class DropReason { kNone, kQueueFull, kClosedByConsumer };

class Subscription {
 public:
  // Use StreamHub to create subscriptions; this constructor is public for tests of the queue.
  explicit Subscription(std::size_t capacity);
  ~Subscription();
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;

  // The consumer's wake-up: called (from a publisher's thread, never under a lock of this
  // object) after a message was queued while the queue was empty, and when the subscription
  // closes. The consumer should then TryPop until it returns null. If messages are already
  // waiting when SetNotify is called, `notify` is called once right away. The callback may run
  // after Close(); capture weak pointers. Pass {} to remove it. The callback must not call
  // into the hub or the service (it may run under a hub lock): post to your own executor.
  void SetNotify(std::function<void()> notify);

  // The next message, or null if none is available now. History first (see above), then live.
  Message TryPop();
  // True once the subscription will never produce another message: closed (end of run, dropped
  // or Close()) and drained. The consumer then closes its socket.
  bool finished();
  // Why it was dropped (kNone while it is healthy or after a normal end).
  DropReason drop_reason() const { return drop_reason_.load(); }
  std::size_t capacity() const { return capacity_; }
  std::size_t queued();  // live messages waiting (tests)

  // Subscriptions that exist now, in this process (each is one WebSocket stream), and those
  // dropped so far for a full queue (GET /metrics).
  static std::int64_t open_count();
  static std::uint64_t dropped_count();

  // The consumer is gone (socket closed): publishers stop pushing to it, and the hub forgets it
  // at once (the on-close hook), so its viewer slot is free whatever the run is doing.
  void Close();

  // --- publisher side (StreamHub) ---
  // Queues one live message; applies the overflow policy. Returns false if the subscription is
  // closed (the hub then forgets it).
  bool Push(Message message);
  // Queues `last` (e.g. the `end` message) and closes: nothing more is accepted. Not subject to
  // the capacity (one message). A dropped subscription ignores it.
  void PushAndClose(Message last);

  // History replay source, set once by the hub before the subscription is published.
  struct History {
    std::shared_ptr<RunStore> store;
    std::string run_id;
    Message meta;                     // first message
    std::int64_t frames_end = 0;      // rows [0, frames_end) come from the store
    std::int64_t events_end = 0;      // events [0, events_end) come from the store
    Message snapshot;                 // after the history (status, or end for finished runs)
    bool close_after = false;         // finished run: close once history is sent
    int history_rows = 1000;          // rows per history frames message
  };
  void SetHistory(History history);
  // Called once, without any lock of this object, when the consumer calls Close(); set by the
  // hub before the subscription is published. Must not call back into this subscription.
  void SetOnClose(std::function<void(const Subscription*)> on_close);

 private:
  Message NextHistoryLocked();
  void NotifyIfNeeded(bool was_empty);

  const std::size_t capacity_;
  std::mutex mutex_;
  std::deque<Message> queue_;
  bool closed_ = false;
  std::atomic<DropReason> drop_reason_{DropReason::kNone};
  std::function<void()> notify_;
  std::function<void(const Subscription*)> on_close_;
  // History state: set under mutex_ before publication, then touched by the consumer only.
  std::optional<History> history_;
  int history_stage_ = 0;        // 0 meta, 1 frames, 2 events, 3 snapshot, 4 done
  std::int64_t history_next_ = 0;
  std::deque<Message> pending_history_;  // stored events, between frames and the snapshot
  bool close_after_history_ = false;
};

}  // namespace rollout::server
