#include "rollout/core/summary.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

namespace rollout::core {

StandardSummarizer::StandardSummarizer(std::vector<ChannelInfo> channels,
                                       const std::vector<std::string>& peak_channels,
                                       const std::vector<std::string>& final_channels,
                                       const std::vector<std::string>& counted_events)
    : channels_(std::move(channels)), counted_events_(counted_events) {
  for (const auto& name : peak_channels) {
    const int c = column(name);
    assert(c > 0 && "peak channel must exist");
    peaks_.push_back({c, name});
  }
  for (const auto& name : final_channels) {
    const int c = column(name);
    assert(c > 0 && "final channel must exist");
    finals_.emplace_back(c, name);
  }
}

int StandardSummarizer::column(const std::string& name) const {
  for (size_t i = 0; i < channels_.size(); ++i) {
    if (channels_[i].name == name) return static_cast<int>(i) + 1;
  }
  return -1;
}

double StandardSummarizer::last_value(const std::string& name) const {
  const int c = column(name);
  if (c < 0 || last_row_.size() == 0) return std::numeric_limits<double>::quiet_NaN();
  return last_row_[c];
}

void StandardSummarizer::OnSample(const ConstVecRef& row) {
  for (auto& p : peaks_) {
    const double v = std::abs(row[p.column]);
    if (v > p.value) {
      p.value = v;
      p.t = row[0];
    }
  }
  // One memcpy of the row (the size is set at the first sample): fewer instructions than
  // Eigen's assignment from a Ref, which checks the size and peels for alignment on every call.
  if (last_row_.size() != row.size()) last_row_.resize(row.size());
  std::memcpy(last_row_.data(), row.data(), static_cast<size_t>(row.size()) * sizeof(double));
}

void StandardSummarizer::OnEvent(const Event& event) { ++event_counts_[event.type]; }

Summary StandardSummarizer::Finish(double end_t) {
  Summary s;
  s.emplace_back("end_t", end_t);
  for (const auto& type : counted_events_) {
    auto it = event_counts_.find(type);
    s.emplace_back(type + "_count", it == event_counts_.end() ? 0.0 : it->second);
  }
  for (const auto& p : peaks_) {
    s.emplace_back("peak_" + p.name, p.value);
    s.emplace_back("peak_" + p.name + "_t", p.t);
  }
  for (const auto& [c, name] : finals_) {
    s.emplace_back("final_" + name, last_row_.size() ? last_row_[c]
                                                     : std::numeric_limits<double>::quiet_NaN());
  }
  return s;
}

}  // namespace rollout::core
