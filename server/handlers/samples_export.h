#pragma once
// Bodies of GET /api/runs/{id}/samples?format=mcap|arrow, from a SampleTable through the MCAP
// and Arrow IPC encoders (rollout/api/mcap_writer.h, arrow_stream_writer.h).
//   MCAP:  topic /rollout/{run}/{scenario}, schema rollout.{scenario}, a Metadata record
//          "rollout" holding ExportMetadata.
//   Arrow: record batches of up to 16 384 rows, ExportMetadata as the schema's metadata.
#include <string>
#include <utility>
#include <vector>

#include "rollout/api/arrow_stream_writer.h"
#include "rollout/api/mcap_writer.h"
#include "server/jobs/run_service.h"

namespace rollout::server::handlers {

inline constexpr const char* kMcapMediaType = "application/x-mcap";
inline constexpr const char* kArrowMediaType = api::ArrowStreamWriter::kMediaType;

// run, scenario, status, seed, params (resolved, JSON), label, rollout_version.
std::vector<std::pair<std::string, std::string>> ExportMetadata(const RunRecord& run);
api::McapOptions McapExportOptions(const RunRecord& run);
api::ArrowOptions ArrowExportOptions(const RunRecord& run);

std::string SamplesToMcap(const SampleTable& table);
std::string SamplesToArrow(const SampleTable& table);

}  // namespace rollout::server::handlers
