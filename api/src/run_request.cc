#include "rollout/api/run_request.h"

#include <cmath>
#include <set>

#include "request_fields.h"

namespace rollout::api {
namespace {

// Live pacing, simulated s per wall s. The lower bound keeps the wall time of one simulated
// step finite in the pacing clock (a 1 ms step at 1e-12 is 1e9 s, beyond a nanosecond
// std::chrono duration's range): at 1e-6 a 1 ms step is 1000 s of wall time.
constexpr double kMinSpeed = 1e-6;
constexpr double kMaxSpeed = 1000.0;

const std::set<std::string>& KnownFields() {
  static const std::set<std::string> fields = {"scenario", "params", "mode",    "speed",
                                               "seed",     "label",  "duration"};
  return fields;
}

// Merges a top-level convenience field (`duration`, `seed`) into `params` under the scenario's
// parameter of the same name, checked against that parameter's spec; errors point at the field.
void MergeTopLevel(const std::string& name, double value, const core::ScenarioInfo& info,
                   RunRequest& request, std::vector<FieldError>& errors) {
  const core::ParamSpec* spec = info.FindParam(name);
  const std::string ptr = "/" + name;
  if (spec == nullptr) {
    errors.push_back({ptr, "scenario " + info.id + " has no '" + name + "' parameter"});
    return;
  }
  if (request.params.count(name) != 0) {
    errors.push_back({ptr, "given twice (also at /params/" + name + ")"});
    return;
  }
  if (core::Status s = spec->Check(value); !s.ok()) {
    errors.push_back({ptr, s.message()});
    return;
  }
  request.params[name] = value;
}

}  // namespace

std::size_t CodePointCount(std::string_view utf8) {
  // Every code point has exactly one byte that is not a continuation byte (10xxxxxx).
  std::size_t n = 0;
  for (char c : utf8) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return n;
}

namespace {

// Each Read* below reads one top-level field of the body into `request` or adds its error.

void ReadMode(const Json& body, RunRequest& request, std::vector<FieldError>& errors) {
  auto it = body.find("mode");
  if (it == body.end()) return;
  if (*it == "batch") {
    request.mode = RunMode::kBatch;
  } else if (*it == "live") {
    request.mode = RunMode::kLive;
  } else {
    errors.push_back({"/mode", "must be one of \"batch\", \"live\""});
  }
}

void ReadSpeed(const Json& body, RunRequest& request, std::vector<FieldError>& errors) {
  auto it = body.find("speed");
  if (it == body.end()) return;
  if (!it->is_number()) {
    errors.push_back({"/speed", "must be a number"});
    return;
  }
  const double speed = it->get<double>();
  if (!(speed >= kMinSpeed && speed <= kMaxSpeed)) {
    errors.push_back({"/speed", "must be in [1e-06, 1000]"});
  } else {
    request.speed = speed;
  }
}

// The seed as a parameter value (a double, like every number parameter), if one was given.
std::optional<double> ReadSeed(const Json& body, RunRequest& request,
                               std::vector<FieldError>& errors) {
  auto it = body.find("seed");
  if (it == body.end()) return std::nullopt;
  const bool non_negative_integer =
      it->is_number_unsigned() || (it->is_number_integer() && it->get<std::int64_t>() >= 0);
  if (!non_negative_integer) {
    errors.push_back({"/seed", "must be a non-negative integer"});
    return std::nullopt;
  }
  request.seed = it->get<std::uint64_t>();
  return static_cast<double>(*request.seed);
}

std::optional<double> ReadDuration(const Json& body, std::vector<FieldError>& errors) {
  auto it = body.find("duration");
  if (it == body.end()) return std::nullopt;
  if (!it->is_number()) {
    errors.push_back({"/duration", "must be a number"});
    return std::nullopt;
  }
  return it->get<double>();
}

// `params` against the scenario's schema, then `duration` and `seed` merged into them.
void ReadParams(const Json& body, const core::Scenario& scenario, std::optional<double> duration,
                std::optional<double> seed, RunRequest& request, std::vector<FieldError>& errors) {
  // By reference: a request tree is never copied (ParseJson bounds its depth, and a copy
  // would recurse once per level).
  static const Json kNoParams;
  const auto params = body.find("params");
  request.params =
      ParamsFromJson(params == body.end() ? kNoParams : *params, scenario.info, errors);
  if (duration) {
    MergeTopLevel("duration", *duration, scenario.info, request, errors);
    request.duration = duration;
  }
  // A seed only matters to scenarios with random inputs; for the others it is kept as the
  // run's seed (so a client may always send one) but has nothing to merge into.
  if (seed && scenario.info.FindParam("seed") != nullptr) {
    MergeTopLevel("seed", *seed, scenario.info, request, errors);
  }
  if (auto p = request.params.find("seed"); !request.seed && p != request.params.end()) {
    if (const double* v = std::get_if<double>(&p->second)) {
      request.seed = static_cast<std::uint64_t>(*v);
    }
  }
}

}  // namespace

std::optional<RunRequest> ParseRunRequest(const Json& body, std::vector<FieldError>& errors) {
  const size_t errors_before = errors.size();
  if (!body.is_object()) {
    errors.push_back({"", "the request body must be a JSON object"});
    return std::nullopt;
  }
  for (const auto& [key, value] : body.items()) {
    if (KnownFields().count(key) == 0) {
      errors.push_back({"/" + PointerToken(key), "unknown field"});
    }
  }
  RunRequest request;
  const core::Scenario* scenario = ParseScenarioField(body, request.scenario, errors);
  ReadMode(body, request, errors);
  ReadSpeed(body, request, errors);
  ParseLabelField(body, request.label, errors);
  const std::optional<double> seed = ReadSeed(body, request, errors);
  const std::optional<double> duration = ReadDuration(body, errors);
  if (scenario != nullptr) {
    ReadParams(body, *scenario, duration, seed, request, errors);
  } else if (auto params = body.find("params");
             params != body.end() && !params->is_object() && !params->is_null()) {
    errors.push_back({"/params", "must be an object"});
  }
  if (errors.size() != errors_before) return std::nullopt;
  return request;
}

}  // namespace rollout::api
