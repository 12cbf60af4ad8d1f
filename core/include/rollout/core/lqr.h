#pragma once
// Continuous-time LQR (ball-plate.md section 3): solves the algebraic Riccati equation
//   A^T P + P A - P B R^-1 B^T P + Q = 0
// with Eigen only (Debian's SLICOT is GPL and Fortran), and returns K = R^-1 B^T P.
// A prescribed degree of stability alpha shifts A to A + alpha I, so that every eigenvalue of
// A - B K has real part < -alpha.
//
// Method: the stable invariant subspace [X1; X2] of the Hamiltonian [[A', -B R^-1 B^T], [-Q, -A'^T]]
// (A' = A + alpha I) from its matrix sign function (Newton iteration with determinant scaling),
// P = X2 X1^-1 symmetrised, then Newton (Kleinman) steps on the Riccati defect until the residual is
// at rounding level.
//
// Backward gains of the time-state control form (ball-plate.md section 3): the note's
//   Kb = -R^-1 B^T Pb,  Pb solving the CARE of (-A + alpha I, B),
// is exactly SolveContinuousLqr(-A, -B, Q, R, alpha).K: with B' = -B, B' R^-1 B'^T = B R^-1 B^T
// (so P = Pb) and K = R^-1 B'^T Pb = -R^-1 B^T Pb = Kb; the closed loop it checks,
// -A - B' K = -A + B Kb, is the note's sigma = -tau loop.
#include <Eigen/Core>

#include "rollout/core/status.h"

namespace rollout::core {

struct LqrSolution {
  Eigen::MatrixXd P;        // stabilising solution, symmetric positive semi-definite
  Eigen::MatrixXd K;        // gain, u = -K x
  // Relative Riccati residual ||Res||_F / (||Q||_F + 2 ||A'^T P||_F + ||P B R^-1 B^T P||_F),
  // Res = A'^T P + P A' - P B R^-1 B^T P + Q: the backward error, ~1e-15 for a well-solved
  // equation whatever ||P|| is (normalising by ||Q|| alone grows like eps ||P||^2 ||S|| / ||Q||).
  double residual = 0.0;
  double max_real_eig = 0;  // max Re eig(A - B K) (must be < -alpha)
};

// Fails (with a message) when the dimensions disagree or an entry is not finite (Invalid, field
// "A", "B", "Q" or "R"), Q is not symmetric PSD ("Q"), R is not symmetric positive definite ("R"),
// alpha is negative or not finite ("alpha"), (A + alpha I, B) is not stabilisable or
// (A + alpha I, Q) has an unobservable mode on the imaginary axis (Failed: Hamiltonian eigenvalue
// on the imaginary axis, or singular X1), the residual exceeds 1e-8, or the closed-loop stability
// check max Re eig(A - B K) < -alpha fails (Failed).
Result<LqrSolution> SolveContinuousLqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                       const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                       double alpha = 0.0);

}  // namespace rollout::core
