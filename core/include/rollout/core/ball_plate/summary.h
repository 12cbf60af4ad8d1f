#pragma once
// Figures of merit of a ball-plate run (ball-plate.md sections 8-10, 13):
//   end_t; reversal_count, coordinate_change_count, stop_count; peak |xp_dot|, |yp_dot|,
//   |phi_dot| with their times (over the logged samples); final e_phys, att_err and
//   final_max_abs_bp = max(|xb|, |yb|, |xp|, |yp|) [m] of the last sample; stop_reason (0 none:
//   the run reached its duration, 1 converged, 2 max_cycles); time_scale_switchings (reversals plus
//   the final stop, the count of section 9). The e_c, e_u of each tau = 0 decision are values of
//   the "reversal", "coordinate_change" and "stop" events.
#include <vector>

#include "rollout/core/summary.h"

namespace rollout::core::ball_plate {

class TimeStateSummarizer final : public StandardSummarizer {
 public:
  explicit TimeStateSummarizer(const std::vector<ChannelInfo>& channels);
  void OnEvent(const Event& event) override;
  Summary Finish(double end_t) override;

 private:
  double stop_reason_ = 0.0;
};

}  // namespace rollout::core::ball_plate
