// The unicycle in 3-D (tbg-arm-unicycle.md section 5): the vehicle as a box at (x, y) heading
// theta (its long side along the heading), and the target pose, the origin with heading 0, as a
// translucent box of the same size.
#include "rollout/core/scene.h"

namespace rollout::core::unicycle {
namespace {

constexpr double kLength = 1.0;  // [m], drawn size; the model is a point with a heading
constexpr double kWidth = 0.6;
constexpr double kHeight = 0.3;

class UnicycleScene final : public SceneMapping {
 public:
  UnicycleScene(int x, int y, int theta) : x_(x), y_(y), theta_(theta) {}

  void Describe(const double* row, std::vector<SceneEntity>& out) const override {
    out.resize(2);
    out[0].id = "vehicle";
    out[0].shapes.resize(1);
    SceneShape& v = out[0].shapes[0];
    v.kind = ShapeKind::kCube;
    v.position = {row[x_], row[y_], 0.5 * kHeight};
    v.orientation = YawQuat(row[theta_]);
    v.size = {kLength, kWidth, kHeight};
    v.color = {0.91, 0.35, 0.05, 1.0};

    out[1].id = "target";
    out[1].shapes.resize(1);
    SceneShape& t = out[1].shapes[0];
    t.kind = ShapeKind::kCube;
    t.position = {0.0, 0.0, 0.5 * kHeight};
    t.orientation = {};
    t.size = {kLength, kWidth, kHeight};
    t.color = {0.17, 0.54, 0.24, 0.4};
  }

 private:
  const int x_, y_, theta_;
};

}  // namespace

SystemScene Scene() {
  SystemScene s;
  s.system = "unicycle";
  s.description = "the vehicle at (x, y) heading theta, and the target pose (origin, heading 0)";
  s.bind = [](const std::vector<ChannelInfo>& channels,
              const ParamSet& /*params*/) -> Result<std::shared_ptr<const SceneMapping>> {
    auto x = SceneChannel(channels, "x");
    if (!x.ok()) return x.status();
    auto y = SceneChannel(channels, "y");
    if (!y.ok()) return y.status();
    auto theta = SceneChannel(channels, "theta");
    if (!theta.ok()) return theta.status();
    return std::shared_ptr<const SceneMapping>(std::make_shared<UnicycleScene>(*x, *y, *theta));
  };
  return s;
}

}  // namespace rollout::core::unicycle
