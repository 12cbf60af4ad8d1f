#pragma once
// Bodies of GET /api/runs/{id}/samples.
//   JSON: {"run":"r_...","channels":[{name,unit,description},...],"first_index":k,"every":n,
//          "indices":[...],"rows":[[t,...],...]}   (numbers in shortest round-trip form)
//   CSV:  metadata lines starting with '#':
//          # rollout <version>
//          # run: r_...
//          # scenario: unicycle.straight
//          # status: succeeded
//          # seed: 42
//          # params: {"k":1,...}          (resolved, one JSON line)
//          # units: t=s,x=m,...
//         then the header row (first column t) and one row per sample (api::WriteCsvRow).
#include <string>

#include "server/jobs/run_service.h"

namespace rollout::server::handlers {

std::string SamplesToJson(const SampleTable& table, std::int64_t every = 1);
std::string SamplesToCsv(const SampleTable& table);

}  // namespace rollout::server::handlers
