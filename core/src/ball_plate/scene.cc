// The ball-plate in 3-D (ball-plate.md sections 1, 2): the fixed lower plate in z = 0, the ball
// of radius rho resting on it at (xb, yb, rho), the driven upper plate touching the ball's top
// at z = 2 rho, centred at (xp, yp) and turned by phi about z.
#include "rollout/core/scene.h"

namespace rollout::core::ball_plate {
namespace {

class BallPlateScene final : public SceneMapping {
 public:
  BallPlateScene(double rho, int xb, int yb, int xp, int yp, int phi)
      : rho_(rho), xb_(xb), yb_(yb), xp_(xp), yp_(yp), phi_(phi) {}

  void Describe(const double* row, std::vector<SceneEntity>& out) const override {
    const double plate_side = 6.0 * rho_;  // as drawn by the viewer's top view
    const double plate_thickness = 0.1 * rho_;
    out.resize(3);
    out[0].id = "lower_plate";
    out[0].shapes.resize(1);
    SceneShape& lower = out[0].shapes[0];
    lower.kind = ShapeKind::kCube;
    lower.position = {0.0, 0.0, -0.5 * plate_thickness};  // fixed
    lower.orientation = {};
    lower.size = {2.0 * plate_side, 2.0 * plate_side, plate_thickness};
    lower.color = {0.55, 0.6, 0.65, 1.0};

    out[1].id = "ball";
    out[1].shapes.resize(1);
    SceneShape& ball = out[1].shapes[0];
    ball.kind = ShapeKind::kSphere;
    ball.position = {row[xb_], row[yb_], rho_};
    ball.orientation = {};
    ball.size = {2.0 * rho_, 2.0 * rho_, 2.0 * rho_};
    ball.color = {0.9, 0.35, 0.05, 1.0};

    out[2].id = "plate";
    out[2].shapes.resize(1);
    SceneShape& plate = out[2].shapes[0];
    plate.kind = ShapeKind::kCube;
    plate.position = {row[xp_], row[yp_], 2.0 * rho_ + 0.5 * plate_thickness};
    plate.orientation = YawQuat(row[phi_]);
    plate.size = {plate_side, plate_side, plate_thickness};
    plate.color = {0.11, 0.49, 0.84, 0.45};  // see-through: the ball is under it
  }

 private:
  const double rho_;
  const int xb_, yb_, xp_, yp_, phi_;
};

}  // namespace

SystemScene Scene() {
  SystemScene s;
  s.system = "ball_plate";
  s.description = "lower plate, ball (radius rho_true) and the upper plate turned by phi";
  s.bind = [](const std::vector<ChannelInfo>& channels,
              const ParamSet& params) -> Result<std::shared_ptr<const SceneMapping>> {
    if (!params.has("rho_true")) return Status::NotFound("rho_true", "the scene needs rho_true");
    int idx[5];
    const char* names[5] = {"xb", "yb", "xp", "yp", "phi"};
    for (int i = 0; i < 5; ++i) {
      auto c = SceneChannel(channels, names[i]);
      if (!c.ok()) return c.status();
      idx[i] = *c;
    }
    return std::shared_ptr<const SceneMapping>(std::make_shared<BallPlateScene>(
        params.number("rho_true"), idx[0], idx[1], idx[2], idx[3], idx[4]));
  };
  return s;
}

}  // namespace rollout::core::ball_plate
