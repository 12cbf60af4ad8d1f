#pragma once
// Helpers shared by the ball-plate scenario tests.
#include <catch2/catch.hpp>

#include <limits>
#include <map>
#include <string>

#include "recording_sink.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

namespace rollout::test {

// Builds scenario `id` with `overrides` (output every control period unless overridden) and
// runs it into a RecordingSink. REQUIREs the build to succeed.
inline RecordingSink RunBallPlate(const std::string& id,
                                  std::map<std::string, core::ParamValue> overrides = {}) {
  overrides.try_emplace("output_dt", 0.0);
  auto model = core::BuildScenario(id, overrides);
  if (!model.ok()) {
    FAIL("build of " << id << " failed: " << model.status().field() << ": "
                     << model.status().message());
  }
  RecordingSink sink;
  core::Simulate(*model, sink);
  return sink;
}

// Value of `key` in event `e`, NaN if absent.
inline double EventValue(const core::Event& e, const std::string& key) {
  for (const auto& [k, v] : e.values) {
    if (k == key) return v;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace rollout::test
