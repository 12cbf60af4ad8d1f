#pragma once
// Shared helpers of the unicycle tests: run a registered scenario into a RecordingSink and read
// its channels.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "recording_sink.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

namespace rollout::test::unicycle {

struct Run {
  core::SimulationModel model;
  RecordingSink sink;
  core::SimStatus status;

  std::vector<double> column(const std::string& name) const {
    const int c = sink.col(name);
    REQUIRE(c >= 0);
    std::vector<double> out;
    for (const auto& r : sink.rows) out.push_back(r[c]);
    return out;
  }
  // Value at the sample whose time is nearest to t.
  double at(const std::string& name, double t) const {
    const int c = sink.col(name);
    REQUIRE(c >= 0);
    size_t best = 0;
    for (size_t i = 0; i < sink.rows.size(); ++i) {
      if (std::abs(sink.rows[i][0] - t) < std::abs(sink.rows[best][0] - t)) best = i;
    }
    return sink.rows[best][c];
  }
  double summary(const std::string& key) const { return sink.summary_value(key); }
};

inline Run RunScenario(const std::string& id,
                       const std::map<std::string, core::ParamValue>& overrides = {}) {
  Run run;
  core::Result<core::SimulationModel> model = core::BuildScenario(id, overrides);
  INFO(model.status().field() << ": " << model.status().message());
  REQUIRE(model.ok());
  run.model = *model;
  run.status = core::Simulate(run.model, run.sink);
  INFO(run.status.message);
  REQUIRE(run.status.ok());
  return run;
}

// Field named by the Status of a rejected build.
inline std::string RejectedField(const std::string& id,
                                 const std::map<std::string, core::ParamValue>& overrides) {
  core::Result<core::SimulationModel> model = core::BuildScenario(id, overrides);
  if (model.ok()) return "<accepted>";
  return model.status().field();
}

// Number of interior local maxima of |v| among samples above 1e-6 of the peak (section 4.6 and
// 5.6's bell-shape criterion).
inline int InteriorMaxima(const std::vector<double>& v) {
  double peak = 0;
  for (double x : v) peak = std::max(peak, std::abs(x));
  int n = 0;
  for (size_t i = 1; i + 1 < v.size(); ++i) {
    const double a = std::abs(v[i - 1]), b = std::abs(v[i]), c = std::abs(v[i + 1]);
    if (b > 1e-6 * peak && b > a && b >= c) ++n;
  }
  return n;
}

}  // namespace rollout::test::unicycle
