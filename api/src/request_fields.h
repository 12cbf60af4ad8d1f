#pragma once
// The request fields that run requests and study specs share ("scenario", "label"): one
// parser each, so both documents refuse the same input with the same words.
#include <string>
#include <vector>

#include "rollout/api/codec.h"
#include "rollout/api/run_request.h"
#include "rollout/core/scenario.h"

namespace rollout::api {

// Reads body["scenario"] into `name`; the registered scenario, or nullptr with an error at
// /scenario (missing, not a string, unknown).
inline const core::Scenario* ParseScenarioField(const Json& body, std::string& name,
                                                std::vector<FieldError>& errors) {
  auto it = body.find("scenario");
  if (it == body.end()) {
    errors.push_back({"/scenario", "is required"});
    return nullptr;
  }
  if (!it->is_string()) {
    errors.push_back({"/scenario", "must be a string"});
    return nullptr;
  }
  name = it->get<std::string>();
  const core::Scenario* scenario = core::FindScenario(name);
  if (scenario == nullptr) {
    errors.push_back({"/scenario", "unknown scenario '" + name + "' (see GET /api/scenarios)"});
  }
  return scenario;
}

// Reads an optional body["label"] into `label`: a string of at most kMaxLabelLength code points.
inline void ParseLabelField(const Json& body, std::string& label, std::vector<FieldError>& errors) {
  auto it = body.find("label");
  if (it == body.end()) return;
  if (!it->is_string()) {
    errors.push_back({"/label", "must be a string"});
  } else if (CodePointCount(it->get_ref<const std::string&>()) > kMaxLabelLength) {
    errors.push_back({"/label", "must be at most " + std::to_string(kMaxLabelLength) +
                                    " characters (Unicode code points)"});
  } else {
    label = it->get<std::string>();
  }
}

}  // namespace rollout::api
