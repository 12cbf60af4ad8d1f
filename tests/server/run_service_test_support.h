#pragma once
// Waiting on a RunService in tests: shared by the jobs, cache and sink tests.
#include <memory>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

#include "domain_test_support.h"
#include "server/handlers/run_requests.h"
#include "server/jobs/run_service.h"

namespace rollout::test {

// A RunService on `store` with options `o`; throws (failing the test) if Create refuses them.
inline std::unique_ptr<server::RunService> MakeRunService(
    const std::shared_ptr<server::RunStore>& store, server::RunServiceOptions o = {}) {
  auto s = server::RunService::Create(store, o);
  if (!s.ok()) throw std::runtime_error(s.error().message);
  return std::move(*s);
}

// The run's last record seen within `timeout_s`: finished (IsFinished) unless the wait timed out.
inline server::RunRecord WaitFinished(server::RunService& service, const std::string& id,
                                      double timeout_s = 60) {
  server::RunRecord last;
  WaitFor([&] {
    auto r = service.Get(id);
    if (r.ok()) last = *r;
    return r.ok() && server::IsFinished(r->status);
  }, timeout_s);
  return last;
}

// A WebSocket command's text, parsed as the run stream's handler does, applied to run `id`.
inline server::ServiceResult<server::LiveState> SendLiveCommand(server::RunService& service,
                                                                const std::string& id,
                                                                const std::string& text) {
  auto command = server::handlers::ParseLiveCommand(text);
  if (!command.ok()) return command.error();
  return service.Control(id, *command);
}

// Submits `request` and waits for the run to finish; REQUIREs both.
inline std::string SubmitAndWaitFinished(server::RunService& service,
                                         const server::SubmitRequest& request) {
  auto run = service.Submit(request);
  REQUIRE(run.ok());
  const std::string id = run->id;
  REQUIRE(server::IsFinished(WaitFinished(service, id).status));
  return id;
}

}  // namespace rollout::test
