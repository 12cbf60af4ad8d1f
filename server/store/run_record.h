#pragma once
// One run as the service stores and shows it (API.md, Nouns: Run), in the core's own types. The
// store persists every field; server/codec/run_json.h writes it as the run object of the REST
// API, of the WebSocket `meta` message and of the /api/stream lifecycle messages.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "rollout/core/channels.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"
#include "rollout/core/sink.h"
#include "server/store/service_result.h"

namespace rollout::server {

// batch: as fast as the worker goes; live: paced at `speed`, steerable while it runs.
enum class RunMode { kBatch, kLive };

// queued -> running -> succeeded | failed | cancelled; `interrupted`: it was running when the
// server stopped (crash or shutdown) and was found at start-up; its partial samples are kept.
enum class RunStatus { kQueued, kRunning, kSucceeded, kFailed, kCancelled, kInterrupted };

const char* ToString(RunStatus status);                    // "queued", "running", ...
std::optional<RunStatus> ParseRunStatus(std::string_view text);
bool IsFinished(RunStatus status);                         // succeeded|failed|cancelled|interrupted
const char* ToString(RunMode mode);                         // "batch" | "live"
std::optional<RunMode> ParseRunMode(std::string_view text);

// Wall-clock times are unix milliseconds (UTC); 0 means "not yet". Shown as ISO-8601 strings
// with milliseconds, e.g. "2024-05-01T12:00:00.123Z".
std::int64_t NowUnixMs();
std::string FormatIsoUtc(std::int64_t unix_ms);
// Accepts "2024-05-01T12:00:00Z", "2024-05-01T12:00:00.123Z", "2024-05-01" (midnight UTC) or an
// integer of unix milliseconds. nullopt if it is none of these.
std::optional<std::int64_t> ParseTimestamp(std::string_view text);

// Why a run failed, was cancelled or interrupted: `code` is a stable slug ("invalid_params",
// "store", "limit", "internal", "cancelled", "interrupted", or a core::EndReason's name),
// `message` one human sentence.
struct RunError {
  std::string code;
  std::string message;
  bool operator==(const RunError&) const = default;
};

// A study member's place in its study.
struct StudyMembership {
  std::string study;        // the study's id ("s_...")
  std::int64_t member = 0;  // the member index, 0 .. members - 1
  bool operator==(const StudyMembership&) const = default;
};

struct RunRecord {
  std::string id;            // "r_" + 13-digit unix ms + "_" + 6 hex (unique, sortable by time)
  std::int64_t seq = 0;      // the store's insertion order; lists are newest (largest seq) first
  std::string scenario;      // registry id, e.g. "unicycle.straight"
  std::string system;        // "ball_plate" | "arm" | "unicycle"
  core::ParamSet params;     // fully resolved: every parameter of the scenario's schema
  std::uint64_t seed = 0;    // the model's seed (part of the request: same request, same samples)
  RunMode mode = RunMode::kBatch;
  double speed = 1.0;        // live runs: simulated seconds per wall second (current value)
  RunStatus status = RunStatus::kQueued;
  std::string label;
  std::int64_t created_ms = 0;
  std::int64_t started_ms = 0;
  std::int64_t finished_ms = 0;
  double t = 0.0;            // simulated time of the last stored sample [s]
  double progress = 0.0;     // t / t_end in [0, 1]
  std::int64_t num_samples = 0;  // rows stored so far (indices 0 .. num_samples-1)
  std::int64_t num_events = 0;   // events stored so far
  core::RunLayout layout;    // channels (t first), settable_states, output_dt, t_end
  std::optional<core::Summary> summary;  // figures of merit once finished
  std::optional<RunError> error;         // when failed, cancelled or interrupted
  std::optional<core::SimStatus> end;    // how the simulation ended, once it has
  // A study's member run (server/studies/): its study and member index; none for a run a
  // person submitted.
  std::optional<StudyMembership> study;
  // The sample rows the run stores: -1 every row, 0 none, N > 0 every k-th row and at most N
  // (k = ceil(planned rows / N)); a study's `keep`. The summary always sees every row.
  std::int64_t keep_rows = -1;
  // The replica that has claimed the run (replicas on one PostgreSQL database: run_claims.h);
  // empty: none (a run waiting to be claimed, and every run of a SQLite store).
  std::string owner;
};

}  // namespace rollout::server
