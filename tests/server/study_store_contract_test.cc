// What every StudyStore must do (server/studies/study_store.h), run against each implementation
// of StudyStoreFactories() on a real database: round trips, status changes, list filters and
// pages, the unfinished studies of a restart, a study's member table from the runs beside it,
// and deletion of a study with every member's samples and events.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "study_store_factories.h"

namespace {

using namespace rollout::server;
using rollout::test::StudyStoreFactories;
using rollout::test::TempDir;

StudyRecord ContractStudy(const std::string& id, const std::string& scenario,
                          const std::string& label, std::int64_t members) {
  StudyRecord s;
  s.id = id;
  s.scenario = scenario;
  s.label = label;
  // The document is text the store keeps as written (a UTF-8 name, a -0.0, escapes).
  s.spec_text = R"({"scenario":")" + scenario + R"(","label":"\u03bb \"q\"","params":{"x0":[-0.0,1e-300]}})";
  s.members = members;
  s.created_ms = 1714564800000 + members;
  return s;
}

RunRecord MemberRun(const std::string& id, const std::string& study, std::int64_t member) {
  RunRecord r;
  r.id = id;
  r.scenario = "unicycle.circle_start";
  r.system = "unicycle";
  r.created_ms = 1714564800500 + member;
  r.layout.channels = {{"t", "s", "time"}, {"x", "m", "x"}};
  r.layout.output_dt = 0.01;
  r.layout.t_end = 1.0;
  r.study = StudyMembership{study, member};
  r.keep_rows = 1000;
  return r;
}

SampleBatch TwoRows(const std::string& id) {
  SampleBatch b;
  b.run_id = id;
  b.first_index = 0;
  b.width = 2;
  b.values = {0.0, 1.5, 0.01, 1.25};
  b.events = {rollout::core::Event{0.005, "arrival", "reached the target", {{"t", 0.005}}}};
  b.t = 0.01;
  b.progress = 0.01;
  return b;
}

}  // namespace

TEST_CASE("study store contract: a study round-trips and changes status", "[store][studies]") {
  for (const auto& factory : StudyStoreFactories()) {
    DYNAMIC_SECTION(factory.name) {
      TempDir dir;
      auto stores = factory.open(dir);
      StudyRecord a = ContractStudy("s_1714564800000_aaaaaa", "unicycle.straight", "grid \xce\xbb", 36);
      REQUIRE(stores.studies->Insert(a).ok());
      StudyRecord b = ContractStudy("s_1714564800001_bbbbbb", "arm3.no_subtask", "", 5);
      REQUIRE(stores.studies->Insert(b).ok());
      CHECK(a.seq > 0);
      CHECK(b.seq > a.seq);

      auto got = stores.studies->Get(a.id);
      REQUIRE(got.ok());
      CHECK(got->seq == a.seq);
      CHECK(got->scenario == "unicycle.straight");
      CHECK(got->label == "grid \xce\xbb");
      CHECK(got->spec_text == a.spec_text);
      CHECK(got->status == StudyStatus::kQueued);
      CHECK(got->members == 36);
      CHECK(got->created_ms == a.created_ms);
      CHECK(got->finished_ms == 0);

      REQUIRE(stores.studies->UpdateStatus(a.id, StudyStatus::kRunning, 0).ok());
      CHECK(stores.studies->Get(a.id)->status == StudyStatus::kRunning);
      REQUIRE(stores.studies->UpdateStatus(a.id, StudyStatus::kFailed, 1714564809999).ok());
      got = stores.studies->Get(a.id);
      CHECK(got->status == StudyStatus::kFailed);
      CHECK(got->finished_ms == 1714564809999);
      // The other study is untouched.
      CHECK(stores.studies->Get(b.id)->status == StudyStatus::kQueued);

      CHECK(stores.studies->Get("s_none").error().kind == ServiceError::Kind::kNotFound);
      CHECK(stores.studies->UpdateStatus("s_none", StudyStatus::kRunning, 0).error().kind ==
            ServiceError::Kind::kNotFound);
    }
  }
}

