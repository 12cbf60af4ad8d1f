#include "server/stream/stream_messages.h"

#include <cmath>

#include "rollout/api/codec.h"
#include "server/codec/run_json.h"

namespace rollout::server {
namespace {

using api::Json;

Message Share(const Json& j) {
  return std::make_shared<const std::string>(j.dump(-1, ' ', false, Json::error_handler_t::replace));
}

}  // namespace

Message MakeMeta(const RunRecord& run) {
  const Json j = ToJson(run);
  return Share({{"type", "meta"},
                {"run", j},
                {"channels", j.at("channels")},
                {"output_dt", j.at("output_dt")},
                {"t_end", j.at("t_end")},
                {"settable_states", j.at("settable_states")}});
}

Message MakeFrames(std::int64_t first_index, int width, const double* values, std::int64_t rows) {
  std::string out;
  out.reserve(static_cast<size_t>(48 + rows * width * 20));
  out += R"({"type":"frames","first_index":)";
  out += std::to_string(first_index);
  out += R"(,"rows":[)";
  for (std::int64_t r = 0; r < rows; ++r) {
    out += r ? ",[" : "[";
    const double* row = values + r * width;
    for (int c = 0; c < width; ++c) {
      if (c) out += ',';
      api::AppendJsonNumber(out, row[c]);  // null never expected: the core stops first
    }
    out += ']';
  }
  out += "]}";
  return std::make_shared<const std::string>(std::move(out));
}

Message MakeEvent(std::int64_t index, const core::Event& event) {
  return Share({{"type", "event"}, {"index", index}, {"event", api::ToJson(event)}});
}

Message MakeStatus(const LiveState& s) {
  return Share({{"type", "status"},
                {"status", ToString(s.status)},
                {"progress", s.progress},
                {"t", s.t},
                {"paused", s.paused},
                {"speed", s.speed}});
}

Message MakeEnd(const RunRecord& run) {
  return Share({{"type", "end"},
                {"status", ToString(run.status)},
                {"summary", run.summary ? api::ToJson(*run.summary) : Json()},
                {"end", run.end ? api::ToJson(*run.end) : Json()},
                {"error", run.error ? ToJson(*run.error) : Json()},
                {"t", run.t},
                {"progress", run.progress}});
}

Message MakeDropped(const std::string& reason) {
  return Share({{"type", "dropped"}, {"reason", reason}});
}

Message MakeRunChanged(const RunRecord& run) {
  return Share({{"type", "run"}, {"run", ToJson(run)}});
}

Message MakeRunDeleted(const std::string& id) { return Share({{"type", "deleted"}, {"id", id}}); }

}  // namespace rollout::server
