// The rigid-body ball between two plates (ball-plate.md sections 1-2, 12): kinematic invariants,
// the chart ODE against the rigid-body rotation, the reference RK4 step, projection and resets.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "rollout/core/ball_plate/chart.h"
#include "rollout/core/ball_plate/coordinate_change.h"
#include "rollout/core/ball_plate/plant.h"

using namespace rollout::core::ball_plate;
using Catch::Matchers::WithinAbs;

namespace {

// Classical RK4 under a held input, then the plant's projection (section 1.3).
void Rk4Step(const BallPlatePlant& plant, Eigen::VectorXd& x, const Eigen::Vector3d& u, double h) {
  const auto n = x.size();
  Eigen::VectorXd k1(n), k2(n), k3(n), k4(n);
  plant.CalcDerivatives(0, x, u, k1);
  plant.CalcDerivatives(0, x + 0.5 * h * k1, u, k2);
  plant.CalcDerivatives(0, x + 0.5 * h * k2, u, k3);
  plant.CalcDerivatives(0, x + h * k3, u, k4);
  x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  plant.Project(x);
}

// The 8-dim chart ODE of section 2: (xb, yb, xp, yp, phi, u, v, psi).
using ChartState = Eigen::Matrix<double, 8, 1>;
ChartState ChartOde(const ChartState& s, const Eigen::Vector3d& in, double rho) {
  const Eigen::Vector2d w = BallVelocity(s.head<2>(), s.segment<2>(2), in[2], in.head<2>());
  const Eigen::Vector3d r = ChartRates({s[5], s[6], s[7]}, w, rho);
  ChartState d;
  d << w, in[0], in[1], in[2], r;
  return d;
}
void Rk4ChartStep(ChartState& s, const Eigen::Vector3d& in, double rho, double h) {
  const ChartState k1 = ChartOde(s, in, rho);
  const ChartState k2 = ChartOde(s + 0.5 * h * k1, in, rho);
  const ChartState k3 = ChartOde(s + 0.5 * h * k2, in, rho);
  const ChartState k4 = ChartOde(s + h * k3, in, rho);
  s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

}  // namespace

TEST_CASE("plant: the lower contact point is at rest, the upper one moves with the plate",
          "[ball_plate]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> d(-1, 1);
  for (double rho : {0.05, 0.075}) {
    const BallPlatePlant plant(rho);
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector2d b(0.1 * d(rng), 0.1 * d(rng)), p(0.1 * d(rng), 0.1 * d(rng));
      const Eigen::VectorXd x =
          BallPlatePlant::MakeState(b, p, d(rng), RFromChart({d(rng), 3 * d(rng), 3 * d(rng)}));
      const Eigen::Vector3d u(d(rng), d(rng), 2 * d(rng));
      Eigen::VectorXd xdot(kNumBallPlateStates);
      plant.CalcDerivatives(0, x, u, xdot);
      const Eigen::Matrix3d R = AttitudeOf(x);
      const Eigen::Matrix3d Rdot = AttitudeOf(xdot);
      const Eigen::Matrix3d W = Rdot * R.transpose();  // skew(omega)
      // Recovering omega from Rdot R^T costs a few ulps of |omega| (up to ~40 rad/s here).
      const double tol = 1e-14 * std::max(1.0, AttitudeOf(xdot).norm());
      CHECK((W + W.transpose()).norm() < tol);
      const Eigen::Vector3d omega = Vee(W);
      CHECK_THAT(omega.z(), WithinAbs(0.0, tol));  // no spin at the lower contact
      const Eigen::Vector3d centre_velocity(xdot[kXb], xdot[kYb], 0.0);
      // Lower contact (0, 0, -rho) from the centre: zero velocity (no slip).
      const Eigen::Vector3d bottom = centre_velocity + omega.cross(Eigen::Vector3d(0, 0, -rho));
      CHECK(bottom.norm() < tol * rho);
      // Upper contact (0, 0, +rho): the plate velocity V(b) = p_dot + phi_dot J (b - p).
      const Eigen::Vector3d top = centre_velocity + omega.cross(Eigen::Vector3d(0, 0, rho));
      const Eigen::Vector2d plate(u[0] - u[2] * (b.y() - p.y()), u[1] + u[2] * (b.x() - p.x()));
      CHECK((top.head<2>() - plate).norm() < tol * rho);
      CHECK_THAT(top.z(), WithinAbs(0.0, tol * rho));
    }
  }
}

