#include "server/studies/study_service.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <random>
#include <utility>

#include <spdlog/spdlog.h>

#include "rollout/api/codec.h"
#include "rollout/api/study_members.h"
#include "rollout/core/scenario.h"

namespace rollout::server {
namespace {

using api::Json;

std::string NewStudyId(std::int64_t now_ms) {
  static std::atomic<std::uint32_t> counter{std::random_device{}()};
  char buf[48];
  std::snprintf(buf, sizeof buf, "s_%013lld_%06x", static_cast<long long>(now_ms),
                static_cast<unsigned>(counter.fetch_add(1) & 0xffffffu));
  return buf;
}

Message MakeMessage(const Json& j) {
  return std::make_shared<const std::string>(j.dump(-1, ' ', false, Json::error_handler_t::replace));
}

// Rows a member may store: keep = summary none, decimated kDecimatedRows, full no bound.
std::int64_t KeepRows(api::StudyKeep keep) {
  switch (keep) {
    case api::StudyKeep::kSummary: return 0;
    case api::StudyKeep::kDecimated: return api::kDecimatedRows;
    case api::StudyKeep::kFull: return -1;
  }
  return -1;
}

// A member row's status is final: succeeded, failed or cancelled (an interrupted run is run
// again, so it is not).
bool IsFinalMemberStatus(const std::string& s) {
  return s == "succeeded" || s == "failed" || s == "cancelled";
}

bool IsFinalMemberStatus(RunStatus s) {
  return s == RunStatus::kSucceeded || s == RunStatus::kFailed || s == RunStatus::kCancelled;
}

api::Json SummaryJson(const std::optional<core::Summary>& summary) {
  return summary ? api::ToJson(*summary) : api::Json();
}

}  // namespace

struct StudyService::ActiveStudy {
  StudyRecord record;
  api::StudySpec spec;
  const core::ScenarioInfo* info = nullptr;
  std::vector<api::VariedColumn> varied;
  std::vector<api::StudyMemberRow> rows;  // index = member
  std::deque<std::int64_t> pending;       // members still to submit, in order
  std::map<std::string, std::int64_t> counts;  // finished members by status
  int in_flight = 0;                      // submitted, not finished (queued or running there)
  std::int64_t finished = 0;
  bool cancelled = false;
  bool done = false;
  std::int64_t refused = 0;  // members the scenario's own checks refused (logged once)
  std::vector<std::shared_ptr<Subscription>> subscribers;

  void Push(const Message& m) {
    subscribers.erase(std::remove_if(subscribers.begin(), subscribers.end(),
                                     [&](const std::shared_ptr<Subscription>& s) {
                                       return !s->Push(m);
                                     }),
                      subscribers.end());
  }
};

StudyService::StudyService(RunService& runs, std::unique_ptr<StudyStore> store,
                           StudyServiceOptions options)
    : runs_(runs), store_(std::move(store)), options_(options) {
  options_.submit_group = std::max(1, options_.submit_group);
  if (options_.max_in_flight <= 0) {
    options_.max_in_flight = runs_.options().workers + 2 * options_.submit_group;
  }
}

StudyService::~StudyService() { Shutdown(); }

void StudyService::Shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
  }
  wake_.notify_all();
  if (scheduler_.joinable()) scheduler_.join();
  if (ticker_.joinable()) ticker_.join();
  runs_.SetFinishListener(nullptr);
}

ServiceResult<std::shared_ptr<StudyService::ActiveStudy>> StudyService::MakeState(
    const StudyRecord& record) {
  auto st = std::make_shared<ActiveStudy>();
  st->record = record;
  std::vector<api::FieldError> errors;
  api::StudyLimits limits;
  limits.max_members = std::max(options_.max_members, record.members);
  const Json document = Json::parse(record.spec_text, nullptr, false);
  auto spec = api::ParseStudySpec(document, errors, limits);
  if (!spec) {
    return ServiceError::Internal("study " + record.id + ": stored spec no longer valid: " +
                                  (errors.empty() ? "" : errors.front().pointer + " " +
                                                             errors.front().message));
  }
  st->spec = std::move(*spec);
  st->info = &core::FindScenario(st->spec.scenario)->info;
  st->varied = api::VariedColumns(st->spec, *st->info);
  st->rows.resize(static_cast<size_t>(record.members));
  for (std::int64_t i = 0; i < record.members; ++i) {
    auto& row = st->rows[static_cast<size_t>(i)];
    row.member = i;
    row.status = "queued";
    row.varied = api::VariedValues(st->varied, api::ExpandMember(st->spec, *st->info, i));
  }
  return st;
}

