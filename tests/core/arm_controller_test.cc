// TbgArmController reference outputs (tbg-arm-unicycle.md section 4.3) and its structure.
#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "arm_test_support.h"
#include "rollout/core/arm/symmetric_adjugate.h"
#include "rollout/core/arm/task_space.h"
#include "rollout/core/arm/tbg_arm_controller.h"
#include "rollout/core/arm/tbg_arm_plant.h"
#include "rollout/core/time_base_generator.h"

using namespace rollout::core;
using namespace rollout::core::arm;
using rollout::test::arm::FourLinkTable;
using rollout::test::arm::kPi;
using rollout::test::arm::ThreeLinkTable;

namespace {

TimeBaseGenerator ArmTbg() {
  TbgParams p;
  p.t_f = 5.0;
  p.beta1 = p.beta2 = 0.75;
  p.eps = 1e-4;
  p.gamma_mode = GammaMode::kExact;
  return TimeBaseGenerator(p);
}

TbgArmController ThreeLink(Subtask subtask, double g0) {
  TbgArmSettings s;
  s.x_target = Eigen::Vector2d(0.0, 1.5);
  s.K3 = {1.0, 1.0, 1.0};
  s.subtask = subtask;
  return TbgArmController(PlanarArm(ThreeLinkTable(), g0), TaskSpace::Cartesian(), ArmTbg(), s);
}

// The 4-link arm under the polar task about (0, 0.4) with the manipulability subtask.
TbgArmController FourLinkPolar(const Eigen::Vector2d& x_target) {
  TbgArmSettings s;
  s.x_target = x_target;
  s.K3 = {1.0, 1.0, 1.0, 1.0};
  s.subtask = Subtask::kManipulability;
  return TbgArmController(PlanarArm(FourLinkTable(), 0.0),
                          TaskSpace::Polar(Eigen::Vector2d(0.0, 0.4)), ArmTbg(), s);
}

double MaxAbs(const Eigen::VectorXd& v) { return v.cwiseAbs().maxCoeff(); }

}  // namespace

TEST_CASE("3-link law: reference outputs of section 4.3", "[arm]") {
  // The note prints 10 significant digits; 1e-8 absolute on values up to ~50 covers its
  // rounding (5e-10 relative) with margin.
  const Eigen::Vector3d q(kPi + 0.05, -11 * kPi / 12 - 0.1, -kPi / 3 + 0.2);
  const Eigen::Vector3d qd(0.3, -0.2, 0.1);
  struct Case {
    Subtask subtask;
    Eigen::Vector3d tau, r;
  };
  const Case cases[] = {
      {Subtask::kNone, {6.8852677935, 45.3171521171, 2.2616211909},
       {-2.0837326244, 1.3891550829, -0.6945775415}},
      {Subtask::kJointTarget, {2.3481272721, 48.0973329522, 2.3126424297},
       {-11.1196778909, 1.3891550829, -0.6945775415}},
      {Subtask::kManipulability, {7.2842602967, 45.0726652414, 2.257134424},
       {-2.0837326244, 0.2490903093, -9.233926952}},
  };
  for (const Case& c : cases) {
    const TbgArmController law = ThreeLink(c.subtask, 9.81);
    TbgArmTerms terms;
    REQUIRE(law.CalcTbgLaw(q, qd, 0.5, 0.0, terms));
    CHECK(std::abs(terms.a - 7.938029045) < 1e-8);
    CHECK(std::abs(terms.c - 0.9922536307) < 1e-9);
    CHECK((terms.F_c - Eigen::Vector2d(-14.004873704, 24.6277689224)).cwiseAbs().maxCoeff() <
          1e-8);
    CHECK(MaxAbs(terms.tau - c.tau) < 1e-8);
    CHECK(MaxAbs(terms.r - c.r) < 1e-8);
  }
}

