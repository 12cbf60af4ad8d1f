#pragma once
// One run as the service stores and shows it (API.md, Nouns: Run). The store persists every
// field; ToJson() is the run object of the REST API, of the WebSocket `meta` message and of the
// /api/stream lifecycle messages.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "rollout/api/codec.h"
#include "rollout/api/run_request.h"
#include "server/store/service_result.h"

namespace rollout::server {

using Json = api::Json;

// queued -> running -> succeeded | failed | cancelled; `interrupted`: it was running when the
// server stopped (crash or shutdown) and was found at start-up; its partial samples are kept.
enum class RunStatus { kQueued, kRunning, kSucceeded, kFailed, kCancelled, kInterrupted };

const char* ToString(RunStatus status);                    // "queued", "running", ...
std::optional<RunStatus> ParseRunStatus(std::string_view text);
bool IsFinished(RunStatus status);                         // succeeded|failed|cancelled|interrupted
const char* ToString(api::RunMode mode);                   // "batch" | "live"
std::optional<api::RunMode> ParseRunMode(std::string_view text);

// Wall-clock times are unix milliseconds (UTC); 0 means "not yet". Shown as ISO-8601 strings
// with milliseconds, e.g. "2024-05-01T12:00:00.123Z".
std::int64_t NowUnixMs();
std::string FormatIsoUtc(std::int64_t unix_ms);
// Accepts "2024-05-01T12:00:00Z", "2024-05-01T12:00:00.123Z", "2024-05-01" (midnight UTC) or an
// integer of unix milliseconds. nullopt if it is none of these.
std::optional<std::int64_t> ParseTimestamp(std::string_view text);

struct RunRecord {
  std::string id;            // "r_" + 13-digit unix ms + "_" + 6 hex (unique, sortable by time)
  std::int64_t seq = 0;      // the store's insertion order; lists are newest (largest seq) first
  std::string scenario;      // registry id, e.g. "unicycle.straight"
  std::string system;        // "ball_plate" | "arm" | "unicycle"
  Json params = Json::object();  // fully resolved parameters (api::ToJson(core::ParamSet))
  std::uint64_t seed = 0;    // the model's seed (part of the request: same request, same samples)
  api::RunMode mode = api::RunMode::kBatch;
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
  Json layout = Json::object();  // api::ToJson(core::RunLayout): channels, settable_states,
                                 // output_dt, t_end
  Json summary = nullptr;    // object of figures of merit once finished (null before)
  Json error = nullptr;      // {code, message} when failed or interrupted (null otherwise)
  Json end = nullptr;        // api::ToJson(core::SimStatus) once the simulation ended

  // The REST run object:
  // {id, scenario, system, params, seed, mode, speed, status, label, created_at, started_at,
  //  finished_at (ISO strings or null), t, progress, samples, events, channels, output_dt,
  //  t_end, settable_states, summary, error, end}
  Json ToJson() const;
};

}  // namespace rollout::server
