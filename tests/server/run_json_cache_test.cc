// The cache of finished runs' JSON (jobs/run_json_cache.h) behind GET /api/runs/{id}: a cached
// text equals one built fresh from the store, a delete makes the next read a 404, a run's text
// follows its status, the bound holds, and a read that raced with a delete cannot re-insert.
#include <catch2/catch.hpp>

#include "rollout/api/codec.h"
#include "domain_test_support.h"
#include "run_service_test_support.h"
#include "server/codec/run_json.h"
#include "server/jobs/run_json_cache.h"
#include "server/jobs/run_service.h"

namespace {

using namespace rollout::server;
using rollout::api::Json;
using rollout::test::FastScenario;
using rollout::test::MakeRequest;
using rollout::test::OpenStore;
using rollout::test::TempDir;
using rollout::test::WaitFor;

std::unique_ptr<RunService> CacheTestService(const std::shared_ptr<RunStore>& store,
                                        RunServiceOptions o = {}) {
  auto s = RunService::Create(store, o);
  if (!s.ok()) throw std::runtime_error(s.error().message);
  return std::move(*s);
}

// The text GET /api/runs/{id} would send without any cache: the store's record, dumped.
std::string CacheFreshText(RunStore& store, const std::string& id) {
  auto r = store.Get(id);
  REQUIRE(r.ok());
  return DumpRunJson(*r);
}

std::string CacheFinishedRun(RunService& service, const rollout::server::SubmitRequest& request) {
  return rollout::test::SubmitAndWaitFinished(service, request);
}

std::string CacheStatusIn(const std::string& text) { return Json::parse(text).at("status"); }

}  // namespace

TEST_CASE("run json cache: a cached text equals a freshly built one", "[cache]") {
  const std::string scenario = FastScenario();  // REQUIREs it to be registered
  TempDir dir;
  auto store = OpenStore(dir.file("runs.db"));
  auto service = CacheTestService(store);
  const std::string id = CacheFinishedRun(*service, MakeRequest(scenario, 0.5));
  REQUIRE(service->run_json_cache().size() == 0);

  auto first = service->GetJson(id);
  REQUIRE(first.ok());
  CHECK(service->run_json_cache().size() == 1);
  auto second = service->GetJson(id);
  REQUIRE(second.ok());
  // The same shared text: the second read was a hit, not a rebuild.
  CHECK(second->get() == first->get());
  CHECK(**second == CacheFreshText(*store, id));
  CHECK(CacheStatusIn(**second) == "succeeded");
  CHECK(Json::parse(**second).at("id") == id);
}

TEST_CASE("run json cache: a delete makes the next read 404", "[cache]") {
  const std::string scenario = FastScenario();  // REQUIREs it to be registered
  TempDir dir;
  auto store = OpenStore(dir.file("runs.db"));
  auto service = CacheTestService(store);
  const std::string id = CacheFinishedRun(*service, MakeRequest(scenario, 0.5));
  REQUIRE(service->GetJson(id).ok());
  REQUIRE(service->run_json_cache().size() == 1);
  REQUIRE(service->Delete(id).ok());
  CHECK(service->run_json_cache().size() == 0);
  auto gone = service->GetJson(id);
  REQUIRE(!gone.ok());
  CHECK(gone.error().kind == ServiceError::Kind::kNotFound);
}

TEST_CASE("run json cache: the text follows the status and unfinished runs are not cached",
          "[cache]") {
  const std::string scenario = FastScenario();  // REQUIREs it to be registered
  TempDir dir;
  auto store = OpenStore(dir.file("runs.db"));
  auto service = CacheTestService(store);
  // A live run paced at 1/20 of real time lasts long enough to be read while it runs.
  auto request = MakeRequest(scenario, 5.0);
  request.mode = rollout::server::RunMode::kLive;
  request.speed = 0.05;
  auto run = service->Submit(request);
  REQUIRE(run.ok());
  const std::string id = run->id;
  REQUIRE(WaitFor([&] {
    auto r = service->Get(id);
    return r.ok() && r->status == RunStatus::kRunning && r->num_samples > 0;
  }));
  auto running = service->GetJson(id);
  REQUIRE(running.ok());
  CHECK(CacheStatusIn(**running) == "running");
  CHECK(service->run_json_cache().size() == 0);
  // A running run's text is rebuilt each time: its progress moves between two reads.
  REQUIRE(WaitFor([&] {
    auto later = service->GetJson(id);
    return later.ok() && Json::parse(**later).at("samples") !=
                             Json::parse(**running).at("samples");
  }));

  REQUIRE(service->Cancel(id).ok());
  REQUIRE(WaitFor([&] {
    auto r = service->Get(id);
    return r.ok() && IsFinished(r->status);
  }));
  auto cancelled = service->GetJson(id);
  REQUIRE(cancelled.ok());
  CHECK(CacheStatusIn(**cancelled) == "cancelled");
  CHECK(**cancelled != **running);
  CHECK(**cancelled == CacheFreshText(*store, id));
  CHECK(service->run_json_cache().size() == 1);
}

TEST_CASE("run json cache: the bound evicts the least recently used", "[cache]") {
  const std::string scenario = FastScenario();  // REQUIREs it to be registered
  TempDir dir;
  auto store = OpenStore(dir.file("runs.db"));
  RunServiceOptions options;
  options.run_cache_entries = 2;
  auto service = CacheTestService(store, options);
  const std::string a = CacheFinishedRun(*service, MakeRequest(scenario, 0.2));
  const std::string b = CacheFinishedRun(*service, MakeRequest(scenario, 0.2));
  const std::string c = CacheFinishedRun(*service, MakeRequest(scenario, 0.2));
  auto text_a = service->GetJson(a);
  REQUIRE(text_a.ok());
  REQUIRE(service->GetJson(b).ok());
  REQUIRE(service->GetJson(a).ok());  // a is now the most recently used; b goes next
  REQUIRE(service->GetJson(c).ok());
  CHECK(service->run_json_cache().size() == 2);
  CHECK(service->run_json_cache().Find(a) != nullptr);
  CHECK(service->run_json_cache().Find(b) == nullptr);
  CHECK(service->run_json_cache().Find(c) != nullptr);
  // An evicted run is simply rebuilt, and equal to its fresh text.
  auto text_b = service->GetJson(b);
  REQUIRE(text_b.ok());
  CHECK(**text_b == CacheFreshText(*store, b));
}

TEST_CASE("run json cache: a read that raced with a delete does not re-insert", "[cache]") {
  RunJsonCache cache(8);
  auto body = std::make_shared<const std::string>("{\"id\":\"r_1\"}");
  // A reader took the generation, read the store (the run was still there)...
  const std::uint64_t before_read = cache.generation();
  // ...then the run was deleted and invalidated before the reader inserted.
  cache.Invalidate("r_1");
  cache.Insert("r_1", body, before_read);
  CHECK(cache.Find("r_1") == nullptr);
  CHECK(cache.size() == 0);
  // A read that started after the invalidation does insert.
  cache.Insert("r_1", body, cache.generation());
  CHECK(cache.Find("r_1") == body);
  CHECK(cache.size() == 1);
}