TEST_CASE("plant: the chart ODE and the rigid-body rotation agree along random inputs",
          "[ball_plate]") {
  // Section 2 verification: 10-s runs with random plate translation and rotation, RK4 with
  // h = 1 ms on both forms. The two integrations differ only by their truncation errors (both
  // O(h^4) per unit time, ~1e-12 here), so 1e-9 (section 10) has a wide margin.
  const double rho = 0.05, h = 1e-3;
  const BallPlatePlant plant(rho);
  std::mt19937_64 rng(2004);
  std::uniform_real_distribution<double> d(-1, 1);
  for (int run = 0; run < 3; ++run) {
    const Chart c0{0.3 * d(rng), d(rng), d(rng)};
    Eigen::VectorXd x = BallPlatePlant::MakeState({0.01, -0.02}, {0.0, 0.01}, 0.0, RFromChart(c0));
    ChartState s;
    s << 0.01, -0.02, 0.0, 0.01, 0.0, c0.u, c0.v, c0.psi;
    // Smooth random input: a sum of two sinusoids per channel (plate speeds <= 0.02 m/s,
    // phi_dot <= 0.6 rad/s keep the contact point away from the chart's poles).
    Eigen::Matrix<double, 3, 4> coef;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 4; ++j) coef(i, j) = d(rng);
    }
    double worst = 0.0, max_u = 0.0;
    for (int k = 0; k < 10000; ++k) {
      const double t = k * h;
      Eigen::Vector3d u;
      for (int i = 0; i < 3; ++i) {
        u[i] = coef(i, 0) * std::sin(0.7 * t + coef(i, 1)) + coef(i, 2) * std::cos(1.9 * t + coef(i, 3));
      }
      u.head<2>() *= 0.01;
      u[2] *= 0.3;
      Rk4Step(plant, x, u, h);
      Rk4ChartStep(s, u, rho, h);
      const Chart c = ChartFromR(AttitudeOf(x));
      max_u = std::max(max_u, std::abs(c.u));
      worst = std::max({worst, std::abs(c.u - s[5]), std::abs(UnwrapNear(c.v, s[6]) - s[6]),
                        std::abs(UnwrapNear(c.psi, s[7]) - s[7]),
                        (x.head<5>() - s.head<5>()).cwiseAbs().maxCoeff()});
    }
    INFO("run " << run << ", max |u| = " << max_u);
    REQUIRE(max_u < 1.4);  // precondition of the comparison: away from the poles
    CHECK(worst < 1e-9);
  }
}

TEST_CASE("plant: one RK4 step matches the reference values", "[ball_plate]") {
  // Section 12: h = 1e-3 from b = (0.04, -0.03), p = (-0.02, 0.03), phi = 0, chart (0.3, 0.2,
  // -0.3), rho = 0.05, p_dot = (0.1, -0.2), phi_dot = 2. Tolerances: half a unit in the last
  // digit the reference gives (8-11 decimals), plus ~1e-12 for re-orthonormalisation.
  const BallPlatePlant plant(0.05);
  Eigen::VectorXd x =
      BallPlatePlant::MakeState({0.04, -0.03}, {-0.02, 0.03}, 0.0, RFromChart({0.3, 0.2, -0.3}));
  Rk4Step(plant, x, {0.1, -0.2, 2.0}, 1e-3);
  CHECK_THAT(x[kXb], WithinAbs(0.04010992, 5e-9));
  CHECK_THAT(x[kYb], WithinAbs(-0.030039995, 5e-10));
  CHECK_THAT(x[kXp], WithinAbs(-0.0199, 1e-15));
  CHECK_THAT(x[kYp], WithinAbs(0.0298, 1e-15));
  CHECK_THAT(x[kPhi], WithinAbs(0.002, 1e-16));
  const Chart c = ChartFromR(AttitudeOf(x));
  CHECK_THAT(c.u, WithinAbs(0.30186351496, 6e-12));
  CHECK_THAT(c.v, WithinAbs(0.20148080071, 6e-12));
  CHECK_THAT(c.psi, WithinAbs(-0.30043892490, 6e-12));
}

