#pragma once
// RunService: the facade the HTTP and WebSocket handlers call (STYLE.md 9: handlers parse, call
// one function, format). It owns the job queue, the worker pool and the stream hub, and uses a
// RunStore. Everything here is reachable by unit tests without a socket.
//
// PUBLISHED CONTRACT (stable; servernet codes against it)
//   Submit(req)            -> RunRecord (status queued)       202 + Location: /api/runs/{id}
//       kInvalid (pointer "/scenario", "/params/<name>", ...) 422; kQueueFull 429/503;
//       kUnavailable (store cannot write) 503.
//       Order: validate + build the model -> reserve a queue slot (full: kQueueFull, NOTHING is
//       stored) -> store the run (queued) -> open its stream channel -> enqueue. So an accepted
//       run is always stored, and a rejected one never is.
//   Get(id)                -> RunRecord                        404 kNotFound
//   GetJson(id)            -> the run object's JSON text (what GET /api/runs/{id} sends);
//                             finished runs' texts are cached (run_json_cache.h)
//   List(filter)           -> RunPage {runs newest first, next_before_seq}; the store's
//                             refusals name the RunFilter member (ServiceError::argument)
//   PlanSamples(id, query) -> SamplesPlan, then OpenSamples(plan) -> pages of rows, streamed
//                             by handlers/samples_stream.h; Samples(id, query) -> SampleTable
//                             (all in memory; handlers/samples_format.h writes JSON / CSV).
//                             Unknown or repeated channel -> kInvalid "/channels"; more than
//                             max_sample_values values -> kInvalid "/every" (before reading)
//   Events(id)             -> vector<core::Event> (api::ToJson each)
//   Cancel(id)             -> RunRecord: queued -> cancelled at once; running -> cancel is
//                             requested and the record returned is the one at the time of the
//                             request (status running; it turns cancelled within one step);
//                             finished -> kConflict 409
//   Delete(id)             -> Done: finished only; queued/running -> kConflict ("cancel first")
//   Pace(id, speed)        -> LiveState; speed in (0, 1000] else kInvalid "/speed"
//   Pause(id) / Resume(id) -> LiveState
//   Disturb(id, {name: v}) -> LiveState; names checked against the run's settable_states
//                             (kInvalid "/set/<name>"), values finite (kInvalid "/set/<name>");
//                             applied at the next step through RunControl::TakeResets and logged
//                             as a "disturbance" event
//       Live controls need a live run that is queued or running, else kConflict 409 (a batch run
//       or a finished run). Pause/pace/disturb on a queued live run apply when it starts.
//   Control(id, command)   -> LiveState: one LiveCommand (Pace, Pause/Resume, Disturb, or a
//                             Cancel of a live run); handlers/run_requests.h parses the
//                             WebSocket's text into one.
//   SubscribeRun(id), SubscribeLifecycle() -> Subscription (stream/subscription.h)
//
// Threads: all methods are thread-safe and never block on a simulation; workers simulate and
// write the store, never touch sockets (STYLE.md 11).
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "rollout/core/scenario.h"
#include "server/jobs/job_queue.h"
#include "server/jobs/run_json_cache.h"
#include "server/jobs/unstored_finals.h"
#include "server/jobs/sample_pager.h"
#include "server/metrics/run_metrics.h"
#include "server/store/run_claims.h"
#include "server/store/run_notices.h"
#include "server/store/run_store.h"
#include "server/stream/stream_hub.h"