ServiceResult<std::unique_ptr<StudyService>> StudyService::Create(RunService& runs,
                                                                  std::unique_ptr<StudyStore> store,
                                                                  StudyServiceOptions options) {
  if (!store) return ServiceError::Invalid("StudyService needs a store");
  std::unique_ptr<StudyService> s(new StudyService(runs, std::move(store), options));
  StudyService* self = s.get();
  // Recovery under the lock: a member that finishes meanwhile waits in OnRunFinished and is
  // then applied to the loaded state (or found already finished there and ignored).
  // Members finishing during recovery wait in finished_queue_ and are applied afterwards (a
  // member recovery already found finished is ignored then).
  runs.SetFinishListener([self](const RunRecord& r) { self->OnRunFinished(r); });
  std::unique_lock lock(s->mutex_);
  auto unfinished = s->store_->Unfinished();
  if (!unfinished.ok()) return unfinished.error();
  for (const StudyRecord& rec : *unfinished) {
    if (auto resumed = s->ResumeLocked(rec); !resumed.ok()) return resumed.error();
  }
  lock.unlock();
  s->scheduler_ = std::thread([self] { self->SchedulerLoop(); });
  s->ticker_ = std::thread([self] { self->TickerLoop(); });
  return s;
}

ServiceResult<Done> StudyService::ResumeLocked(const StudyRecord& rec) {
  auto made = MakeState(rec);
  if (!made.ok()) {
    spdlog::error("{}", made.error().message);
    return Done{};
  }
  auto st = *made;
  auto members = store_->Members(rec.id);
  if (!members.ok()) return members.error();
  std::vector<bool> has_run(static_cast<size_t>(rec.members), false);
  for (const StudyMemberRun& m : *members) {
    if (m.member < 0 || m.member >= rec.members) continue;
    auto& row = st->rows[static_cast<size_t>(m.member)];
    if (m.status == RunStatus::kInterrupted) {
      // Running at the crash: its partial data goes, the member runs again.
      if (auto d = runs_.Delete(m.run_id); !d.ok()) {
        spdlog::warn("study {}: interrupted member run {} not deleted: {}", rec.id, m.run_id,
                     d.error().message);
        continue;
      }
      continue;
    }
    has_run[static_cast<size_t>(m.member)] = true;
    row.run_id = m.run_id;
    if (IsFinalMemberStatus(m.status)) {
      row.status = ToString(m.status);
      row.summary = SummaryJson(m.summary);
      ++st->finished;
      ++st->counts[row.status];
    } else {
      row.status = "running";  // re-queued by RunService's recovery
      ++st->in_flight;
      ++in_flight_;
    }
  }
  for (std::int64_t i = 0; i < rec.members; ++i) {
    if (!has_run[static_cast<size_t>(i)]) st->pending.push_back(i);
  }
  active_[rec.id] = st;
  if (!st->pending.empty()) round_robin_.push_back(rec.id);
  spdlog::info("study {}: resumed with {} of {} members finished, {} to run", rec.id,
               st->finished, rec.members, st->pending.size() + static_cast<size_t>(st->in_flight));
  if (st->finished == rec.members) FinishStudyLocked(*st);
  return Done{};
}

