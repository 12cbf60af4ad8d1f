#include "rollout/core/unicycle/summarizer.h"

#include <cmath>
#include <utility>

namespace rollout::core::unicycle {

UnicycleSummarizer::UnicycleSummarizer(std::vector<ChannelInfo> channels)
    : StandardSummarizer(std::move(channels), {"v", "w"}, {"r"},
                         {"disturbance", "terminal_hold", "t_f_reached", "numerical_failure"}),
      v_column_(column("v")) {}

void UnicycleSummarizer::OnSample(const ConstVecRef& row) {
  StandardSummarizer::OnSample(row);
  const double v = row[v_column_];
  if (std::abs(v) > peak_abs_v_) {
    peak_abs_v_ = std::abs(v);
    peak_v_ = v;
  }
  if (v != 0.0) {
    const double sign = v > 0.0 ? 1.0 : -1.0;
    if (last_sign_ != 0.0 && sign != last_sign_) ++sign_changes_;
    last_sign_ = sign;
  }
}

void UnicycleSummarizer::OnEvent(const Event& event) {
  StandardSummarizer::OnEvent(event);
  if (event.type == "terminal_hold") {
    held_ = true;
    hold_t_ = event.t;
  } else if (event.type == "t_f_reached") {
    reached_t_f_ = true;
    for (const auto& [name, value] : event.values) {
      if (name == "r") arrival_error_ = value;
      if (name == "heading_error") heading_error_ = value;
      if (name == "a_arc") {
        has_a_arc_ = true;
        a_arc_ = value;
      }
    }
  }
}

Summary UnicycleSummarizer::Finish(double end_t) {
  Summary s = StandardSummarizer::Finish(end_t);
  if (reached_t_f_) {
    s.emplace_back("arrival_error", arrival_error_);
    s.emplace_back("heading_error", heading_error_);
    if (has_a_arc_) s.emplace_back("a_arc_at_t_f", a_arc_);
  }
  s.emplace_back("peak_v_signed", peak_v_);
  if (held_) s.emplace_back("terminal_hold_t", hold_t_);
  s.emplace_back("v_sign_changes", sign_changes_);
  return s;
}

}  // namespace rollout::core::unicycle
