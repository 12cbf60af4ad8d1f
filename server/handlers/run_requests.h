#pragma once
// The requests of the run endpoints, parsed into the typed requests RunService takes.
#include "rollout/api/run_request.h"
#include "server/jobs/run_service.h"

namespace rollout::server::handlers {

// POST /api/runs, as api::ParseRunRequest gave it.
SubmitRequest ToSubmitRequest(api::RunRequest request);

}  // namespace rollout::server::handlers
