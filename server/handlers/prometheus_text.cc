#include "server/handlers/prometheus_text.h"

#include <cmath>

#include "rollout/api/codec.h"

namespace rollout::server::handlers {
namespace {

std::string EscapedLabelValue(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

// The codec's shortest round-trip text; the format's spelling of the non-finite values.
std::string Number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  return api::FormatDouble(v);
}

std::string LabelSet(const MetricLabels& labels) {
  if (labels.empty()) return {};
  std::string out = "{";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i) out += ',';
    out += labels[i].first + "=\"" + EscapedLabelValue(labels[i].second) + '"';
  }
  return out + '}';
}

}  // namespace

PrometheusText& PrometheusText::Family(const std::string& name, const char* type,
                                       const std::string& help) {
  text_ += "# HELP " + name + ' ' + help + '\n';
  text_ += "# TYPE " + name + ' ' + type + '\n';
  return *this;
}

PrometheusText& PrometheusText::Sample(const std::string& name, const MetricLabels& labels,
                                       double value) {
  text_ += name + LabelSet(labels) + ' ' + Number(value) + '\n';
  return *this;
}

PrometheusText& PrometheusText::Histogram(const std::string& name, const MetricLabels& labels,
                                          const LatencyHistogram::Snapshot& h) {
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < h.counts.size(); ++i) {
    cumulative += h.counts[i];
    MetricLabels with_le = labels;
    with_le.emplace_back("le", i < LatencyHistogram::kBounds.size()
                                   ? Number(LatencyHistogram::kBounds[i])
                                   : std::string("+Inf"));
    Sample(name + "_bucket", with_le, static_cast<double>(cumulative));
  }
  Sample(name + "_sum", labels, h.sum_s);
  Sample(name + "_count", labels, static_cast<double>(h.count));
  return *this;
}

}  // namespace rollout::server::handlers
