// Continuous-time LQR: Riccati residuals on random systems, a scalar closed form, the three
// ball-plate designs of ball-plate.md sections 4-6 and the failure paths.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "rollout/core/lqr.h"

using rollout::core::LqrSolution;
using rollout::core::SolveContinuousLqr;
using rollout::core::StatusCode;
using Eigen::MatrixXd;

namespace {

MatrixXd RandomMatrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = normal(rng);
  return m;
}

// ||Res||_F / (||Q||_F + 2 ||A'^T P||_F + ||P S P||_F), Res = A'^T P + P A' - P S P + Q,
// S = B R^-1 B^T (lqr.h), recomputed independently of the solver (an explicit inverse of R is
// fine in a test).
double RelativeResidual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                        const MatrixXd& R, double alpha, const MatrixXd& P) {
  const MatrixXd As = A + alpha * MatrixXd::Identity(A.rows(), A.cols());
  const MatrixXd S = B * R.inverse() * B.transpose();
  const MatrixXd res = As.transpose() * P + P * As - P * S * P + Q;
  return res.norm() / (Q.norm() + 2 * (As.transpose() * P).norm() + (P * S * P).norm());
}

Eigen::VectorXcd Eigenvalues(const MatrixXd& M) {
  const Eigen::EigenSolver<MatrixXd> es(M, false);
  return es.eigenvalues();
}

// Every listed eigenvalue has a computed one within tol, and the counts agree.
void CheckEigenvalues(const MatrixXd& M, const std::vector<std::complex<double>>& expected,
                      double tol) {
  const Eigen::VectorXcd eig = Eigenvalues(M);
  REQUIRE(eig.size() == static_cast<Eigen::Index>(expected.size()));
  for (const std::complex<double>& e : expected) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < eig.size(); ++i) best = std::min(best, std::abs(eig[i] - e));
    INFO("expected eigenvalue " << e.real() << " + " << e.imag() << "i");
    CHECK(best <= tol);
  }
}

// Per element |K - K_ref| <= 1e-8 max|K_ref| (the note: "Kf, Kb equal to the listed values to
// 1e-8 (relative)") plus half a unit of the listed 9th decimal (the note rounds to 9-10 decimals).
double GainError(const MatrixXd& K, const MatrixXd& K_ref) {
  return (K - K_ref).cwiseAbs().maxCoeff();
}
double GainTolerance(const MatrixXd& K_ref) { return 1e-8 * K_ref.cwiseAbs().maxCoeff() + 5e-10; }

}  // namespace

TEST_CASE("LQR on random stabilisable systems", "[lqr]") {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> n_dist(1, 8);
  std::uniform_int_distribution<int> m_dist(1, 3);
  const double alphas[] = {0.0, 0.5, 2.0};
  int unstable_count = 0;
  double worst_residual = 0.0;
  for (int trial = 0; trial < 150; ++trial) {
    const int n = n_dist(rng);
    const int m = m_dist(rng);
    const MatrixXd A = RandomMatrix(rng, n, n);  // Gaussian: about half the spectra are unstable
    const MatrixXd B = RandomMatrix(rng, n, m);  // almost surely controllable
    const int p = std::uniform_int_distribution<int>(1, n)(rng);
    const MatrixXd C = RandomMatrix(rng, p, n);
    const MatrixXd Q = C.transpose() * C + 1e-3 * MatrixXd::Identity(n, n);
    const MatrixXd M = RandomMatrix(rng, m, m);
    const MatrixXd R = M * M.transpose() + 0.1 * MatrixXd::Identity(m, m);
    const double alpha = alphas[trial % 3];
    if (Eigenvalues(A).real().maxCoeff() > 0.0) ++unstable_count;

    INFO("trial " << trial << ", n = " << n << ", m = " << m << ", alpha = " << alpha);
    const auto sol = SolveContinuousLqr(A, B, Q, R, alpha);
    INFO(sol.status().message());
    REQUIRE(sol.ok());
    const LqrSolution& s = sol.value();
    // Sign function plus Newton polish is backward stable: the relative residual is ~1e-15 for
    // ||P|| ~ 1e3 and grows to ~5e-11 for the worst-conditioned draws here (||P|| ~ 1.6e7, one
    // input, alpha = 2), where the products' own rounding dominates. 1e-9 leaves 20x margin.
    const double residual = RelativeResidual(A, B, Q, R, alpha, s.P);
    worst_residual = std::max(worst_residual, residual);
    CHECK(residual < 1e-9);
    CHECK(s.residual < 1e-9);
    // The solver symmetrises P as (X + X^T) / 2 and adds symmetric Newton steps: exactly
    // symmetric in floating point.
    CHECK((s.P - s.P.transpose()).cwiseAbs().maxCoeff() == 0.0);
    // Q > 0, so P > 0 (up to rounding).
    const Eigen::SelfAdjointEigenSolver<MatrixXd> p_eig(s.P);
    CHECK(p_eig.eigenvalues().minCoeff() > 0.0);
    // K is R^-1 B^T P.
    const double btp = (B.transpose() * s.P).norm();
    CHECK((R * s.K - B.transpose() * s.P).norm() <= 1e-10 * std::max(1.0, btp));
    // Prescribed degree of stability: every closed-loop eigenvalue left of -alpha.
    const double max_re = Eigenvalues(A - B * s.K).real().maxCoeff();
    CHECK(max_re < -alpha);
    CHECK(s.max_real_eig == Approx(max_re).margin(1e-9));
  }
  // The seed must exercise open-loop unstable plants.
  CHECK(unstable_count >= 30);
  CHECK(worst_residual < 1e-9);
}