TEST_CASE("4-link polar law: reference outputs of section 4.3", "[arm]") {
  const TbgArmController law = FourLinkPolar(Eigen::Vector2d(2 * kPi, 0.2));
  const Eigen::Vector4d q(0.0, kPi / 6, kPi / 3, kPi / 3), qd(0.1, 0.2, -0.1, 0.3);
  TbgArmTerms terms;
  REQUIRE(law.CalcTbgLaw(q, qd, 0.5, 0.0, terms));
  CHECK((terms.task.x - Eigen::Vector2d(0.0, 0.2)).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((terms.F_c - Eigen::Vector2d(99.4879634799, 0.8334930497)).cwiseAbs().maxCoeff() < 1e-8);
  CHECK(MaxAbs(terms.tau -
               Eigen::Vector4d(40.3267642735, 0.6153926058, -34.6866034963, -37.3878688829)) <
        1e-8);
}

TEST_CASE("The law realises x'' = F_c through the plant and projects r dynamically", "[arm]") {
  // Section 4.4: with an exact model, q'' = M^-1 (tau - h - g) gives J q'' + J' q' = F_c, and
  // the null-space part of q'' is (I - Jbar J) r. Rounding only: 1e-10 on O(10) numbers.
  const Eigen::Vector3d q(kPi + 0.05, -11 * kPi / 12 - 0.1, -kPi / 3 + 0.2);
  const Eigen::Vector3d qd(0.3, -0.2, 0.1);
  for (Subtask subtask : {Subtask::kNone, Subtask::kJointTarget, Subtask::kManipulability}) {
    const TbgArmController law = ThreeLink(subtask, 9.81);
    TbgArmTerms terms;
    REQUIRE(law.CalcTbgLaw(q, qd, 0.5, 0.0, terms));
    Eigen::MatrixXd M(3, 3);
    law.arm().CalcMassMatrix(q, M);
    Eigen::VectorXd hg(3);
    law.arm().CalcBiasForces(q, qd, hg);
    const Eigen::VectorXd qdd = M.ldlt().solve(terms.tau - hg);
    const Eigen::MatrixXd J = terms.task.J;
    CHECK((J * qdd + terms.task.drift - terms.F_c).norm() < 1e-10);
    const Eigen::MatrixXd Minv = M.inverse();
    const Eigen::MatrixXd Jbar = Minv * J.transpose() * (J * Minv * J.transpose()).inverse();
    const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(3, 3) - Jbar * J;
    const Eigen::VectorXd expected =
        Jbar * (terms.F_c - terms.task.drift) + N * Eigen::VectorXd(terms.r);
    CHECK((qdd - expected).norm() < 1e-10);
  }
}

TEST_CASE("Polar task: branch-continuous angle, Jacobian and drift", "[arm]") {
  const PlanarArm arm(FourLinkTable(), 0.0);
  const TaskSpace task = TaskSpace::Polar(Eigen::Vector2d(0.0, 0.4));
  // The angle stays continuous across the atan2 cut at +-pi.
  CHECK(task.PolarAngle(Eigen::Vector2d(-0.2, 0.4 - 1e-3), 3.1) ==
        Approx(std::atan2(-1e-3, -0.2) + 2 * kPi).margin(1e-15));
  CHECK(task.PolarAngle(Eigen::Vector2d(0.2, 0.4), 2 * kPi - 0.1) ==
        Approx(2 * kPi).margin(1e-15));
  CHECK(WrapAngle(kPi) == Approx(-kPi).margin(1e-15));
  // J and the drift against central differences along a path q(t) = q0 + t qd (step 1e-6:
  // truncation 1e-12, rounding 1e-10 on O(1) values).
  const Eigen::Vector4d q(0.3, 0.4, 1.2, 0.7), qd(0.1, 0.2, -0.1, 0.3);
  ArmKinematics kin;
  arm.CalcKinematics(q, qd, kin);
  TaskValues tv;
  task.Evaluate(kin, qd, 0.0, tv);
  const double h = 1e-6;
  auto x_at = [&](const Eigen::Vector4d& qq) { return task.Position(arm.EndEffector(qq), 0.0); };
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector4d e = Eigen::Vector4d::Unit(k);
    CHECK((tv.J.col(k) - (x_at(q + h * e) - x_at(q - h * e)) / (2 * h)).norm() < 1e-8);
  }
  // x'' at q'' = 0 is the second derivative of x(q0 + t qd) at t = 0 (step 1e-4: truncation
  // 1e-8 |x''''|, rounding 1e-16 / 1e-8 = 1e-8).
  const double h2 = 1e-4;
  const Eigen::Vector2d xdd = (x_at(q + h2 * qd) - 2 * x_at(q) + x_at(q - h2 * qd)) / (h2 * h2);
  CHECK((tv.drift - xdd).norm() < 1e-6);
  CHECK((tv.x_dot - tv.J * qd).norm() < 1e-15);
}