Json StudyService::CountsJsonLocked(const ActiveStudy& st) const {
  Json c = {{"queued", 0}, {"running", 0}, {"succeeded", 0},
            {"failed", 0}, {"cancelled", 0}, {"interrupted", 0}};
  for (const auto& [k, v] : st.counts) c[k] = v;
  c["running"] = st.in_flight;
  c["queued"] = st.record.members - st.finished - st.in_flight;
  return c;
}

Json StudyService::StudyJsonLocked(const ActiveStudy& st) const {
  Json varied = Json::array();
  for (const auto& v : st.varied) varied.push_back({{"name", v.name}, {"unit", v.unit}});
  const Json spec = api::ToJson(st.spec);
  return {{"id", st.record.id},
          {"label", st.record.label},
          {"scenario", st.record.scenario},
          {"params", spec["params"]},
          {"vary", spec["vary"]},
          {"seeds", st.spec.seeds},
          {"seed", st.spec.seed},
          {"keep", api::ToString(st.spec.keep)},
          {"status", ToString(st.record.status)},
          {"created_at", FormatIsoUtc(st.record.created_ms)},
          {"finished_at", st.record.finished_ms > 0 ? Json(FormatIsoUtc(st.record.finished_ms))
                                                    : Json()},
          {"members", st.record.members},
          {"counts", CountsJsonLocked(st)},
          {"progress", st.record.members > 0 ? static_cast<double>(st.finished) /
                                                   static_cast<double>(st.record.members)
                                             : 1.0},
          {"varied", varied},
          {"summary", api::SummaryStatistics(st.record.scenario, st.rows)}};
}

void StudyService::Announce(const Json& study_json) {
  runs_.hub().PublishLifecycle(MakeMessage({{"type", "study"}, {"study", study_json}}));
}

ServiceResult<Json> StudyService::Submit(const api::StudySpec& spec) {
  StudyRecord rec;
  rec.created_ms = NowUnixMs();
  rec.id = NewStudyId(rec.created_ms);
  rec.scenario = spec.scenario;
  rec.label = spec.label;
  rec.spec_text = api::ToJson(spec).dump(-1, ' ', false, Json::error_handler_t::replace);
  rec.status = StudyStatus::kQueued;
  rec.members = spec.members();
  auto made = MakeState(rec);
  if (!made.ok()) return made.error();
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return ServiceError::Unavailable("the server is shutting down");
  }
  if (auto stored = store_->Insert(rec); !stored.ok()) return stored.error();
  auto st = *made;
  st->record.seq = rec.seq;
  for (std::int64_t i = 0; i < rec.members; ++i) st->pending.push_back(i);
  Json out;
  {
    std::lock_guard lock(mutex_);
    active_[rec.id] = st;
    round_robin_.push_back(rec.id);
    out = StudyJsonLocked(*st);
  }
  Announce(out);
  wake_.notify_all();
  return out;
}

