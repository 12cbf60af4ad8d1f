// The scene of every system (scene.h), listed once like the scenarios in builtin.cc.
#include <cmath>

#include "rollout/core/scene.h"

namespace rollout::core {

SceneQuat YawQuat(double yaw) {
  // q = (0, 0, sin(yaw/2), cos(yaw/2)): a rotation by yaw about z.
  return SceneQuat{0.0, 0.0, std::sin(0.5 * yaw), std::cos(0.5 * yaw)};
}

const std::vector<SystemScene>& SystemScenes() {
  static const std::vector<SystemScene> scenes = {ball_plate::Scene(), arm::Scene(),
                                                  unicycle::Scene()};
  return scenes;
}

const SystemScene* FindSystemScene(std::string_view system) {
  for (const SystemScene& s : SystemScenes()) {
    if (s.system == system) return &s;
  }
  return nullptr;
}

Result<int> SceneChannel(const std::vector<ChannelInfo>& channels, const std::string& name) {
  for (size_t i = 0; i < channels.size(); ++i) {
    if (channels[i].name == name) return static_cast<int>(i);
  }
  return Status::NotFound(name, "the scene needs channel '" + name + "', which this run lacks");
}

}  // namespace rollout::core