TEST_CASE("Hold law keeps the switch posture with omega = 20 rad/s", "[arm]") {
  // tau = h + g + M (-2 w q' - w^2 (q - q_sw)) makes q'' = -2 w q' - w^2 (q - q_sw) exactly.
  const TbgArmController law = ThreeLink(Subtask::kNone, 9.81);
  const Eigen::Vector3d q(0.3, -1.2, 0.7), qd(0.5, -0.4, 1.1), q_sw(0.2, -1.0, 0.6);
  Eigen::VectorXd tau(3);
  law.CalcHoldLaw(q, qd, q_sw, tau);
  Eigen::MatrixXd M(3, 3);
  law.arm().CalcMassMatrix(q, M);
  Eigen::VectorXd hg(3);
  law.arm().CalcBiasForces(q, qd, hg);
  const Eigen::VectorXd qdd = M.ldlt().solve(tau - hg);
  CHECK((qdd - (-40.0 * qd - 400.0 * (q - q_sw))).norm() < 1e-10);
}

TEST_CASE("The plant integrates the TBG in its clock form", "[arm]") {
  // z1 = xi^(1 - beta1), z2 = (1 - xi)^(1 - beta2): through the chain rule both rates are
  // xi' = f(xi): dxi/dt = xi / ((1 - beta1) z1) z1' = -(1 - xi) / ((1 - beta2) z2) z2'.
  // Rounding of pow/expm1 only: 1e-11 relative.
  const TimeBaseGenerator tbg = ArmTbg();
  const TbgArmPlant plant(PlanarArm(ThreeLinkTable(), 0.0), tbg);
  for (double xi : {0.9999, 0.7, 0.5, 0.1, 1e-6}) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(8), xdot(8);
    REQUIRE(plant.SetNamed(x, "xi", xi).ok());
    CHECK(plant.XiOf(x).xi == Approx(xi).epsilon(1e-14));
    plant.CalcDerivatives(0.0, x, Eigen::VectorXd::Zero(3), xdot);
    CHECK(xi / (0.25 * x[6]) * xdot[6] == Approx(tbg.Rate(xi)).epsilon(1e-11));
    CHECK(-(1 - xi) / (0.25 * x[7]) * xdot[7] == Approx(tbg.Rate(xi)).epsilon(1e-11));
  }
  const Eigen::VectorXd x0 = plant.InitialState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  CHECK(plant.XiOf(x0).xi == Approx(1 - 1e-4).epsilon(1e-15));
  CHECK(plant.XiOf(x0).one_minus_xi == Approx(1e-4).epsilon(1e-12));
  Eigen::VectorXd x = x0;
  CHECK(plant.SetNamed(x, "xi", 1.5).field() == "xi");
  CHECK(plant.SetNamed(x, "q4", 0.0).field() == "q4");
}

