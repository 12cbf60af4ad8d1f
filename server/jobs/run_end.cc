#include "server/jobs/run_end.h"

namespace rollout::server {

RunEnd ClassifyRunEnd(const RunEndFacts& f) {
  auto failed = [](std::string code, std::string message) {
    return RunEnd{RunStatus::kFailed, RunError{std::move(code), std::move(message)}};
  };
  if (f.exception) return failed("internal", "the simulation threw: " + *f.exception);
  if (f.store_error) return failed("store", "storage failed: " + *f.store_error);
  if (f.limit && !f.cancelled && !f.shutting_down) return failed("limit", *f.limit);
  if (f.sim.reason == core::EndReason::kCancelled) {
    if (f.shutting_down && !f.cancelled) {
      return {RunStatus::kInterrupted,
              RunError{"interrupted", "the server shut down while the run was running"}};
    }
    return {RunStatus::kCancelled, RunError{"cancelled", f.sim.message}};
  }
  if (f.sim.ok()) return {RunStatus::kSucceeded, std::nullopt};
  return failed(core::ToString(f.sim.reason), f.sim.message);
}

}  // namespace rollout::server