TEST_CASE("study store contract: lists filter, page newest first, and refuse a bad limit",
          "[store][studies]") {
  for (const auto& factory : StudyStoreFactories()) {
    DYNAMIC_SECTION(factory.name) {
      TempDir dir;
      auto stores = factory.open(dir);
      // 23 studies: scenarios alternate, every third labelled "mc", statuses cycle.
      const StudyStatus cycle[] = {StudyStatus::kQueued, StudyStatus::kRunning,
                                   StudyStatus::kSucceeded, StudyStatus::kFailed,
                                   StudyStatus::kCancelled};
      std::vector<std::string> ids;
      for (int i = 0; i < 23; ++i) {
        StudyRecord s = ContractStudy("s_17145648000" + std::to_string(10 + i) + "_cccccc",
                                      i % 2 ? "arm3.no_subtask" : "unicycle.straight",
                                      i % 3 == 0 ? "mc" : "", i + 1);
        REQUIRE(stores.studies->Insert(s).ok());
        REQUIRE(stores.studies->UpdateStatus(s.id, cycle[i % 5], 0).ok());
        ids.push_back(s.id);
      }
      // Pages of 4, newest first, every study once.
      StudyFilter f;
      f.limit = 4;
      std::vector<std::string> seen;
      for (int page = 0; page < 10; ++page) {
        auto p = stores.studies->List(f);
        REQUIRE(p.ok());
        CHECK(p->studies.size() <= 4);
        for (const auto& s : p->studies) seen.push_back(s.id);
        if (!p->next_before_seq) break;
        f.before_seq = p->next_before_seq;
      }
      CHECK(seen == std::vector<std::string>(ids.rbegin(), ids.rend()));

      StudyFilter by;
      by.limit = 500;
      by.scenario = "arm3.no_subtask";
      by.label = "mc";
      by.statuses = {StudyStatus::kRunning, StudyStatus::kSucceeded, StudyStatus::kCancelled};
      // Odd i, i % 3 == 0: 3, 9, 15, 21; statuses 3 -> failed, 9 -> cancelled, 15 -> queued,
      // 21 -> running.
      auto p = stores.studies->List(by);
      REQUIRE(p.ok());
      std::vector<std::string> got;
      for (const auto& s : p->studies) got.push_back(s.id);
      CHECK(got == std::vector<std::string>{ids[21], ids[9]});
      CHECK_FALSE(p->next_before_seq.has_value());

      for (int limit : {0, 501}) {
        StudyFilter bad;
        bad.limit = limit;
        auto refused = stores.studies->List(bad);
        REQUIRE_FALSE(refused.ok());
        CHECK(refused.error().kind == ServiceError::Kind::kInvalid);
        CHECK(refused.error().argument == "limit");
      }

      // Unfinished: queued and running ones, oldest first.
      auto unfinished = stores.studies->Unfinished();
      REQUIRE(unfinished.ok());
      std::vector<std::string> open_ids;
      for (const auto& s : *unfinished) open_ids.push_back(s.id);
      std::vector<std::string> expected;
      for (int i = 0; i < 23; ++i) {
        if (i % 5 < 2) expected.push_back(ids[static_cast<size_t>(i)]);
      }
      CHECK(open_ids == expected);
    }
  }
}

