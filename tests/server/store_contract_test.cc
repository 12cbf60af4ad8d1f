// What every RunStore must do (server/store/run_store.h), run against each implementation of
// RunStoreFactories() on a real database: typed round trips (bit-exact samples, the record's core
// values), list filters and pages, recovery, delete, and refusals that name the argument.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "rollout/api/codec.h"
#include "run_store_factories.h"

namespace {

using namespace rollout::server;
using rollout::test::RunStoreFactories;
using rollout::test::TempDir;

RunRecord ContractRun(const std::string& id, std::int64_t created_ms) {
  RunRecord r;
  r.id = id;
  r.scenario = "unicycle.straight";
  r.system = "unicycle";
  r.params.Set("k", 1.5);
  r.params.Set("gamma_mode", std::string("exact"));
  r.params.Set("q0", std::vector<double>{0.1, 0.2});
  r.seed = 42;
  r.mode = RunMode::kLive;
  r.speed = 2.5;
  r.label = "bench \xce\xbb";  // UTF-8 survives
  r.created_ms = created_ms;
  r.layout.channels = {{"t", "s", "time"}, {"x", "m", "x"}, {"y", "m", "y"}};
  r.layout.settable_states = {"x", "y"};
  r.layout.output_dt = 0.001;
  r.layout.t_end = 1.0;
  return r;
}

// Rows [t, x, y] with awkward doubles: they must come back bit for bit.
std::vector<double> ContractRows(std::int64_t first, std::int64_t n) {
  std::vector<double> v;
  for (std::int64_t i = first; i < first + n; ++i) {
    v.push_back(static_cast<double>(i) * 1e-3);
    v.push_back(std::sin(static_cast<double>(i)) / 3.0);
    v.push_back(i % 3 == 0 ? -0.0 : (i % 3 == 1 ? 5e-324 : 1.7976931348623157e308));
  }
  return v;
}

SampleBatch ContractBatch(const std::string& id, std::int64_t first, std::int64_t n,
                          std::vector<rollout::core::Event> events = {}) {
  SampleBatch b;
  b.run_id = id;
  b.first_index = first;
  b.width = 3;
  b.values = ContractRows(first, n);
  b.events = std::move(events);
  b.t = static_cast<double>(first + n - 1) * 1e-3;
  b.progress = b.t;
  return b;
}

}  // namespace

