#pragma once
// What a system looks like in 3-D, from one sample row: a few primitive shapes per entity (the
// ball-plate's plates and ball, the arm's links, the unicycle and its target). The server turns
// them into a 3-D viewer's messages (Foxglove's SceneUpdate) without knowing any system: each
// system registers one SceneMapping factory beside its scenarios (core/src/scenarios/scenes.cc),
// bound to a run's channel layout and resolved parameters.
//
// Frame: the world frame W of the model notes, z up; the planar systems move in z = 0. Units: m.
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rollout/core/channels.h"
#include "rollout/core/scenario.h"
#include "rollout/core/status.h"

namespace rollout::core {

struct SceneVec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};
struct SceneQuat {  // unit quaternion (x, y, z, w); identity by default
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
};
struct SceneColor {  // linear RGBA in [0, 1]
  double r = 0.5, g = 0.5, b = 0.5, a = 1.0;
};

enum class ShapeKind {
  kCube,       // box about `position`, edges `size` along its own axes
  kSphere,     // ellipsoid about `position`, diameters `size`
  kCylinder,   // about `position`, diameters size.x, size.y, height size.z along its own z
  kLineStrip,  // `points` joined in order, `thickness` wide (position/orientation: identity)
};

struct SceneShape {
  ShapeKind kind = ShapeKind::kCube;
  SceneVec3 position;        // p_WS: the shape's centre in W [m]
  SceneQuat orientation;     // R_WS
  SceneVec3 size;            // [m], see ShapeKind
  SceneColor color;
  std::vector<SceneVec3> points;  // kLineStrip, in W [m]
  double thickness = 0.0;         // kLineStrip [m]
};

struct SceneEntity {
  std::string id;  // stable across rows ("ball", "links"): a viewer replaces the entity by id
  std::vector<SceneShape> shapes;
};

// The rotation about z by `yaw` [rad].
SceneQuat YawQuat(double yaw);

// One run's mapping from a sample row (values in the run's channel order, t first) to entities.
// Immutable once bound; Describe may run on any thread.
class SceneMapping {
 public:
  virtual ~SceneMapping() = default;
  // Fills `out` (resized as needed) with the entities at this row.
  virtual void Describe(const double* row, std::vector<SceneEntity>& out) const = 0;
};

// Binds a system's mapping to a run: the channels it needs (by name, from `channels`) and the
// parameters (e.g. link lengths, ball radius). A missing channel or parameter is an error status
// naming it.
using SceneFactory = std::function<Result<std::shared_ptr<const SceneMapping>>(
    const std::vector<ChannelInfo>& channels, const ParamSet& params)>;

struct SystemScene {
  std::string system;       // ScenarioInfo::system, e.g. "arm"
  std::string description;  // what the scene shows, one line
  SceneFactory bind;
};

// Every system's scene (core/src/scenarios/scenes.cc), in a stable order.
const std::vector<SystemScene>& SystemScenes();
const SystemScene* FindSystemScene(std::string_view system);

// Index of channel `name` in `channels`, or a NotFound-style status naming it.
Result<int> SceneChannel(const std::vector<ChannelInfo>& channels, const std::string& name);

namespace ball_plate {
SystemScene Scene();  // core/src/ball_plate/scene.cc
}
namespace arm {
SystemScene Scene();  // core/src/arm/scene.cc
}
namespace unicycle {
SystemScene Scene();  // core/src/unicycle/scene.cc
}

}  // namespace rollout::core