bool StudyService::SubmitGroupLocked(std::unique_lock<std::mutex>& lock, int room) {
  (void)lock;
  const std::string id = round_robin_.front();
  round_robin_.pop_front();
  auto it = active_.find(id);
  if (it == active_.end() || it->second->pending.empty()) return true;
  const std::shared_ptr<ActiveStudy> keep = it->second;  // FinishStudyLocked may forget it
  ActiveStudy& st = *keep;
  if (st.record.status == StudyStatus::kQueued) {
    st.record.status = StudyStatus::kRunning;
    if (auto up = store_->UpdateStatus(id, StudyStatus::kRunning, 0); !up.ok()) {
      spdlog::warn("study {}: status not stored: {}", id, up.error().message);
    }
    Announce(StudyJsonLocked(st));
  }
  std::vector<std::int64_t> group;
  std::vector<std::pair<SubmitRequest, RunOrigin>> requests;
  while (static_cast<int>(group.size()) < room && !st.pending.empty()) {
    const std::int64_t member = st.pending.front();
    st.pending.pop_front();
    const api::StudyMember m = api::ExpandMember(st.spec, *st.info, member);
    SubmitRequest request;
    request.scenario = st.spec.scenario;
    request.params = m.params;
    request.mode = RunMode::kBatch;
    request.seed = m.seed;
    request.label = st.spec.label;
    group.push_back(member);
    requests.emplace_back(std::move(request),
                          RunOrigin{StudyMembership{id, member}, KeepRows(st.spec.keep)});
  }
  if (!st.pending.empty()) round_robin_.push_back(id);
  st.in_flight += static_cast<int>(group.size());
  in_flight_ += static_cast<int>(group.size());
  // Under the lock: no member can finish (OnRunFinished waits for it) before its row says it
  // was submitted.
  const auto runs = runs_.SubmitMembers(requests);
  std::vector<std::int64_t> wait;  // members that found no room: they go first next time
  for (std::size_t k = 0; k < group.size(); ++k) {
    const std::int64_t member = group[k];
    auto& row = st.rows[static_cast<size_t>(member)];
    if (runs[k].ok()) {
      row.run_id = runs[k]->id;
      row.status = "running";
      continue;
    }
    --st.in_flight;
    --in_flight_;
    const ServiceError& error = runs[k].error();
    if (error.kind == ServiceError::Kind::kQueueFull ||
        error.kind == ServiceError::Kind::kUnavailable) {
      // The queue is full of other runs, or the store is busy: this member waits its turn.
      wait.push_back(member);
      continue;
    }
    // A member the scenario's own checks refuse (cross-field bounds): failed, the study goes on.
    // Logged for the first refused member only: a study may have 100 000 of them.
    if (st.refused++ == 0) {
      spdlog::info("study {}: member {} refused (later refusals not logged): {}", id, member,
                   error.message);
    }
    row.status = "failed";
    ++st.counts["failed"];
    ++st.finished;
    st.Push(MakeMessage({{"type", "member"}, {"member", member}, {"run_id", ""},
                         {"status", "failed"}, {"varied", row.varied}, {"summary", nullptr},
                         {"error", error.message}}));
  }
  if (!wait.empty()) {
    if (st.pending.empty()) round_robin_.push_front(id);
    st.pending.insert(st.pending.begin(), wait.begin(), wait.end());
  }
  if (st.finished == st.record.members) FinishStudyLocked(st);
  return wait.empty();
}

void StudyService::SchedulerLoop() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    DrainFinishedLocked();
    // Members go in groups (one store transaction each) once a whole group has room.
    const int room = options_.max_in_flight - in_flight_;
    if (room >= std::min(options_.submit_group, options_.max_in_flight) && !round_robin_.empty()) {
      if (!SubmitGroupLocked(lock, std::min(room, options_.submit_group))) {
        wake_.wait_for(lock, std::chrono::milliseconds(5));
      }
      continue;
    }
    // A finish handed over between the drain and this wait is picked up at the latest after
    // the timeout (its notify can come before the wait: finished_mutex_ is not mutex_).
    wake_.wait_for(lock, std::chrono::milliseconds(active_.empty() ? 1000 : 2));
  }
}

void StudyService::AdoptAndReconcileLocked() {
  // Studies left without an owner (their replica's lease ran out) are claimed by Unfinished.
  if (auto unfinished = store_->Unfinished(); unfinished.ok()) {
    for (const StudyRecord& rec : *unfinished) {
      if (active_.count(rec.id) || finished_.count(rec.id)) continue;
      spdlog::info("study {}: adopted from a replica that is gone", rec.id);
      if (auto resumed = ResumeLocked(rec); !resumed.ok()) {
        spdlog::warn("study {}: not adopted: {}", rec.id, resumed.error().message);
      }
    }
  }
  // A member's end whose notice this replica missed is read from the store. Over a list taken
  // first: applying the last end finishes the study, which moves it out of active_.
  std::vector<std::pair<std::string, std::shared_ptr<ActiveStudy>>> waiting;
  for (const auto& [id, st] : active_) {
    if (!st->done && st->in_flight != 0) waiting.emplace_back(id, st);
  }
  for (const auto& [id, st] : waiting) {
    auto members = store_->Members(id);
    if (!members.ok()) continue;
    for (const StudyMemberRun& m : *members) {
      if (st->done) break;
      if (IsFinalMemberStatus(m.status)) {
        ApplyFinishedLocked({id, m.run_id, m.status, m.member, SummaryJson(m.summary)});
      }
    }
  }
}

