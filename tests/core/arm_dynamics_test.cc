// PlanarArm kinematics and dynamics (tbg-arm-unicycle.md sections 4.1, 4.2) against finite
// differences, the Lagrangian structure, energy conservation and the note's reference values.
#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/Eigenvalues>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "arm_test_support.h"
#include "rollout/core/arm/planar_arm.h"

using namespace rollout::core::arm;
using rollout::test::arm::FourLinkTable;
using rollout::test::arm::kPi;
using rollout::test::arm::ThreeLinkTable;

namespace {

// A random but valid arm of n links (deterministic seed: STYLE.md 5).
LinkTable RandomTable(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> len(0.2, 1.5), mass(0.2, 2.0), frac(0.1, 0.9),
      inertia(0.001, 0.3);
  LinkTable t;
  for (int i = 0; i < n; ++i) {
    t.l.push_back(len(rng));
    t.m.push_back(mass(rng));
    t.lc.push_back(frac(rng) * t.l.back());
    t.I.push_back(inertia(rng));
  }
  return t;
}

Eigen::VectorXd RandomVector(int n, double scale, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

Eigen::MatrixXd Mass(const PlanarArm& arm, const Eigen::VectorXd& q) {
  Eigen::MatrixXd M(arm.num_links(), arm.num_links());
  arm.CalcMassMatrix(q, M);
  return M;
}

TaskJacobian Jacobian(const PlanarArm& arm, const Eigen::VectorXd& q) {
  ArmKinematics kin;
  arm.CalcKinematics(q, Eigen::VectorXd::Zero(q.size()), kin);
  return kin.J;
}

}  // namespace

TEST_CASE("M(q) is symmetric positive definite", "[arm]") {
  std::mt19937 rng(42);
  for (int n = 2; n <= 5; ++n) {
    for (int trial = 0; trial < 20; ++trial) {
      const PlanarArm arm(RandomTable(n, rng), 9.81);
      const Eigen::VectorXd q = RandomVector(n, kPi, rng);
      const Eigen::MatrixXd M = Mass(arm, q);
      CHECK((M - M.transpose()).cwiseAbs().maxCoeff() == 0.0);
      // Column k is RNEA(q, 0, e_k; g0 = 0) (section 4.2); CalcMassMatrix uses the equivalent
      // composite-rigid-body sum, so the two agree to rounding (1e-13 on O(10) entries).
      for (int k = 0; k < n; ++k) {
        Eigen::VectorXd col(n);
        arm.InverseDynamics(q, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Unit(n, k), 0.0, col);
        CHECK((M.col(k) - col).cwiseAbs().maxCoeff() < 1e-13);
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
      CHECK(eig.eigenvalues().minCoeff() > 0.0);
    }
  }
}

TEST_CASE("h(q, q') is the Christoffel form of the Lagrangian", "[arm]") {
  // h_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) q'_j q'_k, with dM by central differences.
  // Step 1e-5: truncation ~ h^2 |M'''| ~ 1e-10 and rounding ~ 1e-16 |M| / h ~ 1e-11 per entry,
  // so 1e-8 on h (sums of n^2 such terms with |q'| <= 2) has a wide margin.
  std::mt19937 rng(7);
  const double step = 1e-5;
  for (int n = 2; n <= 5; ++n) {
    for (int trial = 0; trial < 10; ++trial) {
      const PlanarArm arm(RandomTable(n, rng), 0.0);
      const Eigen::VectorXd q = RandomVector(n, kPi, rng);
      const Eigen::VectorXd qd = RandomVector(n, 2.0, rng);
      std::vector<Eigen::MatrixXd> dM(static_cast<size_t>(n));
      for (int k = 0; k < n; ++k) {
        Eigen::VectorXd qp = q, qm = q;
        qp[k] += step;
        qm[k] -= step;
        dM[static_cast<size_t>(k)] = (Mass(arm, qp) - Mass(arm, qm)) / (2 * step);
      }
      Eigen::VectorXd h_fd = Eigen::VectorXd::Zero(n);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          for (int k = 0; k < n; ++k) {
            h_fd[i] += (dM[static_cast<size_t>(k)](i, j) - 0.5 * dM[static_cast<size_t>(i)](j, k)) *
                       qd[j] * qd[k];
          }
        }
      }
      Eigen::VectorXd h(n);
      arm.CalcCoriolis(q, qd, h);
      CHECK((h - h_fd).cwiseAbs().maxCoeff() < 1e-8);
      // g = dU/dq: with g0 != 0, the bias forces minus h are the gravity torques.
      const PlanarArm heavy(arm.links(), 9.81);
      Eigen::VectorXd hg(n), g(n), g_fd(n);
      heavy.CalcBiasForces(q, qd, hg);
      heavy.CalcGravity(q, g);
      CHECK((hg - h - g).cwiseAbs().maxCoeff() < 1e-12);  // one RNEA pass vs two: rounding
      for (int k = 0; k < n; ++k) {
        Eigen::VectorXd qp = q, qm = q;
        qp[k] += step;
        qm[k] -= step;
        const Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
        g_fd[k] = (heavy.Energy(qp, z) - heavy.Energy(qm, z)) / (2 * step);
      }
      CHECK((g - g_fd).cwiseAbs().maxCoeff() < 1e-7);  // |U'''| h^2 ~ 1e-9 with |U| ~ 30 J
    }
  }
}