namespace rollout::server {

class ActiveRun;  // a queued or running run's live control (jobs/active_run.h)
class RunSink;    // a running run's batches to the store and the hub (jobs/run_sink.h)
struct RunEndFacts;

// Where a run comes from when a study submits it (server/studies/): stored with the run.
struct RunOrigin {
  std::optional<StudyMembership> study;  // the study and member index
  std::int64_t keep_rows = -1;           // RunRecord::keep_rows
};

struct RunServiceOptions {
  // JOB QUEUE BOUND: at most queue_capacity runs wait (queued, not yet running); one more is
  // refused with kQueueFull before anything is stored. Runs re-queued at start-up recovery are
  // admitted even beyond the bound (they were accepted before).
  // Applies to the batch queue and to the live queue separately.
  std::size_t queue_capacity = 256;
  // WORKER POLICY: batch runs and live runs have separate workers and separate queues, so live
  // runs never starve batch work. A live run spends most of its wall time asleep (paced at
  // `speed`, or paused) while it holds its thread; on the shared pool two slow or paused live
  // runs held both workers and batch runs waited forever. `workers` threads run batch runs
  // only; `live_workers` threads run live runs only (more live runs wait in the live queue).
  int workers = 2;                   // batch simulation threads, 1..64
  int live_workers = 4;              // live simulation threads, 1..64
  // WALL-CLOCK LIMIT per run [s], from its start, paused time included: then it stops and
  // ends `failed` with "wall-clock limit of N s reached" (its rows so far are kept). One hour
  // by default: a batch run here takes seconds, a live run at speed 1 of the longest preset
  // (ball-plate, 40 s) well under a minute.
  double max_run_wall_s = 3600.0;
  // PER-RUN ROW CAP: a run may store at most this many sample rows. Checked at Submit from the
  // resolved layout (t_end / output_dt + 1 rows; more: kInvalid at /params/output_dt, or
  // /params/duration or /params/t_f for a scenario without output_dt, stating the cap) and
  // enforced while the run goes (a row beyond the cap stops it: `failed`, "row cap of N rows
  // reached", the rows up to the cap kept). 5 M rows of ~10 channels is ~400 MB of store.
  std::int64_t max_run_rows = 5'000'000;
  // A batch is written to the store (one transaction) and then published to the stream hub
  // when it holds batch_rows rows, or at the next point of a grid of batch_wall_s (batch runs)
  // / 1/live_publish_hz (live runs) steps of wall time from the start, whichever first; an event
  // also cuts a batch, so each batch's events precede its rows. The first row is a batch of its
  // own, written at once, so a viewer's first frame does not wait for a whole batch.
  std::size_t batch_rows = 500;
  // Batch runs store batches of up to this many rows (still cut by batch_wall_s and events):
  // each stored batch is a statement and a commit, the larger part of a long run's writes on
  // PostgreSQL. Viewers get them in frames messages of batch_rows rows, as live runs'.
  std::size_t stored_batch_rows = 4096;
  double batch_wall_s = 0.1;
  double live_publish_hz = 60.0;
  double status_period_s = 0.25;      // `status` messages (progress) at most this often
  double max_speed = 1000.0;          // live speed bound (simulated s per wall s)
  StreamHubOptions hub;
  std::int64_t max_sample_values = 20'000'000;  // per samples response (PlanSamples)
  // Bound of the cache of finished runs' JSON texts (run_json_cache.h states the policy).
  std::size_t run_cache_entries = 1024;
  // REPLICAS (store/run_claims.h; only with a RunClaims): an idle worker looks in the database
  // for a run to claim this often [s], and at once when this server stores study members.
  double claim_poll_s = 0.1;

  // Empty if valid, else the first problem ("workers must be in 1..64").
  core::Status Validate() const;  // the field is the option's name
};

// A run to start: POST /api/runs, parsed and type-checked (api::ParseRunRequest), `duration`
// already merged into `params`. Submit checks the rest (scenario, ranges, speed, label).
struct SubmitRequest {
  std::string scenario;                            // a registry id
  std::map<std::string, core::ParamValue> params;  // overrides of the scenario's defaults
  RunMode mode = RunMode::kBatch;
  double speed = 1.0;                  // live runs: simulated s per wall s, (0, max_speed]
  std::optional<std::uint64_t> seed;   // the run's seed when the scenario has no "seed" parameter
  std::string label;                   // free text, at most api::kMaxLabelLength code points
};

// A live control (the WebSocket commands of API.md), applied by RunService::Control.
struct PaceCommand {
  double speed = 1.0;
};
struct PauseCommand {
  bool paused = true;  // false: resume
};
struct DisturbCommand {
  std::map<std::string, double> set;  // settable state -> value
};
struct CancelCommand {};
using LiveCommand = std::variant<PaceCommand, PauseCommand, DisturbCommand, CancelCommand>;

// GET /api/runs/{id}/samples query, parsed (handlers/run_requests.h parses the query string).
struct SamplesQuery {
  std::vector<std::string> channels;  // names of layout channels; empty = all ("t" always first)
  std::int64_t every = 1;             // >= 1
  std::optional<double> from;         // t >= from [s]
  std::optional<double> to;           // t <= to [s]
};

struct SampleTable {
  RunRecord run;
  std::vector<core::ChannelInfo> channels;  // selected columns; channels[0] is t
  SampleRows rows;
};

class RunService {
 public:
  // Runs start-up recovery on the store (running -> interrupted, queued re-queued), then starts
  // the workers. kInvalid for bad options, the store's error if recovery fails.
  //
  // With `claims` (replicas on one PostgreSQL database, store/run_claims.h) the database is the
  // queue: recovery is the claims' start-up Sweep instead (the runs of this replica's previous
  // life and of expired replicas), a person's runs are claimed by this replica when stored and
  // run here, study members are stored unclaimed and run by whichever replica's idle worker
  // claims them first, and a heartbeat renews this replica's lease and sweeps expired ones.
  static ServiceResult<std::unique_ptr<RunService>> Create(std::shared_ptr<RunStore> store,
                                                           RunServiceOptions options = {},
                                                           std::shared_ptr<RunClaims> claims = {});
  ~RunService();  // Shutdown()
  RunService(const RunService&) = delete;
  RunService& operator=(const RunService&) = delete;

