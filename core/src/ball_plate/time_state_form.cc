// Linearised state-control parts and LQ gains (ball-plate.md sections 3-6).
#include "rollout/core/ball_plate/time_state_form.h"

#include "rollout/core/lqr.h"

namespace rollout::core::ball_plate {

StateControlLinearization PositionLinearization() {
  // d(e)/d(tau) = -mu/2 + J e/2, d(b)/d(tau) = mu/2 + J e/2 (section 4).
  StateControlLinearization lin{Eigen::MatrixXd::Zero(4, 4), Eigen::MatrixXd::Zero(4, 2)};
  lin.A(0, 1) = -0.5;
  lin.A(1, 0) = 0.5;
  lin.A(2, 1) = -0.5;
  lin.A(3, 0) = 0.5;
  lin.B(0, 0) = -0.5;
  lin.B(1, 1) = -0.5;
  lin.B(2, 0) = 0.5;
  lin.B(3, 1) = 0.5;
  return lin;
}

StateControlLinearization OrientationLinearization(double rho) {
  // du/dtau ~ (mu - psi)/rho, dpsi/dtau ~ u/rho, dxb/dtau = mu (section 5).
  StateControlLinearization lin{Eigen::MatrixXd::Zero(3, 3), Eigen::MatrixXd::Zero(3, 1)};
  lin.A(0, 1) = -1.0 / rho;
  lin.A(1, 0) = 1.0 / rho;
  lin.B(0, 0) = 1.0 / rho;
  lin.B(2, 0) = 1.0;
  return lin;
}

StateControlLinearization SimultaneousLinearization(double rho, double l) {
  // Section 6.2, linearisation of dxi/dtau at xi = 0, mu = 0.
  StateControlLinearization lin{Eigen::MatrixXd::Zero(6, 6), Eigen::MatrixXd::Zero(6, 2)};
  Eigen::MatrixXd& A = lin.A;
  A(0, 1) = -0.5;
  A(0, 3) = 0.5;
  A(1, 0) = 0.5;
  A(1, 2) = -0.5;
  A(4, 1) = -0.5 / rho;
  A(4, 3) = 0.5 / rho;
  A(4, 5) = -l / rho;
  A(5, 4) = l / rho;
  Eigen::MatrixXd& B = lin.B;
  B(0, 0) = 0.5;
  B(1, 1) = 0.5;
  B(2, 0) = 1.0;
  B(3, 1) = 1.0;
  B(4, 0) = 0.5 / rho;
  return lin;
}

Result<TimeStateGains> DesignTimeStateGains(const StateControlLinearization& lin,
                                            const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                            double alpha) {
  Result<LqrSolution> forward = SolveContinuousLqr(lin.A, lin.B, Q, R, alpha);
  if (!forward.ok()) return forward.status();
  const Eigen::MatrixXd minus_A = -lin.A;
  const Eigen::MatrixXd minus_B = -lin.B;
  Result<LqrSolution> backward = SolveContinuousLqr(minus_A, minus_B, Q, R, alpha);
  if (!backward.ok()) return backward.status();
  return TimeStateGains{forward->K, backward->K};
}

}  // namespace rollout::core::ball_plate