TEST_CASE("LQR scalar closed form", "[lqr]") {
  // a x + b u: p = (a r + sqrt(a^2 r^2 + b^2 q r)) / b^2, k = b p / r,
  // closed loop a - b k = -sqrt(a^2 + b^2 q / r).
  struct Case { double a, b, q, r, alpha; };
  const Case cases[] = {{1.0, 1.0, 1.0, 1.0, 0.0}, {-2.0, 0.5, 3.0, 0.1, 0.0},
                        {3.0, -2.0, 0.01, 5.0, 0.0}, {0.0, 1.0, 1.0, 1.0, 0.0},
                        {0.7, 1.3, 2.0, 0.4, 1.5}};
  for (const Case& c : cases) {
    const double a = c.a + c.alpha;  // section 3: shift by alpha
    const double p = (a * c.r + std::sqrt(a * a * c.r * c.r + c.b * c.b * c.q * c.r)) / (c.b * c.b);
    const auto sol = SolveContinuousLqr(MatrixXd::Constant(1, 1, c.a), MatrixXd::Constant(1, 1, c.b),
                                        MatrixXd::Constant(1, 1, c.q), MatrixXd::Constant(1, 1, c.r),
                                        c.alpha);
    INFO("a = " << c.a << ", b = " << c.b << ", q = " << c.q << ", r = " << c.r);
    REQUIRE(sol.ok());
    // A 1x1 problem is solved to rounding: a few ulps of p.
    CHECK(sol->P(0, 0) == Approx(p).epsilon(1e-13));
    CHECK(sol->K(0, 0) == Approx(c.b * p / c.r).epsilon(1e-13));
    CHECK(sol->max_real_eig ==
          Approx(-std::sqrt(a * a + c.b * c.b * c.q / c.r) - c.alpha).epsilon(1e-12));
  }
}

TEST_CASE("LQR ball-plate position design (section 4)", "[lqr]") {
  MatrixXd A(4, 4), B(4, 2);
  A << 0, -0.5, 0, 0,  //
      0.5, 0, 0, 0,    //
      0, -0.5, 0, 0,   //
      0.5, 0, 0, 0;
  B << -0.5, 0, 0, -0.5, 0.5, 0, 0, 0.5;
  const MatrixXd Q = MatrixXd::Identity(4, 4);
  const MatrixXd R = 0.03 * MatrixXd::Identity(2, 2);
  MatrixXd Kf_ref(2, 4), Kb_ref(2, 4);
  Kf_ref << -4.9981475261, -4.0580802215, 4.1067405871, -4.0580802215,  //
      4.0580802215, -4.9981475261, 4.0580802215, 4.1067405871;
  Kb_ref << 4.9981475261, -4.0580802215, -4.1067405871, -4.0580802215,  //
      4.0580802215, 4.9981475261, 4.0580802215, -4.1067405871;

  const auto fwd = SolveContinuousLqr(A, B, Q, R, 0.0);
  const auto bwd = SolveContinuousLqr(-A, -B, Q, R, 0.0);
  REQUIRE(fwd.ok());
  REQUIRE(bwd.ok());
  CHECK(fwd->residual < 1e-12);
  CHECK(bwd->residual < 1e-12);
  CHECK(GainError(fwd->K, Kf_ref) <= GainTolerance(Kf_ref));
  CHECK(GainError(bwd->K, Kb_ref) <= GainTolerance(Kb_ref));
  // Listed to 5 decimals.
  const std::vector<std::complex<double>> eig = {
      {-0.49971, 0.50760}, {-0.49971, -0.50760}, {-4.05274, 0.00760}, {-4.05274, -0.00760}};
  CheckEigenvalues(A - B * fwd->K, eig, 1e-4);
  CheckEigenvalues(-A + B * bwd->K, eig, 1e-4);
}