TEST_CASE("store contract: a run's record, samples and events round-trip exactly", "[store]") {
  using rollout::api::ToJson;  // core values compare through the codec
  for (const auto& factory : RunStoreFactories()) {
    DYNAMIC_SECTION(factory.name) {
      TempDir dir;
      auto store = factory.open(dir);
      RunRecord r = ContractRun("r_1", 1714564800123);
      REQUIRE(store->Insert(r).ok());
      CHECK(r.seq > 0);
      RunRecord dup = ContractRun("r_1", 1);
      CHECK(store->Insert(dup).error().kind == ServiceError::Kind::kConflict);

      rollout::core::Event e1{0.25, "reversal", "time-scale reversal", {{"tau", 0.5}, {"k", 2}}};
      rollout::core::Event e2{0.75, "disturbance", "live state reset", {{"x", 8}}};
      REQUIRE(store->AppendBatch(ContractBatch("r_1", 0, 500, {e1})).ok());
      REQUIRE(store->AppendBatch(ContractBatch("r_1", 500, 500, {e2})).ok());
      REQUIRE(store->AppendBatch(ContractBatch("r_1", 1000, 1)).ok());
      // A batch that does not continue the run is refused and changes nothing.
      CHECK(store->AppendBatch(ContractBatch("r_1", 2000, 10)).error().kind ==
            ServiceError::Kind::kInternal);
      CHECK(store->AppendBatch(ContractBatch("nope", 0, 10)).error().kind ==
            ServiceError::Kind::kNotFound);

      r.status = RunStatus::kSucceeded;
      r.t = 1.0;
      r.progress = 1.0;
      r.started_ms = 1714564800200;
      r.finished_ms = 1714564801200;
      // A non-finite figure is kept as "no number" (NaN back).
      r.summary = rollout::core::Summary{{"final_error", 1e-9},
                                         {"overshoot", std::numeric_limits<double>::quiet_NaN()},
                                         {"reversals", 2}};
      r.error = RunError{"cancelled", "stopped by the user"};
      rollout::core::SimStatus end;
      end.reason = rollout::core::EndReason::kDiverged;
      end.t = 0.5;
      end.state_index = 2;
      end.state_name = "theta";
      end.cpu_time_s = 0.0123;
      end.message = "diverged at t = 0.5";
      r.end = end;
      REQUIRE(store->Update(r).ok());

      auto got = store->Get("r_1");
      REQUIRE(got.ok());
      CHECK(got->seq == r.seq);
      CHECK(got->id == r.id);
      CHECK(got->scenario == r.scenario);
      CHECK(got->system == r.system);
      CHECK(ToJson(got->params) == ToJson(r.params));
      CHECK(got->seed == 42u);
      CHECK(got->mode == RunMode::kLive);
      CHECK(got->speed == 2.5);
      CHECK(got->label == r.label);
      CHECK(got->status == RunStatus::kSucceeded);
      CHECK(got->created_ms == r.created_ms);
      CHECK(got->started_ms == r.started_ms);
      CHECK(got->finished_ms == r.finished_ms);
      CHECK(got->num_samples == 1001);  // the counters are the store's (AppendBatch)
      CHECK(got->num_events == 2);
      CHECK(got->t == 1.0);
      CHECK(ToJson(got->layout) == ToJson(r.layout));
      REQUIRE(got->summary.has_value());
      REQUIRE(got->summary->size() == 3);
      CHECK(std::isnan(got->summary->at(1).second));
      CHECK(ToJson(*got->summary) == ToJson(*r.summary));
      CHECK(got->error == r.error);
      REQUIRE(got->end.has_value());
      CHECK(got->end->reason == rollout::core::EndReason::kDiverged);
      CHECK(got->end->state_index == 2);
      CHECK(got->end->cpu_time_s == 0.0123);
      CHECK(ToJson(*got->end) == ToJson(end));

      auto all = store->ReadSamples("r_1", {});
      REQUIRE(all.ok());
      REQUIRE(all->rows() == 1001);
      REQUIRE(all->width == 3);
      const std::vector<double> expected = ContractRows(0, 1001);
      REQUIRE(all->values.size() == expected.size());
      // Bit-exact, including -0.0 and the smallest denormal.
      CHECK(std::memcmp(all->values.data(), expected.data(), expected.size() * sizeof(double)) ==
            0);
      for (std::int64_t i = 0; i < all->rows(); ++i) {
        REQUIRE(all->indices[static_cast<size_t>(i)] == i);
      }

      SampleRange sub;
      sub.t_from = 0.1;
      sub.t_to = 0.6;
      sub.every = 10;
      sub.columns = {0, 2};
      auto part = store->ReadSamples("r_1", sub);
      REQUIRE(part.ok());
      CHECK(part->width == 2);
      // Indices 100..600 that are multiples of 10: the bounds compare stored doubles, and
      // 100 * 1e-3 == 0.1 and 600 * 1e-3 == 0.6 in binary64, so both ends are included.
      REQUIRE(part->rows() == 51);
      CHECK(part->indices.front() == 100);
      CHECK(part->indices.back() == 600);
      CHECK(part->values[1] == expected[100 * 3 + 2]);

      auto events = store->ReadEvents("r_1", 0, std::numeric_limits<std::int64_t>::max());
      REQUIRE(events.ok());
      REQUIRE(events->size() == 2);
      CHECK((*events)[0].t == 0.25);
      CHECK((*events)[0].type == "reversal");
      CHECK((*events)[0].detail == "time-scale reversal");
      CHECK((*events)[0].values == e1.values);
      CHECK((*events)[1].values == e2.values);
      auto tail = store->ReadEvents("r_1", 1, 2);
      REQUIRE(tail.ok());
      REQUIRE(tail->size() == 1);
      CHECK(tail->front().type == "disturbance");

      CHECK(store->Get("nope").error().kind == ServiceError::Kind::kNotFound);
      CHECK(*store->IntegrityCheck() == "ok");
    }
  }
}

