#pragma once
// How a run that a worker simulated ends: its final status and error, from what happened. A pure
// function, so every branch has a unit test (tests/server/run_end_test.cc).
#include <optional>
#include <string>

#include "rollout/core/simulate.h"
#include "server/store/run_record.h"

namespace rollout::server {

// What the worker saw when Simulate returned (or threw).
struct RunEndFacts {
  core::SimStatus sim;                     // Simulate's status (default when it threw)
  std::optional<std::string> exception;    // what() of an exception out of Simulate
  std::optional<std::string> store_error;  // the store refused a batch: its message
  std::optional<std::string> limit;        // a limit stopped the run: "row cap of N rows reached"
  bool cancelled = false;                  // the user asked to cancel
  bool shutting_down = false;              // the server is stopping
};

struct RunEnd {
  RunStatus status = RunStatus::kSucceeded;
  std::optional<RunError> error;
};

// In order of precedence: an exception (failed, "internal"); a store failure (failed, "store");
// a limit, unless the user or the shutdown stopped the run too (failed, "limit"); a cancelled
// simulation: interrupted when only the shutdown stopped it, else cancelled; the end reached:
// succeeded; any other end: failed with the EndReason's name as code.
RunEnd ClassifyRunEnd(const RunEndFacts& facts);

}  // namespace rollout::server