TEST_CASE("M(q) is the Hessian of the kinetic energy", "[arm]") {
  // T = 1/2 q'^T M q' exactly, so T(e_i + e_j) etc. recover M from Energy() (g0 = 0), an
  // independent computation (centre-of-mass velocities) of the same quantity.
  std::mt19937 rng(11);
  for (int n = 2; n <= 5; ++n) {
    const PlanarArm arm(RandomTable(n, rng), 0.0);
    const Eigen::VectorXd q = RandomVector(n, kPi, rng);
    const Eigen::MatrixXd M = Mass(arm, q);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
        v[i] += 1.0;
        v[j] += 1.0;
        const double Tij = arm.Energy(q, v);
        const Eigen::VectorXd ei = Eigen::VectorXd::Unit(n, i);
        const double expected = 0.5 * (M(i, i) + M(j, j)) + M(i, j);
        if (i != j) CHECK(std::abs(Tij - expected) < 1e-12);  // rounding of O(10) numbers
        CHECK(std::abs(arm.Energy(q, ei) - 0.5 * M(i, i)) < 1e-12);
      }
    }
  }
}

TEST_CASE("Energy is conserved in unforced, undamped free fall", "[arm]") {
  // With tau = 0 the RNEA equations are the Euler-Lagrange equations of L = T - U, so T + U is a
  // first integral; what drifts is the integrator's error. Dormand-Prince at rtol = atol = 1e-13
  // keeps the global error near 1e-11 over 3 s of a chaotic triple pendulum (the note measured
  // 3e-10 J), so 1e-8 J separates a correct h, g and M from any wrong term by orders of
  // magnitude (a wrong coefficient in h changes the energy at the 1e-2 J level).
  const PlanarArm arm(ThreeLinkTable(), 9.81);
  const int n = 3;
  using State = std::vector<double>;
  State x = {0.3, -1.2, 0.7, 0.5, -0.4, 1.1};
  auto rhs = [&](const State& s, State& ds, double) {
    const Eigen::Map<const Eigen::VectorXd> q(s.data(), n), qd(s.data() + n, n);
    Eigen::MatrixXd M(n, n);
    arm.CalcMassMatrix(q, M);
    Eigen::VectorXd hg(n);
    arm.CalcBiasForces(q, qd, hg);
    const Eigen::VectorXd qdd = M.ldlt().solve(-hg);
    for (int i = 0; i < n; ++i) {
      ds[static_cast<size_t>(i)] = qd[i];
      ds[static_cast<size_t>(n + i)] = qdd[i];
    }
  };
  auto energy = [&](const State& s) {
    return arm.Energy(Eigen::Map<const Eigen::VectorXd>(s.data(), n),
                      Eigen::Map<const Eigen::VectorXd>(s.data() + n, n));
  };
  const double E0 = energy(x);
  namespace odeint = boost::numeric::odeint;
  double max_drift = 0.0;
  odeint::integrate_const(odeint::make_controlled(1e-13, 1e-13, odeint::runge_kutta_dopri5<State>()),
                          rhs, x, 0.0, 3.0, 0.01, [&](const State& s, double) {
                            max_drift = std::max(max_drift, std::abs(energy(s) - E0));
                          });
  CHECK(max_drift < 1e-8);
  // It did move: the pendulum fell (the test is not vacuous).
  CHECK(std::abs(x[0] - 0.3) > 0.1);
}