void StudyService::TickerLoop() {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.progress_period_s));
  auto next = std::chrono::steady_clock::now() + period;
  // Replicas: how often orphaned studies are looked for and members' ends read back.
  constexpr auto kAdoptionPeriod = std::chrono::seconds(2);
  auto next_adoption = std::chrono::steady_clock::now() + kAdoptionPeriod;
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    wake_.wait_until(lock, next, [&] { return stopping_; });
    if (stopping_) break;
    next += period;
    if (next < std::chrono::steady_clock::now()) next = std::chrono::steady_clock::now() + period;
    if (runs_.claims() != nullptr && std::chrono::steady_clock::now() >= next_adoption) {
      next_adoption = std::chrono::steady_clock::now() + kAdoptionPeriod;
      AdoptAndReconcileLocked();
    }
    for (auto& [id, st] : active_) {
      if (st->subscribers.empty() || st->done) continue;
      st->Push(MakeMessage({{"type", "progress"},
                            {"counts", CountsJsonLocked(*st)},
                            {"progress", static_cast<double>(st->finished) /
                                             static_cast<double>(std::max<std::int64_t>(st->record.members, 1))}}));
    }
  }
}

void StudyService::OnRunFinished(const RunRecord& run) {
  if (!run.study) return;
  {
    std::lock_guard q(finished_mutex_);
    finished_queue_.push_back(
        {run.study->study, run.id, run.status, run.study->member, SummaryJson(run.summary)});
  }
  wake_.notify_all();
}

void StudyService::DrainFinishedLocked() {
  std::vector<FinishedMember> batch;
  {
    std::lock_guard q(finished_mutex_);
    batch.swap(finished_queue_);
  }
  for (const auto& f : batch) ApplyFinishedLocked(f);
}

void StudyService::ApplyFinishedLocked(const FinishedMember& f) {
  if (stopping_) return;  // shutdown: the stopped members are run again at the next start
  auto it = active_.find(f.study);
  if (it == active_.end()) return;
  ActiveStudy& st = *it->second;
  if (f.member < 0 || f.member >= st.record.members) return;
  auto& row = st.rows[static_cast<size_t>(f.member)];
  if (IsFinalMemberStatus(row.status) || row.run_id != f.run_id) return;
  if (f.status == RunStatus::kInterrupted) return;  // at shutdown; recovery runs it again
  row.status = ToString(f.status);
  row.summary = f.summary;
  ++st.counts[row.status];
  ++st.finished;
  --st.in_flight;
  --in_flight_;
  st.Push(MakeMessage({{"type", "member"}, {"member", f.member}, {"run_id", f.run_id},
                       {"status", row.status}, {"varied", row.varied}, {"summary", row.summary}}));
  if (st.finished == st.record.members) FinishStudyLocked(st);
}

void StudyService::FinishStudyLocked(ActiveStudy& st) {
  if (st.done) return;
  st.done = true;
  const std::int64_t ok = st.counts.count("succeeded") ? st.counts.at("succeeded") : 0;
  st.record.status = st.cancelled                ? StudyStatus::kCancelled
                     : ok == st.record.members ? StudyStatus::kSucceeded
                                               : StudyStatus::kFailed;
  st.record.finished_ms = NowUnixMs();
  if (auto up = store_->UpdateStatus(st.record.id, st.record.status, st.record.finished_ms);
      !up.ok()) {
    spdlog::error("study {}: final status not stored: {}", st.record.id, up.error().message);
  }
  const Json j = StudyJsonLocked(st);
  const Message end = MakeMessage({{"type", "end"}, {"study", j}});
  for (auto& s : st.subscribers) s->PushAndClose(end);
  st.subscribers.clear();
  Announce(j);
  const std::string id = st.record.id;
  auto keep = active_[id];
  active_.erase(id);
  finished_[id] = keep;
  finished_order_.push_back(id);
  while (finished_order_.size() > options_.finished_cache) {
    finished_.erase(finished_order_.front());
    finished_order_.pop_front();
  }
}

