// Study members in the job runner: the queue's two lanes, members submitted in groups (one store
// transaction per group, RunService::SubmitMembers), and the store writes a batch run costs
// (its start with its first batch, its end with its last), against a real SQLite file.
#include <catch2/catch.hpp>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "domain_test_support.h"
#include "run_service_test_support.h"
#include "server/jobs/job_queue.h"
#include "server/jobs/run_service.h"

namespace {

using namespace rollout::server;
using rollout::test::OpenStore;
using rollout::test::TempDir;
using rollout::test::WaitFinished;

// A member that keeps only its summary. The ball-plate preset takes ~25 ms (Release), so the
// members queued behind the first are still queued when the test's next request comes.
std::pair<SubmitRequest, RunOrigin> Member(const std::string& study, std::int64_t index) {
  SubmitRequest r;
  r.scenario = "ball_plate.simultaneous_perturbed";
  r.seed = static_cast<std::uint64_t>(index + 1);
  return {r, RunOrigin{StudyMembership{study, index}, 0}};
}

std::uint64_t MemberStoreWrites(const RunService& service, StoreWrite write) {
  return service.metrics().store_latency(write).count;
}

}  // namespace

TEST_CASE("job queue: foreground items go before background ones, each lane in order, one bound",
          "[jobs]") {
  JobQueue<int> q(5);
  for (int i = 0; i < 3; ++i) {
    REQUIRE(q.TryReserve());
    q.Push(100 + i, QueueLane::kBackground);
  }
  REQUIRE(q.TryReserve());
  q.Push(1);
  REQUIRE(q.TryReserve());
  q.Push(2, QueueLane::kForeground);
  CHECK(q.size() == 5);
  CHECK_FALSE(q.TryReserve());  // the bound counts both lanes
  CHECK(q.RemoveIf([](int v) { return v == 101; }));  // found in the background lane
  CHECK(*q.Pop() == 1);
  CHECK(*q.Pop() == 2);
  q.PushUnbounded(3);  // arrives after the members, still goes first
  CHECK(*q.Pop() == 3);
  CHECK(*q.Pop() == 100);
  CHECK(*q.Pop() == 102);
  CHECK(q.size() == 0);
  q.Close();
  CHECK_FALSE(q.Pop().has_value());
}

TEST_CASE("jobs: members are stored in one transaction, refused one by one, and queued behind a person's runs",
          "[jobs][studies]") {
  TempDir dir;
  auto store = OpenStore(dir.file("runs.db"));
  RunServiceOptions o;
  o.workers = 1;
  o.queue_capacity = 6;
  auto service = rollout::test::MakeRunService(store, o);

  std::vector<std::pair<SubmitRequest, RunOrigin>> members;
  for (int i = 0; i < 8; ++i) members.push_back(Member("s_1", i));
  members[2].first.scenario = "unicycle.circle_start";
  members[2].first.params["t_f"] = -1.0;  // out of its bounds: refused alone
  const std::uint64_t inserts_before = MemberStoreWrites(*service, StoreWrite::kInsert);
  const auto results = service->SubmitMembers(members);
  REQUIRE(results.size() == 8);
  CHECK(results[2].error().kind == ServiceError::Kind::kInvalid);
  REQUIRE_FALSE(results[2].error().errors.empty());
  CHECK(results[2].error().errors.front().pointer == "/params/t_f");
  // Seven accepted by the checks, six slots in the queue: the seventh waits for room.
  std::vector<std::string> accepted;
  for (int i : {0, 1, 3, 4, 5, 6}) {
    REQUIRE(results[static_cast<size_t>(i)].ok());
    CHECK(results[static_cast<size_t>(i)]->study->member == i);
    accepted.push_back(results[static_cast<size_t>(i)]->id);
  }
  CHECK(results[7].error().kind == ServiceError::Kind::kQueueFull);
  // The six in one insert, stored in order (seq increasing with the member index).
  CHECK(MemberStoreWrites(*service, StoreWrite::kInsert) - inserts_before == 1);
  std::int64_t previous_seq = 0;
  for (int i : {0, 1, 3, 4, 5, 6}) {
    CHECK(results[static_cast<size_t>(i)]->seq > previous_seq);
    previous_seq = results[static_cast<size_t>(i)]->seq;
  }
  RunFilter f;
  f.study = "s_1";
  CHECK(store->List(f)->runs.size() == 6);

  // A person's run submitted now starts before every member still queued: only the member the
  // worker already has (at most one) may start before it.
  SubmitRequest person;
  person.scenario = "unicycle.straight";
  service->Cancel(accepted.back());  // a slot for it
  auto p = service->Submit(person);
  REQUIRE(p.ok());
  const RunRecord done = WaitFinished(*service, p->id);
  CHECK(done.status == RunStatus::kSucceeded);
  int started_before = 0;
  for (const std::string& id : accepted) {
    const RunRecord m = WaitFinished(*service, id);
    if (m.status == RunStatus::kCancelled) continue;
    CHECK(m.status == RunStatus::kSucceeded);
    CHECK(m.num_samples == 0);  // keep_rows 0: the summary only
    REQUIRE(m.summary.has_value());
    if (m.started_ms < done.started_ms) ++started_before;
  }
  CHECK(started_before <= 1);
}