TEST_CASE("J_p, J_p' q' and dJ_p/dq_k match finite differences", "[arm]") {
  // Central differences with step 1e-6 on O(1) trigonometric sums: truncation ~ 1e-12,
  // rounding ~ 1e-16 / 1e-6 = 1e-10, hence 1e-8.
  std::mt19937 rng(3);
  const double step = 1e-6;
  for (int n = 2; n <= 5; ++n) {
    const PlanarArm arm(RandomTable(n, rng), 0.0);
    const Eigen::VectorXd q = RandomVector(n, kPi, rng);
    const Eigen::VectorXd qd = RandomVector(n, 2.0, rng);
    ArmKinematics kin;
    arm.CalcKinematics(q, qd, kin);
    // The same sums in the same order: the condition memo hands the kinematics' p_ee to the
    // polar branch tracking in place of EndEffector's (tbg_arm_controller.h).
    const Eigen::Vector2d p_ee = arm.EndEffector(q);
    CHECK(kin.p_ee.x() == p_ee.x());
    CHECK(kin.p_ee.y() == p_ee.y());
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += step;
      qm[k] -= step;
      const Eigen::Vector2d col = (arm.EndEffector(qp) - arm.EndEffector(qm)) / (2 * step);
      CHECK((kin.J.col(k) - col).norm() < 1e-8);
      TaskJacobian dJ;
      arm.CalcJacobianDerivative(kin, k, dJ);
      const Eigen::MatrixXd dJ_fd =
          (Eigen::MatrixXd(Jacobian(arm, qp)) - Eigen::MatrixXd(Jacobian(arm, qm))) / (2 * step);
      CHECK((Eigen::MatrixXd(dJ) - dJ_fd).cwiseAbs().maxCoeff() < 1e-8);
    }
    // J' q' = d/dt (J) q' = [J(q + h q') - J(q - h q')] / (2h) q'.
    const Eigen::Vector2d drift_fd =
        (Eigen::MatrixXd(Jacobian(arm, q + step * qd)) -
         Eigen::MatrixXd(Jacobian(arm, q - step * qd))) / (2 * step) * qd;
    CHECK((kin.Jdot_qdot - drift_fd).norm() < 1e-8);
    // The manipulability gradient against differences of w.
    Eigen::VectorXd grad(n);
    const double w = arm.CalcManipulabilityGradient(kin, grad);
    CHECK(std::abs(w - PlanarArm::Manipulability(kin)) < 1e-15);
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += step;
      qm[k] -= step;
      ArmKinematics kp, km;
      arm.CalcKinematics(qp, qd, kp);
      arm.CalcKinematics(qm, qd, km);
      const double fd =
          (PlanarArm::Manipulability(kp) - PlanarArm::Manipulability(km)) / (2 * step);
      CHECK(std::abs(grad[k] - fd) < 1e-8);
    }
  }
}

