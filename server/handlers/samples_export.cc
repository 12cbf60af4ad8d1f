#include "server/handlers/samples_export.h"

#include "rollout/api/codec.h"

namespace rollout::server::handlers {
namespace {

template <class Writer>
std::string Encode(Writer writer, const SampleTable& table) {
  std::string out;
  writer.Begin(out);
  writer.AddRows(table.rows.values.data(), table.rows.indices.size(), out);
  writer.Finish(out);
  return out;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> ExportMetadata(const RunRecord& run) {
  return {{"run", run.id},
          {"scenario", run.scenario},
          {"status", ToString(run.status)},
          {"seed", std::to_string(run.seed)},
          {"params",
           api::ToJson(run.params).dump(-1, ' ', false, api::Json::error_handler_t::replace)},
          {"label", run.label},
          {"rollout_version", ROLLOUT_VERSION}};
}

api::McapOptions McapExportOptions(const RunRecord& run) {
  api::McapOptions options;
  options.topic = "/rollout/" + run.id + "/" + run.scenario;
  options.schema_name = "rollout." + run.scenario;
  options.metadata = ExportMetadata(run);
  return options;
}

api::ArrowOptions ArrowExportOptions(const RunRecord& run) {
  // 4 Ki rows per batch: nothing is sent before a whole batch is encoded, so a smaller one is an
  // earlier first byte (a stored 30 001-row unicycle run: 16 -> 6 ms, BENCHMARKS.md, Viewer) and
  // a smaller open batch in memory (0.75 MiB at 23 channels); a reader still gets long column
  // chunks (apache-arrow and pyarrow join them).
  return api::ArrowOptions{ExportMetadata(run), 4096};
}

std::string SamplesToMcap(const SampleTable& table) {
  return Encode(api::McapWriter(table.channels, McapExportOptions(table.run)), table);
}

std::string SamplesToArrow(const SampleTable& table) {
  return Encode(api::ArrowStreamWriter(table.channels, ArrowExportOptions(table.run)), table);
}

}  // namespace rollout::server::handlers
