// The planar arm in 3-D (tbg-arm-unicycle.md section 4.1): joint k at
// p_k = p_{k-1} + l_k (cos theta_k, sin theta_k), theta_k = q_1 + ... + q_k (relative joint
// angles), p_0 = the base at the origin; the links as one line strip through p_0..p_n, a sphere
// per joint, and the Cartesian target x* (for the polar task: P + d* (cos phi*, sin phi*)).
#include <cmath>

#include "rollout/core/scene.h"

namespace rollout::core::arm {
namespace {

class ArmScene final : public SceneMapping {
 public:
  ArmScene(std::vector<double> lengths, std::vector<int> q, bool has_target, SceneVec3 target)
      : lengths_(std::move(lengths)), q_(std::move(q)), has_target_(has_target),
        target_(target) {}

  void Describe(const double* row, std::vector<SceneEntity>& out) const override {
    double reach = 0.0;
    for (double l : lengths_) reach += l;
    const double width = 0.03 * reach;
    out.resize(has_target_ ? 2 : 1);
    SceneEntity& links = out[0];
    links.id = "links";
    links.shapes.resize(q_.size() + 2);
    SceneShape& strip = links.shapes[0];
    strip.kind = ShapeKind::kLineStrip;
    strip.thickness = width;
    strip.color = {0.2, 0.23, 0.25, 1.0};
    strip.points.resize(q_.size() + 1);
    strip.points[0] = {};
    double theta = 0.0, x = 0.0, y = 0.0;
    for (size_t k = 0; k < q_.size(); ++k) {
      theta += row[q_[k]];
      x += lengths_[k] * std::cos(theta);
      y += lengths_[k] * std::sin(theta);
      strip.points[k + 1] = {x, y, 0.0};
    }
    for (size_t k = 0; k <= q_.size(); ++k) {
      SceneShape& joint = links.shapes[k + 1];
      joint.kind = ShapeKind::kSphere;
      joint.position = strip.points[k];
      const double d = (k == 0 ? 2.5 : 1.6) * width;  // the base drawn larger
      joint.size = {d, d, d};
      joint.color = {1.0, 1.0, 1.0, 1.0};
    }
    if (has_target_) {
      out[1].id = "target";
      out[1].shapes.resize(1);
      SceneShape& t = out[1].shapes[0];
      t.kind = ShapeKind::kSphere;
      t.position = target_;
      t.size = {2.0 * width, 2.0 * width, 2.0 * width};
      t.color = {0.17, 0.54, 0.24, 1.0};
    }
  }

 private:
  const std::vector<double> lengths_;
  const std::vector<int> q_;  // channel index of q1..qn
  const bool has_target_;
  const SceneVec3 target_;
};

}  // namespace

SystemScene Scene() {
  SystemScene s;
  s.system = "arm";
  s.description = "links from q1..qn and the link lengths l, joints, and the target x*";
  s.bind = [](const std::vector<ChannelInfo>& channels,
              const ParamSet& params) -> Result<std::shared_ptr<const SceneMapping>> {
    if (!params.has("l")) return Status::NotFound("l", "the scene needs the link lengths l");
    const std::vector<double>& l = params.vector("l");
    std::vector<int> q;
    for (size_t k = 0; k < l.size(); ++k) {
      auto c = SceneChannel(channels, "q" + std::to_string(k + 1));
      if (!c.ok()) return c.status();
      q.push_back(*c);
    }
    bool has_target = params.has("x_target") && params.vector("x_target").size() == 2;
    SceneVec3 target;
    if (has_target) {
      const std::vector<double>& xt = params.vector("x_target");
      if (params.has("P") && params.vector("P").size() == 2) {  // polar task: (phi*, d*) about P
        const std::vector<double>& p = params.vector("P");
        target = {p[0] + xt[1] * std::cos(xt[0]), p[1] + xt[1] * std::sin(xt[0]), 0.0};
      } else {
        target = {xt[0], xt[1], 0.0};
      }
    }
    return std::shared_ptr<const SceneMapping>(
        std::make_shared<ArmScene>(l, std::move(q), has_target, target));
  };
  return s;
}

}  // namespace rollout::core::arm
