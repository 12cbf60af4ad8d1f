#include "server/codec/run_json.h"

namespace rollout::server {

using api::Json;

Json ToJson(const RunError& error) { return {{"code", error.code}, {"message", error.message}}; }

Json ToJson(const RunRecord& run) {
  auto time = [](std::int64_t ms) { return ms > 0 ? Json(FormatIsoUtc(ms)) : Json(); };
  Json channels = Json::array();
  for (const auto& c : run.layout.channels) channels.push_back(api::ToJson(c));
  return {{"id", run.id},
          {"scenario", run.scenario},
          {"system", run.system},
          {"params", api::ToJson(run.params)},
          {"seed", run.seed},
          {"mode", ToString(run.mode)},
          {"speed", run.speed},
          {"status", ToString(run.status)},
          {"label", run.label},
          {"created_at", time(run.created_ms)},
          {"started_at", time(run.started_ms)},
          {"finished_at", time(run.finished_ms)},
          {"t", run.t},
          {"progress", run.progress},
          {"samples", run.num_samples},
          {"events", run.num_events},
          {"channels", std::move(channels)},
          {"output_dt", run.layout.output_dt},
          {"t_end", run.layout.t_end},
          {"settable_states", run.layout.settable_states},
          {"summary", run.summary ? api::ToJson(*run.summary) : Json()},
          {"error", run.error ? ToJson(*run.error) : Json()},
          {"end", run.end ? api::ToJson(*run.end) : Json()},
          {"study", run.study ? Json(run.study->study) : Json()},
          {"member", run.study ? Json(run.study->member) : Json()}};
}

std::string DumpRunJson(const RunRecord& run) {
  return ToJson(run).dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace rollout::server
