// The ball orientation chart, its kinematics and the Lemma-4 coordinate change
// (ball-plate.md sections 2, 7, 10 and 12).
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

#include "rollout/core/ball_plate/chart.h"
#include "rollout/core/ball_plate/coordinate_change.h"
#include "rollout/core/ball_plate/plant.h"
#include "rollout/core/ball_plate/simultaneous_control.h"

using namespace rollout::core::ball_plate;
using Catch::Matchers::WithinAbs;

namespace {


double AngleDiff(double a, double b) { return std::abs(UnwrapNear(a, b) - b); }

}  // namespace

TEST_CASE("chart: R_from_chart(0.3, -0.7, 1.1) matches the reference row", "[ball_plate]") {
  const Eigen::Matrix3d R = RFromChart({0.3, -0.7, 1.1});
  // Section 10 gives the first row to 9-10 significant digits.
  CHECK_THAT(R(0, 0), WithinAbs(-0.676656207, 1e-9));
  CHECK_THAT(R(0, 1), WithinAbs(0.5952776545, 1e-9));
  CHECK_THAT(R(0, 2), WithinAbs(0.4333369261, 1e-9));
  // A rotation: orthonormal with determinant +1 (rounding level).
  CHECK((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-15);
  CHECK_THAT(R.determinant(), WithinAbs(1.0, 1e-15));
}

TEST_CASE("chart: definitions hold and the target is R0", "[ball_plate]") {
  const Chart c{0.4, -1.2, 2.5};
  const Eigen::Matrix3d R = RFromChart(c);
  // R n = (0, 0, -1): P is the lowest point; R e_u = (cos psi, -sin psi, 0) (section 2).
  CHECK((R * ChartNormal(c.u, c.v) - Eigen::Vector3d(0, 0, -1)).norm() < 1e-15);
  CHECK((R * ChartNorth(c.u, c.v) - Eigen::Vector3d(std::cos(c.psi), -std::sin(c.psi), 0)).norm() <
        1e-15);
  // (e_u, e_v, n) is right-handed.
  CHECK((ChartNorth(c.u, c.v).cross(ChartWest(c.u, c.v)) - ChartNormal(c.u, c.v)).norm() < 1e-15);
  CHECK((RFromChart({0, 0, 0}) - TargetAttitude()).norm() == 0.0);
  CHECK(AttitudeError(TargetAttitude()) == 0.0);
}

TEST_CASE("chart: round trip chart -> R -> chart is exact to 1e-12", "[ball_plate]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u_dist(-1.5, 1.5), a_dist(-std::numbers::pi + 1e-9, std::numbers::pi);
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const Chart c{u_dist(rng), a_dist(rng), a_dist(rng)};
    const Chart back = ChartFromR(RFromChart(c));
    worst = std::max({worst, std::abs(back.u - c.u), AngleDiff(back.v, c.v),
                      AngleDiff(back.psi, c.psi)});
  }
  // Section 10: round-trip error < 1e-12 (|u| <= 1.5 keeps asin well conditioned).
  CHECK(worst < 1e-12);
}

TEST_CASE("chart: rates and ball velocity match the reference values", "[ball_plate]") {
  const Eigen::Vector3d r = ChartRates({0.3, -0.7, 1.1}, {0.02, -0.01}, 0.05);
  // Section 12, 10 significant digits.
  CHECK_THAT(r[0], WithinAbs(0.3596799206, 1e-10));
  CHECK_THAT(r[1], WithinAbs(-0.2781885993, 1e-10));
  CHECK_THAT(r[2], WithinAbs(0.0822103523, 1e-10));
  // psi_dot = -sin u v_dot (section 2).
  CHECK_THAT(r[2], WithinAbs(-std::sin(0.3) * r[1], 1e-15));
  const Eigen::Vector2d w = BallVelocity({0.1, 0.2}, {-0.1, 0.05}, 0.7, {0.3, -0.2});
  CHECK_THAT(w.x(), WithinAbs(0.0975, 1e-15));
  CHECK_THAT(w.y(), WithinAbs(-0.03, 1e-15));
}

TEST_CASE("chart: attitude error is accurate near zero", "[ball_plate]") {
  // arccos((trace - 1)/2) would only give ~1e-8 here; the atan2 form is exact to rounding.
  for (double a : {1e-9, 1.74e-5, 0.3, 3.0}) {
    const Eigen::Matrix3d R = Rx(a) * TargetAttitude();
    CHECK_THAT(AttitudeError(R), WithinAbs(a, 1e-15 + 1e-14 * a));
  }
}