  // Stops accepting runs, stops the running ones (they are stored as `interrupted`, like a
  // crash, and keep their samples; queued ones stay queued for the next start) and joins the
  // workers. Idempotent.
  void Shutdown();

  ServiceResult<RunRecord> Submit(const SubmitRequest& request);
  // A study member: a batch run that records its study, member index and row bound.
  ServiceResult<RunRecord> Submit(const SubmitRequest& request, const RunOrigin& origin);
  // Study members, many at once: each is checked as Submit checks it, and those accepted are
  // stored in one transaction (RunStore::InsertMany) and queued in the background lane
  // (job_queue.h), behind every run a person submits. One result per request, in order: a
  // refused member does not stop the others; when the queue has fewer free slots than
  // members, the members beyond them get kQueueFull; a store failure refuses them all.
  std::vector<ServiceResult<RunRecord>> SubmitMembers(
      const std::vector<std::pair<SubmitRequest, RunOrigin>>& members);
  // Called on the worker thread after each run's final record is stored and announced (no lock
  // of this service held). One listener (the study service); nullptr removes it.
  void SetFinishListener(std::function<void(const RunRecord&)> listener);
  ServiceResult<RunRecord> Get(const std::string& id);
  // DumpRunJson(Get(id)) (codec/run_json.h), from the cache for a finished run. Equal, byte for byte, to what
  // a fresh Get would give (a finished run does not change until it is deleted).
  ServiceResult<std::shared_ptr<const std::string>> GetJson(const std::string& id);
  ServiceResult<RunPage> List(const RunFilter& filter);
  // GET /samples, decided before any row is read (sample_pager.h): bad query, unknown or
  // repeated channel (kInvalid "/channels"), more than max_sample_values values (kInvalid
  // "/every"). Reads at most ~log2(rows) single rows, to turn from/to into an index range.
  ServiceResult<SamplesPlan> PlanSamples(const std::string& id, const SamplesQuery& query);
  // The plan's rows a page at a time (the pager keeps the store alive).
  SamplePager OpenSamples(SamplesPlan plan, std::int64_t page_values = 32 * 1024);
  // The whole selection in memory (tests and small reads): PlanSamples + every page.
  ServiceResult<SampleTable> Samples(const std::string& id, const SamplesQuery& query);
  ServiceResult<std::vector<core::Event>> Events(const std::string& id);
  ServiceResult<RunRecord> Cancel(const std::string& id);
  ServiceResult<Done> Delete(const std::string& id);

  ServiceResult<LiveState> Pace(const std::string& id, double speed);
  ServiceResult<LiveState> Pause(const std::string& id);
  ServiceResult<LiveState> Resume(const std::string& id);
  ServiceResult<LiveState> Disturb(const std::string& id, const std::map<std::string, double>& set);
  ServiceResult<LiveState> Control(const std::string& id, const LiveCommand& command);

  ServiceResult<std::shared_ptr<Subscription>> SubscribeRun(const std::string& id);
  ServiceResult<std::shared_ptr<Subscription>> SubscribeLifecycle();

