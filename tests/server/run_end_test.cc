// ClassifyRunEnd (jobs/run_end.h): every branch, and the precedence between them.
#include <catch2/catch.hpp>

#include "server/jobs/run_end.h"

namespace {

using rollout::core::EndReason;
using rollout::server::ClassifyRunEnd;
using rollout::server::RunEnd;
using rollout::server::RunEndFacts;
using rollout::server::RunError;
using rollout::server::RunStatus;

RunEndFacts EndedWith(EndReason reason, std::string message = "") {
  RunEndFacts f;
  f.sim.reason = reason;
  f.sim.message = std::move(message);
  return f;
}

}  // namespace

TEST_CASE("run end: the end reached is success, with no error", "[jobs]") {
  const RunEnd end = ClassifyRunEnd(EndedWith(EndReason::kReachedEnd));
  CHECK(end.status == RunStatus::kSucceeded);
  CHECK_FALSE(end.error.has_value());
}

TEST_CASE("run end: a numerical end fails with the reason's name as code", "[jobs]") {
  const RunEnd end = ClassifyRunEnd(EndedWith(EndReason::kDiverged, "diverged at t = 1.5"));
  CHECK(end.status == RunStatus::kFailed);
  CHECK(end.error == RunError{"diverged", "diverged at t = 1.5"});
  CHECK(ClassifyRunEnd(EndedWith(EndReason::kStepFailed)).error->code == "step_failed");
  CHECK(ClassifyRunEnd(EndedWith(EndReason::kNumericalFailure)).error->code ==
        "numerical_failure");
}

TEST_CASE("run end: a cancelled simulation is cancelled, or interrupted by a shutdown only",
          "[jobs]") {
  RunEndFacts f = EndedWith(EndReason::kCancelled, "cancelled at t = 0.2");
  f.cancelled = true;
  CHECK(ClassifyRunEnd(f).status == RunStatus::kCancelled);
  CHECK(ClassifyRunEnd(f).error == RunError{"cancelled", "cancelled at t = 0.2"});
  f.shutting_down = true;  // the user's cancel came first: still cancelled
  CHECK(ClassifyRunEnd(f).status == RunStatus::kCancelled);
  f.cancelled = false;
  CHECK(ClassifyRunEnd(f).status == RunStatus::kInterrupted);
  CHECK(ClassifyRunEnd(f).error->code == "interrupted");
}

TEST_CASE("run end: a limit fails the run unless the user or the shutdown stopped it too",
          "[jobs]") {
  RunEndFacts f = EndedWith(EndReason::kCancelled);
  f.limit = "row cap of 1000 rows reached";
  CHECK(ClassifyRunEnd(f).status == RunStatus::kFailed);
  CHECK(ClassifyRunEnd(f).error == RunError{"limit", "row cap of 1000 rows reached"});
  f.cancelled = true;
  CHECK(ClassifyRunEnd(f).status == RunStatus::kCancelled);
  f.cancelled = false;
  f.shutting_down = true;
  CHECK(ClassifyRunEnd(f).status == RunStatus::kInterrupted);
}

TEST_CASE("run end: an exception, then a store failure, come before everything else", "[jobs]") {
  RunEndFacts f = EndedWith(EndReason::kReachedEnd);
  f.store_error = "database or disk is full";
  f.limit = "wall-clock limit of 1 s reached";
  f.cancelled = true;
  CHECK(ClassifyRunEnd(f).error == RunError{"store", "storage failed: database or disk is full"});
  f.exception = "bad_alloc";
  CHECK(ClassifyRunEnd(f).status == RunStatus::kFailed);
  CHECK(ClassifyRunEnd(f).error == RunError{"internal", "the simulation threw: bad_alloc"});
}