TEST_CASE("LQR ball-plate orientation design (section 5)", "[lqr]") {
  const double rho = 0.05;
  MatrixXd A(3, 3), B(3, 1);
  A << 0, -1 / rho, 0, 1 / rho, 0, 0, 0, 0, 0;
  B << 1 / rho, 0, 1;
  MatrixXd Q = MatrixXd::Zero(3, 3);
  Q.diagonal() << 1, 1, 1 / (rho * rho);
  const MatrixXd R = MatrixXd::Constant(1, 1, 0.1);
  const double alpha = 5.0;
  MatrixXd Kf_ref(1, 3), Kb_ref(1, 3);
  Kf_ref << 0.9510375512, 7.4700515205, 104.305244498;
  Kb_ref << -0.9510375512, 7.4700515205, -104.305244498;

  const auto fwd = SolveContinuousLqr(A, B, Q, R, alpha);
  const auto bwd = SolveContinuousLqr(-A, -B, Q, R, alpha);
  REQUIRE(fwd.ok());
  REQUIRE(bwd.ok());
  CHECK(fwd->residual < 1e-12);
  CHECK(bwd->residual < 1e-12);
  CHECK(GainError(fwd->K, Kf_ref) <= GainTolerance(Kf_ref));
  CHECK(GainError(bwd->K, Kb_ref) <= GainTolerance(Kb_ref));
  // Listed to 4 decimals (half a unit = 5e-5).
  const std::vector<std::complex<double>> eig = {
      {-16.0681, 14.1190}, {-16.0681, -14.1190}, {-91.1898, 0.0}};
  CheckEigenvalues(A - B * fwd->K, eig, 1e-4);
  CheckEigenvalues(-A + B * bwd->K, eig, 1e-4);
  CHECK(fwd->max_real_eig < -alpha);
  CHECK(bwd->max_real_eig < -alpha);
}

TEST_CASE("LQR ball-plate simultaneous design (section 6.2, 6.4)", "[lqr]") {
  const double rho = 0.05;
  const double l = 0.05;
  MatrixXd A = MatrixXd::Zero(6, 6);
  A(0, 1) = -0.5;
  A(0, 3) = 0.5;
  A(1, 0) = 0.5;
  A(1, 2) = -0.5;
  A(4, 1) = -1 / (2 * rho);
  A(4, 3) = 1 / (2 * rho);
  A(4, 5) = -l / rho;
  A(5, 4) = l / rho;
  MatrixXd B = MatrixXd::Zero(6, 2);
  B(0, 0) = 0.5;
  B(1, 1) = 0.5;
  B(2, 0) = 1;
  B(3, 1) = 1;
  B(4, 0) = 1 / (2 * rho);
  MatrixXd Q = MatrixXd::Zero(6, 6);
  Q.diagonal() << 1 / (l * l), 1 / (l * l), 1 / (l * l), 1 / (l * l), 1, 1;
  const MatrixXd R = (1 / (l * l)) * MatrixXd::Identity(2, 2);
  const double alpha = 0.5;
  MatrixXd Kf_ref(2, 6), Kb_ref(2, 6);
  Kf_ref << 3.321943618, -3.3633771139, 2.5040912008, 1.7093011942, -0.027537765, 0.4029520371,
      11.006039322, 3.5281443727, -9.2294861877, 2.0156132204, 0.3754079164, 0.0373397929;
  Kb_ref << -3.321943618, -3.3633771139, -2.5040912008, 1.7093011942, 0.027537765, 0.4029520371,
      11.006039322, -3.5281443728, -9.2294861877, -2.0156132204, 0.3754079164, -0.0373397929;

  const auto fwd = SolveContinuousLqr(A, B, Q, R, alpha);
  const auto bwd = SolveContinuousLqr(-A, -B, Q, R, alpha);
  REQUIRE(fwd.ok());
  REQUIRE(bwd.ok());
  CHECK(fwd->residual < 1e-12);
  CHECK(bwd->residual < 1e-12);
  CHECK(GainError(fwd->K, Kf_ref) <= GainTolerance(Kf_ref));
  CHECK(GainError(bwd->K, Kb_ref) <= GainTolerance(Kb_ref));
  const std::vector<std::complex<double>> eig = {{-1.04855, 0.98207}, {-1.04855, -0.98207},
                                                 {-1.02314, 0.56864}, {-1.02314, -0.56864},
                                                 {-1.76300, 0.08321}, {-1.76300, -0.08321}};
  CheckEigenvalues(A - B * fwd->K, eig, 1e-4);
  CheckEigenvalues(-A + B * bwd->K, eig, 1e-4);
}