TEST_CASE("store contract: a batch may start the run, and Finish stores the last batch with the final record or nothing", "[store]") {
  for (const auto& factory : RunStoreFactories()) {
    DYNAMIC_SECTION(factory.name) {
      TempDir dir;
      auto store = factory.open(dir);
      RunRecord r = ContractRun("r_fin", 1714564800000);
      REQUIRE(store->Insert(r).ok());

      // A batch of progress alone, carrying the start: status running, started_ms stored,
      // no rows, no events.
      SampleBatch start = ContractBatch("r_fin", 0, 0);
      start.t = 0.125;
      start.progress = 0.125;
      start.started_ms = 1714564800042;
      REQUIRE(store->AppendBatch(start).ok());
      auto running = store->Get("r_fin");
      REQUIRE(running.ok());
      CHECK(running->status == RunStatus::kRunning);
      CHECK(running->started_ms == 1714564800042);
      CHECK(running->num_samples == 0);
      CHECK(running->t == 0.125);
      REQUIRE(store->AppendBatch(ContractBatch("r_fin", 0, 10)).ok());

      RunRecord final_record = r;
      final_record.status = RunStatus::kSucceeded;
      final_record.started_ms = 1714564800042;
      final_record.finished_ms = 1714564800999;
      final_record.t = 1.0;
      final_record.progress = 1.0;
      final_record.summary = rollout::core::Summary{{"final_error", 2.5e-7}};

      // A last batch that does not continue the run: refused, and the final record with it.
      CHECK(store->Finish(ContractBatch("r_fin", 11, 5), final_record).error().kind ==
            ServiceError::Kind::kInternal);
      // A batch of another run: refused.
      CHECK(store->Finish(ContractBatch("other", 10, 5), final_record).error().kind ==
            ServiceError::Kind::kInternal);
      auto unchanged = store->Get("r_fin");
      REQUIRE(unchanged.ok());
      CHECK(unchanged->status == RunStatus::kRunning);
      CHECK(unchanged->num_samples == 10);
      CHECK(!unchanged->summary.has_value());

      rollout::core::Event reached{0.99, "target_reached", "within tolerance", {{"e", 2.5e-7}}};
      REQUIRE(store->Finish(ContractBatch("r_fin", 10, 5, {reached}), final_record).ok());
      auto done = store->Get("r_fin");
      REQUIRE(done.ok());
      CHECK(done->status == RunStatus::kSucceeded);
      CHECK(done->started_ms == 1714564800042);
      CHECK(done->finished_ms == 1714564800999);
      CHECK(done->num_samples == 15);
      CHECK(done->num_events == 1);
      REQUIRE(done->summary.has_value());
      CHECK(done->summary->at(0).second == 2.5e-7);
      auto rows = store->ReadSamples("r_fin", {});
      REQUIRE(rows.ok());
      const std::vector<double> expected = ContractRows(0, 15);
      REQUIRE(rows->values.size() == expected.size());
      CHECK(std::memcmp(rows->values.data(), expected.data(), expected.size() * sizeof(double)) == 0);
      auto events = store->ReadEvents("r_fin", 0, 10);
      REQUIRE(events.ok());
      REQUIRE(events->size() == 1);
      CHECK(events->front().type == "target_reached");
      // Of a run that is not there: refused.
      RunRecord ghost = final_record;
      ghost.id = "ghost";
      CHECK(store->Finish(ContractBatch("ghost", 0, 1), ghost).error().kind ==
            ServiceError::Kind::kNotFound);
      CHECK(*store->IntegrityCheck() == "ok");
    }
  }
}

TEST_CASE("store contract: a refused argument is named, with no request pointer", "[store]") {
  for (const auto& factory : RunStoreFactories()) {
    DYNAMIC_SECTION(factory.name) {
      TempDir dir;
      auto store = factory.open(dir);
      RunRecord r = ContractRun("r_1", 1);
      REQUIRE(store->Insert(r).ok());
      REQUIRE(store->AppendBatch(ContractBatch("r_1", 0, 100)).ok());
      auto argument_of = [](const ServiceError& e) {
        CHECK(e.kind == ServiceError::Kind::kInvalid);
        CHECK(e.errors.empty());  // pointers are the handlers' to give
        CHECK_THAT(e.message, Catch::StartsWith(e.argument + " "));
        return e.argument;
      };
      RunFilter f;
      f.limit = 0;
      CHECK(argument_of(store->List(f).error()) == "limit");
      f.limit = 501;
      CHECK(argument_of(store->List(f).error()) == "limit");
      f = {};
      f.summary_key = "a'b";
      CHECK(argument_of(store->List(f).error()) == "summary_key");
      SampleRange range;
      range.every = 0;
      CHECK(argument_of(store->ReadSamples("r_1", range).error()) == "every");
      range = {};
      range.max_values = 100;  // 100 rows x 3 values
      CHECK(argument_of(store->ReadSamples("r_1", range).error()) == "max_values");
    }
  }
}

