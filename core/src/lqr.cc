// Continuous-time LQR by the matrix sign function of the Hamiltonian, polished by Newton
// (Kleinman) steps (ball-plate.md section 3). Eigen only.
#include "rollout/core/lqr.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <utility>

#include "rollout/core/format.h"

namespace rollout::core {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Accepted relative residual (lqr.h, LqrSolution::residual): 1e-8, far above the ~1e-15 of a
// backward-stable solve, far below what a wrong P gives.
constexpr double kMaxResidual = 1e-8;

std::string Dims(const MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

bool AllFinite(const MatrixXd& m) { return m.allFinite(); }

// ||M - M^T||_F <= tol * max(1, ||M||_F): symmetric up to rounding of its producer.
bool IsSymmetric(const MatrixXd& m) {
  const double tol = 1e3 * kEps * std::max(1.0, m.norm());
  return (m - m.transpose()).norm() <= tol;
}

Status CheckInputs(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                   double alpha) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n) {
    return Status::Invalid("A", "must be square and non-empty, got " + Dims(A));
  }
  if (B.rows() != n || B.cols() == 0) {
    return Status::Invalid("B", "must be " + std::to_string(n) + "xm with m >= 1, got " + Dims(B));
  }
  const Eigen::Index m = B.cols();
  if (Q.rows() != n || Q.cols() != n) {
    return Status::Invalid("Q", "must be " + std::to_string(n) + "x" + std::to_string(n) +
                                    ", got " + Dims(Q));
  }
  if (R.rows() != m || R.cols() != m) {
    return Status::Invalid("R", "must be " + std::to_string(m) + "x" + std::to_string(m) +
                                    ", got " + Dims(R));
  }
  if (!AllFinite(A)) return Status::Invalid("A", "must be finite");
  if (!AllFinite(B)) return Status::Invalid("B", "must be finite");
  if (!AllFinite(Q)) return Status::Invalid("Q", "must be finite");
  if (!AllFinite(R)) return Status::Invalid("R", "must be finite");
  if (!std::isfinite(alpha) || alpha < 0.0) {
    return Status::Invalid("alpha", "must be finite and >= 0, got " + FormatNumber(alpha));
  }
  if (!IsSymmetric(Q)) return Status::Invalid("Q", "must be symmetric");
  if (!IsSymmetric(R)) return Status::Invalid("R", "must be symmetric");
  // Q >= 0 up to rounding: a slightly negative eigenvalue of a PSD matrix is ~eps ||Q||.
  const Eigen::SelfAdjointEigenSolver<MatrixXd> q_eig(Q, Eigen::EigenvaluesOnly);
  if (q_eig.eigenvalues().minCoeff() < -1e3 * kEps * std::max(1.0, Q.norm())) {
    return Status::Invalid("Q", "must be positive semi-definite, smallest eigenvalue " +
                                    FormatNumber(q_eig.eigenvalues().minCoeff()));
  }
  return Status::Ok();
}

// The Riccati defect A'^T P + P A' - P S P + Q (S = B R^-1 B^T) and its size relative to its
// terms, ||defect||_F / (||Q||_F + 2 ||A'^T P||_F + ||P S P||_F): a backward-stable solver makes
// this ~eps whatever the conditioning (the terms cancel; rounding is relative to their size).
struct Defect {
  MatrixXd value;
  double relative = 0.0;
};
Defect RiccatiDefect(const MatrixXd& As, const MatrixXd& S, const MatrixXd& Q, const MatrixXd& P) {
  const MatrixXd AtP = As.transpose() * P;
  const MatrixXd PSP = P * S * P;
  const MatrixXd d = AtP + AtP.transpose() - PSP + Q;
  Defect out;
  out.value = 0.5 * (d + d.transpose());
  const double scale = Q.norm() + 2.0 * AtP.norm() + PSP.norm();
  out.relative = scale > 0.0 ? out.value.norm() / scale : 0.0;
  return out;
}

