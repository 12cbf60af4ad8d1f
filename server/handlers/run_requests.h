#pragma once
// The requests of the run endpoints, parsed into the typed requests RunService takes, with a
// JSON pointer per bad field; query parameters are named as "/<name>" ("/limit", "/cursor").
// The HTTP layer percent-decodes and splits the query into name -> value first (a repeated
// name: the last value wins).
//
// /api/runs:  scenario, system, label (exact), status (comma list of statuses),
//             created_from, created_to (ISO-8601 or unix ms; from inclusive, to exclusive),
//             summary_key (+ summary_min and/or summary_max, numbers), limit (1..500, default
//             50), cursor (opaque, from next_cursor). Unknown names -> kInvalid "/<name>".
// /samples:   channels (comma list of channel names), every (integer >= 1), from, to (numbers,
//             seconds, from <= to), format (json|csv|mcap|arrow; chosen by the handler).
// WebSocket:  {"type":"pace","speed":2} | {"type":"pause"} | {"type":"resume"} |
//             {"type":"disturb","set":{"x":8}} | {"type":"cancel"}; at most 64 KiB.
#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "rollout/api/run_request.h"
#include "server/jobs/run_service.h"

namespace rollout::server::handlers {

using QueryParams = std::map<std::string, std::string>;

// POST /api/runs, as api::ParseRunRequest gave it.
SubmitRequest ToSubmitRequest(api::RunRequest request);

ServiceResult<RunFilter> ParseRunFilter(const QueryParams& query);
ServiceResult<SamplesQuery> ParseSamplesQuery(const QueryParams& query);
// Bad JSON -> kInvalid at the parser's pointer; not an object or no known "type" -> "" / "/type".
ServiceResult<LiveCommand> ParseLiveCommand(const std::string& text);

// The opaque `cursor` of GET /api/runs <-> the RunFilter::before_seq it continues from.
// DecodeCursor gives nullopt for anything EncodeCursor did not produce.
std::string EncodeCursor(std::int64_t before_seq);
std::optional<std::int64_t> DecodeCursor(const std::string& cursor);

// A store's refusal of a RunFilter member (ServiceError::argument) as the query parameter that
// set it: the error gets that parameter's pointer ("limit" -> "/limit").
ServiceError ForRunsQuery(ServiceError error);

}  // namespace rollout::server::handlers
