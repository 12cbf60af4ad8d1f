#pragma once
// Figures of merit of an arm run (tbg-arm-unicycle.md sections 4.5, 4.6, 7):
//   arrival_error       |x(t_f) - x*| in task units, from the "t_f_reached" event (exact t_f)
//   peak_ee_speed(_t)   the bell's peak and its time (sampled)
//   initial_/final_Q2, initial_/final_Q3, min_Q3, max_Q3 along the path (sampled)
//   peak_qdot_sq(_t), peak_tau<i>(_t)
//   max_qdot_after_t_f  max |q'| (Euclidean) over the samples at t >= t_f
//   t_sw                time of the switch to the terminal hold
// and the counts of terminal_hold, t_f_reached and numerical_failure events. Keys that need an
// event that did not happen (arrival_error, max_qdot_after_t_f, t_sw) are left out.
#include <vector>

#include "rollout/core/summary.h"

namespace rollout::core::arm {

class ArmSummarizer final : public StandardSummarizer {
 public:
  ArmSummarizer(const std::vector<ChannelInfo>& channels, int num_links, double t_f);
  void OnSample(const ConstVecRef& row) override;
  void OnEvent(const Event& event) override;
  Summary Finish(double end_t) override;

 private:
  double t_f_;
  int q2_col_, q3_col_, qdot_sq_col_;
  bool first_ = true;
  double initial_q2_ = 0.0, initial_q3_ = 0.0, min_q3_ = 0.0, max_q3_ = 0.0;
  double max_qdot_sq_after_ = -1.0;
  double arrival_error_ = -1.0;
  double t_sw_ = -1.0;
};

}  // namespace rollout::core::arm
