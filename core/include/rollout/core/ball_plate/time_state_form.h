#pragma once
// The time-state control form (ball-plate.md section 3): linearised state-control parts (A, B) of
// the three controllers (sections 4, 5, 6.2) and the forward/backward LQ gains with a prescribed
// degree of stability alpha (per unit of tau).
#include <Eigen/Core>

#include "rollout/core/status.h"

namespace rollout::core::ball_plate {

struct StateControlLinearization {
  Eigen::MatrixXd A;  // d(xi)/d(tau) = A xi + B mu near xi = 0, mu = 0
  Eigen::MatrixXd B;
};

// Position control, xi = (ex, ey, xb, yb), mu = (xp_dot, yp_dot) / phi_dot (section 4; exact).
StateControlLinearization PositionLinearization();
// Orientation control, xi = (u, psi, xb_c), mu = w1 / w2, radius rho [m] (section 5).
StateControlLinearization OrientationLinearization(double rho);
// Simultaneous control, xi = (xb_c, yb_c - l tau, c_cx + l, c_cy - l tau, u, psi),
// mu = c_c_dot / phi_dot - (0, l), radius rho and virtual-centre offset l [m] (section 6.2).
StateControlLinearization SimultaneousLinearization(double rho, double l);

struct TimeStateGains {
  Eigen::MatrixXd Kf;  // mu = -Kf xi while tau increases
  Eigen::MatrixXd Kb;  // mu = -Kb xi while tau decreases
};

// Kf = LQR(A, B, Q, R, alpha).K and Kb = LQR(-A, -B, Q, R, alpha).K (= -R^-1 B^T Pb, section 3;
// see lqr.h for why the sign of B flips). Q (n x n), R (m x m) as for SolveContinuousLqr; errors
// name "Q", "R" or "alpha".
Result<TimeStateGains> DesignTimeStateGains(const StateControlLinearization& lin,
                                            const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                            double alpha);

}  // namespace rollout::core::ball_plate