TEST_CASE("plant: rolling 1 cm along +y and +x from R0 gives the documented signs",
          "[ball_plate]") {
  // Section 2 sign checks (rho = 0.05): along +y v = -0.2, along +x u = +0.2. The plate moves
  // 2 cm (the ball moves half as far) at constant speed, so RK4 is accurate to ~1e-13.
  const BallPlatePlant plant(0.05);
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::VectorXd x = BallPlatePlant::MakeState({0, 0}, {0, 0}, 0.0, TargetAttitude());
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    u[axis] = 0.02;  // 1 s of 2 cm/s plate motion
    for (int k = 0; k < 1000; ++k) Rk4Step(plant, x, u, 1e-3);
    CHECK_THAT(x[axis], WithinAbs(0.01, 1e-14));
    const Chart c = ChartFromR(AttitudeOf(x));
    if (axis == 1) {
      CHECK_THAT(c.v, WithinAbs(-0.2, 1e-12));
      CHECK_THAT(c.u, WithinAbs(0.0, 1e-12));
    } else {
      CHECK_THAT(c.u, WithinAbs(0.2, 1e-12));
      CHECK_THAT(c.v, WithinAbs(0.0, 1e-12));
    }
  }
}

TEST_CASE("plant: projection restores a rotation matrix", "[ball_plate]") {
  const BallPlatePlant plant(0.05);
  const Eigen::Matrix3d R = RFromChart({0.3, -0.2, 0.9});
  for (double size : {1e-9, 1e-2}) {  // Newton-Schulz branch, SVD branch
    Eigen::VectorXd x = BallPlatePlant::MakeState({0, 0}, {0, 0}, 0.0, R);
    x.segment<9>(kR00) += size * Eigen::VectorXd::LinSpaced(9, -1.0, 1.0);
    plant.Project(x);
    const Eigen::Matrix3d P = AttitudeOf(x);
    // Orthonormal to rounding: a few ulps per entry of the 3x3 products.
    CHECK((P.transpose() * P - Eigen::Matrix3d::Identity()).norm() < 1e-14);
    CHECK_THAT(P.determinant(), WithinAbs(1.0, 1e-14));
    // The polar factor is the nearest rotation: within the perturbation's size of R.
    CHECK((P - R).norm() < 3 * size);
  }
}

TEST_CASE("plant: SetNamed converts chart angles and names unknown fields", "[ball_plate]") {
  const BallPlatePlant plant(0.05);
  Eigen::VectorXd x =
      BallPlatePlant::MakeState({0.01, 0.02}, {0, 0}, 0.0, RFromChart({0.3, 0.2, -0.3}));
  REQUIRE(plant.SetNamed(x, "v", -0.5).ok());
  Chart c = ChartFromR(AttitudeOf(x));
  CHECK_THAT(c.u, WithinAbs(0.3, 1e-15));
  CHECK_THAT(c.v, WithinAbs(-0.5, 1e-15));
  CHECK_THAT(c.psi, WithinAbs(-0.3, 1e-15));
  REQUIRE(plant.SetNamed(x, "u", 0.1).ok());
  REQUIRE(plant.SetNamed(x, "psi", 1.0).ok());
  c = ChartFromR(AttitudeOf(x));
  CHECK_THAT(c.u, WithinAbs(0.1, 1e-15));
  CHECK_THAT(c.v, WithinAbs(-0.5, 1e-15));
  CHECK_THAT(c.psi, WithinAbs(1.0, 1e-15));
  REQUIRE(plant.SetNamed(x, "xp", 0.3).ok());
  CHECK(x[kXp] == 0.3);
  const auto bad = plant.SetNamed(x, "theta", 1.0);
  CHECK_FALSE(bad.ok());
  CHECK(bad.field() == "theta");
  CHECK(plant.settable_names() ==
        std::vector<std::string>{"xb", "yb", "xp", "yp", "phi", "u", "v", "psi"});
  CHECK(plant.state_names().size() == 14);
}