ServiceResult<std::shared_ptr<StudyService::ActiveStudy>> StudyService::LoadFinished(
    const std::string& id) {
  auto rec = store_->Get(id);
  if (!rec.ok()) return rec.error();
  auto made = MakeState(*rec);
  if (!made.ok()) return made.error();
  auto st = *made;
  auto members = store_->Members(id);
  if (!members.ok()) return members.error();
  for (const StudyMemberRun& m : *members) {
    if (m.member < 0 || m.member >= rec->members) continue;
    auto& row = st->rows[static_cast<size_t>(m.member)];
    row.run_id = m.run_id;
    row.status = ToString(m.status);
    row.summary = SummaryJson(m.summary);
    if (IsFinalMemberStatus(m.status)) {
      ++st->finished;
      ++st->counts[row.status];
    }
  }
  // Members refused at submission have no run: failed (or cancelled with the study).
  for (auto& row : st->rows) {
    if (row.run_id.empty() && !IsFinalMemberStatus(row.status)) {
      row.status = rec->status == StudyStatus::kCancelled ? "cancelled" : "failed";
      ++st->finished;
      ++st->counts[row.status];
    }
  }
  st->done = true;
  return st;
}

ServiceResult<Json> StudyService::Get(const std::string& id) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = active_.find(id); it != active_.end()) return StudyJsonLocked(*it->second);
    if (auto it = finished_.find(id); it != finished_.end()) return StudyJsonLocked(*it->second);
  }
  auto st = LoadFinished(id);
  if (!st.ok()) return st.error();
  std::lock_guard lock(mutex_);
  if (auto it = active_.find(id); it != active_.end()) return StudyJsonLocked(*it->second);
  finished_[id] = *st;
  finished_order_.push_back(id);
  while (finished_order_.size() > options_.finished_cache) {
    finished_.erase(finished_order_.front());
    finished_order_.pop_front();
  }
  return StudyJsonLocked(**st);
}

ServiceResult<StudyService::ListPage> StudyService::List(const StudyFilter& filter) {
  auto recs = store_->List(filter);
  if (!recs.ok()) return recs.error();
  ListPage out;
  out.next_before_seq = recs->next_before_seq;
  for (const auto& r : recs->studies) {
    auto j = Get(r.id);
    if (j.ok()) out.studies.push_back(std::move(*j));
  }
  return out;
}

ServiceResult<StudyMembersPage> StudyService::Members(const std::string& id,
                                                      const StudyMembersQuery& q) {
  std::shared_ptr<ActiveStudy> st;
  std::vector<api::StudyMemberRow> rows;
  StudyMembersPage page;
  {
    std::lock_guard lock(mutex_);
    if (auto it = active_.find(id); it != active_.end()) st = it->second;
    else if (auto f = finished_.find(id); f != finished_.end()) st = f->second;
    // Copied under the lock: the scheduler writes an active study's record and rows.
    if (st) {
      rows = st->rows;
      page.study = st->record;
    }
  }
  if (!st) {
    auto loaded = LoadFinished(id);
    if (!loaded.ok()) return loaded.error();
    st = *loaded;
    rows = st->rows;
    page.study = st->record;
    std::lock_guard lock(mutex_);
    if (!active_.count(id)) {
      finished_[id] = st;
      finished_order_.push_back(id);
      while (finished_order_.size() > options_.finished_cache) {
        finished_.erase(finished_order_.front());
        finished_order_.pop_front();
      }
    }
  }
  page.columns = api::MembersColumns(page.study.scenario, st->varied,
                                     api::FigureNames(page.study.scenario, rows));
  if (q.sort != "member" || q.descending) {
    if (!api::SortMemberRows(rows, page.columns, q.sort, q.descending)) {
      return ServiceError::InvalidArgument(
          "sort", "names no column: '" + q.sort + "' (see the columns of the members table)");
    }
  }
  const auto n = static_cast<std::int64_t>(rows.size());
  const std::int64_t begin = std::min(q.offset, n);
  const std::int64_t end = std::min(n, begin + q.limit);
  page.rows.assign(std::make_move_iterator(rows.begin() + begin),
                   std::make_move_iterator(rows.begin() + end));
  page.next_offset = end < n ? end : -1;
  return page;
}

