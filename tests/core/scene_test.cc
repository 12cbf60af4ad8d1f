// The per-system scene mappings (scene.h) on real runs of the presets: the shapes sit where the
// model's own channels say (the arm's last joint is the end effector, the ball touches both
// plates, the vehicle is at (x, y) heading theta).
#include <catch2/catch.hpp>

#include <cmath>

#include "recording_sink.h"
#include "rollout/core/scenario.h"
#include "rollout/core/scene.h"

using namespace rollout;

namespace {

struct SceneRun {
  test::RecordingSink sink;
  core::ParamSet params;
  std::shared_ptr<const core::SceneMapping> mapping;
};

// Runs `id` with `overrides` and binds its system's scene to the run's layout and parameters.
SceneRun RunWithScene(const std::string& id, std::map<std::string, core::ParamValue> overrides) {
  SceneRun r;
  auto model = core::BuildScenario(id, overrides, &r.params);
  REQUIRE(model.ok());
  core::Simulate(*model, r.sink);
  REQUIRE(r.sink.rows.size() > 10);
  const core::Scenario* scenario = core::FindScenario(id);
  REQUIRE(scenario != nullptr);
  const core::SystemScene* scene = core::FindSystemScene(scenario->info.system);
  REQUIRE(scene != nullptr);
  auto bound = scene->bind(r.sink.layout.channels, r.params);
  REQUIRE(bound.ok());
  r.mapping = *bound;
  return r;
}

const core::SceneEntity& EntityNamed(const std::vector<core::SceneEntity>& es,
                                     const std::string& id) {
  for (const auto& e : es) {
    if (e.id == id) return e;
  }
  FAIL("no entity " << id);
  return es.front();
}

// The yaw of a quaternion that rotates about z only.
double SceneYaw(const core::SceneQuat& q) { return 2.0 * std::atan2(q.z, q.w); }

double WrapToPi(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

TEST_CASE("every system with scenarios has a scene", "[scene]") {
  for (const auto& s : core::Scenarios()) {
    INFO(s.info.id);
    CHECK(core::FindSystemScene(s.info.system) != nullptr);
  }
  CHECK(core::FindSystemScene("no_such_system") == nullptr);
}

TEST_CASE("the arm scene's last joint is the end effector at every row", "[scene]") {
  for (const char* id : {"arm3.no_subtask", "arm4.polar_circle"}) {
    INFO(id);
    SceneRun r = RunWithScene(id, {{"duration", 2.0}});
    const int ex = r.sink.col("ee_x"), ey = r.sink.col("ee_y");
    const size_t n = r.params.vector("l").size();
    std::vector<core::SceneEntity> es;
    for (const auto& row : r.sink.rows) {
      r.mapping->Describe(row.data(), es);
      const core::SceneShape& strip = EntityNamed(es, "links").shapes.at(0);
      REQUIRE(strip.kind == core::ShapeKind::kLineStrip);
      REQUIRE(strip.points.size() == n + 1);
      CHECK(strip.points[0].x == 0.0);
      // p_ee = sum l_i u(th_i) (tbg-arm-unicycle.md 4.1), the same sum the plant writes to
      // ee_x/ee_y, in another order of additions: a few ulps of a metre-sized reach.
      CHECK(std::abs(strip.points[n].x - row[ex]) < 1e-12);
      CHECK(std::abs(strip.points[n].y - row[ey]) < 1e-12);
      // Each link keeps its length.
      for (size_t k = 0; k < n; ++k) {
        const double len = std::hypot(strip.points[k + 1].x - strip.points[k].x,
                                      strip.points[k + 1].y - strip.points[k].y);
        CHECK(std::abs(len - r.params.vector("l")[k]) < 1e-12);
      }
    }
  }
}

TEST_CASE("the arm scene's target of the polar task lies at distance d* from the pole", "[scene]") {
  SceneRun r = RunWithScene("arm4.polar_circle", {{"duration", 0.1}});
  std::vector<core::SceneEntity> es;
  r.mapping->Describe(r.sink.rows.front().data(), es);
  const core::SceneVec3 t = EntityNamed(es, "target").shapes.at(0).position;
  const auto& p = r.params.vector("P");
  const auto& xt = r.params.vector("x_target");
  CHECK(std::abs(std::hypot(t.x - p[0], t.y - p[1]) - xt[1]) < 1e-12);
  CHECK(std::abs(std::atan2(t.y - p[1], t.x - p[0]) - WrapToPi(xt[0])) < 1e-12);
}

TEST_CASE("the ball-plate scene's ball touches the lower plate and the upper plate", "[scene]") {
  SceneRun r = RunWithScene("ball_plate.simultaneous", {{"duration", 1.0}});
  const double rho = r.params.number("rho_true");
  const int xb = r.sink.col("xb"), xp = r.sink.col("xp"), phi = r.sink.col("phi");
  std::vector<core::SceneEntity> es;
  for (const auto& row : r.sink.rows) {
    r.mapping->Describe(row.data(), es);
    const core::SceneShape& ball = EntityNamed(es, "ball").shapes.at(0);
    const core::SceneShape& plate = EntityNamed(es, "plate").shapes.at(0);
    const core::SceneShape& lower = EntityNamed(es, "lower_plate").shapes.at(0);
    CHECK(ball.position.x == row[xb]);
    CHECK(ball.size.x == 2.0 * rho);
    // Contact: the ball's bottom on the lower plate's top face, its top on the upper plate's
    // bottom face (exact sums of the same doubles, up to one rounding).
    CHECK(std::abs((ball.position.z - rho) - (lower.position.z + 0.5 * lower.size.z)) < 1e-15);
    CHECK(std::abs((ball.position.z + rho) - (plate.position.z - 0.5 * plate.size.z)) < 1e-15);
    CHECK(plate.position.x == row[xp]);
    CHECK(std::abs(WrapToPi(SceneYaw(plate.orientation) - row[phi])) < 1e-12);
  }
}

TEST_CASE("the unicycle scene's vehicle is at (x, y) heading theta, the target at the origin", "[scene]") {
  SceneRun r = RunWithScene("unicycle.straight", {});
  const int x = r.sink.col("x"), y = r.sink.col("y"), th = r.sink.col("theta");
  std::vector<core::SceneEntity> es;
  for (const auto& row : r.sink.rows) {
    r.mapping->Describe(row.data(), es);
    const core::SceneShape& v = EntityNamed(es, "vehicle").shapes.at(0);
    CHECK(v.position.x == row[x]);
    CHECK(v.position.y == row[y]);
    CHECK(std::abs(WrapToPi(SceneYaw(v.orientation) - row[th])) < 1e-12);
    const core::SceneShape& t = EntityNamed(es, "target").shapes.at(0);
    CHECK(t.position.x == 0.0);
    CHECK(t.position.y == 0.0);
  }
}

TEST_CASE("a scene bound to a layout without its channel names the channel", "[scene]") {
  const core::SystemScene* scene = core::FindSystemScene("unicycle");
  REQUIRE(scene != nullptr);
  std::vector<core::ChannelInfo> channels = {{"t", "s", "time"}, {"x", "m", "x"}};
  auto bound = scene->bind(channels, core::ParamSet{});
  REQUIRE_FALSE(bound.ok());
  CHECK(bound.status().field() == "y");
}