  // Introspection (health endpoint, tests).
  std::size_t queued() const { return queue_.size() + live_queue_.size(); }
  std::size_t running();
  const RunServiceOptions& options() const { return options_; }
  StreamHub& hub() { return *hub_; }
  RunJsonCache& run_json_cache() { return run_json_; }
  RunStore& store() { return *store_; }
  // GET /metrics (metrics/run_metrics.h): counters since start-up, and the gauges below.
  const RunMetrics& metrics() const { return *metrics_; }
  std::size_t queue_depth(bool live) const { return live ? live_queue_.size() : queue_.size(); }
  int busy_workers(bool live) const { return (live ? busy_live_ : busy_batch_).load(); }
  // Final records the store refused, held and retried (jobs/unstored_finals.h).
  std::size_t unstored_finals() const { return unstored_finals_.size(); }
  // Replicas: this replica's claims (nullptr: one server on the store).
  RunClaims* claims() const { return claims_.get(); }
  // Replicas: how this replica passes live commands to the replica that executes a run (set
  // once, before requests are served), and the other replicas' notices, delivered one at a
  // time (run_service_replicas.cc says what each changes here).
  void SetNoticeSender(std::shared_ptr<RunNoticeSender> sender);
  void OnNotice(const RunNotice& notice);

 private:
  RunService(std::shared_ptr<RunStore> store, RunServiceOptions options);
  // A run found queued at start-up: its model rebuilt from the stored parameters, then queued
  // (or failed at once when this build refuses them).
  void Requeue(RunRecord r);
  // A run checked and resolved (Submit's checks), neither stored nor queued yet.
  struct Admission {
    RunRecord record;
    core::SimulationModel model;
  };
  ServiceResult<Admission> Admit(const SubmitRequest& request, const RunOrigin& origin);
  // Reserves queue slots for the admissions (those beyond the free slots: kQueueFull), stores
  // them in one transaction and queues them; results in the admissions' order.
  std::vector<ServiceResult<RunRecord>> Enqueue(std::vector<Admission> admitted, bool live,
                                                QueueLane lane);
  void WorkerLoop(JobQueue<std::shared_ptr<ActiveRun>>& queue, std::atomic<int>& busy);
  // Replicas: the local queue first, then runs claimed from the database.
  void ClaimingWorkerLoop(JobQueue<std::shared_ptr<ActiveRun>>& queue, std::atomic<int>& busy);
  // A run this replica claimed from the database, made ready to execute (its model rebuilt as
  // Requeue does); nullptr when this build refuses its parameters (it is then stored failed).
  std::shared_ptr<ActiveRun> Adopt(RunRecord claimed);
  // Replicas: renews the lease every lease/3 and sweeps expired replicas every lease/2.
  void HeartbeatLoop();
  void ApplySweep(const LeaseSweep& sweep);
  // Every sweep: the runs the store says this replica owns that it does not hold go back to the
  // queue (RunClaims::ReleaseUnknown).
  void ReleaseUnknownClaims(std::int64_t now_ms);
  // A queued run another replica may claim, not known here: cancelled in the store if nobody has
  // claimed it yet (kConflict otherwise).
  ServiceResult<RunRecord> CancelUnclaimed(RunRecord stored);
  // Another replica's run changed: lifecycle subscribers told, a relayed channel updated or
  // closed, this replica's study told of its member's end.
  void OnRemoteChange(const RunNotice& notice);
  // RELAYS: a viewer here of a run another replica executes gets a channel opened from the
  // stored record, fed with the rows and events each batch notice says are stored (read back
  // from the store), and closed by the run's end notice.
  ServiceResult<std::shared_ptr<Subscription>> SubscribeRelayed(const std::string& id);
  bool EndRelayIfRestarted(const RunRecord& r);
  void EndRelayOf(const RunRecord& claimed);
  bool IsRelayed(const std::string& id);
  void RelayRows(const std::string& id, std::int64_t samples, std::int64_t events);
  void RelayRowsLocked(const std::string& id, std::int64_t samples, std::int64_t events);
  // After missed notices: every relayed run caught up with the store.
  void Resync();
  // A command for a run that another replica executes, sent to it; nullopt when the run is not
  // another replica's (the local rules apply).
  std::optional<ServiceResult<LiveState>> PassToOwner(const std::string& id,
                                                      const LiveCommand& command);
  void ApplyPassedCommand(const std::string& id, const std::string& text);
  JobQueue<std::shared_ptr<ActiveRun>>& QueueFor(bool live) { return live ? live_queue_ : queue_; }
  // A worker's whole handling of one run: MarkRunning, Simulate, then Conclude.
  void Execute(const std::shared_ptr<ActiveRun>& run);
  // Announces the run as running. A live run's start is stored at once (false, and the run
  // finalized failed, when the store refuses); a batch run's goes with its first batch
  // (RunSink::StartWithFirstBatch): a batch run found `queued` at start-up is run again, which
  // is what its recovery would do anyway, and it saves a commit per run.
  bool MarkRunning(const std::shared_ptr<ActiveRun>& run, RunSink& sink);
  RunEndFacts Simulate(ActiveRun& run, RunSink& sink);
  RunRecord FinalRecord(ActiveRun& run, const RunSink& sink, const RunEndFacts& facts);
  // The run's end: its last batch and its final record in one transaction (RunStore::Finish);
  // if the store refuses that, the batch alone (as any batch) and then the final record alone.
  void Conclude(const std::shared_ptr<ActiveRun>& run, RunSink& sink, RunEndFacts facts);
  // A stored `queued` run that a worker has started (its start not stored yet): as running.
  void OverlayStart(RunRecord& stored);
  std::shared_ptr<ActiveRun> FindActive(const std::string& id);
  ServiceResult<std::shared_ptr<ActiveRun>> FindLive(const std::string& id);
  // Pace, pause and resume: the change to the live run, then its new state announced.
  ServiceResult<LiveState> ApplyAndAnnounce(const std::string& id,
                                            const std::function<void(ActiveRun&)>& change);
  void Finalize(const std::shared_ptr<ActiveRun>& run, RunRecord final_record);
  // Finalize's work. With `last`, the sink's pending batch is stored with the final record
  // (RunStore::Finish) and false is returned, with nothing stored or announced, if the store
  // refuses; without, the final record is stored alone, or held for retry (always true).
  bool EndRun(const std::shared_ptr<ActiveRun>& run, const RunRecord& final_record,
              RunSink* last);
  // Every kFinalRetryPeriod until Shutdown: the held final records are offered to the store.
  void FinalRetryLoop();

