#pragma once
// Figures of merit of a unicycle run (tbg-arm-unicycle.md sections 5.5, 5.6, 7), on top of the
// StandardSummarizer's end_t, event counts (disturbance, terminal_hold, t_f_reached,
// numerical_failure), peak_v / peak_w (absolute, with times) and final_r:
//   arrival_error    |(x, y)| at t_f [m]            (from the t_f_reached event; absent if the
//   heading_error    |wrap(theta(t_f))| [rad]        run ended before t_f)
//   a_arc_at_t_f     arc length at t_f [m]           (Canudas de Wit law only)
//   peak_v_signed    v at the peak of |v| [m/s]
//   terminal_hold_t  time of the terminal hold [s]  (TBG law only; absent before the hold)
//   v_sign_changes   sign changes of v between non-zero samples
#include <string>
#include <vector>

#include "rollout/core/summary.h"

namespace rollout::core::unicycle {

class UnicycleSummarizer final : public StandardSummarizer {
 public:
  explicit UnicycleSummarizer(std::vector<ChannelInfo> channels);
  void OnSample(const ConstVecRef& row) override;
  void OnEvent(const Event& event) override;
  Summary Finish(double end_t) override;

 private:
  int v_column_;
  double peak_abs_v_ = -1.0, peak_v_ = 0.0;
  double last_sign_ = 0.0;
  int sign_changes_ = 0;
  bool reached_t_f_ = false, held_ = false;
  double arrival_error_ = 0.0, heading_error_ = 0.0, hold_t_ = 0.0;
  bool has_a_arc_ = false;
  double a_arc_ = 0.0;
};

}  // namespace rollout::core::unicycle
