#include "server/stream/stream_hub.h"

#include <algorithm>
#include <utility>

namespace rollout::server {

struct StreamHub::RunChannel {
  std::mutex mutex;  // guards everything below; taken after StreamHub::mutex_, never before
  RunRecord run;
  LiveState state;
  std::int64_t frames_published = 0;
  std::int64_t events_published = 0;
  std::vector<std::shared_ptr<Subscription>> subscribers;

  // Pushes to every subscriber; forgets the closed and dropped ones.
  void Broadcast(const Message& m) {
    subscribers.erase(std::remove_if(subscribers.begin(), subscribers.end(),
                                     [&](const std::shared_ptr<Subscription>& s) {
                                       return !s->Push(m);
                                     }),
                      subscribers.end());
  }
};

StreamHub::StreamHub(std::shared_ptr<RunStore> store, StreamHubOptions options)
    : store_(std::move(store)), options_(options) {}

StreamHub::~StreamHub() {
  std::map<std::string, std::shared_ptr<RunChannel>> runs;
  {
    std::lock_guard lock(mutex_);
    runs.swap(runs_);
  }
  for (auto& [id, ch] : runs) {
    std::lock_guard lock(ch->mutex);
    for (auto& s : ch->subscribers) s->PushAndClose(nullptr);
  }
}

ServiceResult<std::shared_ptr<Subscription>> StreamHub::SubscribeRun(const std::string& run_id) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = runs_.find(run_id); it != runs_.end()) {
      RunChannel& ch = *it->second;
      std::lock_guard ch_lock(ch.mutex);
      if (ch.subscribers.size() >= options_.max_subscribers_per_run) {
        return ServiceError::Unavailable("run '" + run_id + "' already has " +
                                         std::to_string(ch.subscribers.size()) + " viewers");
      }
      auto sub = std::make_shared<Subscription>(options_.subscriber_capacity);
      // The snapshot: below it everything is stored, above it everything will be pushed.
      Subscription::History h;
      h.store = store_;
      h.run_id = run_id;
      h.meta = MakeMeta(ch.run);
      h.frames_end = ch.frames_published;
      h.events_end = ch.events_published;
      h.snapshot = MakeStatus(ch.state);
      h.history_rows = options_.history_rows;
      sub->SetHistory(std::move(h));
      // A viewer that goes away frees its slot at once: a paused or queued run broadcasts
      // nothing, so waiting for the next failed Push kept closed viewers counted (64 connect /
      // close cycles on a paused run made every new viewer a 503).
      sub->SetOnClose([weak = std::weak_ptr<RunChannel>(it->second)](const Subscription* gone) {
        auto channel = weak.lock();
        if (!channel) return;
        std::lock_guard channel_lock(channel->mutex);
        auto& subs = channel->subscribers;
        subs.erase(std::remove_if(subs.begin(), subs.end(),
                                  [&](const std::shared_ptr<Subscription>& s) {
                                    return s.get() == gone;
                                  }),
                   subs.end());
      });
      ch.subscribers.push_back(sub);
      return sub;
    }
  }
  // Not open: a finished run (its final record was stored before its channel closed).
  auto run = store_->Get(run_id);
  if (!run.ok()) return run.error();
  auto sub = std::make_shared<Subscription>(options_.subscriber_capacity);
  Subscription::History h;
  h.store = store_;
  h.run_id = run_id;
  h.meta = MakeMeta(*run);
  h.frames_end = run->num_samples;
  h.events_end = run->num_events;
  if (IsFinished(run->status)) {
    h.snapshot = MakeEnd(*run);
  } else {
    LiveState s;
    s.status = run->status;
    s.t = run->t;
    s.progress = run->progress;
    s.speed = run->speed;
    h.snapshot = MakeStatus(s);
  }
  h.close_after = true;
  h.history_rows = options_.history_rows;
  sub->SetHistory(std::move(h));
  return sub;
}

ServiceResult<std::shared_ptr<Subscription>> StreamHub::SubscribeLifecycle() {
  std::lock_guard lock(mutex_);
  lifecycle_.erase(std::remove_if(lifecycle_.begin(), lifecycle_.end(),
                                  [](const std::weak_ptr<Subscription>& w) { return w.expired(); }),
                   lifecycle_.end());
  if (lifecycle_.size() >= options_.max_lifecycle_subscribers) {
    return ServiceError::Unavailable("too many /api/stream viewers (" +
                                     std::to_string(lifecycle_.size()) + ")");
  }
  auto sub = std::make_shared<Subscription>(options_.subscriber_capacity);
  lifecycle_.push_back(sub);
  return sub;
}

void StreamHub::OpenRun(const RunRecord& run) {
  auto ch = std::make_shared<RunChannel>();
  ch->run = run;
  ch->state.status = run.status;
  ch->state.speed = run.speed;
  ch->state.t = run.t;
  ch->state.progress = run.progress;
  ch->frames_published = run.num_samples;
  ch->events_published = run.num_events;
  std::lock_guard lock(mutex_);
  if (auto it = runs_.find(run.id); it != runs_.end()) {
    std::lock_guard ch_lock(it->second->mutex);
    it->second->run = ch->run;
    it->second->state = ch->state;
    return;
  }
  runs_[run.id] = std::move(ch);
}

