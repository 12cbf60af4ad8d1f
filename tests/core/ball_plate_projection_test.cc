// The plant projects its attitude only once the orthonormality defect max |R R^T - I| reaches
// 1e-13 (plant.h, Project; ball-plate.md section 1.3 allows any good re-orthonormalisation).
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <Eigen/SVD>
#include <algorithm>
#include <cstring>

#include "rollout/core/ball_plate/chart.h"
#include "rollout/core/ball_plate/plant.h"

using namespace rollout::core::ball_plate;

namespace {

double OrthonormalDefect(const Eigen::VectorXd& x) {
  const Eigen::Matrix3d R = AttitudeOf(x);
  return (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

// The polar factor U V^T by the SVD: the projection of section 1.3, for the reference.
void ProjectBySvdEveryStep(Eigen::VectorXd& x) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(AttitudeOf(x),
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  SetAttitude(x, svd.matrixU() * svd.matrixV().transpose());
}

}  // namespace

TEST_CASE("plant: an attitude within 1e-13 of a rotation is left as it is") {
  const BallPlatePlant plant(0.05);
  const Eigen::VectorXd x0 =
      BallPlatePlant::MakeState({0, 0}, {0, 0}, 0.0, RFromChart({0.3, -0.2, 0.9}));
  for (const double size : {0.0, 1e-15, 1e-14}) {
    Eigen::VectorXd x = x0;
    x.segment<9>(kR00) += size * Eigen::VectorXd::LinSpaced(9, -1.0, 1.0);
    INFO("perturbation " << size << ", defect " << OrthonormalDefect(x));
    REQUIRE(OrthonormalDefect(x) < 1e-13);
    const Eigen::VectorXd before = x;
    plant.Project(x);
    CHECK(std::memcmp(x.data(), before.data(), sizeof(double) * 14) == 0);
  }
  // Just above the bound: projected back to rounding.
  Eigen::VectorXd x = x0;
  x.segment<9>(kR00) += 1e-12 * Eigen::VectorXd::LinSpaced(9, -1.0, 1.0);
  REQUIRE(OrthonormalDefect(x) > 1e-13);
  plant.Project(x);
  CHECK(OrthonormalDefect(x) < 1e-15);
}

TEST_CASE("plant: rolling fast, the attitude stays within 1e-13 of a rotation and of the attitude projected every step") {
  // The ball rolls at |omega| ~ 10 rad/s (plate speed 1 m/s): an RK4 step shrinks R by
  // ~(h omega)^6 / 144 ~ 7e-15, so the plant projects every ~15 steps. The reference takes the
  // same steps and the SVD's polar factor after every one. A projection undoes the shrink (its
  // polar factor is the rotation), so the two differ by rounding: every projection rounds R by
  // ~1 ulp in some direction, which over 20 000 steps may add up to 20 000 x 2.2e-16 = 4.4e-12
  // (1.3e-12 measured); 5e-12 bounds that.
  // Without and with a turning plate (the two RK4 paths).
  const BallPlatePlant plant(0.05);
  struct Case {
    Eigen::Vector3d u;  // p_dot [m/s], phi_dot [rad/s]
    int steps;
  };
  for (const Case& c : {Case{{0.6, -0.8, 0.0}, 20000}, Case{{0.6, -0.8, 1.0}, 2000}}) {
    INFO("phi_dot " << c.u[2]);
    Eigen::VectorXd x =
        BallPlatePlant::MakeState({0.01, 0.02}, {0, 0}, 0.0, RFromChart({0.3, 0.2, -0.3}));
    Eigen::VectorXd reference = x;
    rollout::core::Rk4Workspace work;
    work.Resize(x.size());
    double worst_defect = 0.0, worst_difference = 0.0;
    for (int k = 0; k < c.steps; ++k) {
      plant.AdvanceRk4(0.0, 1e-3, 1, c.u, x, work);
      // The same step, then the polar factor every step.
      plant.AdvanceRk4(0.0, 1e-3, 1, c.u, reference, work);
      ProjectBySvdEveryStep(reference);
      worst_defect = std::max(worst_defect, OrthonormalDefect(x));
      worst_difference = std::max(
          worst_difference, (AttitudeOf(x) - AttitudeOf(reference)).cwiseAbs().maxCoeff());
    }
    INFO("worst defect " << worst_defect << ", worst difference " << worst_difference);
    // 1e-13 plus the rounding of this test's own R R^T.
    CHECK(worst_defect < 1.01e-13);
    CHECK(worst_difference < 5e-12);
    // R was left unprojected between projections: its defect went well above rounding.
    CHECK(worst_defect > 1e-14);
  }
}
