// The replicas' claims on a real PostgreSQL database (server/store/run_claims.h): concurrent
// claimers never take one run twice, person's runs go before study members, an expired
// replica's runs are handed back (batch runs re-queued with their rows deleted, live runs
// interrupted, studies unowned), a restart takes its own previous runs back, and the store's
// fencing refuses writes of a run another replica holds.
#include <catch2/catch.hpp>

#include <pqxx/pqxx>

#include <atomic>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "postgres_server.h"
#include "server/store/postgres_run_claims.h"
#include "server/store/postgres_run_store.h"

namespace {

using namespace rollout::server;
using rollout::test::TempDatabase;

std::unique_ptr<PostgresRunStore> StoreOwnedBy(const std::string& uri, const std::string& owner) {
  PostgresStoreOptions options;
  options.owner = owner;
  auto s = PostgresRunStore::Open(uri, options);
  if (!s.ok()) throw std::runtime_error(s.error().message);
  return std::move(s).value();
}

std::unique_ptr<PostgresRunClaims> ClaimsOf(const std::string& uri, const std::string& replica,
                                            std::int64_t lease_ms = 1000) {
  auto c = PostgresRunClaims::Open(uri, replica, lease_ms);
  if (!c.ok()) throw std::runtime_error(c.error().message);
  return std::move(c).value();
}

RunRecord QueuedRun(const std::string& id, RunMode mode = RunMode::kBatch) {
  RunRecord r;
  r.id = id;
  r.scenario = "unicycle.straight";
  r.system = "unicycle";
  r.mode = mode;
  r.status = RunStatus::kQueued;
  r.created_ms = 1000;
  r.layout.channels = {{"t", "s", "time"}, {"x", "m", "x"}};
  r.layout.t_end = 1.0;
  return r;
}

std::int64_t ScalarOf(const std::string& uri, const std::string& sql) {
  pqxx::connection c(uri);
  pqxx::nontransaction q(c);
  return q.exec1(sql)[0].as<std::int64_t>();
}

SampleBatch TwoRows(const std::string& id, std::int64_t first, bool start) {
  SampleBatch b;
  b.run_id = id;
  b.first_index = first;
  b.width = 2;
  b.values = {0.0, 1.0, 0.1, 2.0};
  b.t = 0.1;
  if (start) b.started_ms = 2000;
  return b;
}

}  // namespace

TEST_CASE("claims: two replicas claiming at once take every run exactly once",
          "[store][postgres][replicas]") {
  TempDatabase db;
  auto store = StoreOwnedBy(db.uri(), "");
  std::vector<RunRecord> runs;
  for (int i = 0; i < 60; ++i) {
    runs.push_back(QueuedRun("r_" + std::to_string(100 + i)));
    runs.back().study = StudyMembership{"s_1", i};
  }
  REQUIRE(store->InsertMany(runs).ok());
  auto a = ClaimsOf(db.uri(), "a");
  auto b = ClaimsOf(db.uri(), "b");
  REQUIRE(a->Renew(1000).ok());
  REQUIRE(b->Renew(1000).ok());
  std::vector<std::string> by_a, by_b;
  auto claim_all = [](PostgresRunClaims& c, std::vector<std::string>& out) {
    for (;;) {
      auto r = c.ClaimNext(RunMode::kBatch, 1000);
      REQUIRE(r.ok());
      if (!*r) return;
      CHECK((*r)->owner == c.replica());
      out.push_back((*r)->id);
    }
  };
  std::thread ta([&] { claim_all(*a, by_a); });
  std::thread tb([&] { claim_all(*b, by_b); });
  ta.join();
  tb.join();
  std::set<std::string> all(by_a.begin(), by_a.end());
  all.insert(by_b.begin(), by_b.end());
  CHECK(all.size() == 60);
  CHECK(by_a.size() + by_b.size() == 60);
  CHECK(ScalarOf(db.uri(), "SELECT COUNT(*) FROM run_claims") == 60);
  CHECK(ScalarOf(db.uri(), "SELECT COUNT(*) FROM runs WHERE owner IS NULL") == 0);
  // Live runs are claimed by the live workers only.
  auto none = a->ClaimNext(RunMode::kLive, 1000);
  REQUIRE(none.ok());
  CHECK_FALSE(*none);
}

TEST_CASE("claims: a person's run is claimed before study members queued earlier",
          "[store][postgres][replicas]") {
  TempDatabase db;
  auto store = StoreOwnedBy(db.uri(), "");
  RunRecord member = QueuedRun("r_member");
  member.study = StudyMembership{"s_1", 0};
  RunRecord person = QueuedRun("r_person");
  REQUIRE(store->Insert(member).ok());
  REQUIRE(store->Insert(person).ok());
  auto a = ClaimsOf(db.uri(), "a");
  REQUIRE(a->Renew(1000).ok());
  auto first = a->ClaimNext(RunMode::kBatch, 1000);
  REQUIRE(first.ok());
  REQUIRE(*first);
  CHECK((*first)->id == "r_person");
  auto second = a->ClaimNext(RunMode::kBatch, 1000);
  REQUIRE(second.ok());
  REQUIRE(*second);
  CHECK((*second)->id == "r_member");
}

