#include "server/store/run_columns.h"

#include "rollout/api/codec.h"
#include "rollout/api/stored_json.h"

namespace rollout::server {
namespace {

using api::Json;

// Invalid UTF-8 (a label from a client, say) is replaced, not refused: a run is never lost to
// its text.
std::string DumpDocument(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// A column's document; null for SQL NULL or text that is not JSON.
Json ParseDocument(const std::optional<std::string>& text) {
  if (!text) return Json();
  Json j = Json::parse(*text, nullptr, /*allow_exceptions=*/false);
  return j.is_discarded() ? Json() : j;
}

Json RunErrorDocument(const RunError& error) {
  return {{"code", error.code}, {"message", error.message}};
}

}  // namespace

RunDocuments DocumentsOf(const RunRecord& run) {
  RunDocuments d = FinalDocumentsOf(run);
  d.params = DumpDocument(api::ToJson(run.params));
  d.layout = DumpDocument(api::ToJson(run.layout));
  return d;
}

RunDocuments FinalDocumentsOf(const RunRecord& run) {
  RunDocuments d;
  if (run.summary) d.summary = DumpDocument(api::ToJson(*run.summary));
  if (run.error) d.error = DumpDocument(RunErrorDocument(*run.error));
  if (run.end) d.end = DumpDocument(api::ToJson(*run.end));
  return d;
}

std::optional<core::Summary> ReadSummaryDocument(const std::optional<std::string>& summary) {
  if (const Json s = ParseDocument(summary); s.is_object()) return api::SummaryFromJson(s);
  return std::nullopt;
}

void ReadDocuments(RunRecord& run, const std::optional<std::string>& params,
                   const std::optional<std::string>& layout,
                   const std::optional<std::string>& summary,
                   const std::optional<std::string>& error, const std::optional<std::string>& end) {
  run.params = api::ParamSetFromJson(ParseDocument(params));
  run.layout = api::RunLayoutFromJson(ParseDocument(layout));
  run.summary = ReadSummaryDocument(summary);
  run.error.reset();
  if (const Json e = ParseDocument(error); e.is_object()) {
    RunError value;
    if (auto it = e.find("code"); it != e.end() && it->is_string()) {
      value.code = it->get<std::string>();
    }
    if (auto it = e.find("message"); it != e.end() && it->is_string()) {
      value.message = it->get<std::string>();
    }
    run.error = std::move(value);
  }
  run.end.reset();
  if (const Json s = ParseDocument(end); s.is_object()) run.end = api::SimStatusFromJson(s);
}

std::string InterruptedErrorDocument() {
  return DumpDocument(RunErrorDocument(
      {"interrupted",
       "the server stopped while the run was running; its samples up to the last stored batch "
       "are kept"}));
}

std::string EventValuesDocument(const core::Event& event) {
  Json vals = Json::array();
  for (const auto& [k, v] : event.values) vals.push_back({k, v});
  return DumpDocument(vals);
}

void ReadEventValues(core::Event& event, const std::optional<std::string>& document) {
  const Json vals = ParseDocument(document);
  if (!vals.is_array()) return;
  for (const Json& kv : vals) {
    if (kv.is_array() && kv.size() == 2 && kv[0].is_string() && kv[1].is_number()) {
      event.values.emplace_back(kv[0].get<std::string>(), kv[1].get<double>());
    }
  }
}

}  // namespace rollout::server