  // Before store_: the store is wrapped in a MeteredRunStore that records into it.
  std::shared_ptr<RunMetrics> metrics_;
  std::shared_ptr<RunStore> store_;
  RunServiceOptions options_;
  std::unique_ptr<StreamHub> hub_;
  RunJsonCache run_json_;
  JobQueue<std::shared_ptr<ActiveRun>> queue_;       // batch runs (the worker policy above)
  JobQueue<std::shared_ptr<ActiveRun>> live_queue_;  // live runs
  std::mutex active_mutex_;
  std::map<std::string, std::shared_ptr<ActiveRun>> active_;  // queued or running
  std::vector<std::thread> workers_;
  std::atomic<int> busy_batch_{0};  // workers executing a run, per pool
  std::atomic<int> busy_live_{0};
  // Held by Finalize from storing a run's final record to announcing its end, and by Delete:
  // so a run cannot be deleted between the two, which made /api/stream say `deleted` before
  // `succeeded` (the lifecycle test caught it now and then).
  std::mutex finish_mutex_;
  std::mutex shutdown_mutex_;
  bool shut_down_ = false;
  std::mutex listener_mutex_;
  std::function<void(const RunRecord&)> finish_listener_;
  UnstoredFinals unstored_finals_{kMaxUnstoredFinals};
  std::mutex retry_mutex_;
  std::condition_variable retry_wake_;
  bool retry_stop_ = false;  // guarded by retry_mutex_
  std::thread final_retry_;
  std::shared_ptr<RunClaims> claims_;
  std::mutex sender_mutex_;
  std::shared_ptr<RunNoticeSender> notice_sender_;  // guarded by sender_mutex_
  std::mutex relay_mutex_;           // taken before the hub's locks, never after
  std::set<std::string> relays_;     // runs relayed to viewers here (guarded by relay_mutex_)
  std::thread heartbeat_;  // stopped with retry_stop_ (retry_mutex_, retry_wake_)
};

}  // namespace rollout::server