TEST_CASE("jobs: a batch run stores its start with its first batch and its end with its last",
          "[jobs]") {
  TempDir dir;
  auto store = OpenStore(dir.file("runs.db"));
  auto service = rollout::test::MakeRunService(store);
  auto r = service->Submit(rollout::test::MakeRequest("unicycle.straight", 1.0));
  REQUIRE(r.ok());
  const RunRecord done = WaitFinished(*service, r->id);
  REQUIRE(done.status == RunStatus::kSucceeded);
  // No update of its own for the start, one Finish for the last batch and the final record.
  // The metric counts a write after the store's commit returns, and the finished record can be
  // read as soon as it commits: wait (bounded) for the count, then assert it exactly.
  rollout::test::WaitFor(
      [&] { return MemberStoreWrites(*service, StoreWrite::kFinish) >= 1; }, 10);
  CHECK(MemberStoreWrites(*service, StoreWrite::kUpdate) == 0);
  CHECK(MemberStoreWrites(*service, StoreWrite::kFinish) == 1);
  const RunRecord stored = *store->Get(r->id);
  CHECK(stored.started_ms >= stored.created_ms);
  CHECK(stored.finished_ms >= stored.started_ms);
  CHECK(stored.num_samples == done.num_samples);
  CHECK(stored.num_samples > 1);
  // Every row the run made is stored, the last batch's included: t of the last row is t_end.
  const auto rows = store->ReadSamples(r->id, {});
  REQUIRE(rows.ok());
  CHECK(rows->rows() == stored.num_samples);
  CHECK(rows->values[static_cast<size_t>((rows->rows() - 1) * rows->width)] == Approx(stored.t));
  CHECK(stored.t == Approx(1.0));
}

TEST_CASE("jobs: a member that keeps its summary only is one share of an insert and one finish, and a long one is seen running in the store",
          "[jobs][studies]") {
  TempDir dir;
  auto store = OpenStore(dir.file("runs.db"));
  auto service = rollout::test::MakeRunService(store);
  std::vector<std::pair<SubmitRequest, RunOrigin>> members;
  for (int i = 0; i < 3; ++i) {
    members.push_back(Member("s_short", i));
    members.back().first.scenario = "unicycle.circle_start";
  }
  const auto results = service->SubmitMembers(members);
  for (const auto& r : results) {
    REQUIRE(r.ok());
    CHECK(WaitFinished(*service, r->id).status == RunStatus::kSucceeded);
  }
  // Members shorter than a flush period (0.1 s): no batch, no update of their own. (The last
  // finish is counted just after its commit, which WaitFinished may already have seen.)
  rollout::test::WaitFor(
      [&] { return MemberStoreWrites(*service, StoreWrite::kFinish) >= 3; }, 10);
  CHECK(MemberStoreWrites(*service, StoreWrite::kInsert) == 1);
  CHECK(MemberStoreWrites(*service, StoreWrite::kAppendBatch) == 0);
  CHECK(MemberStoreWrites(*service, StoreWrite::kUpdate) == 0);
  CHECK(MemberStoreWrites(*service, StoreWrite::kFinish) == 3);
  const RunRecord first = *store->Get(results[0]->id);
  CHECK(first.started_ms >= first.created_ms);
  CHECK(first.finished_ms >= first.started_ms);

  // A member of ~0.4 s or more (the unicycle held at its target for 10 000 s): the store says
  // running before it ends.
  auto long_member = Member("s_long", 0);
  long_member.first.scenario = "unicycle.straight";
  long_member.first.params["duration"] = 10000.0;
  long_member.first.params["output_dt"] = 0.01;
  const auto queued = service->SubmitMembers({long_member});
  REQUIRE(queued.front().ok());
  const std::string id = queued.front()->id;
  bool seen_running = false;
  rollout::test::WaitFor([&] {
    const RunRecord now = *store->Get(id);
    if (now.status == RunStatus::kRunning) seen_running = now.started_ms > 0;
    return seen_running || IsFinished(now.status);
  });
  CHECK(seen_running);
  CHECK(service->Cancel(id).ok());
  CHECK(WaitFinished(*service, id).status == RunStatus::kCancelled);
}