TEST_CASE("LQR failure cases", "[lqr]") {
  const MatrixXd I2 = MatrixXd::Identity(2, 2);
  const MatrixXd R1 = MatrixXd::Identity(1, 1);

  SECTION("uncontrollable unstable mode") {
    MatrixXd A(2, 2), B(2, 1);
    A << 1, 0, 0, -1;
    B << 0, 1;
    const auto sol = SolveContinuousLqr(A, B, I2, R1);
    REQUIRE_FALSE(sol.ok());
    CHECK(sol.status().code() == StatusCode::kFailedPrecondition);
    CHECK_THAT(sol.status().message(), Catch::Contains("stabilisable"));
  }
  SECTION("uncontrollable mode on the imaginary axis") {
    MatrixXd A(2, 2), B(2, 1);
    A << 0, 0, 0, -1;
    B << 0, 1;
    const auto sol = SolveContinuousLqr(A, B, I2, R1);
    REQUIRE_FALSE(sol.ok());
    CHECK(sol.status().code() == StatusCode::kFailedPrecondition);
  }
  SECTION("alpha moves a stable uncontrollable mode right of the axis") {
    MatrixXd A(2, 2), B(2, 1);
    A << -1, 0, 0, 0;
    B << 0, 1;
    REQUIRE(SolveContinuousLqr(A, B, I2, R1, 0.5).ok());  // -1 + 0.5 still stable
    const auto sol = SolveContinuousLqr(A, B, I2, R1, 2.0);
    REQUIRE_FALSE(sol.ok());
    CHECK(sol.status().code() == StatusCode::kFailedPrecondition);
  }
  SECTION("R not positive definite") {
    MatrixXd R(2, 2);
    R << 1, 0, 0, -1;
    const auto sol = SolveContinuousLqr(I2, I2, I2, R);
    REQUIRE_FALSE(sol.ok());
    CHECK(sol.status().code() == StatusCode::kInvalidArgument);
    CHECK(sol.status().field() == "R");
    const auto singular = SolveContinuousLqr(I2, I2, I2, MatrixXd::Zero(2, 2));
    REQUIRE_FALSE(singular.ok());
    CHECK(singular.status().field() == "R");
  }
  SECTION("R not symmetric") {
    MatrixXd R(2, 2);
    R << 1, 0.5, 0, 1;
    const auto sol = SolveContinuousLqr(I2, I2, I2, R);
    REQUIRE_FALSE(sol.ok());
    CHECK(sol.status().field() == "R");
  }
  SECTION("Q not positive semi-definite") {
    MatrixXd Q(2, 2);
    Q << 1, 0, 0, -1;
    const auto sol = SolveContinuousLqr(-I2, I2, Q, I2);
    REQUIRE_FALSE(sol.ok());
    CHECK(sol.status().field() == "Q");
  }
  SECTION("dimension mismatch") {
    const auto a_bad = SolveContinuousLqr(MatrixXd::Zero(2, 3), MatrixXd::Zero(2, 1), I2, R1);
    REQUIRE_FALSE(a_bad.ok());
    CHECK(a_bad.status().code() == StatusCode::kInvalidArgument);
    CHECK(a_bad.status().field() == "A");
    const auto b_bad = SolveContinuousLqr(I2, MatrixXd::Zero(3, 1), I2, R1);
    REQUIRE_FALSE(b_bad.ok());
    CHECK(b_bad.status().field() == "B");
    const auto q_bad = SolveContinuousLqr(I2, MatrixXd::Ones(2, 1), MatrixXd::Identity(3, 3), R1);
    REQUIRE_FALSE(q_bad.ok());
    CHECK(q_bad.status().field() == "Q");
    const auto r_bad = SolveContinuousLqr(I2, MatrixXd::Ones(2, 1), I2, I2);
    REQUIRE_FALSE(r_bad.ok());
    CHECK(r_bad.status().field() == "R");
  }
  SECTION("non-finite input and negative alpha") {
    MatrixXd A = I2;
    A(0, 1) = std::nan("");
    const auto nan_a = SolveContinuousLqr(A, I2, I2, I2);
    REQUIRE_FALSE(nan_a.ok());
    CHECK(nan_a.status().field() == "A");
    const auto neg = SolveContinuousLqr(I2, I2, I2, I2, -1.0);
    REQUIRE_FALSE(neg.ok());
    CHECK(neg.status().field() == "alpha");
  }
}