TEST_CASE("lemma 4: angle, branch and the changed chart", "[ball_plate]") {
  // Section 12 reference value (12 decimals).
  CHECK_THAT(Lemma4Angle(0.01, 0.2), WithinAbs(1.520502202683, 1e-12));
  // The |a| <= pi/2 branch.
  CHECK(Lemma4Angle(-0.3, 0.5) <= std::numbers::pi / 2);
  CHECK(Lemma4Angle(-0.3, 0.5) > -std::numbers::pi / 2);
  // Section 7 example: (u, v) = (0.05, 0.1) -> a = 63.38 deg, (u', v', psi') =
  // (0.1118, 0, 0.0025) (the note rounds to 4 digits).
  const double a = Lemma4Angle(0.05, 0.1);
  CHECK_THAT(a * 180 / std::numbers::pi, WithinAbs(63.38, 0.005));
  const Eigen::VectorXd x =
      BallPlatePlant::MakeState({0, 0}, {0, 0}, 0.0, RFromChart({0.05, 0.1, 0.0}));
  const ControllerFrameCoordinates q = ToControllerFrame(x, a, 0.0);
  CHECK_THAT(q.u, WithinAbs(0.1118, 5e-5));
  CHECK_THAT(q.v, WithinAbs(0.0, 1e-15));  // exactly 0 up to rounding
  CHECK_THAT(q.psi, WithinAbs(0.0025, 5e-5));
  // u' is the angular distance of P from Q, which the change preserves.
  const double distance = std::acos(std::cos(0.05) * std::cos(0.1));
  CHECK_THAT(std::abs(q.u), WithinAbs(distance, 1e-14));
}

TEST_CASE("lemma 4: the target is invariant, Rz(a) R0 Rx(a) = R0", "[ball_plate]") {
  for (double a : {-1.5, -0.3, 0.7, 2.9}) {
    CHECK((Rz(a) * TargetAttitude() * Rx(a) - TargetAttitude()).norm() < 1e-15);
  }
}

TEST_CASE("lemma 4: a coordinate change moves the controller frame, not the plant",
          "[ball_plate]") {
  // The physical state is data the controller never writes: the change only alters the angle A
  // through which it is viewed. Composed changes add up (section 7).
  const Eigen::VectorXd x = BallPlatePlant::MakeState({0.01, -0.02}, {0.03, 0.005}, 0.4,
                                                      RFromChart({0.2, -0.35, 0.1}));
  const ControllerFrameCoordinates before = ToControllerFrame(x, 0.0, 0.0);
  const double a = Lemma4Angle(before.u, before.v);
  const ControllerFrameCoordinates after = ToControllerFrame(x, a, 0.0);
  CHECK_THAT(after.v, WithinAbs(0.0, 1e-15));
  CHECK(std::abs(after.u - before.u) > 0.1);
  CHECK(after.phi == x[kPhi]);
  // Positions rotate by A: norms are preserved.
  CHECK_THAT(std::hypot(after.xb, after.yb), WithinAbs(std::hypot(x[kXb], x[kYb]), 1e-16));
  CHECK_THAT(std::hypot(after.xp, after.yp), WithinAbs(std::hypot(x[kXp], x[kYp]), 1e-16));
  // Two changes compose: viewing with A1 + A2 equals applying both rotations.
  const double a2 = 0.37;
  const Eigen::Matrix3d R = AttitudeOf(x);
  const Eigen::Matrix3d twice = Rz(a2) * (Rz(a) * R * Rx(a)) * Rx(a2);
  CHECK((twice - Rz(a + a2) * R * Rx(a + a2)).norm() < 1e-15);
}

TEST_CASE("simultaneous: RotationStepMinusIdentity matches the library over a dense sweep",
          "[ball_plate]") {
  // References: sin d from std::sin, cos d - 1 as -2 sin^2(d / 2) (no cancellation).
  double max_cos_ulp = 0.0, max_sin_ulp = 0.0;
  const int n = 200000;
  for (int i = -n; i <= n; ++i) {
    const double d = 0.04 * i / n;  // past the series' bound 1/32 into the library branch
    if (d == 0.0) continue;
    const Eigen::Vector2d s = RotationStepMinusIdentity(d);
    const double h = std::sin(0.5 * d);
    const double cos_ref = -2.0 * h * h, sin_ref = std::sin(d);
    const double eps = std::numeric_limits<double>::epsilon();
    if (std::abs(d) <= 0.03125) {
      max_cos_ulp = std::max(max_cos_ulp, std::abs(s.x() - cos_ref) / (eps * std::abs(cos_ref)));
    }
    max_sin_ulp = std::max(max_sin_ulp, std::abs(s.y() - sin_ref) / (eps * std::abs(sin_ref)));
  }
  INFO("cos d - 1: " << max_cos_ulp << " ulp, sin d: " << max_sin_ulp << " ulp (relative)");
  CHECK(max_cos_ulp <= 4.0);  // the reference's own rounding is ~2 ulp
  CHECK(max_sin_ulp <= 2.0);
  CHECK(RotationStepMinusIdentity(0.0) == Eigen::Vector2d(0.0, 0.0));
  const Eigen::Vector2d beyond(std::cos(1.0) - 1.0, std::sin(1.0));  // the library branch
  CHECK(RotationStepMinusIdentity(1.0) == beyond);
}