TEST_CASE("the fixed-size (3 and 4 links) and dynamic-size law give the same bits", "[arm]") {
  // The specialised runs and the generic loop both use the fixed-size law for 3 and 4 links;
  // every other link count runs the Eigen::Dynamic instance of the same templates, which must
  // not round differently (arm_types.h).
  const TimeBaseGenerator::XiPair xi{0.37, 0.63};
  const Eigen::Vector3d q3(kPi + 0.05, -11 * kPi / 12 - 0.1, -kPi / 3 + 0.2);
  const Eigen::Vector3d qd3(0.3, -0.2, 0.1);
  for (Subtask subtask : {Subtask::kNone, Subtask::kJointTarget, Subtask::kManipulability}) {
    const TbgArmController law = ThreeLink(subtask, 9.81);
    TbgArmTermsN<3> fixed;
    TbgArmTerms dynamic;
    REQUIRE(law.CalcTbgLaw<3>(q3.data(), qd3.data(), xi, 0.0, fixed));
    REQUIRE(law.CalcTbgLaw<Eigen::Dynamic>(q3.data(), qd3.data(), xi, 0.0, dynamic));
    for (int i = 0; i < 3; ++i) {
      CHECK(fixed.tau[i] == dynamic.tau[i]);
      CHECK(fixed.hg[i] == dynamic.hg[i]);
    }
    CHECK(fixed.condition == dynamic.condition);
  }
  const TbgArmController law4 = FourLinkPolar(Eigen::Vector2d(kPi / 2, 0.5));
  const Eigen::Vector4d q4(0.4, 0.7, -0.3, 0.9), qd4(0.1, -0.2, 0.05, 0.3);
  TbgArmTermsN<4> fixed;
  TbgArmTerms dynamic;
  REQUIRE(law4.CalcTbgLaw<4>(q4.data(), qd4.data(), xi, 0.5, fixed));
  REQUIRE(law4.CalcTbgLaw<Eigen::Dynamic>(q4.data(), qd4.data(), xi, 0.5, dynamic));
  for (int i = 0; i < 4; ++i) {
    CHECK(fixed.tau[i] == dynamic.tau[i]);
    CHECK(fixed.grad_Q[i] == dynamic.grad_Q[i]);
  }
  CHECK(fixed.condition == dynamic.condition);
}

TEST_CASE("WrapAngle's inline case gives the formula's bits", "[arm]") {
  // The fast path returns phi on [-pi, 3]; the formula must give exactly that there, and
  // WrapAngle must equal it everywhere (a dense sweep over [-10, 10] and the interval's ends
  // with their neighbours).
  std::vector<double> args;
  for (int i = -1000000; i <= 1000000; ++i) args.push_back(1e-5 * i);
  for (double edge : {-kPi, 3.0, kPi, -kPi - 1e-12, 0.0, -0.0}) {
    double up = edge, down = edge;
    for (int k = 0; k < 64; ++k) {
      up = std::nextafter(up, 10.0);
      down = std::nextafter(down, -10.0);
      args.push_back(up);
      args.push_back(down);
    }
    args.push_back(edge);
  }
  long differing = 0;
  for (double phi : args) {
    if (std::bit_cast<std::uint64_t>(WrapAngle(phi)) !=
        std::bit_cast<std::uint64_t>(WrapAngleFormula(phi))) {
      ++differing;
    }
  }
  CHECK(differing == 0);
}

namespace {

// adj(M) M = det(M) I and det(M) against Eigen's LU, to rounding.
template <int N>
void CheckAdjugate(const Eigen::Matrix<double, N, N>& M) {
  JointMatrixN<N> m = M, adj;
  const double det = SymmetricAdjugate<N>(m, adj);
  CHECK(std::abs(det - M.determinant()) <= 1e-12 * std::abs(M.determinant()));
  CHECK(((adj * M) - det * Eigen::Matrix<double, N, N>::Identity()).cwiseAbs().maxCoeff() <=
        1e-12 * det * M.cwiseAbs().maxCoeff() * 10.0);
}

}  // namespace

TEST_CASE("the symmetric adjugate: adj(M) M = det(M) I for 3 and 4 links", "[arm]") {
  // Mass matrices of the two arms at scattered postures, and symmetric positive-definite matrices
  // A A^T + I; det against Eigen's LU.
  const PlanarArm arm3(ThreeLinkTable(), 9.81), arm4(FourLinkTable(), 0.0);
  for (int k = 0; k < 50; ++k) {
    const double s = 0.37 * k;
    Eigen::Matrix3d M3;
    arm3.CalcMassMatrix(Eigen::Vector3d(std::sin(s), 2.0 * std::cos(1.3 * s), s - 3.0), M3);
    Eigen::Matrix4d M4;
    arm4.CalcMassMatrix(Eigen::Vector4d(s, std::sin(2 * s), -std::cos(s), 0.5 * s), M4);
    const Eigen::Matrix4d A = Eigen::Matrix4d::NullaryExpr(
        [k](Eigen::Index i, Eigen::Index j) { return std::sin(1.0 + k + 3.0 * i + 7.0 * j); });
    const Eigen::Matrix4d S4 = A * A.transpose() + Eigen::Matrix4d::Identity();
    const Eigen::Matrix3d S3 = S4.topLeftCorner<3, 3>();
    for (const Eigen::Matrix3d& M : {M3, S3}) CheckAdjugate<3>(M);
    for (const Eigen::Matrix4d& M : {M4, S4}) CheckAdjugate<4>(M);
  }
}

