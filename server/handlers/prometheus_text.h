#pragma once
// The Prometheus text exposition format, version 0.0.4 (what GET /metrics answers): per metric
// family a `# HELP` and a `# TYPE` line, then one sample per line, `name{label="value",...} v`.
// Label values are escaped (backslash, double quote, newline); histograms are written as their
// cumulative `_bucket{le=...}` series with `_sum` and `_count`.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "server/metrics/run_metrics.h"

namespace rollout::server::handlers {

inline constexpr const char* kPrometheusMediaType = "text/plain; version=0.0.4; charset=utf-8";

using MetricLabels = std::vector<std::pair<std::string, std::string>>;

class PrometheusText {
 public:
  // Starts a family: `type` is "counter", "gauge" or "histogram".
  PrometheusText& Family(const std::string& name, const char* type, const std::string& help);
  PrometheusText& Sample(const std::string& name, const MetricLabels& labels, double value);
  PrometheusText& Histogram(const std::string& name, const MetricLabels& labels,
                            const LatencyHistogram::Snapshot& histogram);
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

}  // namespace rollout::server::handlers
