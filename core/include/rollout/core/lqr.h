#pragma once
// Continuous-time LQR (ball-plate.md section 3): solves the algebraic Riccati equation
//   A^T P + P A - P B R^-1 B^T P + Q = 0
// with Eigen only (Debian's SLICOT is GPL and Fortran), and returns K = R^-1 B^T P.
// A prescribed degree of stability alpha shifts A to A + alpha I, so that every eigenvalue of
// A - B K has real part < -alpha.
#include <Eigen/Core>

#include "rollout/core/status.h"

namespace rollout::core {

struct LqrSolution {
  Eigen::MatrixXd P;        // stabilising solution, symmetric positive semi-definite
  Eigen::MatrixXd K;        // gain, u = -K x
  double residual = 0.0;    // ||A'^T P + P A' - P B R^-1 B^T P + Q||_F / max(1, ||Q||_F)
  double max_real_eig = 0;  // max Re eig(A - B K) (must be < -alpha)
};

// Fails (with a message) when the dimensions disagree, R is not positive definite, (A, B) is not
// stabilisable (Hamiltonian eigenvalues on the imaginary axis), or the residual check or the
// closed-loop stability check fails.
Result<LqrSolution> SolveContinuousLqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                       const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                       double alpha = 0.0);

}  // namespace rollout::core
