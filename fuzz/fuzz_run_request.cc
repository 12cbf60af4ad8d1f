// libFuzzer target: the body of POST /api/runs, parsed as the handler parses it (api::ParseJson:
// depth-limited, duplicate keys refused; a parse error is a 400 naming the byte or key), then api::ParseRunRequest and the checks RunService::Submit
// makes before anything is stored (core::BuildScenario and the model's Validate). Properties:
// every refusal names a field with a JSON pointer; an accepted request's resolved parameters,
// sent back as `params`, are accepted again and resolve to the same values (the codec round trip
// that GET /api/runs/{id} followed by a resubmission relies on).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "check.h"
#include "rollout/api/codec.h"
#include "rollout/api/json_parse.h"
#include "rollout/api/run_request.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

namespace {

using rollout::api::Json;

// Resolves and builds as Submit does; true and `resolved` set if the model is valid.
bool BuildsValid(const rollout::api::RunRequest& request, rollout::core::ParamSet* resolved) {
  auto model = rollout::core::BuildScenario(request.scenario, request.params, resolved);
  if (!model.ok()) {
    FUZZ_CHECK(!model.status().ok(), "a failed build without a status");
    return false;
  }
  return model->Validate().ok();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rollout;
  api::JsonParseError parse_error;
  const std::optional<Json> body =
      api::ParseJson(std::string_view(reinterpret_cast<const char*>(data), size), parse_error);
  if (!body) {
    // 400 (run_handlers.cc): the error says what and where.
    FUZZ_CHECK(!parse_error.message.empty(), "a refused body without a message");
    FUZZ_CHECK(parse_error.pointer.empty() || parse_error.pointer.front() == '/',
               "bad pointer " + parse_error.pointer);
    return 0;
  }
  std::vector<api::FieldError> errors;
  auto request = api::ParseRunRequest(*body, errors);
  if (!request) {
    FUZZ_CHECK(!errors.empty(), "a refused run request without a field error");
    for (const auto& e : errors) {
      FUZZ_CHECK(e.pointer.empty() || e.pointer.front() == '/', "bad pointer " + e.pointer);
      FUZZ_CHECK(!e.message.empty(), "a field error without a message at " + e.pointer);
    }
    return 0;
  }
  FUZZ_CHECK(core::FindScenario(request->scenario) != nullptr,
             "an unknown scenario accepted: " + request->scenario);
  core::ParamSet resolved;
  if (!BuildsValid(*request, &resolved)) return 0;

  // Round trip: the resolved parameters as a new request's params.
  const Json params = api::ToJson(resolved);
  Json again = {{"scenario", request->scenario}, {"params", params}};
  std::vector<api::FieldError> again_errors;
  auto reparsed = api::ParseRunRequest(again, again_errors);
  FUZZ_CHECK(reparsed.has_value(),
             "resolved params refused: " + params.dump() +
                 (again_errors.empty() ? "" : " at " + again_errors.front().pointer + ": " +
                                                  again_errors.front().message));
  core::ParamSet resolved_again;
  FUZZ_CHECK(BuildsValid(*reparsed, &resolved_again), "resolved params do not build: " + params.dump());
  FUZZ_CHECK(api::ToJson(resolved_again) == params,
             "resolved params change on resubmission: " + params.dump() + " -> " +
                 api::ToJson(resolved_again).dump());
  return 0;
}
