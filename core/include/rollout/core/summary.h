#pragma once
// A reusable Summarizer: counts events by type, records the peak |value| (and its time) of chosen
// channels and the final value of others. Systems compose it with their own figures of merit.
#include <map>
#include <string>
#include <vector>

#include "rollout/core/controller.h"

namespace rollout::core {

class StandardSummarizer : public Summarizer {
 public:
  // `channels` is the controller's channel list (without "t"; taken by value, so a list built
  // for the summarizer moves in). Peaks are reported as "peak_<name>" and "peak_<name>_t",
  // finals as "final_<name>", event counts as "<type>_count" for every type in `counted_events`
  // (0 when none happened).
  StandardSummarizer(std::vector<ChannelInfo> channels,
                     const std::vector<std::string>& peak_channels,
                     const std::vector<std::string>& final_channels,
                     const std::vector<std::string>& counted_events);
  void OnSample(const ConstVecRef& row) override;
  void OnEvent(const Event& event) override;
  Summary Finish(double end_t) override;

  // Column index in the row (1-based: row[0] is t) of a channel, or -1.
  int column(const std::string& name) const;
  double last_value(const std::string& name) const;  // NaN before the first sample

 protected:
  struct Peak { int column; std::string name; double value = 0.0; double t = 0.0; };
  std::vector<ChannelInfo> channels_;
  std::vector<Peak> peaks_;
  std::vector<std::pair<int, std::string>> finals_;
  std::vector<std::string> counted_events_;
  std::map<std::string, int> event_counts_;
  Eigen::VectorXd last_row_;
};

}  // namespace rollout::core
