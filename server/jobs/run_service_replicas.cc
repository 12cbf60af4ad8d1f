// RunService's part in replicas on one database (store/run_claims.h, store/run_notices.h):
// claiming, the lease heartbeat, and what the other replicas' notices change here: their runs'
// lifecycle on /api/stream, their members' ends for this replica's studies, their rows for the
// viewers connected here, and the live commands they pass on for runs executing here.
#include "server/jobs/run_service.h"

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

#include "server/jobs/active_run.h"
#include "server/jobs/live_command_text.h"

namespace rollout::server {

void RunService::HeartbeatLoop() {
  const auto renew_every = std::chrono::milliseconds(std::max<std::int64_t>(1, claims_->lease_ms() / 3));
  const std::int64_t sweep_every_ms = claims_->lease_ms() / 2;
  std::int64_t swept_ms = NowUnixMs();
  // A replica sweeps only after a whole lease of its own renewals: when the database comes back
  // from an outage every lease has run out, and the first replica to sweep would otherwise
  // expire all the others before they could renew.
  std::int64_t healthy_since_ms = NowUnixMs();
  bool failing = false;
  std::unique_lock lock(retry_mutex_);
  while (!retry_stop_) {
    retry_wake_.wait_for(lock, renew_every, [&] { return retry_stop_; });
    if (retry_stop_) break;
    lock.unlock();
    auto renewed = claims_->Renew(NowUnixMs());
    if (!renewed.ok() && !failing) {
      spdlog::error("replica {}: lease not renewed: {}", claims_->replica(), renewed.error().message);
    } else if (renewed.ok() && failing) {
      spdlog::info("replica {}: lease renewed again", claims_->replica());
    }
    if (renewed.ok() && failing) healthy_since_ms = NowUnixMs();
    failing = !renewed.ok();
    if (const std::int64_t now = NowUnixMs(); renewed.ok() && now - swept_ms >= sweep_every_ms &&
                                               now - healthy_since_ms >= claims_->lease_ms()) {
      swept_ms = now;
      if (auto swept = claims_->Sweep(now, false); swept.ok()) ApplySweep(*swept);
      ReleaseUnknownClaims(now);
    }
    lock.lock();
  }
}

void RunService::ReleaseUnknownClaims(std::int64_t now_ms) {
  std::vector<std::string> known = unstored_finals_.Ids();
  {
    std::lock_guard lock(active_mutex_);
    for (const auto& [id, run] : active_) known.push_back(id);
  }
  // A claim younger than a lease may be on its way into active_ (ClaimNext returned, Adopt not
  // yet done): left alone.
  auto released = claims_->ReleaseUnknown(known, now_ms - claims_->lease_ms());
  if (released.ok() && *released > 0) {
    spdlog::warn("replica {}: {} run(s) it owned but did not hold (a claim's answer was lost) "
                 "back in the queue", claims_->replica(), *released);
    queue_.Wake(static_cast<std::size_t>(options_.workers));
    live_queue_.Wake(static_cast<std::size_t>(options_.live_workers));
    Resync();  // as after a sweep: a relay of one of them ends
  }
}

void RunService::ApplySweep(const LeaseSweep& sweep) {
  if (!sweep.expired.empty() || sweep.requeued > 0 || !sweep.interrupted.empty()) {
    std::string names;
    for (const std::string& r : sweep.expired) names += (names.empty() ? "" : ", ") + r;
    spdlog::warn("replica {}: expired replicas [{}]: {} run(s) back in the queue, {} live run(s) "
                 "interrupted, {} studies left without an owner",
                 claims_->replica(), names, sweep.requeued, sweep.interrupted.size(),
                 sweep.orphaned_studies);
  }
  metrics_->LeasesExpired(sweep.expired.size());
  for (const RunRecord& r : sweep.interrupted) {
    run_json_.Invalidate(r.id);
    hub_->PublishRunChanged(r);
  }
  // This replica's own notices are not delivered to it: its relays of the runs it just
  // interrupted or handed back learn of them here.
  if (sweep.requeued > 0 || !sweep.interrupted.empty()) Resync();
  if (sweep.requeued > 0) {
    queue_.Wake(static_cast<std::size_t>(options_.workers));
    live_queue_.Wake(static_cast<std::size_t>(options_.live_workers));
  }
}

void RunService::ClaimingWorkerLoop(JobQueue<std::shared_ptr<ActiveRun>>& queue,
                                    std::atomic<int>& busy) {
  const RunMode mode = &queue == &live_queue_ ? RunMode::kLive : RunMode::kBatch;
  // Live runs reach the queue unclaimed only when a replica died (study members are batch
  // runs): the live workers look ten times less often.
  const auto poll = std::chrono::duration<double>(options_.claim_poll_s * (mode == RunMode::kLive ? 10 : 1));
  bool claimed_last = false;  // then look again at once: more may be waiting
  bool failing = false;
  for (;;) {
    std::optional<std::shared_ptr<ActiveRun>> run =
        queue.PopFor(claimed_last ? std::chrono::duration<double>(0) : poll);
    claimed_last = false;
    if (!run) {
      if (queue.closed()) return;
      auto claimed = claims_->ClaimNext(mode, NowUnixMs());
      if (!claimed.ok() && !failing) {
        spdlog::error("replica {}: claims failing: {}", claims_->replica(), claimed.error().message);
      }
      failing = !claimed.ok();
      if (!claimed.ok() || !*claimed) continue;
      claimed_last = true;
      run = Adopt(std::move(**claimed));
      if (!*run) continue;
    }
    metrics_->RunClaimed();
    ++busy;
    Execute(*run);
    --busy;
  }
}

ServiceResult<RunRecord> RunService::CancelUnclaimed(RunRecord stored) {
  if (!stored.owner.empty()) {
    return ServiceError::Conflict("run " + stored.id + " is " + ToString(stored.status) +
                                  " on replica " + stored.owner +
                                  "; cancel it through that replica");
  }
  stored.status = RunStatus::kCancelled;
  stored.finished_ms = NowUnixMs();
  stored.error = RunError{"cancelled", "cancelled before it started"};
  {
    std::lock_guard finish(finish_mutex_);
    run_json_.Invalidate(stored.id);
    // Refused (kConflict) when a replica has claimed it since the read above.
    if (auto updated = store_->Update(stored); !updated.ok()) return updated.error();
    metrics_->RunFinished(stored.status, stored.t);
    hub_->PublishRunChanged(stored);
  }
  std::lock_guard listener(listener_mutex_);
  if (finish_listener_) finish_listener_(stored);
  return stored;
}

void RunService::SetNoticeSender(std::shared_ptr<RunNoticeSender> sender) {
  std::lock_guard lock(sender_mutex_);
  notice_sender_ = std::move(sender);
}

void RunService::OnNotice(const RunNotice& n) {
  if (!claims_ || n.from == claims_->replica()) return;
  switch (n.kind) {
    case RunNotice::Kind::kStored:
      if (hub_->HasLifecycleSubscribers()) {
        if (auto r = store_->Get(n.run_id); r.ok()) hub_->PublishRunChanged(*r);
      }
      return;
    case RunNotice::Kind::kBatch:
      RelayRows(n.run_id, n.samples, n.events);
      return;
    case RunNotice::Kind::kChanged:
      OnRemoteChange(n);
      return;
    case RunNotice::Kind::kDeleted:
      run_json_.Invalidate(n.run_id);
      hub_->PublishRunDeleted(n.run_id);
      return;
    case RunNotice::Kind::kCommand:
      if (n.to == claims_->replica()) ApplyPassedCommand(n.run_id, n.command);
      return;
    case RunNotice::Kind::kResync:
      Resync();
      return;
  }
}

void RunService::OnRemoteChange(const RunNotice& n) {
  const bool relayed = IsRelayed(n.run_id);
  if (relayed && n.status == RunStatus::kQueued) {
    if (auto r = store_->Get(n.run_id); r.ok()) EndRelayIfRestarted(*r);
    return;
  }
  if (!IsFinished(n.status)) {
    if (!relayed && !hub_->HasLifecycleSubscribers()) return;
    if (auto r = store_->Get(n.run_id); r.ok()) hub_->PublishRunChanged(*r);
    return;
  }
  run_json_.Invalidate(n.run_id);
  const bool wanted = relayed || !n.study.empty() || hub_->HasLifecycleSubscribers();
  if (!wanted) return;
  auto r = store_->Get(n.run_id);
  if (!r.ok()) return;
  if (relayed) {
    std::lock_guard relay(relay_mutex_);
    RelayRowsLocked(r->id, r->num_samples, r->num_events);
    relays_.erase(r->id);
    hub_->CloseRun(*r);
  } else {
    hub_->PublishRunChanged(*r);
  }
  if (r->study) {
    std::lock_guard listener(listener_mutex_);
    if (finish_listener_) finish_listener_(*r);
  }
}

// A relayed run that is not the execution its channel followed any more: back in the queue
// after it had stored rows (its replica's lease ran out, run_claims.h), or already running
// again with fewer rows than were relayed (the notices between were missed). Those rows are
// gone; the channel ends here (`end` with the run's status) so that no viewer sees two
// executions joined, and opening the run again watches the new one. A relay of a run still
// waiting for its first start stays open. True if it ended.
bool RunService::EndRelayIfRestarted(const RunRecord& r) {
  std::lock_guard relay(relay_mutex_);
  auto published = hub_->PublishedOf(r.id);
  if (relays_.count(r.id) == 0 || !published) return false;
  const bool handed_back =
      r.status == RunStatus::kQueued && (published->frames > 0 || published->events > 0);
  const bool rerun = r.num_samples < published->frames || r.num_events < published->events;
  if (!handed_back && !rerun) return false;
  relays_.erase(r.id);
  hub_->CloseRun(r);  // and announces the change on /api/stream
  return true;
}

// A run this replica relayed and now executes itself (it claimed it after its replica died):
// a channel that showed another execution's rows ends (EndRelayIfRestarted); one that showed
// none becomes the local run's, its subscribers kept.
void RunService::EndRelayOf(const RunRecord& claimed) {
  std::lock_guard relay(relay_mutex_);
  if (relays_.erase(claimed.id) == 0) return;
  auto published = hub_->PublishedOf(claimed.id);
  if (published && (published->frames > 0 || published->events > 0)) hub_->CloseRun(claimed);
}

bool RunService::IsRelayed(const std::string& id) {
  std::lock_guard relay(relay_mutex_);
  return relays_.count(id) > 0;
}

void RunService::RelayRows(const std::string& id, std::int64_t samples, std::int64_t events) {
  std::lock_guard relay(relay_mutex_);
  if (relays_.count(id) == 0) return;
  RelayRowsLocked(id, samples, events);
}

void RunService::RelayRowsLocked(const std::string& id, std::int64_t samples,
                                 std::int64_t events) {
  auto published = hub_->PublishedOf(id);
  if (!published) return;
  SampleRows rows;
  if (samples > published->frames) {
    SampleRange range;
    range.begin_index = published->frames;
    range.end_index = samples;
    auto read = store_->ReadSamples(id, range);
    if (!read.ok()) return;  // the next notice, or the run's end, tries again
    rows = std::move(*read);
  }
  std::vector<core::Event> new_events;
  if (events > published->events) {
    auto read = store_->ReadEvents(id, published->events, events);
    if (!read.ok()) return;
    new_events = std::move(*read);
  }
  if (rows.rows() == 0 && new_events.empty()) return;
  hub_->PublishBatch(id, published->frames, rows.width, rows.values.data(), rows.rows(),
                     published->events, new_events);
}

ServiceResult<std::shared_ptr<Subscription>> RunService::SubscribeRelayed(const std::string& id) {
  auto stored = store_->Get(id);
  if (!stored.ok()) return stored.error();
  if (IsFinished(stored->status)) return hub_->SubscribeRun(id);
  {
    std::lock_guard relay(relay_mutex_);
    if (relays_.insert(id).second) hub_->OpenRun(*stored);
  }
  auto sub = hub_->SubscribeRun(id);
  // What was committed between the read above and the channel's opening is not in any notice
  // this replica will handle: read again, and close at once a run that ended meanwhile.
  auto again = store_->Get(id);
  if (again.ok()) {
    std::lock_guard relay(relay_mutex_);
    if (relays_.count(id) > 0) {
      RelayRowsLocked(id, again->num_samples, again->num_events);
      if (IsFinished(again->status)) {
        relays_.erase(id);
        hub_->CloseRun(*again);
      }
    }
  }
  return sub;
}

void RunService::Resync() {
  std::vector<std::string> ids;
  {
    std::lock_guard relay(relay_mutex_);
    ids.assign(relays_.begin(), relays_.end());
  }
  for (const std::string& id : ids) {
    auto r = store_->Get(id);
    if (!r.ok()) continue;
    if (EndRelayIfRestarted(*r) || r->status == RunStatus::kQueued) continue;
    RunNotice n = RunNotice::Of(RunNotice::Kind::kChanged, {}, id, r->status);
    RelayRows(id, r->num_samples, r->num_events);
    if (IsFinished(r->status)) OnRemoteChange(n);
  }
}

std::optional<ServiceResult<LiveState>> RunService::PassToOwner(const std::string& id,
                                                                const LiveCommand& command) {
  if (!claims_ || FindActive(id)) return std::nullopt;
  auto stored = store_->Get(id);
  if (!stored.ok()) return ServiceResult<LiveState>(stored.error());
  if (IsFinished(stored->status) || stored->owner.empty() ||
      stored->owner == claims_->replica()) {
    return std::nullopt;  // the local rules answer (a 409, or a cancel of an unclaimed run)
  }
  if (stored->mode != RunMode::kLive && !std::holds_alternative<CancelCommand>(command)) {
    return std::nullopt;
  }
  std::shared_ptr<RunNoticeSender> sender;
  {
    std::lock_guard lock(sender_mutex_);
    sender = notice_sender_;
  }
  if (!sender) {
    return ServiceResult<LiveState>(ServiceError::Unavailable(
        "run " + id + " executes on replica " + stored->owner + ", which cannot be reached"));
  }
  RunNotice n = RunNotice::Of(RunNotice::Kind::kCommand, claims_->replica(), id, stored->status);
  n.to = stored->owner;
  n.command = FormatLiveCommand(command);
  if (auto sent = sender->Send(n); !sent.ok()) return ServiceResult<LiveState>(sent.error());
  // The state as it will be once the owner applies it (its next status message confirms).
  LiveState s;
  s.status = stored->status;
  s.t = stored->t;
  s.progress = stored->progress;
  s.speed = stored->speed;
  if (const auto* pace = std::get_if<PaceCommand>(&command)) s.speed = pace->speed;
  if (const auto* pause = std::get_if<PauseCommand>(&command)) s.paused = pause->paused;
  return ServiceResult<LiveState>(s);
}

void RunService::ApplyPassedCommand(const std::string& id, const std::string& text) {
  auto command = ParseLiveCommandText(text);
  if (!command) {
    spdlog::warn("run {}: a command passed by another replica is not understood: {}", id, text);
    return;
  }
  // A cancel is for any run (a study member too); the rest are live controls.
  std::string refused;
  if (std::holds_alternative<CancelCommand>(*command)) {
    if (auto c = Cancel(id); !c.ok()) refused = c.error().message;
  } else if (auto applied = Control(id, *command); !applied.ok()) {
    refused = applied.error().message;
  }
  if (!refused.empty()) spdlog::info("run {}: passed command '{}' not applied: {}", id, text, refused);
}

}  // namespace rollout::server
