#pragma once
// StudyService: studies on top of RunService (api/study_spec.h for the document, issue
// "Studies"). A study's members are ordinary batch runs, submitted through RunService::Submit
// with the study id and member index, so every run endpoint works on them.
//
// SCHEDULING. Members are not all queued at once: at most `max_in_flight` members of all
// studies (default: the batch workers + 2 groups) are queued or running at any time. They are
// submitted in groups of `submit_group` from one study at a time, round-robin over the running
// studies, each group stored in one transaction (RunService::SubmitMembers): a member's insert
// then costs a share of one commit instead of a commit. Members wait in the job queue's
// background lane, so a run a person submits goes ahead of every queued member and starts as
// soon as a worker finishes the member it is running (job_queue.h). Live runs have threads of
// their own (RunServiceOptions) and never wait for members.
//
// CRASH SAFETY. The members' runs are the record: on start-up, for every study still queued or
// running, members whose run is finished are kept, runs still queued were re-queued by
// RunService's own recovery, runs left `interrupted` (running at the crash) are deleted and run
// again, and members without a run are submitted. No member has two runs.
//
// STREAMS. A study's subscribers get meta, progress (every progress_period_s while it runs),
// member (each finished member) and end. SUBSCRIBER QUEUE BOUND: subscriber_capacity messages
// (a member message is ~1 KB); a subscriber that falls that far behind is dropped (one
// `dropped` message, then closed), as for run streams. /api/stream gets {"type":"study"} on
// every status change and {"type":"study_deleted"}.
//
// LAYERS. The service takes the parsed study (api::StudySpec) and keeps its member table as
// api::StudyMemberRow: the study's typed form and its table live in api/ because the command
// line (`rollout study`) shares them. It submits members as typed runs (SubmitRequest +
// RunOrigin) and stores through StudyStore, which names no wire format; the documents it
// returns (Submit, Get, List) are the API's study objects.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "rollout/api/study_spec.h"
#include "rollout/api/study_table.h"
#include "server/jobs/run_service.h"
#include "server/studies/study_store.h"
#include "server/stream/subscription.h"

namespace rollout::server {

struct StudyServiceOptions {
  std::int64_t max_members = 100'000;  // --max-study-members
  int max_in_flight = 0;               // 0: RunServiceOptions::workers + 2 * submit_group
  int submit_group = 32;               // members per store transaction (>= 1)
  double progress_period_s = 0.08;     // 12.5 progress messages per second while running
  std::size_t subscriber_capacity = 16384;
  std::size_t finished_cache = 8;      // finished studies' member tables kept in memory
};

struct StudyMembersQuery {
  std::string sort = "member";
  bool descending = false;
  std::int64_t limit = 100;
  std::int64_t offset = 0;  // the decoded cursor
};

struct StudyMembersPage {
  std::vector<api::StudyTableColumn> columns;
  std::vector<api::StudyMemberRow> rows;
  std::int64_t next_offset = -1;  // -1: no more
  StudyRecord study;
};

class StudyService {
 public:
  static ServiceResult<std::unique_ptr<StudyService>> Create(RunService& runs,
                                                             std::unique_ptr<StudyStore> store,
                                                             StudyServiceOptions options = {});
  ~StudyService();
  void Shutdown();

  const StudyServiceOptions& options() const { return options_; }
  api::StudyLimits limits() const { return {options_.max_members}; }

  // Stores the study (queued) and schedules its members. The spec is already validated.
  ServiceResult<api::Json> Submit(const api::StudySpec& spec);
  ServiceResult<api::Json> Get(const std::string& id);
  // The studies of one page, newest first, and the page after it.
  struct ListPage {
    std::vector<api::Json> studies;
    std::optional<std::int64_t> next_before_seq;
  };
  ServiceResult<ListPage> List(const StudyFilter& filter);
  ServiceResult<StudyMembersPage> Members(const std::string& id, const StudyMembersQuery& query);
  // Queued members are cancelled, running ones asked to stop; 409 once the study has finished.
  ServiceResult<api::Json> Cancel(const std::string& id);
  // Cancels what still runs, waits (bounded) for it to stop, then deletes the study and all its
  // members' data.
  ServiceResult<Done> Delete(const std::string& id);
  ServiceResult<std::shared_ptr<Subscription>> Subscribe(const std::string& id);

 private:
  struct ActiveStudy;
  StudyService(RunService& runs, std::unique_ptr<StudyStore> store, StudyServiceOptions options);
  void OnRunFinished(const RunRecord& run);
  struct FinishedMember {
    std::string study, run_id;
    RunStatus status = RunStatus::kQueued;
    std::int64_t member = -1;
    api::Json summary;  // null when the run has none
  };
  void ApplyFinishedLocked(const FinishedMember& f);
  void DrainFinishedLocked();
  // A stored unfinished study made active here: its finished members kept, its unfinished ones
  // in flight, the rest pending (at start-up, and when adopted from a replica that is gone).
  ServiceResult<Done> ResumeLocked(const StudyRecord& record);
  // Replicas (store/run_claims.h), every 2 s: adopts the studies that lost their owner, and
  // applies members' ends this replica was not told of.
  void AdoptAndReconcileLocked();
  // Members that finished, handed from the workers to the scheduler thread. Its own mutex, never
  // held with another: a worker never waits for mutex_ (which recovery holds while it deletes
  // runs through RunService), so the two cannot wait for each other.
  std::mutex finished_mutex_;
  std::vector<FinishedMember> finished_queue_;
  void SchedulerLoop();
  void TickerLoop();
  // Submits up to `room` pending members of the study first in the round-robin; false if some
  // found no room in the job queue or the store was busy (they are pending again, first).
  bool SubmitGroupLocked(std::unique_lock<std::mutex>& lock, int room);
  void FinishStudyLocked(ActiveStudy& study);
  api::Json StudyJsonLocked(const ActiveStudy& study) const;
  api::Json CountsJsonLocked(const ActiveStudy& study) const;
  void Announce(const api::Json& study_json);
  ServiceResult<std::shared_ptr<ActiveStudy>> LoadFinished(const std::string& id);
  ServiceResult<std::shared_ptr<ActiveStudy>> MakeState(const StudyRecord& record);

  RunService& runs_;
  std::unique_ptr<StudyStore> store_;
  StudyServiceOptions options_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::map<std::string, std::shared_ptr<ActiveStudy>> active_;     // queued or running
  std::deque<std::string> round_robin_;                              // active ids with pending members
  std::map<std::string, std::shared_ptr<ActiveStudy>> finished_;   // cache of finished ones
  std::deque<std::string> finished_order_;
  std::map<std::string, std::pair<std::string, std::int64_t>> run_to_member_;  // run id -> (study, member)
  int in_flight_ = 0;
  std::thread scheduler_;
  std::thread ticker_;
};

}  // namespace rollout::server
