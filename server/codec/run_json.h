#pragma once
// The server's domain types on the wire (API.md): the JSON of a run, built from its typed record.
// The handlers and the stream hub's messages are its only users; the domain below them (jobs/,
// stream/ headers, store/) passes typed records.
#include "rollout/api/codec.h"
#include "server/store/run_record.h"

namespace rollout::server {

// {code, message}
api::Json ToJson(const RunError& error);

// The REST run object, also the `run` of the WebSocket `meta` and /api/stream `run` messages:
// {id, scenario, system, params, seed, mode, speed, status, label, created_at, started_at,
//  finished_at (ISO strings or null), t, progress, samples, events, channels, output_dt,
//  t_end, settable_states, summary, error, end, study, member}; summary, error and end are null
//  until set, study and member null for a run that is not a study's member.
api::Json ToJson(const RunRecord& run);

// The run's JSON text as GET /api/runs/{id} sends it (invalid UTF-8 replaced, not refused).
std::string DumpRunJson(const RunRecord& run);

}  // namespace rollout::server
