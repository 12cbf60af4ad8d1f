#include "rollout/core/arm/arm_summarizer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "rollout/core/arm/arm_types.h"

namespace rollout::core::arm {
namespace {

std::vector<std::string> PeakChannels(int n) {
  std::vector<std::string> names = {"ee_speed", "qdot_sq"};
  for (int i = 1; i <= n; ++i) names.push_back(IndexedName("tau", i));
  return names;
}

}  // namespace

ArmSummarizer::ArmSummarizer(const std::vector<ChannelInfo>& channels, int num_links, double t_f)
    : StandardSummarizer(channels, PeakChannels(num_links), {"Q2", "Q3", "task1", "task2"},
                         {"terminal_hold", "t_f_reached", "numerical_failure"}),
      t_f_(t_f),
      q2_col_(column("Q2")),
      q3_col_(column("Q3")),
      qdot_sq_col_(column("qdot_sq")) {}

void ArmSummarizer::OnSample(const ConstVecRef& row) {
  StandardSummarizer::OnSample(row);
  const double q3 = row[q3_col_];
  if (first_) {
    first_ = false;
    initial_q2_ = row[q2_col_];
    initial_q3_ = q3;
    min_q3_ = max_q3_ = q3;
  }
  min_q3_ = std::min(min_q3_, q3);
  max_q3_ = std::max(max_q3_, q3);
  // Samples at t_f itself count: the hold must already keep the joints still there.
  if (row[0] >= t_f_ - 1e-9 * std::max(1.0, t_f_)) {
    max_qdot_sq_after_ = std::max(max_qdot_sq_after_, row[qdot_sq_col_]);
  }
}

void ArmSummarizer::OnEvent(const Event& event) {
  StandardSummarizer::OnEvent(event);
  if (event.type == "terminal_hold") t_sw_ = event.t;
  if (event.type == "t_f_reached") {
    for (const auto& [key, value] : event.values) {
      if (key == "arrival_error") arrival_error_ = value;
    }
  }
}

Summary ArmSummarizer::Finish(double end_t) {
  Summary s = StandardSummarizer::Finish(end_t);
  if (arrival_error_ >= 0) s.emplace_back("arrival_error", arrival_error_);
  if (t_sw_ >= 0) s.emplace_back("t_sw", t_sw_);
  if (!first_) {
    s.emplace_back("initial_Q2", initial_q2_);
    s.emplace_back("initial_Q3", initial_q3_);
    s.emplace_back("min_Q3", min_q3_);
    s.emplace_back("max_Q3", max_q3_);
  }
  if (max_qdot_sq_after_ >= 0) s.emplace_back("max_qdot_after_t_f", std::sqrt(max_qdot_sq_after_));
  return s;
}

}  // namespace rollout::core::arm
