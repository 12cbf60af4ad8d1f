#include "rollout/core/plant.h"

namespace rollout::core {

Status Plant::SetNamed(VecRef x, const std::string& name, double value) const {
  const auto names = state_names();
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) {
      x[static_cast<Eigen::Index>(i)] = value;
      return Status::Ok();
    }
  }
  std::string known;
  for (const auto& n : settable_names()) known += (known.empty() ? "" : ", ") + n;
  return Status::NotFound(name, "unknown state component '" + name + "' (known: " + known + ")");
}

}  // namespace rollout::core