// Sign of H by the scaled Newton iteration Z <- (c Z + (c Z)^-1) / 2, c = |det Z|^(-1/N)
// (determinant scaling, Byers 1987). Returns false if it does not converge.
bool MatrixSign(const MatrixXd& H, MatrixXd& Z) {
  const Eigen::Index N = H.rows();
  Z = H;
  bool scale = true;
  for (int iter = 0; iter < 100; ++iter) {
    const Eigen::PartialPivLU<MatrixXd> lu(Z);
    double log_det = 0.0;
    for (Eigen::Index i = 0; i < N; ++i) log_det += std::log(std::abs(lu.matrixLU()(i, i)));
    if (!std::isfinite(log_det)) return false;  // singular: an eigenvalue at 0
    const double c = scale ? std::exp(-log_det / static_cast<double>(N)) : 1.0;
    MatrixXd Znext = 0.5 * (c * Z + lu.inverse() / c);
    const double change = (Znext - Z).lpNorm<1>();
    const double size = Znext.lpNorm<1>();
    Z = std::move(Znext);
    if (!Z.allFinite()) return false;
    // Quadratic convergence: once the step is small, scaling only perturbs it.
    if (change <= 1e-2 * size) scale = false;
    if (change <= 1e2 * kEps * size) return true;
  }
  return false;
}

// Solves Acl^T X + X Acl = -C for symmetric C and Hurwitz Acl by Bartels-Stewart on the complex
// Schur form Acl = U T U^*: T^* Y + Y T = -U^* C U, column by column (T^* lower triangular).
MatrixXd SolveLyapunov(const MatrixXd& Acl, const MatrixXd& C) {
  const Eigen::Index n = Acl.rows();
  const Eigen::ComplexSchur<MatrixXd> schur(Acl);
  const MatrixXcd& T = schur.matrixT();
  const MatrixXcd& U = schur.matrixU();
  const MatrixXcd F = -(U.adjoint() * C.cast<std::complex<double>>() * U);
  const MatrixXcd Tstar = T.adjoint();
  MatrixXcd Y(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXcd rhs = F.col(j);
    if (j > 0) rhs.noalias() -= Y.leftCols(j) * T.col(j).head(j);
    MatrixXcd L = Tstar;
    L.diagonal().array() += T(j, j);
    Y.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  const MatrixXd X = (U * Y * U.adjoint()).real();
  return 0.5 * (X + X.transpose());
}

double MaxRealEig(const MatrixXd& M) {
  const Eigen::EigenSolver<MatrixXd> es(M, false);
  return es.eigenvalues().real().maxCoeff();
}

}  // namespace

