#pragma once
// The only way results leave a simulation (STYLE.md 2): the layout once, then samples and events
// in time order, then the final status with the summary. Implementations live outside the core
// (CSV writer, SQLite batcher, WebSocket hub, a benchmark's null sink).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "rollout/core/channels.h"

namespace rollout::core {

struct SimStatus;

struct RunLayout {
  std::vector<ChannelInfo> channels;  // channels[0] is "t"
  std::vector<std::string> settable_states;  // names accepted by a state reset
  double output_dt = 0.0;             // nominal spacing of samples [s]
  double t_end = 0.0;                 // planned end of the run [s]
};

class Sink {
 public:
  virtual ~Sink() = default;
  virtual void OnStart(const RunLayout& /*layout*/) {}
  // One row: row[0] = t, then the channels in layout order. Rows arrive with increasing t.
  virtual void OnSample(const Eigen::Ref<const Eigen::VectorXd>& row) = 0;
  virtual void OnEvent(const Event& /*event*/) {}
  virtual void OnFinish(const SimStatus& /*status*/, const Summary& /*summary*/) {}
};

// Discards everything (benchmarks).
class NullSink final : public Sink {
 public:
  void OnSample(const Eigen::Ref<const Eigen::VectorXd>& /*row*/) override {}
};

}  // namespace rollout::core
