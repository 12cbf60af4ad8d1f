#pragma once
// The body of POST /api/runs (API.md): {scenario, params?, mode?, speed?, seed?, label?, duration?}.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rollout/api/codec.h"
#include "rollout/core/scenario.h"

namespace rollout::api {

enum class RunMode { kBatch, kLive };

// A label's length is counted in Unicode code points (JSON Schema's maxLength), not bytes.
inline constexpr std::size_t kMaxLabelLength = 200;
// Code points of valid UTF-8 text (the JSON parser has checked it).
std::size_t CodePointCount(std::string_view utf8);

struct RunRequest {
  std::string scenario;                           // a registry id
  std::map<std::string, core::ParamValue> params; // overrides, type- and range-checked
  RunMode mode = RunMode::kBatch;
  double speed = 1.0;                             // live runs: simulated s per wall s, [1e-6, 1000]
  std::optional<std::uint64_t> seed;              // -> the scenario's "seed" parameter, if any
  std::string label;                              // free text, <= kMaxLabelLength code points
  std::optional<double> duration;                 // -> the scenario's "duration" parameter [s]
};

// Parses and validates a request document. On failure returns nullopt and fills `errors` with a
// JSON pointer per offending field ("/scenario", "/params/rho_n", "/speed", ...). Unknown
// scenario ids are reported at "/scenario". `duration` and `seed` are checked against the
// scenario's "duration" / "seed" parameter specs and merged into `params`.
std::optional<RunRequest> ParseRunRequest(const Json& body, std::vector<FieldError>& errors);

}  // namespace rollout::api