ServiceResult<Json> StudyService::Cancel(const std::string& id) {
  std::vector<std::string> to_cancel;
  {
    std::lock_guard lock(mutex_);
    auto it = active_.find(id);
    if (it == active_.end()) {
      if (finished_.count(id) || store_->Get(id).ok()) {
        return ServiceError::Conflict("study " + id + " has finished");
      }
      return ServiceError::NotFound("no study with id '" + id + "'");
    }
    ActiveStudy& st = *it->second;
    st.cancelled = true;
    for (std::int64_t m : st.pending) {
      auto& row = st.rows[static_cast<size_t>(m)];
      row.status = "cancelled";
      ++st.counts["cancelled"];
      ++st.finished;
    }
    st.pending.clear();
    round_robin_.erase(std::remove(round_robin_.begin(), round_robin_.end(), id),
                       round_robin_.end());
    for (const auto& row : st.rows) {
      if (row.status == "running" && !row.run_id.empty()) to_cancel.push_back(row.run_id);
    }
    if (st.finished == st.record.members) {
      Json j = StudyJsonLocked(st);
      FinishStudyLocked(st);
      return StudyJsonLocked(*finished_.at(id));
    }
  }
  // Outside the lock: cancelling a queued run finishes it at once (OnRunFinished).
  for (const auto& run_id : to_cancel) (void)runs_.Cancel(run_id);
  return Get(id);
}

ServiceResult<Done> StudyService::Delete(const std::string& id) {
  bool active = false;
  {
    std::lock_guard lock(mutex_);
    active = active_.count(id) != 0;
  }
  if (active) {
    (void)Cancel(id);
    // Running members stop within one step; bounded wait.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    std::unique_lock lock(mutex_);
    while (active_.count(id) != 0 && std::chrono::steady_clock::now() < deadline) {
      wake_.wait_for(lock, std::chrono::milliseconds(10));
    }
    if (active_.count(id) != 0) return ServiceError::Conflict("study " + id + " is still stopping");
  }
  auto members = store_->Members(id);
  if (!members.ok()) return members.error();
  if (auto rec = store_->Get(id); !rec.ok()) return rec.error();
  if (auto d = store_->Delete(id); !d.ok()) return d.error();
  for (const auto& m : *members) {
    runs_.run_json_cache().Invalidate(m.run_id);
    runs_.hub().PublishRunDeleted(m.run_id);
  }
  {
    std::lock_guard lock(mutex_);
    finished_.erase(id);
    finished_order_.erase(std::remove(finished_order_.begin(), finished_order_.end(), id),
                          finished_order_.end());
  }
  runs_.hub().PublishLifecycle(MakeMessage({{"type", "study_deleted"}, {"id", id}}));
  return Done{};
}

ServiceResult<std::shared_ptr<Subscription>> StudyService::Subscribe(const std::string& id) {
  auto sub = std::make_shared<Subscription>(options_.subscriber_capacity);
  {
    std::lock_guard lock(mutex_);
    if (auto it = active_.find(id); it != active_.end()) {
      sub->Push(MakeMessage({{"type", "meta"}, {"study", StudyJsonLocked(*it->second)}}));
      it->second->subscribers.push_back(sub);
      return sub;
    }
  }
  auto j = Get(id);
  if (!j.ok()) return j.error();
  sub->Push(MakeMessage({{"type", "meta"}, {"study", *j}}));
  sub->PushAndClose(MakeMessage({{"type", "end"}, {"study", *j}}));
  return sub;
}

}  // namespace rollout::server