TEST_CASE("3-link reference values of section 4.2", "[arm]") {
  // The note prints 10 decimals: 1e-9 covers its rounding (5e-11) and our rounding (1e-15).
  const PlanarArm arm(ThreeLinkTable(), 9.81);
  const Eigen::Vector3d q(0.3, -1.2, 0.7), qd(0.5, -0.4, 1.1);
  Eigen::Matrix3d M_ref;
  M_ref << 4.7465836404, 2.3858531483, 0.2358145843, 2.3858531483, 1.8197826562, 0.1480563281,
      0.2358145843, 0.1480563281, 0.03333;
  Eigen::MatrixXd M(3, 3);
  arm.CalcMassMatrix(q, M);
  CHECK((M - M_ref).cwiseAbs().maxCoeff() < 1e-9);
  Eigen::VectorXd h(3), g(3);
  arm.CalcCoriolis(q, qd, h);
  arm.CalcGravity(q, g);
  CHECK((h - Eigen::Vector3d(-0.3764030373, -0.4577432307, -0.0110193119)).cwiseAbs().maxCoeff() <
        1e-9);
  CHECK((g - Eigen::Vector3d(27.004750954, 9.010797114, 0.9614453129)).cwiseAbs().maxCoeff() <
        1e-9);
  ArmKinematics kin;
  arm.CalcKinematics(q, qd, kin);
  CHECK((kin.p_ee - Eigen::Vector2d(2.3777847305, -0.9788048232)).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((kin.Jdot_qdot - Eigen::Vector2d(-0.9538062079, 0.0809117702)).cwiseAbs().maxCoeff() <
        1e-9);
  Eigen::Matrix<double, 2, 3> J_ref;
  J_ref << 0.9788048232, 1.2743250298, 0.0993346654, 2.3777847305, 1.4224482413, 0.4900332889;
  CHECK((Eigen::MatrixXd(kin.J) - J_ref).cwiseAbs().maxCoeff() < 1e-9);
  Eigen::VectorXd grad(3);
  const double w = arm.CalcManipulabilityGradient(kin, grad);
  CHECK(std::abs(w - 1.7248217410) < 1e-9);
  CHECK(std::abs(grad[0]) < 1e-12);  // w does not depend on q1 (rotation of the whole arm)
  CHECK(std::abs(grad[1] - (-0.8708172957)) < 1e-9);
  CHECK(std::abs(grad[2] - (-0.1130593418)) < 1e-9);
}

TEST_CASE("4-link reference values of section 4.2", "[arm]") {
  const PlanarArm arm(FourLinkTable(), 9.81);
  Eigen::Vector4d q(0.0, kPi / 6, kPi / 3, kPi / 3), qd(0.2, -0.3, 0.4, -0.5);
  Eigen::Matrix4d M_ref;
  M_ref << 3.9513455814, 2.8384727907, 1.7298068023, 0.7885068023, 2.8384727907, 2.7297, 1.757,
      0.8157, 1.7298068023, 1.757, 1.7256, 0.8314, 0.7885068023, 0.8157, 0.8314, 0.8157;
  Eigen::MatrixXd M(4, 4);
  arm.CalcMassMatrix(q, M);
  CHECK((M - M_ref).cwiseAbs().maxCoeff() < 1e-9);
  Eigen::VectorXd h(4), g(4);
  arm.CalcCoriolis(q, qd, h);
  arm.CalcGravity(q, g);
  CHECK((h - Eigen::Vector4d(-0.0083375035, 0.0015534965, 0.0068433878, 0.0033473198))
            .cwiseAbs()
            .maxCoeff() < 1e-9);
  CHECK((g - Eigen::Vector4d(16.1164953846, 5.3353053846, -1.3338263461, -1.3338263461))
            .cwiseAbs()
            .maxCoeff() < 1e-9);
  ArmKinematics kin;
  arm.CalcKinematics(q, qd, kin);
  CHECK((kin.p_ee - Eigen::Vector2d(0.2, 0.4)).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((kin.Jdot_qdot - Eigen::Vector2d(-0.0028038476, -0.023)).cwiseAbs().maxCoeff() < 1e-9);
  Eigen::VectorXd grad(4);
  const double w = arm.CalcManipulabilityGradient(kin, grad);
  CHECK(std::abs(w - 0.2046585575) < 1e-9);
  CHECK(std::abs(grad[0]) < 1e-12);
  CHECK((grad.tail(3) - Eigen::Vector3d(-0.0369946968, -0.0660311694, -0.0665548693))
            .cwiseAbs()
            .maxCoeff() < 1e-9);
}

TEST_CASE("Link tables are validated with the parameter's name", "[arm]") {
  LinkTable t = ThreeLinkTable();
  CHECK(t.Validate().ok());
  t.m.pop_back();
  CHECK(t.Validate().field() == "m");
  t = ThreeLinkTable();
  t.lc[1] = 2.0;  // beyond l_1 = 1.5
  CHECK(t.Validate().field() == "lc/1");
  t = ThreeLinkTable();
  t.l[0] = 0.0;
  CHECK(t.Validate().field() == "l/0");
}
