#pragma once
// Fan-out of runs to WebSocket subscribers (ARCHITECTURE.md, stream/).
//
// Per run: a channel exists from submission until the run ends. A subscriber that joins at any
// time receives, in order and with no gap and no duplicate (frames carry first_index):
//   meta, the frames already stored (from the store), the events already stored, a status
//   snapshot, then live frames/events/status, then `end`, then the subscription closes.
// Joining a finished run gives meta, all stored frames and events, `end`, close.
//
// Why there is no gap: a publisher writes a batch to the store BEFORE it publishes it, and the
// hub snapshots (frames published, events published) under the run's lock while registering the
// subscriber; everything below the snapshot is in the store, everything above it reaches the
// subscriber's queue.
//
// Publishers are the job workers (one per run); they never wait for subscribers
// (subscription.h states the overflow policy).
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "server/store/run_store.h"
#include "server/stream/stream_messages.h"
#include "server/stream/subscription.h"

namespace rollout::server {

struct StreamHubOptions {
  std::size_t subscriber_capacity = 1024;  // messages per subscriber queue (subscription.h)
  int history_rows = 1000;                 // rows per frames message of a history replay
  std::size_t max_subscribers_per_run = 64;  // more: kUnavailable
  std::size_t max_lifecycle_subscribers = 256;
};

class StreamHub {
 public:
  StreamHub(std::shared_ptr<RunStore> store, StreamHubOptions options = {});
  ~StreamHub();

  // --- consumers (WS sessions) ---
  // kNotFound for an unknown run id; kUnavailable when the run has too many subscribers.
  ServiceResult<std::shared_ptr<Subscription>> SubscribeRun(const std::string& run_id);
  // /api/stream: {"type":"run"} on every status change, {"type":"deleted"} on delete.
  ServiceResult<std::shared_ptr<Subscription>> SubscribeLifecycle();

  // --- publishers (RunService and its workers) ---
  // Opens the run's channel (at submission, before the run is stored, or at recovery). A
  // channel already open for the run (a replica relaying it until this replica claimed it)
  // keeps its subscribers and takes the record.
  void OpenRun(const RunRecord& run);
  // Rows [first_index, first_index + rows) and events [first_event, ...) just stored.
  void PublishBatch(const std::string& run_id, std::int64_t first_index, int width,
                    const double* values, std::int64_t rows, std::int64_t first_event,
                    const std::vector<core::Event>& events);
  void PublishStatus(const std::string& run_id, const LiveState& state);
  // The run's record changed status (running, finished): lifecycle subscribers are told; the
  // run channel's meta follows the record.
  void PublishRunChanged(const RunRecord& run);
  // The run ended (its final record is stored): `end` to every subscriber, channel removed.
  void CloseRun(const RunRecord& final_run);
  // Forgets a channel opened for a run that could not be stored (no message is sent).
  void DiscardRun(const std::string& run_id);
  // The run was deleted (lifecycle subscribers are told).
  void PublishRunDeleted(const std::string& run_id);
  // Any other lifecycle message (studies: {"type":"study"}, {"type":"study_deleted"}).
  void PublishLifecycle(Message message);

  // Replicas (jobs/run_service.h): a channel can relay a run another replica executes; these
  // say where it stands. Published: the rows and events the channel has carried so far.
  struct Published {
    std::int64_t frames = 0;
    std::int64_t events = 0;
  };
  std::optional<Published> PublishedOf(const std::string& run_id);
  bool HasLifecycleSubscribers();

  std::size_t subscriber_count(const std::string& run_id);  // tests
  std::size_t open_runs();                                  // tests

 private:
  struct RunChannel;
  std::shared_ptr<RunStore> store_;
  StreamHubOptions options_;
  std::mutex mutex_;  // guards runs_ and lifecycle_
  std::map<std::string, std::shared_ptr<RunChannel>> runs_;
  std::vector<std::weak_ptr<Subscription>> lifecycle_;
};

}  // namespace rollout::server
