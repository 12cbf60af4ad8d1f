#pragma once
// Helpers of the store/jobs/stream tests: a temporary folder with a real SQLite file, and the
// choice of a fast registered scenario.
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "server/jobs/run_service.h"
#include "rollout/core/scenario.h"
#include "server/store/sqlite_run_store.h"
#include "temp_dir.h"

namespace rollout::test {

inline std::shared_ptr<server::SqliteRunStore> OpenStore(const std::string& path,
                                                         server::SqliteStoreOptions o = {}) {
  auto s = server::SqliteRunStore::Open(path, o);
  if (!s.ok()) throw std::runtime_error(s.error().message);
  return std::shared_ptr<server::SqliteRunStore>(std::move(*s));
}

// The fast scenario the service tests run: unicycle.straight (~1 s at its default duration).
// REQUIREd to be registered, so a renamed scenario fails the tests instead of skipping them.
inline std::string FastScenario() {
  const std::string id = "unicycle.straight";
  REQUIRE(core::FindScenario(id) != nullptr);
  return id;
}

// A request for `id` lasting `duration` s (if the scenario has that parameter), with samples at
// every control period when `dense` (if it has output_dt).
inline server::SubmitRequest MakeRequest(const std::string& id, double duration, bool dense = false) {
  server::SubmitRequest r;
  r.scenario = id;
  const core::Scenario* s = core::FindScenario(id);
  if (s != nullptr && s->info.FindParam("duration") != nullptr) r.params["duration"] = duration;
  if (dense && s != nullptr && s->info.FindParam("output_dt") != nullptr) {
    r.params["output_dt"] = 0.0;
  }
  return r;
}

// Polls `done` every 2 ms for at most `timeout_s`.
inline bool WaitFor(const std::function<bool()>& done, double timeout_s = 20.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return done();
}

}  // namespace rollout::test
