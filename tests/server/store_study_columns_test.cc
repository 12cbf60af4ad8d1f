// The study columns of every run store (SQLite migration 5, PostgreSQL migration 3;
// server/studies/): a member run keeps its study, member index and row bound, and
// RunFilter::study lists a study's members. Run against each of RunStoreFactories().
#include <catch2/catch.hpp>

#include <set>

#include "run_store_factories.h"

namespace {

using namespace rollout::server;
using rollout::test::RunStoreFactories;
using rollout::test::TempDir;

RunRecord StudyColumnsRun(const std::string& id, std::int64_t created_ms) {
  RunRecord r;
  r.id = id;
  r.scenario = "unicycle.straight";
  r.system = "unicycle";
  r.created_ms = created_ms;
  r.layout.channels = {{"t", "s", "time"}, {"x", "m", "x"}};
  r.layout.output_dt = 0.01;
  r.layout.t_end = 1.0;
  return r;
}

}  // namespace

TEST_CASE("store: a study member keeps its study, index and row bound, listed by study",
          "[store][studies]") {
  for (const auto& factory : RunStoreFactories()) {
    DYNAMIC_SECTION(factory.name) {
      TempDir dir;
      auto store = factory.open(dir);
      for (int i = 0; i < 7; ++i) {
        RunRecord r = StudyColumnsRun("r_m" + std::to_string(i), 2000 + i);
        // Members 0..4 of s_a (keep = summary: no rows), 0..1 of s_b (at most 1000 rows).
        r.study = StudyMembership{i < 5 ? "s_a" : "s_b", i < 5 ? i : i - 5};
        r.keep_rows = i < 5 ? 0 : 1000;
        REQUIRE(store->Insert(r).ok());
      }
      RunRecord plain = StudyColumnsRun("r_plain", 3000);
      REQUIRE(store->Insert(plain).ok());

      auto member = store->Get("r_m6");
      REQUIRE(member.ok());
      REQUIRE(member->study.has_value());
      CHECK(member->study->study == "s_b");
      CHECK(member->study->member == 1);
      CHECK(member->keep_rows == 1000);
      // Update does not touch what the run is a member of.
      member->status = RunStatus::kSucceeded;
      REQUIRE(store->Update(*member).ok());
      CHECK(store->Get("r_m6")->study == member->study);
      auto other = store->Get("r_plain");
      REQUIRE(other.ok());
      CHECK_FALSE(other->study.has_value());
      CHECK(other->keep_rows == -1);

      RunFilter f;
      f.limit = 500;
      f.study = "s_a";
      auto page = store->List(f);
      REQUIRE(page.ok());
      REQUIRE(page->runs.size() == 5);
      std::set<std::int64_t> members;
      for (const auto& r : page->runs) {
        REQUIRE(r.study.has_value());
        CHECK(r.study->study == "s_a");
        CHECK(r.keep_rows == 0);
        members.insert(r.study->member);
      }
      CHECK(members == std::set<std::int64_t>{0, 1, 2, 3, 4});
      // Recovery returns a queued member with its study and row bound (it is run again as one).
      auto queued = store->Recover(9000);
      REQUIRE(queued.ok());
      bool found = false;
      for (const auto& r : *queued) {
        if (r.id != "r_m5") continue;
        found = true;
        REQUIRE(r.study.has_value());
        CHECK(r.study->study == "s_b");
        CHECK(r.study->member == 0);
        CHECK(r.keep_rows == 1000);
      }
      CHECK(found);
      f.study = "s_none";
      CHECK(store->List(f)->runs.empty());
    }
  }
}