TEST_CASE("claims: an expired replica's runs are handed back, its writes fenced",
          "[store][postgres][replicas]") {
  TempDatabase db;
  auto a_store = StoreOwnedBy(db.uri(), "a");
  auto b_store = StoreOwnedBy(db.uri(), "b");
  auto a = ClaimsOf(db.uri(), "a", 1000);
  auto b = ClaimsOf(db.uri(), "b", 1000);
  REQUIRE(a->Renew(1000).ok());  // a's lease: until 2000
  REQUIRE(b->Renew(1000).ok());
  // a holds: a batch run with rows, a live run running, a claimed one not started, a study.
  RunRecord batch = QueuedRun("r_batch");
  RunRecord live = QueuedRun("r_live", RunMode::kLive);
  RunRecord waiting = QueuedRun("r_waiting");
  RunRecord theirs = QueuedRun("r_b");
  for (RunRecord* r : {&batch, &live, &waiting}) {
    r->owner = "a";
    REQUIRE(a_store->Insert(*r).ok());
  }
  theirs.owner = "b";
  REQUIRE(b_store->Insert(theirs).ok());
  REQUIRE(a_store->AppendBatch(TwoRows("r_batch", 0, true)).ok());
  live.status = RunStatus::kRunning;
  live.started_ms = 1500;
  REQUIRE(a_store->Update(live).ok());
  {
    pqxx::connection c(db.uri());
    pqxx::work w(c);
    w.exec("INSERT INTO studies (id, scenario, spec, status, members, created_ms, owner) VALUES "
           "('s_a', 'unicycle.straight', '{}', 'running', 1, 1000, 'a')");
    w.commit();
  }
  // Before a's lease ends nothing moves.
  auto early = b->Sweep(1900, false);
  REQUIRE(early.ok());
  CHECK(early->expired.empty());
  CHECK(early->requeued == 0);
  // After it, b's sweep expires a.
  auto swept = b->Sweep(2500, false);
  REQUIRE(swept.ok());
  CHECK(swept->expired == std::vector<std::string>{"a"});
  CHECK(swept->requeued == 2);  // r_batch and r_waiting
  REQUIRE(swept->interrupted.size() == 1);
  CHECK(swept->interrupted[0].id == "r_live");
  CHECK(swept->interrupted[0].status == RunStatus::kInterrupted);
  CHECK(swept->orphaned_studies == 1);
  auto requeued = b_store->Get("r_batch");
  REQUIRE(requeued.ok());
  CHECK(requeued->status == RunStatus::kQueued);
  CHECK(requeued->owner.empty());
  CHECK(requeued->num_samples == 0);
  CHECK(ScalarOf(db.uri(), "SELECT COUNT(*) FROM sample_chunks") == 0);
  CHECK(b_store->Get("r_b")->owner == "b");  // b's own run untouched
  CHECK(ScalarOf(db.uri(), "SELECT COUNT(*) FROM replicas WHERE id = 'a'") == 0);
  CHECK(ScalarOf(db.uri(), "SELECT COUNT(*) FROM studies WHERE owner IS NULL") == 1);

  // b claims r_batch; a, back from a long pause, cannot write into it any more.
  auto claimed = b->ClaimNext(RunMode::kBatch, 2600);
  REQUIRE(claimed.ok());
  REQUIRE(*claimed);
  const std::string id = (*claimed)->id;
  auto late = a_store->AppendBatch(TwoRows(id, 0, true));
  REQUIRE_FALSE(late.ok());
  CHECK(late.error().kind == ServiceError::Kind::kConflict);
  CHECK(late.error().message.find("claimed by replica b") != std::string::npos);
  RunRecord finished = *b_store->Get(id);
  finished.status = RunStatus::kSucceeded;
  auto late_end = a_store->Update(finished);
  REQUIRE_FALSE(late_end.ok());
  CHECK(late_end.error().kind == ServiceError::Kind::kConflict);
  CHECK(b_store->AppendBatch(TwoRows(id, 0, true)).ok());  // the owner writes
  // A queued run nobody holds may be cancelled by anyone.
  auto other = b->ClaimNext(RunMode::kBatch, 2600);  // the second requeued one goes to b too
  REQUIRE(other.ok());
  RunRecord free_run = QueuedRun("r_free");
  REQUIRE(b_store->Insert(free_run).ok());
  free_run.status = RunStatus::kCancelled;
  CHECK(a_store->Update(free_run).ok());
}

TEST_CASE("claims: a restart under the same id takes its previous runs back at once",
          "[store][postgres][replicas]") {
  TempDatabase db;
  auto store = StoreOwnedBy(db.uri(), "a");
  auto before = ClaimsOf(db.uri(), "a", 60'000);
  REQUIRE(before->Renew(1000).ok());  // a lease far from over
  RunRecord run = QueuedRun("r_mine");
  run.owner = "a";
  REQUIRE(store->Insert(run).ok());
  REQUIRE(store->AppendBatch(TwoRows("r_mine", 0, true)).ok());
  auto after = ClaimsOf(db.uri(), "a", 60'000);
  REQUIRE(after->Renew(2000).ok());
  auto not_startup = after->Sweep(2000, false);
  REQUIRE(not_startup.ok());
  CHECK(not_startup->requeued == 0);
  auto startup = after->Sweep(2000, true);
  REQUIRE(startup.ok());
  CHECK(startup->requeued == 1);
  CHECK(startup->expired.empty());  // its own row stays: it is alive
  CHECK(store->Get("r_mine")->status == RunStatus::kQueued);
  // A clean stop hands back what it claimed and did not start.
  auto mine = after->ClaimNext(RunMode::kBatch, 2100);
  REQUIRE(mine.ok());
  REQUIRE(*mine);
  REQUIRE(after->Leave().ok());
  CHECK(store->Get("r_mine")->owner.empty());
  CHECK(ScalarOf(db.uri(), "SELECT COUNT(*) FROM replicas") == 0);
}