TEST_CASE("store contract: list filters and pages, newest first, no gaps", "[store]") {
  for (const auto& factory : RunStoreFactories()) {
    DYNAMIC_SECTION(factory.name) {
      TempDir dir;
      auto store = factory.open(dir);
      const std::vector<std::string> scenarios = {"a.one", "b.two", "a.three"};
      for (int i = 0; i < 37; ++i) {
        RunRecord r = ContractRun("r_" + std::to_string(i), 1000 + i * 10);
        r.scenario = scenarios[static_cast<size_t>(i % 3)];
        r.system = r.scenario.substr(0, 1);
        r.label = i % 2 ? "odd" : "even";
        REQUIRE(store->Insert(r).ok());
        r.status = i % 4 == 0 ? RunStatus::kSucceeded
                              : (i % 4 == 1 ? RunStatus::kFailed : RunStatus::kCancelled);
        r.summary = rollout::core::Summary{{"final_error", i * 0.1}};
        REQUIRE(store->Update(r).ok());
      }

      for (int limit : {1, 5, 36, 37, 50}) {
        RunFilter f;
        f.limit = limit;
        std::vector<std::int64_t> seqs;
        std::set<std::string> ids;
        for (int page = 0; page < 100; ++page) {
          auto p = store->List(f);
          REQUIRE(p.ok());
          CHECK(p->runs.size() <= static_cast<size_t>(limit));
          for (const auto& r : p->runs) {
            seqs.push_back(r.seq);
            ids.insert(r.id);
          }
          if (!p->next_before_seq) break;
          f.before_seq = p->next_before_seq;
        }
        CHECK(ids.size() == 37);  // no duplicate, no gap
        REQUIRE(seqs.size() == 37);
        for (size_t i = 1; i < seqs.size(); ++i) CHECK(seqs[i] < seqs[i - 1]);  // newest first
      }

      auto count = [&](RunFilter f) {
        f.limit = 500;
        auto p = store->List(f);
        REQUIRE(p.ok());
        return p->runs.size();
      };
      RunFilter f;
      f.scenario = "b.two";
      CHECK(count(f) == 12);  // i = 1, 4, ..., 34
      f = {};
      f.system = "a";
      CHECK(count(f) == 25);
      f = {};
      f.statuses = {RunStatus::kSucceeded, RunStatus::kFailed};
      CHECK(count(f) == 19);  // i % 4 in {0, 1}: 10 + 9
      f = {};
      f.label = "odd";
      CHECK(count(f) == 18);
      f = {};
      f.created_from_ms = 1100;  // i >= 10
      f.created_to_ms = 1200;    // i < 20
      CHECK(count(f) == 10);
      f = {};
      f.summary_key = "final_error";
      f.summary_min = 1.0;   // i * 0.1 >= 1.0 -> i >= 10 (0.1 * 10 == 1.0 exactly in doubles)
      f.summary_max = 2.05;  // i <= 20
      CHECK(count(f) == 11);
      f = {};
      f.summary_key = "no_such_figure";
      CHECK(count(f) == 0);
    }
  }
}

TEST_CASE("store contract: recovery interrupts running runs and re-queues queued ones oldest first",
          "[store]") {
  for (const auto& factory : RunStoreFactories()) {
    DYNAMIC_SECTION(factory.name) {
      TempDir dir;
      auto store = factory.open(dir);
      for (const char* id : {"r_a", "r_b", "r_c"}) {
        RunRecord r = ContractRun(id, 1);
        REQUIRE(store->Insert(r).ok());
      }
      RunRecord b = *store->Get("r_b");
      b.status = RunStatus::kRunning;
      REQUIRE(store->Update(b).ok());
      REQUIRE(store->AppendBatch(ContractBatch("r_b", 0, 10)).ok());
      auto queued = store->Recover(99);
      REQUIRE(queued.ok());
      REQUIRE(queued->size() == 2);
      CHECK((*queued)[0].id == "r_a");
      CHECK((*queued)[1].id == "r_c");
      auto interrupted = store->Get("r_b");
      REQUIRE(interrupted.ok());
      CHECK(interrupted->status == RunStatus::kInterrupted);
      CHECK(interrupted->finished_ms == 99);
      REQUIRE(interrupted->error.has_value());
      CHECK(interrupted->error->code == "interrupted");
      CHECK(interrupted->num_samples == 10);  // its samples are kept
    }
  }
}

TEST_CASE("store contract: delete removes the run, its samples and its events", "[store]") {
  for (const auto& factory : RunStoreFactories()) {
    DYNAMIC_SECTION(factory.name) {
      TempDir dir;
      auto store = factory.open(dir);
      RunRecord keep = ContractRun("r_keep", 1);
      RunRecord gone = ContractRun("r_gone", 2);
      REQUIRE(store->Insert(keep).ok());
      REQUIRE(store->Insert(gone).ok());
      rollout::core::Event e{0.1, "stop", "", {}};
      REQUIRE(store->AppendBatch(ContractBatch("r_keep", 0, 100, {e})).ok());
      REQUIRE(store->AppendBatch(ContractBatch("r_gone", 0, 100, {e})).ok());
      REQUIRE(store->Delete("r_gone").ok());
      CHECK(store->Get("r_gone").error().kind == ServiceError::Kind::kNotFound);
      CHECK(store->ReadSamples("r_gone", {}).error().kind == ServiceError::Kind::kNotFound);
      CHECK(store->ReadEvents("r_gone").error().kind == ServiceError::Kind::kNotFound);
      CHECK(store->Delete("r_gone").error().kind == ServiceError::Kind::kNotFound);
      CHECK(store->ReadSamples("r_keep", {})->rows() == 100);
      CHECK(store->ReadEvents("r_keep", 0, 10)->size() == 1);
    }
  }
}
