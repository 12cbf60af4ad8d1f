// Ball-plate run summary (ball-plate.md sections 8-10, 13).
#include "rollout/core/ball_plate/summary.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace rollout::core::ball_plate {

TimeStateSummarizer::TimeStateSummarizer(const std::vector<ChannelInfo>& channels)
    : StandardSummarizer(channels, {"xp_dot", "yp_dot", "phi_dot"}, {"e_phys", "att_err"},
                         {"reversal", "coordinate_change", "stop"}) {}

void TimeStateSummarizer::OnEvent(const Event& event) {
  StandardSummarizer::OnEvent(event);
  if (event.type != "stop") return;
  for (const auto& [name, value] : event.values) {
    if (name == "reason") stop_reason_ = value;
  }
}

Summary TimeStateSummarizer::Finish(double end_t) {
  Summary s = StandardSummarizer::Finish(end_t);
  double max_bp = 0.0;
  for (const char* name : {"xb", "yb", "xp", "yp"}) {
    max_bp = std::max(max_bp, std::abs(last_value(name)));
  }
  s.emplace_back("final_max_abs_bp", max_bp);
  s.emplace_back("stop_reason", stop_reason_);
  double switchings = stop_reason_ > 0 ? 1.0 : 0.0;
  for (const auto& [name, value] : s) {
    if (name == "reversal_count") switchings += value;
  }
  s.emplace_back("time_scale_switchings", switchings);
  return s;
}

}  // namespace rollout::core::ball_plate
