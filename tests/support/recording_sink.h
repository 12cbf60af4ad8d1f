#pragma once
// A sink that keeps everything in memory, for tests.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "rollout/core/simulate.h"
#include "rollout/core/sink.h"

namespace rollout::test {

class RecordingSink : public core::Sink {
 public:
  void OnStart(const core::RunLayout& l) override { layout = l; }
  void OnSample(const Eigen::Ref<const Eigen::VectorXd>& row) override { rows.emplace_back(row); }
  void OnEvent(const core::Event& e) override { events.push_back(e); }
  void OnFinish(const core::SimStatus& s, const core::Summary& sum) override {
    status = s;
    summary = sum;
  }

  // Column of a channel (row index into each sample), or -1.
  int col(const std::string& name) const {
    for (size_t i = 0; i < layout.channels.size(); ++i) {
      if (layout.channels[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
  // Value of channel `name` in the last row at or before t.
  double at(const std::string& name, double t) const {
    const int c = col(name);
    double v = 0;
    for (const auto& r : rows) {
      if (r[0] > t + 1e-12) break;
      v = r[c];
    }
    return v;
  }
  std::vector<const core::Event*> of_type(const std::string& type) const {
    std::vector<const core::Event*> out;
    for (const auto& e : events) if (e.type == type) out.push_back(&e);
    return out;
  }
  double summary_value(const std::string& key) const {
    for (const auto& [k, v] : summary) if (k == key) return v;
    return std::numeric_limits<double>::quiet_NaN();
  }

  core::RunLayout layout;
  std::vector<Eigen::VectorXd> rows;
  std::vector<core::Event> events;
  core::SimStatus status;
  core::Summary summary;
};

}  // namespace rollout::test
