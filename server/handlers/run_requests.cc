#include "server/handlers/run_requests.h"

namespace rollout::server::handlers {

SubmitRequest ToSubmitRequest(api::RunRequest request) {
  return {std::move(request.scenario),
          std::move(request.params),
          request.mode == api::RunMode::kLive ? RunMode::kLive : RunMode::kBatch,
          request.speed,
          request.seed,
          std::move(request.label)};
}

}  // namespace rollout::server::handlers