TEST_CASE("study store contract: members come from the runs, delete takes their data along",
          "[store][studies]") {
  for (const auto& factory : StudyStoreFactories()) {
    DYNAMIC_SECTION(factory.name) {
      TempDir dir;
      auto stores = factory.open(dir);
      StudyRecord a = ContractStudy("s_1714564800000_dddddd", "unicycle.circle_start", "", 3);
      StudyRecord b = ContractStudy("s_1714564800001_eeeeee", "unicycle.circle_start", "", 1);
      REQUIRE(stores.studies->Insert(a).ok());
      REQUIRE(stores.studies->Insert(b).ok());
      // Members 2, 0 of a (inserted out of order), 1 twice (an interrupted run and its rerun),
      // member 0 of b, and a person's run.
      for (auto [id, member] : std::vector<std::pair<std::string, int>>{
               {"r_a2", 2}, {"r_a0", 0}, {"r_a1_old", 1}, {"r_a1", 1}}) {
        RunRecord r = MemberRun(id, a.id, member);
        REQUIRE(stores.runs->Insert(r).ok());
        REQUIRE(stores.runs->AppendBatch(TwoRows(id)).ok());
      }
      RunRecord b0 = MemberRun("r_b0", b.id, 0);
      REQUIRE(stores.runs->Insert(b0).ok());
      REQUIRE(stores.runs->AppendBatch(TwoRows("r_b0")).ok());
      RunRecord person = MemberRun("r_person", "", 0);
      person.study.reset();
      REQUIRE(stores.runs->Insert(person).ok());

      auto a0 = stores.runs->Get("r_a0");
      a0->status = RunStatus::kSucceeded;
      a0->summary = rollout::core::Summary{{"arrival_time", 1.0000000000000002},
                                           {"final_error", -0.0},
                                           {"overshoot", std::nan("")}};
      REQUIRE(stores.runs->Update(*a0).ok());
      auto old = stores.runs->Get("r_a1_old");
      old->status = RunStatus::kInterrupted;
      REQUIRE(stores.runs->Update(*old).ok());

      auto members = stores.studies->Members(a.id);
      REQUIRE(members.ok());
      REQUIRE(members->size() == 4);
      CHECK((*members)[0].member == 0);
      CHECK((*members)[0].run_id == "r_a0");
      CHECK((*members)[0].status == RunStatus::kSucceeded);
      REQUIRE((*members)[0].summary.has_value());
      const auto& summary = *(*members)[0].summary;
      REQUIRE(summary.size() == 3);
      CHECK(summary[0].first == "arrival_time");
      CHECK(summary[0].second == 1.0000000000000002);
      CHECK(std::signbit(summary[1].second));
      CHECK(std::isnan(summary[2].second));
      // Member 1: both runs, in insertion order; the service keeps one and deletes the other.
      CHECK((*members)[1].member == 1);
      CHECK((*members)[1].run_id == "r_a1_old");
      CHECK((*members)[1].status == RunStatus::kInterrupted);
      CHECK((*members)[2].run_id == "r_a1");
      CHECK((*members)[2].status == RunStatus::kQueued);
      CHECK_FALSE((*members)[2].summary.has_value());
      CHECK((*members)[3].member == 2);
      CHECK(stores.studies->Members("s_none")->empty());

      REQUIRE(stores.studies->Delete(a.id).ok());
      CHECK(stores.studies->Get(a.id).error().kind == ServiceError::Kind::kNotFound);
      for (const char* id : {"r_a0", "r_a1", "r_a1_old", "r_a2"}) {
        CHECK(stores.runs->Get(id).error().kind == ServiceError::Kind::kNotFound);
      }
      CHECK(stores.studies->Members(a.id)->empty());
      // The other study, its member's samples and events, and the person's run are intact.
      CHECK(stores.studies->Get(b.id).ok());
      CHECK(stores.runs->Get("r_person").ok());
      SampleRange all;
      auto rows = stores.runs->ReadSamples("r_b0", all);
      REQUIRE(rows.ok());
      CHECK(rows->values == std::vector<double>{0.0, 1.5, 0.01, 1.25});
      CHECK(stores.runs->ReadEvents("r_b0", 0, 10)->size() == 1);
      CHECK(stores.runs->IntegrityCheck().value() == "ok");
      CHECK(stores.studies->Delete(a.id).error().kind == ServiceError::Kind::kNotFound);
    }
  }
}