Result<LqrSolution> SolveContinuousLqr(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                                       const MatrixXd& R, double alpha) {
  if (Status s = CheckInputs(A, B, Q, R, alpha); !s.ok()) return s;
  const Eigen::Index n = A.rows();

  const Eigen::LLT<MatrixXd> r_llt(R);
  if (r_llt.info() != Eigen::Success) {
    return Status::Invalid("R", "must be positive definite (Cholesky failed)");
  }
  // Section 3: the prescribed degree of stability shifts A.
  const MatrixXd As = A + alpha * MatrixXd::Identity(n, n);
  const MatrixXd BRinvBt = B * r_llt.solve(B.transpose());
  const MatrixXd S = 0.5 * (BRinvBt + BRinvBt.transpose());  // B R^-1 B^T, exactly symmetric
  const MatrixXd Qs = 0.5 * (Q + Q.transpose());

  // Hamiltonian [[A', -S], [-Q, -A'^T]]; its eigenvalues come in pairs (l, -l).
  MatrixXd H(2 * n, 2 * n);
  H << As, -S, -Qs, -As.transpose();

  // An eigenvalue on (or within rounding of) the imaginary axis means a mode on the shifted axis
  // that is uncontrollable or unobservable: there is no stabilising solution. A double eigenvalue
  // is computed to ~sqrt(eps) ||H||, hence the tolerance.
  const Eigen::EigenSolver<MatrixXd> h_eig(H, false);
  const double h_norm = std::max(1.0, H.norm());
  const double min_abs_re = h_eig.eigenvalues().real().cwiseAbs().minCoeff();
  if (min_abs_re <= 1e2 * std::sqrt(kEps) * h_norm) {
    return Status::Failed(
        "LQR: (A + alpha I, B) is not stabilisable or (A + alpha I, Q) has an unobservable mode on "
        "the imaginary axis (Hamiltonian eigenvalue with |Re| = " + FormatNumber(min_abs_re, 3) + ")");
  }

  MatrixXd W;
  if (!MatrixSign(H, W)) {
    return Status::Failed("LQR: the matrix sign iteration on the Hamiltonian did not converge");
  }
  // Stable invariant subspace = range of the spectral projector (I - sign H) / 2, of rank n.
  const MatrixXd projector = 0.5 * (MatrixXd::Identity(2 * n, 2 * n) - W);
  const Eigen::ColPivHouseholderQR<MatrixXd> qr(projector);
  const MatrixXd basis = qr.householderQ() * MatrixXd::Identity(2 * n, n);
  const MatrixXd X1 = basis.topRows(n);
  const MatrixXd X2 = basis.bottomRows(n);
  // For an orthonormal basis sigma_min(X1) = 1 / sqrt(1 + ||P||_2^2): a singular X1 means an
  // uncontrollable unstable mode (no finite stabilising P).
  const Eigen::JacobiSVD<MatrixXd> x1_svd(X1);
  const double x1_smin = x1_svd.singularValues().minCoeff();
  // Threshold ~1e3 eps: a truly uncontrollable unstable mode gives sigma_min ~ eps; anything
  // larger is an ill-conditioned but genuine solution, which the residual check then judges.
  if (x1_smin <= 1e3 * kEps) {
    return Status::Failed(
        "LQR: (A + alpha I, B) is not stabilisable (an unstable mode is uncontrollable; "
        "sigma_min(X1) = " + FormatNumber(x1_smin, 3) + ")");
  }
  // P = X2 X1^-1, i.e. X1^T P^T = X2^T.
  const Eigen::PartialPivLU<MatrixXd> x1_lu(X1.transpose());
  const MatrixXd P0 = x1_lu.solve(X2.transpose()).transpose();
  MatrixXd P = 0.5 * (P0 + P0.transpose());  // not in place: P = f(P, P^T) would alias

  // Newton (Kleinman) polish in defect form: (A' - S P)^T dP + dP (A' - S P) = -Res(P).
  Defect defect = RiccatiDefect(As, S, Qs, P);
  for (int step = 0; step < 3 && defect.relative > 4 * kEps; ++step) {
    const MatrixXd Acl = As - S * P;
    const MatrixXd P_next = P + SolveLyapunov(Acl, defect.value);
    if (!P_next.allFinite()) break;
    Defect defect_next = RiccatiDefect(As, S, Qs, P_next);
    if (!(defect_next.relative < defect.relative)) break;
    P = P_next;
    defect = std::move(defect_next);
  }
  const double residual = defect.relative;

  LqrSolution sol;
  sol.P = P;
  sol.K = r_llt.solve(B.transpose() * P);  // K = R^-1 B^T P
  sol.residual = residual;
  sol.max_real_eig = MaxRealEig(A - B * sol.K);
  if (!(residual <= kMaxResidual)) {
    return Status::Failed("LQR: Riccati residual " + FormatNumber(residual, 3) +
                          " exceeds " + FormatNumber(kMaxResidual));
  }
  if (!(sol.max_real_eig < -alpha)) {
    return Status::Failed("LQR: closed loop max Re eig(A - B K) = " +
                          FormatNumber(sol.max_real_eig, 6) + " is not < -alpha = " +
                          FormatNumber(-alpha));
  }
  return sol;
}

}  // namespace rollout::core
