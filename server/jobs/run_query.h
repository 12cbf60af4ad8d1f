#pragma once
// Query strings of GET /api/runs and GET /api/runs/{id}/samples -> typed queries, with a JSON
// pointer per bad parameter named after the query parameter ("/limit", "/cursor", "/from").
// The HTTP layer percent-decodes and splits the query into name -> value first (a repeated
// name: the last value wins).
//
// /api/runs:  scenario, system, label (exact), status (comma list of statuses),
//             created_from, created_to (ISO-8601 or unix ms; from inclusive, to exclusive),
//             summary_key (+ summary_min and/or summary_max, numbers), limit (1..500, default
//             50), cursor (opaque, from next_cursor). Unknown names -> kInvalid "/<name>".
// /samples:   channels (comma list of channel names), every (integer >= 1), from, to (numbers,
//             seconds, from <= to), format (json|csv; parsed by the handler, accepted here).
#include <map>
#include <string>

#include "server/jobs/run_service.h"

namespace rollout::server {

using QueryParams = std::map<std::string, std::string>;

ServiceResult<RunFilter> ParseRunFilter(const QueryParams& query);
ServiceResult<SamplesQuery> ParseSamplesQuery(const QueryParams& query);

}  // namespace rollout::server