namespace {

// CalcMatchedAcceleration at (q, q', xi) against M^-1 (tau - h - g) from the law's own torques,
// M and h + g, solved by Eigen's LDLT: the same q'' to rounding; the condition to rounding.
template <int N>
void CheckMatchedAcceleration(const TbgArmController& law, const double* q, const double* qd,
                              const TimeBaseGenerator::XiPair& xi, double phi_prev) {
  TbgArmTermsN<N> full;
  REQUIRE(law.CalcTbgLaw<N>(q, qd, xi, phi_prev, full));
  const Eigen::Matrix<double, N, N> M = full.M;
  const Eigen::Matrix<double, N, 1> rhs = full.tau - full.hg;
  const Eigen::Matrix<double, N, 1> expected = M.ldlt().solve(rhs);
  TbgArmTermsN<N> terms;
  law.CalcRequests<N>(q, qd, xi, law.tbg().TimeScale(xi, law.settings().p), phi_prev, terms);
  JointVectorN<N> qddot;
  double condition = 0.0;
  REQUIRE(TbgArmController::CalcMatchedAcceleration<N>(terms, qddot, condition));
  const double scale = std::max(1.0, expected.cwiseAbs().maxCoeff());
  CHECK((qddot - expected).cwiseAbs().maxCoeff() <= 1e-11 * scale);
  CHECK(std::abs(condition - full.condition) <= 1e-11 * full.condition);
}

}  // namespace

TEST_CASE("the arm's matched acceleration is M^-1 (tau - h - g) under the law's torques",
          "[arm]") {
  for (int k = 0; k < 40; ++k) {
    const double s = 0.23 * k;
    const TimeBaseGenerator::XiPair xi{0.05 + 0.02 * k, 0.95 - 0.02 * k};
    const Eigen::Vector3d q3(kPi + 0.05 + 0.3 * std::sin(s), -11 * kPi / 12 - 0.1 + 0.2 * s,
                             -kPi / 3 + 0.2 * std::cos(s));
    const Eigen::Vector3d qd3(0.3 * std::cos(s), -0.2 + 0.1 * s, std::sin(2 * s));
    for (Subtask subtask : {Subtask::kNone, Subtask::kJointTarget, Subtask::kManipulability}) {
      CheckMatchedAcceleration<3>(ThreeLink(subtask, 9.81), q3.data(), qd3.data(), xi, 0.0);
    }
    const TbgArmController law4 = FourLinkPolar(Eigen::Vector2d(kPi / 2, 0.5));
    const Eigen::Vector4d q4(0.4 + 0.1 * s, 0.7 - 0.05 * s, -0.3 + std::sin(s), 0.9);
    const Eigen::Vector4d qd4(0.1, -0.2 * std::cos(s), 0.05, 0.3 * std::sin(s));
    CheckMatchedAcceleration<4>(law4, q4.data(), qd4.data(), xi, 0.5);
  }
  // Where J M^-1 J^T is singular (the stretched 3-link arm: J's x row is 0), both refuse.
  const TbgArmController law = ThreeLink(Subtask::kNone, 9.81);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const TimeBaseGenerator::XiPair xi{0.5, 0.5};
  TbgArmTermsN<3> full, terms;
  CHECK_FALSE(law.CalcTbgLaw<3>(zero.data(), zero.data(), xi, 0.0, full));
  law.CalcRequests<3>(zero.data(), zero.data(), xi, law.tbg().TimeScale(xi, law.settings().p), 0.0,
                      terms);
  JointVectorN<3> qddot;
  double condition = 0.0;
  CHECK_FALSE(TbgArmController::CalcMatchedAcceleration<3>(terms, qddot, condition));
}
