#include "server/jobs/run_service.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <optional>
#include <cmath>
#include <cstdio>
#include <random>

#include <spdlog/spdlog.h>

#include "rollout/api/codec.h"
#include "rollout/api/run_request.h"
#include "server/metrics/metered_run_store.h"
#include "rollout/core/scenario.h"
#include "server/codec/run_json.h"
#include "server/jobs/active_run.h"
#include "server/jobs/run_end.h"
#include "server/jobs/run_sink.h"

namespace rollout::server {
namespace {

std::string NewRunId(std::int64_t now_ms) {
  // Unique within a process by the counter, across restarts by the random start.
  static std::atomic<std::uint32_t> counter{std::random_device{}()};
  char buf[48];
  std::snprintf(buf, sizeof buf, "r_%013lld_%06x", static_cast<long long>(now_ms),
                static_cast<unsigned>(counter.fetch_add(1) & 0xffffffu));
  return buf;
}

// A core Status from a scenario factory -> a field error of the request document.
ServiceError FromBuildStatus(const core::Status& s) {
  std::string pointer;
  if (s.field() == "scenario") {
    pointer = "/scenario";
  } else if (s.field().empty()) {
    pointer = "/params";
  } else {
    pointer = api::ParamPointer(s.field());
  }
  return ServiceError::InvalidField(pointer, s.message());
}

// The row cap at submission (RunServiceOptions::max_run_rows): a run samples at k * output_dt
// for k = 0 .. floor(t_end / output_dt) (core/simulate.cc), so it stores that many + 1 rows at
// most. The pointer names the parameter that sets the spacing, else the one that sets the end.
ServiceResult<Done> CheckRowCap(const core::Scenario& scenario, const core::RunLayout& layout,
                                std::int64_t max_rows) {
  if (!(layout.output_dt > 0) || !(layout.t_end >= 0)) return Done{};
  const double rows = std::floor(layout.t_end / layout.output_dt + 1e-9) + 1;
  if (rows <= static_cast<double>(max_rows)) return Done{};
  std::string pointer = "/params";
  for (const char* name : {"output_dt", "duration", "t_f"}) {
    if (scenario.info.FindParam(name) != nullptr) {
      pointer = api::ParamPointer(name);
      break;
    }
  }
  char count[32];
  std::snprintf(count, sizeof count, "%.0f", rows);
  return ServiceError::InvalidField(
      pointer, "the run would store " + std::string(count) + " sample rows (t_end " +
                   api::FormatDouble(layout.t_end) + " s / output_dt " +
                   api::FormatDouble(layout.output_dt) + " s + 1), more than the per-run cap of " +
                   std::to_string(max_rows) + " rows; raise output_dt or shorten the run");
}

// The one speed rule of submits and live pace commands: (0, max_speed].
std::optional<ServiceError> SpeedProblem(double speed, double max_speed) {
  if (speed > 0 && speed <= max_speed) return std::nullopt;
  return ServiceError::InvalidField("/speed",
                                    "must be in (0, " + api::FormatDouble(max_speed) + "]");
}

// A disturbance checked against the run's settable states: its assignments, or the fields at fault.
ServiceResult<std::vector<std::pair<std::string, double>>> CheckDisturbance(
    const RunRecord& record, const std::map<std::string, double>& set) {
  const std::vector<std::string>& settable = record.layout.settable_states;
  std::vector<FieldError> errors;
  std::vector<std::pair<std::string, double>> assignments;
  for (const auto& [name, value] : set) {
    const std::string ptr = "/set/" + api::PointerToken(name);
    if (std::find(settable.begin(), settable.end(), name) == settable.end()) {
      std::string known;
      for (const auto& n : settable) known += (known.empty() ? "" : ", ") + n;
      errors.push_back({ptr, "not a settable state of " + record.scenario + " (settable: " +
                                 known + ")"});
    } else if (!std::isfinite(value)) {
      errors.push_back({ptr, "must be a finite number"});
    } else {
      assignments.emplace_back(name, value);
    }
  }
  if (!errors.empty()) return ServiceError::Invalid("invalid disturbance", std::move(errors));
  return assignments;
}

}  // namespace

core::Status RunServiceOptions::Validate() const {
  using core::Status;
  if (queue_capacity < 1 || queue_capacity > 1'000'000) {
    return Status::Invalid("queue_capacity", "must be in 1..1e6");
  }
  if (workers < 1 || workers > 64) return Status::Invalid("workers", "must be in 1..64");
  if (live_workers < 1 || live_workers > 64) {
    return Status::Invalid("live_workers", "must be in 1..64");
  }
  if (!(max_run_wall_s > 0 && max_run_wall_s <= 1e7)) {
    return Status::Invalid("max_run_wall_s", "must be in (0, 1e7]");
  }
  if (max_run_rows < 1) return Status::Invalid("max_run_rows", "must be >= 1");
  if (batch_rows < 1 || batch_rows > 1'000'000) {
    return Status::Invalid("batch_rows", "must be in 1..1e6");
  }
  if (stored_batch_rows < batch_rows || stored_batch_rows > 1'000'000) {
    return Status::Invalid("stored_batch_rows", "must be in batch_rows..1e6");
  }
  if (!(batch_wall_s > 0 && batch_wall_s <= 60)) {
    return Status::Invalid("batch_wall_s", "must be in (0, 60]");
  }
  if (!(live_publish_hz > 0 && live_publish_hz <= 1000)) {
    return Status::Invalid("live_publish_hz", "must be in (0, 1000]");
  }
  if (!(status_period_s > 0 && status_period_s <= 60)) {
    return Status::Invalid("status_period_s", "must be in (0, 60]");
  }
  if (!(max_speed > 0 && std::isfinite(max_speed))) {
    return Status::Invalid("max_speed", "must be > 0");
  }
  if (hub.subscriber_capacity < 1) {
    return Status::Invalid("hub.subscriber_capacity", "must be >= 1");
  }
  if (hub.history_rows < 1) return Status::Invalid("hub.history_rows", "must be >= 1");
  if (max_sample_values < 1) return Status::Invalid("max_sample_values", "must be >= 1");
  if (run_cache_entries < 1 || run_cache_entries > 1'000'000) {
    return Status::Invalid("run_cache_entries", "must be in 1..1e6");
  }
  if (!(claim_poll_s >= 0.001 && claim_poll_s <= 60)) {
    return Status::Invalid("claim_poll_s", "must be in [0.001, 60]");
  }
  return Status::Ok();
}

RunService::RunService(std::shared_ptr<RunStore> store, RunServiceOptions options)
    : metrics_(std::make_shared<RunMetrics>()),
      store_(std::make_shared<MeteredRunStore>(std::move(store), metrics_)),
      options_(options),
      hub_(std::make_unique<StreamHub>(store_, options_.hub)),
      run_json_(options_.run_cache_entries),
      queue_(options_.queue_capacity),
      live_queue_(options_.queue_capacity) {}

ServiceResult<std::unique_ptr<RunService>> RunService::Create(std::shared_ptr<RunStore> store,
                                                              RunServiceOptions options,
                                                              std::shared_ptr<RunClaims> claims) {
  if (!store) return ServiceError::Invalid("RunService needs a store");
  if (core::Status problem = options.Validate(); !problem.ok()) {
    return ServiceError::Invalid("run service options: " + problem.field() + " " +
                                 problem.message());
  }
  std::unique_ptr<RunService> service(new RunService(std::move(store), options));
  service->claims_ = std::move(claims);
  if (RunClaims* c = service->claims_.get()) {
    if (auto renewed = c->Renew(NowUnixMs()); !renewed.ok()) return renewed.error();
    auto swept = c->Sweep(NowUnixMs(), true);
    if (!swept.ok()) return swept.error();
    service->ApplySweep(*swept);
  } else {
    auto queued = service->store_->Recover(NowUnixMs());
    if (!queued.ok()) return queued.error();
    for (RunRecord& r : *queued) service->Requeue(std::move(r));
    if (!queued->empty()) {
      spdlog::info("re-queued {} run(s) found queued at start-up", queued->size());
    }
  }
  RunService* s = service.get();
  service->final_retry_ = std::thread([s] { s->FinalRetryLoop(); });
  if (s->claims_) service->heartbeat_ = std::thread([s] { s->HeartbeatLoop(); });
  auto start = [s](JobQueue<std::shared_ptr<ActiveRun>>& queue, std::atomic<int>& busy) {
    if (s->claims_) {
      s->workers_.emplace_back([s, &queue, &busy] { s->ClaimingWorkerLoop(queue, busy); });
    } else {
      s->workers_.emplace_back([s, &queue, &busy] { s->WorkerLoop(queue, busy); });
    }
  };
  for (int i = 0; i < options.workers; ++i) start(s->queue_, s->busy_batch_);
  for (int i = 0; i < options.live_workers; ++i) start(s->live_queue_, s->busy_live_);
  return service;
}

void RunService::Requeue(RunRecord r) {
  const QueueLane lane = r.study ? QueueLane::kBackground : QueueLane::kForeground;
  if (auto run = Adopt(std::move(r))) QueueFor(run->live()).PushUnbounded(run, lane);
}

std::shared_ptr<ActiveRun> RunService::Adopt(RunRecord r) {
  // Its parameters were resolved and validated when it was accepted; this build's registry may
  // still refuse them (a scenario renamed or a range narrowed since), and then the run fails.
  auto model = core::BuildScenario(r.scenario, r.params.values());
  std::optional<RunError> refused;
  if (!model.ok()) {
    refused = RunError{"invalid_params", model.status().field() + ": " + model.status().message()};
  } else if (core::Status s = model->Validate(); !s.ok()) {
    refused = RunError{"invalid_params", s.field() + ": " + s.message()};
  }
  if (claims_) EndRelayOf(r);  // it runs here now, from the start
  hub_->OpenRun(r);
  auto run = std::make_shared<ActiveRun>(r, refused ? core::SimulationModel{} : std::move(*model));
  if (refused) {
    Finalize(run, run->Mutate([&](RunRecord& rec) {
      rec.status = RunStatus::kFailed;
      rec.finished_ms = NowUnixMs();
      rec.error = std::move(refused);
    }));
    return nullptr;
  }
  {
    std::lock_guard lock(active_mutex_);
    active_[r.id] = run;
  }
  {
    std::lock_guard relay(relay_mutex_);
    relays_.erase(r.id);  // relayed while unclaimed: its channel is this replica's own now
  }
  // Claimed by a worker while Shutdown went through the active runs: told here instead.
  std::lock_guard lock(shutdown_mutex_);
  if (shut_down_) run->RequestShutdown();
  return run;
}

RunService::~RunService() { Shutdown(); }

void RunService::Shutdown() {
  {
    std::lock_guard lock(shutdown_mutex_);
    if (shut_down_) return;
    shut_down_ = true;
  }
  queue_.Close();
  live_queue_.Close();
  {
    std::lock_guard lock(active_mutex_);
    for (auto& [id, run] : active_) run->RequestShutdown();
  }
  for (std::thread& w : workers_) {
    if (w.joinable()) w.join();
  }
  workers_.clear();
  // The workers are done: every final record is stored or held. One last offer of the held ones;
  // what the store still refuses is marked interrupted by the next start-up.
  {
    std::lock_guard lock(retry_mutex_);
    retry_stop_ = true;
  }
  retry_wake_.notify_all();
  if (final_retry_.joinable()) final_retry_.join();
  if (heartbeat_.joinable()) heartbeat_.join();
  if (const std::size_t left = unstored_finals_.RetryAll(*store_); left > 0) {
    spdlog::error("{} final record(s) not stored at shutdown; the next start marks those runs "
                  "interrupted",
                  left);
  }
  // The runs this replica claimed and did not start are handed to the others now, not after
  // its lease runs out.
  if (claims_) {
    if (auto left = claims_->Leave(); !left.ok()) {
      spdlog::warn("replica {}: leaving: {} (its claims expire with its lease)",
                   claims_->replica(), left.error().message);
    }
  }
}

void RunService::FinalRetryLoop() {
  constexpr auto kFinalRetryPeriod = std::chrono::seconds(1);
  std::unique_lock lock(retry_mutex_);
  while (!retry_stop_) {
    retry_wake_.wait_for(lock, kFinalRetryPeriod, [&] { return retry_stop_; });
    if (retry_stop_ || unstored_finals_.size() == 0) continue;
    lock.unlock();
    {
      std::lock_guard finish(finish_mutex_);  // not between a Delete's check and its delete
      unstored_finals_.RetryAll(*store_);
    }
    lock.lock();
  }
}

std::size_t RunService::running() {
  std::lock_guard lock(active_mutex_);
  std::size_t n = 0;
  for (auto& [id, run] : active_) {
    if (run->state().status == RunStatus::kRunning) ++n;
  }
  return n;
}

ServiceResult<RunRecord> RunService::Submit(const SubmitRequest& request) {
  return Submit(request, RunOrigin{});
}

void RunService::SetFinishListener(std::function<void(const RunRecord&)> listener) {
  std::lock_guard lock(listener_mutex_);
  finish_listener_ = std::move(listener);
}

ServiceResult<RunRecord> RunService::Submit(const SubmitRequest& request,
                                            const RunOrigin& origin) {
  auto admitted = Admit(request, origin);
  if (!admitted.ok()) return admitted.error();
  std::vector<Admission> one;
  one.push_back(std::move(*admitted));
  return std::move(Enqueue(std::move(one), request.mode == RunMode::kLive,
                           origin.study ? QueueLane::kBackground : QueueLane::kForeground)
                       .front());
}

std::vector<ServiceResult<RunRecord>> RunService::SubmitMembers(
    const std::vector<std::pair<SubmitRequest, RunOrigin>>& members) {
  std::vector<ServiceResult<RunRecord>> results(members.size(), ServiceResult<RunRecord>(RunRecord{}));
  std::vector<Admission> admitted;
  std::vector<std::size_t> where;  // admitted[k] is members[where[k]]
  for (std::size_t i = 0; i < members.size(); ++i) {
    if (members[i].first.mode != RunMode::kBatch) {
      results[i] = ServiceError::InvalidField("/mode", "a study member is a batch run");
      continue;
    }
    auto one = Admit(members[i].first, members[i].second);
    if (!one.ok()) {
      results[i] = one.error();
      continue;
    }
    admitted.push_back(std::move(*one));
    where.push_back(i);
  }
  auto queued = Enqueue(std::move(admitted), false, QueueLane::kBackground);
  for (std::size_t k = 0; k < queued.size(); ++k) results[where[k]] = std::move(queued[k]);
  return results;
}

ServiceResult<RunService::Admission> RunService::Admit(const SubmitRequest& request,
                                                       const RunOrigin& origin) {
  {
    std::lock_guard lock(shutdown_mutex_);
    if (shut_down_) return ServiceError::Unavailable("the server is shutting down");
  }
  const core::Scenario* scenario = core::FindScenario(request.scenario);
  if (scenario == nullptr) {
    return ServiceError::InvalidField("/scenario", "unknown scenario '" + request.scenario + "'");
  }
  if (auto problem = SpeedProblem(request.speed, options_.max_speed)) return *problem;
  if (api::CodePointCount(request.label) > api::kMaxLabelLength) {
    return ServiceError::InvalidField("/label", "must be at most " +
                                                    std::to_string(api::kMaxLabelLength) +
                                                    " characters (Unicode code points)");
  }
  core::ParamSet resolved;
  auto model = core::BuildScenario(request.scenario, request.params, &resolved);
  if (!model.ok()) return FromBuildStatus(model.status());
  if (core::Status s = model->Validate(); !s.ok()) return FromBuildStatus(s);
  const core::RunLayout layout = model->Layout();
  if (auto capped = CheckRowCap(*scenario, layout, options_.max_run_rows); !capped.ok()) {
    return capped.error();
  }
  Admission a;
  RunRecord& r = a.record;
  r.created_ms = NowUnixMs();
  r.id = NewRunId(r.created_ms);
  r.scenario = scenario->info.id;
  r.system = scenario->info.system;
  r.params = std::move(resolved);
  // A scenario without a seed parameter keeps the request's seed as the run's (run_request.cc).
  r.seed = request.seed.value_or(model->seed);
  r.mode = request.mode;
  r.speed = request.speed;
  r.status = RunStatus::kQueued;
  r.label = request.label;
  r.study = origin.study;
  r.keep_rows = origin.keep_rows;
  r.layout = layout;
  a.model = std::move(*model);
  return a;
}

std::vector<ServiceResult<RunRecord>> RunService::Enqueue(std::vector<Admission> admitted,
                                                          bool live, QueueLane lane) {
  std::vector<ServiceResult<RunRecord>> results;
  // The bound (job_queue.h): refuse before anything is stored.
  JobQueue<std::shared_ptr<ActiveRun>>& queue = QueueFor(live);
  std::size_t reserved = 0;
  while (reserved < admitted.size() && queue.TryReserve()) ++reserved;
  std::vector<RunRecord> records;
  std::vector<std::shared_ptr<ActiveRun>> runs;
  // Replicas: study members are stored for any replica to claim (RunService::Create); this one
  // keeps nothing of them in memory, and its own workers claim them like the others'.
  const bool unclaimed = claims_ && lane == QueueLane::kBackground;
  for (std::size_t k = 0; k < reserved; ++k) {
    records.push_back(admitted[k].record);
    if (unclaimed) continue;
    if (claims_) records.back().owner = claims_->replica();
    // Visible to viewers and controls before it is visible in the store, so no request can see
    // a stored queued run that the runner does not know. The model built here is the one that
    // runs (Execute).
    runs.push_back(std::make_shared<ActiveRun>(records.back(), std::move(admitted[k].model)));
    hub_->OpenRun(records.back());
    std::lock_guard lock(active_mutex_);
    active_[records.back().id] = runs.back();
  }
  // One run alone is an Insert; many, one transaction; none (no room), no write.
  ServiceResult<Done> stored = Done{};
  if (records.size() == 1) {
    stored = store_->Insert(records.front());
  } else if (!records.empty()) {
    stored = store_->InsertMany(records);
  }
  if (!stored.ok() || unclaimed) {
    for (const RunRecord& r : records) {
      queue.Release();
      if (unclaimed) continue;
      {
        std::lock_guard lock(active_mutex_);
        active_.erase(r.id);
      }
      hub_->DiscardRun(r.id);
    }
  }
  for (std::size_t k = 0; k < records.size(); ++k) {
    if (!stored.ok()) {
      results.emplace_back(stored.error());
      continue;
    }
    hub_->PublishRunChanged(records[k]);
    if (!unclaimed) {
      runs[k]->Mutate([&](RunRecord& rec) { rec.seq = records[k].seq; });
      queue.Push(runs[k], lane);
    }
    results.emplace_back(std::move(records[k]));
  }
  if (unclaimed && stored.ok() && !records.empty()) {
    queue.Wake(static_cast<std::size_t>(live ? options_.live_workers : options_.workers));
  }
  for (std::size_t k = reserved; k < admitted.size(); ++k) {
    results.emplace_back(ServiceError::QueueFull(
        std::string("the ") + (live ? "live" : "batch") + " job queue is full (" +
        std::to_string(queue.capacity()) + " runs waiting); retry later"));
  }
  return results;
}

ServiceResult<RunRecord> RunService::Get(const std::string& id) {
  // The store is the truth (progress and counters are updated with every batch, the final
  // record is stored before anyone is told); only the live speed lives in memory until the end.
  auto stored = store_->Get(id);
  if (!stored.ok()) return stored;
  if (!IsFinished(stored->status)) {
    if (auto held = unstored_finals_.Find(id)) {
      held->seq = stored->seq;
      return *held;
    }
    if (auto run = FindActive(id)) stored->speed = run->state().speed;
    OverlayStart(*stored);
  }
  return stored;
}

ServiceResult<std::shared_ptr<const std::string>> RunService::GetJson(const std::string& id) {
  if (auto cached = run_json_.Find(id)) return cached;
  const std::uint64_t generation = run_json_.generation();
  auto run = Get(id);
  if (!run.ok()) return run.error();
  auto text = std::make_shared<const std::string>(DumpRunJson(*run));
  // Queued and running runs change with every batch: only terminal ones are kept.
  if (IsFinished(run->status)) run_json_.Insert(id, text, generation);
  return text;
}

ServiceResult<RunPage> RunService::List(const RunFilter& filter) {
  auto page = store_->List(filter);
  if (!page.ok()) return page;
  unstored_finals_.Overlay(*page);
  // (Not under a status filter: the page holds the runs the store found with those statuses.)
  if (filter.statuses.empty()) {
    for (RunRecord& run : page->runs) OverlayStart(run);
  }
  return page;
}

ServiceResult<SamplesPlan> RunService::PlanSamples(const std::string& id,
                                                  const SamplesQuery& query) {
  if (query.every < 1) return ServiceError::InvalidField("/every", "must be an integer >= 1");
  if (query.from && query.to && *query.from > *query.to) {
    return ServiceError::InvalidField("/from", "must be <= to");
  }
  auto run = store_->Get(id);
  if (!run.ok()) return run.error();
  SamplesPlan plan;
  plan.run = *run;
  plan.every = query.every;
  plan.from = query.from;
  plan.to = query.to;
  const std::vector<core::ChannelInfo>& all = run->layout.channels;
  if (query.channels.empty()) {
    plan.channels = all;
  } else {
    plan.columns.push_back(0);
    plan.channels.push_back(all.empty() ? core::ChannelInfo{"t", "s", "time"} : all[0]);
    std::vector<FieldError> errors;
    for (size_t q = 0; q < query.channels.size(); ++q) {
      const std::string& name = query.channels[q];
      // A repeated name would repeat its column: 990 copies of one name made a 20 000-row run
      // a 430 MB response. Refused rather than silently merged, so the columns a client gets
      // are always the ones it asked for, in its order.
      if (std::find(query.channels.begin(), query.channels.begin() + static_cast<long>(q),
                    name) != query.channels.begin() + static_cast<long>(q)) {
        errors.push_back({"/channels", "channel '" + name + "' is named more than once"});
        continue;
      }
      if (name == "t") continue;
      int col = -1;
      for (size_t i = 1; i < all.size(); ++i) {
        if (all[i].name == name) col = static_cast<int>(i);
      }
      if (col < 0) {
        std::string known;
        for (size_t i = 1; i < all.size(); ++i) known += (i > 1 ? ", " : "") + all[i].name;
        errors.push_back({"/channels", "unknown channel '" + name + "' (known: " + known + ")"});
        continue;
      }
      plan.columns.push_back(col);
      plan.channels.push_back(all[static_cast<size_t>(col)]);
    }
    if (!errors.empty()) {
      std::string detail = "invalid channels of run " + id + ": " + errors.front().message;
      return ServiceError::Invalid(std::move(detail), std::move(errors));
    }
  }
  // The rows as stored now; rows are append-only, so [0, n) stays what it is while we read.
  plan.begin_index = 0;
  plan.end_index = std::max<std::int64_t>(0, run->num_samples);
  if (query.from || query.to) {
    // t increases with the index (core/sink.h): the time range is an index range. t of row
    // k costs one small read; ~log2(n) of them.
    auto t_at = [&](std::int64_t k) -> ServiceResult<double> {
      SampleRange one;
      one.begin_index = k;
      one.end_index = k + 1;
      one.columns = {0};
      auto row = store_->ReadSamples(id, one);
      if (!row.ok()) return row.error();
      if (row->rows() != 1) {
        return ServiceError::Internal("store: row " + std::to_string(k) + " of run " + id +
                                      " is missing");
      }
      return row->values.front();
    };
    // First index in [lo, hi) whose t satisfies `after` (false...false true...true).
    auto partition = [&](std::int64_t lo, std::int64_t hi,
                         auto after) -> ServiceResult<std::int64_t> {
      while (lo < hi) {
        const std::int64_t mid = lo + (hi - lo) / 2;
        auto t = t_at(mid);
        if (!t.ok()) return t.error();
        if (after(*t)) hi = mid; else lo = mid + 1;
      }
      return lo;
    };
    if (query.from) {
      auto lo = partition(plan.begin_index, plan.end_index,
                          [&](double t) { return t >= *query.from; });
      if (!lo.ok()) return lo.error();
      plan.begin_index = *lo;
    }
    if (query.to) {
      auto hi = partition(plan.begin_index, plan.end_index,
                          [&](double t) { return t > *query.to; });
      if (!hi.ok()) return hi.error();
      plan.end_index = *hi;
    }
  }
  // Selected: the multiples of `every` in [begin, end).
  const std::int64_t b = plan.begin_index;
  const std::int64_t e = plan.end_index;
  // (every may be near 2^63: the step up to the next multiple is compared, never added blindly.)
  const std::int64_t step = b % plan.every == 0 ? 0 : plan.every - b % plan.every;
  if (e > b && step < e - b) {
    plan.first_index = b + step;
    plan.rows = (e - 1 - plan.first_index) / plan.every + 1;
  } else {
    plan.first_index = b;
    plan.rows = 0;
  }
  // THE VALUE CAP, before a row is read.
  const std::int64_t width = std::max(1, plan.width());
  if (plan.rows > options_.max_sample_values / width) {
    return ServiceError::InvalidField(
        "/every", "the selection exceeds " + std::to_string(options_.max_sample_values) +
                      " values (" + std::to_string(plan.rows) + " rows x " +
                      std::to_string(width) + " columns); decimate with every= or narrow "
                      "from=/to=");
  }
  return plan;
}

SamplePager RunService::OpenSamples(SamplesPlan plan, std::int64_t page_values) {
  return SamplePager(store_, std::move(plan), page_values);
}

ServiceResult<SampleTable> RunService::Samples(const std::string& id, const SamplesQuery& query) {
  auto plan = PlanSamples(id, query);
  if (!plan.ok()) return plan.error();
  SampleTable table;
  table.run = plan->run;
  table.channels = plan->channels;
  table.rows.width = plan->width();
  SamplePager pager = OpenSamples(std::move(*plan));
  SampleRows page;
  for (;;) {
    auto more = pager.Next(page);
    if (!more.ok()) return more.error();
    if (!*more) break;
    table.rows.indices.insert(table.rows.indices.end(), page.indices.begin(), page.indices.end());
    table.rows.values.insert(table.rows.values.end(), page.values.begin(), page.values.end());
  }
  return table;
}

ServiceResult<std::vector<core::Event>> RunService::Events(const std::string& id) {
  return store_->ReadEvents(id, 0, std::numeric_limits<std::int64_t>::max());
}

std::shared_ptr<ActiveRun> RunService::FindActive(const std::string& id) {
  std::lock_guard lock(active_mutex_);
  auto it = active_.find(id);
  return it == active_.end() ? nullptr : it->second;
}

ServiceResult<RunRecord> RunService::Cancel(const std::string& id) {
  std::shared_ptr<ActiveRun> run;
  {
    // Finalize stores the final record and forgets the active run under finish_mutex_: looking
    // the run up under it means a run whose final status is already stored is never "active"
    // here (cancelling a just-finished run is a 409, not a silent no-op).
    std::lock_guard finish(finish_mutex_);
    run = FindActive(id);
  }
  if (!run) {
    auto stored = store_->Get(id);
    if (!stored.ok()) return stored.error();
    if (claims_ && !IsFinished(stored->status)) {
      if (stored->owner.empty()) return CancelUnclaimed(*stored);
      if (auto passed = PassToOwner(id, CancelCommand{})) {
        if (!passed->ok()) return passed->error();
        return *stored;  // as at the request; it turns cancelled on its owner within a step
      }
    }
    return ServiceError::Conflict("run " + id + " is already " + ToString(stored->status));
  }
  // Still waiting in the queue: take it out and finish it here.
  if (QueueFor(run->live()).RemoveIf(
          [&](const std::shared_ptr<ActiveRun>& r) { return r.get() == run.get(); })) {
    RunRecord final_record = run->Mutate([](RunRecord& r) {
      r.status = RunStatus::kCancelled;
      r.finished_ms = NowUnixMs();
      r.error = RunError{"cancelled", "cancelled before it started"};
    });
    Finalize(run, final_record);
    return final_record;
  }
  run->RequestCancel();  // a worker has it (running or about to start)
  return run->record();
}

ServiceResult<Done> RunService::Delete(const std::string& id) {
  // Decided on the stored status: once the final record is stored the worker writes nothing
  // more for this run, even if it has not yet let go of it.
  std::lock_guard finish(finish_mutex_);
  auto stored = store_->Get(id);
  if (!stored.ok()) return stored.error();
  if (!IsFinished(stored->status)) {
    if (unstored_finals_.Find(id)) {
      return ServiceError::Unavailable("run " + id +
                                       " has ended but its final record is not stored yet (the "
                                       "store refuses writes); retry later");
    }
    return ServiceError::Conflict("run " + id + " is " + ToString(stored->status) +
                                  "; cancel it first");
  }
  auto deleted = store_->Delete(id);
  // Even a failed delete may have changed the row (the store reports, it does not promise).
  run_json_.Invalidate(id);
  if (!deleted.ok()) return deleted.error();
  hub_->PublishRunDeleted(id);
  return Done{};
}

ServiceResult<std::shared_ptr<ActiveRun>> RunService::FindLive(const std::string& id) {
  std::shared_ptr<ActiveRun> run = FindActive(id);
  if (!run) {
    auto stored = store_->Get(id);
    if (!stored.ok()) return stored.error();
    if (claims_ && !IsFinished(stored->status) && !stored->owner.empty()) {
      return ServiceError::Conflict("run " + id + " is " + ToString(stored->status) +
                                    " on replica " + stored->owner +
                                    "; send live controls through that replica");
    }
    return ServiceError::Conflict("run " + id + " is " + ToString(stored->status) +
                                  "; live controls need a queued or running live run");
  }
  if (!run->live()) {
    return ServiceError::Conflict("run " + id +
                                  " is a batch run; live controls need mode \"live\"");
  }
  return run;
}

ServiceResult<LiveState> RunService::Pace(const std::string& id, double speed) {
  if (auto problem = SpeedProblem(speed, options_.max_speed)) return *problem;
  if (auto passed = PassToOwner(id, PaceCommand{speed})) return *passed;
  return ApplyAndAnnounce(id, [speed](ActiveRun& run) { run.SetSpeed(speed); });
}

ServiceResult<LiveState> RunService::Pause(const std::string& id) {
  if (auto passed = PassToOwner(id, PauseCommand{true})) return *passed;
  return ApplyAndAnnounce(id, [](ActiveRun& run) { run.SetPaused(true); });
}

ServiceResult<LiveState> RunService::Resume(const std::string& id) {
  if (auto passed = PassToOwner(id, PauseCommand{false})) return *passed;
  return ApplyAndAnnounce(id, [](ActiveRun& run) { run.SetPaused(false); });
}

ServiceResult<LiveState> RunService::ApplyAndAnnounce(
    const std::string& id, const std::function<void(ActiveRun&)>& change) {
  auto run = FindLive(id);
  if (!run.ok()) return run.error();
  change(**run);
  LiveState s = (*run)->state();
  hub_->PublishStatus(id, s);
  return s;
}

ServiceResult<LiveState> RunService::Disturb(const std::string& id,
                                             const std::map<std::string, double>& set) {
  // Checked here against the stored layout before it is passed to another replica.
  if (claims_ && !FindActive(id)) {
    auto stored = store_->Get(id);
    if (stored.ok() && stored->mode == RunMode::kLive && !IsFinished(stored->status)) {
      if (set.empty()) return ServiceError::InvalidField("/set", "must name at least one state");
      auto checked = CheckDisturbance(*stored, set);
      if (!checked.ok()) return checked.error();
      if (auto passed = PassToOwner(id, DisturbCommand{set})) return *passed;
    }
  }
  auto run = FindLive(id);
  if (!run.ok()) return run.error();
  if (set.empty()) return ServiceError::InvalidField("/set", "must name at least one state");
  auto assignments = CheckDisturbance((*run)->record(), set);
  if (!assignments.ok()) return assignments.error();
  (*run)->AddResets(*assignments);
  return (*run)->state();
}



ServiceResult<LiveState> RunService::Control(const std::string& id, const LiveCommand& command) {
  if (const auto* pace = std::get_if<PaceCommand>(&command)) return Pace(id, pace->speed);
  if (const auto* pause = std::get_if<PauseCommand>(&command)) {
    return pause->paused ? Pause(id) : Resume(id);
  }
  if (const auto* disturb = std::get_if<DisturbCommand>(&command)) return Disturb(id, disturb->set);
  if (auto passed = PassToOwner(id, CancelCommand{})) return *passed;
  auto run = FindLive(id);
  if (!run.ok()) return run.error();
  auto cancelled = Cancel(id);
  if (!cancelled.ok()) return cancelled.error();
  return (*run)->state();
}

ServiceResult<std::shared_ptr<Subscription>> RunService::SubscribeRun(const std::string& id) {
  if (claims_ && !FindActive(id)) return SubscribeRelayed(id);
  return hub_->SubscribeRun(id);
}

ServiceResult<std::shared_ptr<Subscription>> RunService::SubscribeLifecycle() {
  return hub_->SubscribeLifecycle();
}

void RunService::WorkerLoop(JobQueue<std::shared_ptr<ActiveRun>>& queue, std::atomic<int>& busy) {
  while (auto run = queue.Pop()) {
    metrics_->RunClaimed();
    ++busy;
    Execute(*run);
    --busy;
  }
}

void RunService::Finalize(const std::shared_ptr<ActiveRun>& run, RunRecord final_record) {
  EndRun(run, final_record, nullptr);
}

bool RunService::EndRun(const std::shared_ptr<ActiveRun>& run, const RunRecord& final_record,
                        RunSink* last) {
  (void)run;
  {
    std::lock_guard finish(finish_mutex_);
    // Invalidated before the final write, not after: no text of an unfinished run is ever cached,
    // and a reader that sees the stored final status (its generation taken after this bump) must be
    // able to cache it. Invalidating after the write refused the first reader's text at random.
    run_json_.Invalidate(final_record.id);
    if (last != nullptr) {
      // Rolled back as a whole when refused: the caller stores the two apart.
      if (!store_->Finish(*last->PendingBatch(), final_record).ok()) return false;
      last->BatchStored();
    } else if (auto stored = store_->Update(final_record); !stored.ok()) {
      if (stored.error().kind == ServiceError::Kind::kConflict) {
        // Replicas: the run is another replica's now (this one's lease ran out); its end there
        // is the one that counts, and no retry would be taken.
        spdlog::error("run {}: final status not stored: {}", final_record.id,
                      stored.error().message);
      } else {
        // Held and served from memory, and retried until the store takes it (unstored_finals.h).
        spdlog::error("run {}: final status not stored, held for retry: {}", final_record.id,
                      stored.error().message);
        unstored_finals_.Hold(final_record);
      }
    }
    metrics_->RunFinished(final_record.status, final_record.t);
    hub_->CloseRun(final_record);
    std::lock_guard lock(active_mutex_);
    active_.erase(final_record.id);
  }
  // After finish_mutex_ is released: the listener may call back into this service.
  std::lock_guard listener(listener_mutex_);
  if (finish_listener_) finish_listener_(final_record);
  return true;
}

void RunService::Conclude(const std::shared_ptr<ActiveRun>& run, RunSink& sink,
                          RunEndFacts facts) {
  if (const SampleBatch* last = sink.PendingBatch()) {
    RunRecord final_record = FinalRecord(*run, sink, facts);
    final_record.num_samples += last->rows();
    final_record.num_events += static_cast<std::int64_t>(last->events.size());
    if (EndRun(run, final_record, &sink)) return;
    // Refused as one: the batch alone, as any batch (a refusal marks the store failed, and the
    // run then ends failed), then the final record alone, with Update's reserve and retries.
    sink.Flush();
    if (run->store_failed()) facts.store_error = run->store_error().message;
  }
  Finalize(run, FinalRecord(*run, sink, facts));
}

void RunService::OverlayStart(RunRecord& stored) {
  if (stored.status != RunStatus::kQueued) return;
  const std::shared_ptr<ActiveRun> run = FindActive(stored.id);
  if (!run || run->state().status != RunStatus::kRunning) return;
  stored.status = RunStatus::kRunning;
  stored.started_ms = run->record().started_ms;
}

void RunService::Execute(const std::shared_ptr<ActiveRun>& run) {
  if (run->shutting_down()) return;  // stays queued in the store for the next start
  if (run->cancelled()) {
    Finalize(run, run->Mutate([](RunRecord& r) {
      r.status = RunStatus::kCancelled;
      r.finished_ms = NowUnixMs();
      r.error = RunError{"cancelled", "cancelled before it started"};
    }));
    return;
  }
  RunSink sink(*store_, *hub_, *run, options_);
  if (!MarkRunning(run, sink)) return;
  Conclude(run, sink, Simulate(*run, sink));
}

bool RunService::MarkRunning(const std::shared_ptr<ActiveRun>& run, RunSink& sink) {
  RunRecord running = run->Mutate([](RunRecord& r) {
    r.status = RunStatus::kRunning;
    r.started_ms = NowUnixMs();
  });
  if (!run->live()) {
    sink.StartWithFirstBatch(running.started_ms);
  } else if (auto s = store_->Update(running); !s.ok()) {
    Finalize(run, run->Mutate([&](RunRecord& r) {
      r.status = RunStatus::kFailed;
      r.finished_ms = NowUnixMs();
      r.error = RunError{"store", s.error().message};
    }));
    return false;
  }
  hub_->PublishRunChanged(running);
  hub_->PublishStatus(running.id, run->state());
  run->StartWallClock(options_.max_run_wall_s);
  return true;
}

RunEndFacts RunService::Simulate(ActiveRun& run, RunSink& sink) {
  RunEndFacts facts;
  try {
    facts.sim = core::Simulate(run.model(), sink, &run);
  } catch (const std::exception& e) {
    facts.exception = e.what();
  } catch (...) {
    facts.exception = "unknown exception";
  }
  if (facts.exception && !sink.finished()) sink.OnFinish(facts.sim, {});
  if (run.store_failed()) facts.store_error = run.store_error().message;
  if (run.limit_reached()) facts.limit = run.limit_message();
  facts.cancelled = run.cancelled();
  facts.shutting_down = run.shutting_down();
  return facts;
}

RunRecord RunService::FinalRecord(ActiveRun& run, const RunSink& sink, const RunEndFacts& facts) {
  const RunEnd end = ClassifyRunEnd(facts);
  const double t_end = run.model().t_end;
  RunRecord final_record = run.Mutate([&](RunRecord& r) {
    r.finished_ms = NowUnixMs();
    r.t = sink.t();
    r.progress = t_end > 0 ? std::clamp(sink.t() / t_end, 0.0, 1.0) : 0.0;
    r.summary = sink.summary();
    r.end = facts.sim;
    r.status = end.status;
    r.error = end.error;
  });
  // The counters are the store's (AppendBatch owns them). The record holds them as of the last
  // batch the store took (RunSink sets them after each), so the store is read again only when a
  // batch failed, and with it whatever that batch may have left.
  if (run.store_failed()) {
    if (auto stored = store_->Get(final_record.id); stored.ok()) {
      final_record.num_samples = stored->num_samples;
      final_record.num_events = stored->num_events;
    }
  }
  return final_record;
}

}  // namespace rollout::server
