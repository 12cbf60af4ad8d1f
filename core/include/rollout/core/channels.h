#pragma once
// Named output channels, events and run summaries: the vocabulary shared by the core, the API,
// the store and the viewer. Names and units follow the model specifications (ball-plate
// section 13, TBG arm and unicycle section 7).
#include <string>
#include <utility>
#include <vector>

namespace rollout::core {

struct ChannelInfo {
  std::string name;         // ASCII, e.g. "xb", "ee_speed"
  std::string unit;         // SI: "m", "rad", "m/s", "1" for dimensionless
  std::string description;  // one line, for tooltips and CSV preambles
};

// A discrete moment of a run: "reversal", "coordinate_change", "stop", "terminal_hold",
// "t_f_reached", "disturbance", "numerical_failure".
struct Event {
  double t = 0.0;
  std::string type;
  std::string detail;                                  // human-readable, e.g. "converged"
  std::vector<std::pair<std::string, double>> values;  // e.g. {"angle", 1.5708}
};

// Figures of merit of a finished run, in a stable order (e.g. "final_error", "reversals").
using Summary = std::vector<std::pair<std::string, double>>;

}  // namespace rollout::core