std::optional<StreamHub::Published> StreamHub::PublishedOf(const std::string& run_id) {
  std::lock_guard lock(mutex_);
  auto it = runs_.find(run_id);
  if (it == runs_.end()) return std::nullopt;
  std::lock_guard ch_lock(it->second->mutex);
  return Published{it->second->frames_published, it->second->events_published};
}

bool StreamHub::HasLifecycleSubscribers() {
  std::lock_guard lock(mutex_);
  return !lifecycle_.empty();
}

void StreamHub::PublishBatch(const std::string& run_id, std::int64_t first_index, int width,
                             const double* values, std::int64_t rows, std::int64_t first_event,
                             const std::vector<core::Event>& events) {
  std::shared_ptr<RunChannel> ch;
  {
    std::lock_guard lock(mutex_);
    auto it = runs_.find(run_id);
    if (it == runs_.end()) return;
    ch = it->second;
  }
  const std::int64_t frames_after = first_index + rows;
  const std::int64_t events_after = first_event + static_cast<std::int64_t>(events.size());
  {
    // Nobody watching (most batch runs and study members): no message is built. A subscriber
    // that joins after this reads these rows from the store (SubscribeRun: under this lock).
    std::lock_guard lock(ch->mutex);
    if (ch->subscribers.empty()) {
      ch->frames_published = frames_after;
      ch->events_published = events_after;
      return;
    }
  }
  // Built once, outside the channel lock, shared by every subscriber.
  std::vector<Message> event_messages;
  for (size_t i = 0; i < events.size(); ++i) {
    event_messages.push_back(MakeEvent(first_event + static_cast<std::int64_t>(i), events[i]));
  }
  Message frames = rows > 0 ? MakeFrames(first_index, width, values, rows) : nullptr;
  std::lock_guard lock(ch->mutex);
  // Events of a batch happened before its first row (the sink cuts batches at events).
  for (const Message& m : event_messages) ch->Broadcast(m);
  if (frames) ch->Broadcast(frames);
  ch->frames_published = frames_after;
  ch->events_published = events_after;
}

void StreamHub::PublishStatus(const std::string& run_id, const LiveState& state) {
  std::shared_ptr<RunChannel> ch;
  {
    std::lock_guard lock(mutex_);
    auto it = runs_.find(run_id);
    if (it == runs_.end()) return;
    ch = it->second;
  }
  Message m = MakeStatus(state);
  std::lock_guard lock(ch->mutex);
  ch->state = state;
  ch->Broadcast(m);
}

void StreamHub::PublishRunChanged(const RunRecord& run) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = runs_.find(run.id); it != runs_.end()) {
      std::lock_guard ch_lock(it->second->mutex);
      it->second->run = run;
      it->second->state.status = run.status;
    }
    // The run's JSON is built only for someone listening: a study's members change status
    // thousands of times a second, usually with nobody on /api/stream.
    if (lifecycle_.empty()) return;
  }
  Message m = MakeRunChanged(run);
  std::lock_guard lock(mutex_);
  lifecycle_.erase(std::remove_if(lifecycle_.begin(), lifecycle_.end(),
                                  [&](const std::weak_ptr<Subscription>& w) {
                                    auto s = w.lock();
                                    return !s || !s->Push(m);
                                  }),
                   lifecycle_.end());
}

void StreamHub::CloseRun(const RunRecord& final_run) {
  std::shared_ptr<RunChannel> ch;
  {
    std::lock_guard lock(mutex_);
    auto it = runs_.find(final_run.id);
    if (it != runs_.end()) {
      ch = it->second;
      runs_.erase(it);
    }
  }
  if (ch) {
    Message end = MakeEnd(final_run);
    std::lock_guard lock(ch->mutex);
    for (auto& s : ch->subscribers) s->PushAndClose(end);
    ch->subscribers.clear();
  }
  PublishRunChanged(final_run);
}

void StreamHub::DiscardRun(const std::string& run_id) {
  std::shared_ptr<RunChannel> ch;
  {
    std::lock_guard lock(mutex_);
    auto it = runs_.find(run_id);
    if (it == runs_.end()) return;
    ch = it->second;
    runs_.erase(it);
  }
  std::lock_guard lock(ch->mutex);
  for (auto& s : ch->subscribers) s->PushAndClose(nullptr);
  ch->subscribers.clear();
}

void StreamHub::PublishRunDeleted(const std::string& run_id) {
  Message m = MakeRunDeleted(run_id);
  std::lock_guard lock(mutex_);
  lifecycle_.erase(std::remove_if(lifecycle_.begin(), lifecycle_.end(),
                                  [&](const std::weak_ptr<Subscription>& w) {
                                    auto s = w.lock();
                                    return !s || !s->Push(m);
                                  }),
                   lifecycle_.end());
}

void StreamHub::PublishLifecycle(Message m) {
  std::lock_guard lock(mutex_);
  lifecycle_.erase(std::remove_if(lifecycle_.begin(), lifecycle_.end(),
                                  [&](const std::weak_ptr<Subscription>& w) {
                                    auto s = w.lock();
                                    return !s || !s->Push(m);
                                  }),
                   lifecycle_.end());
}

std::size_t StreamHub::subscriber_count(const std::string& run_id) {
  std::lock_guard lock(mutex_);
  auto it = runs_.find(run_id);
  if (it == runs_.end()) return 0;
  std::lock_guard ch_lock(it->second->mutex);
  return it->second->subscribers.size();
}

std::size_t StreamHub::open_runs() {
  std::lock_guard lock(mutex_);
  return runs_.size();
}

}  // namespace rollout::server
