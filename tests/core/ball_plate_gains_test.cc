// Time-state control form: linearisations against the exact state-control parts and the LQ
// gains against the verified values (ball-plate.md sections 3-6, 10).
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <vector>

#include "rollout/core/ball_plate/time_state_form.h"

using namespace rollout::core::ball_plate;
using Catch::Matchers::WithinAbs;

namespace {

Eigen::MatrixXd Rows(int r, int c, std::vector<double> v) {
  Eigen::MatrixXd m(r, c);
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < c; ++j) m(i, j) = v[static_cast<size_t>(i * c + j)];
  }
  return m;
}

// max |K - K_ref| / max |K_ref|: the note lists 9-11 significant digits.
double RelativeError(const Eigen::MatrixXd& K, const Eigen::MatrixXd& ref) {
  return (K - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

std::vector<double> SortedRealParts(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd ev = M.eigenvalues();
  std::vector<double> re;
  for (Eigen::Index i = 0; i < ev.size(); ++i) re.push_back(ev[i].real());
  std::sort(re.begin(), re.end());
  return re;
}

using Field = std::function<Eigen::VectorXd(const Eigen::VectorXd&, const Eigen::VectorXd&)>;

// Central differences of f at (0, 0): error O(d^2 f''') ~ 1e-10 with d = 1e-5.
void Jacobians(const Field& f, int n, int m, Eigen::MatrixXd& A, Eigen::MatrixXd& B) {
  const double d = 1e-5;
  A.resize(n, n);
  B.resize(n, m);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n), mu0 = Eigen::VectorXd::Zero(m);
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[j] = d;
    A.col(j) = (f(x0 + e, mu0) - f(x0 - e, mu0)) / (2 * d);
  }
  for (int j = 0; j < m; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(m);
    e[j] = d;
    B.col(j) = (f(x0, mu0 + e) - f(x0, mu0 - e)) / (2 * d);
  }
}

}  // namespace

TEST_CASE("time-state form: linearisations match the exact state-control parts",
          "[ball_plate]") {
  const double rho = 0.05, l = 0.05;
  Eigen::MatrixXd A, B;
  // Orientation control, section 5 (xi = (u, psi, xb)).
  Jacobians(
      [&](const Eigen::VectorXd& x, const Eigen::VectorXd& mu) {
        const double u = x[0], psi = x[1], m = mu[0];
        Eigen::VectorXd d(3);
        d << (std::cos(psi) * m - std::sin(psi)) / rho,
            std::tan(u) * (std::sin(psi) * m + std::cos(psi)) / rho, m;
        return d;
      },
      3, 1, A, B);
  const StateControlLinearization o = OrientationLinearization(rho);
  CHECK((A - o.A).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((B - o.B).cwiseAbs().maxCoeff() < 1e-6);
  // Simultaneous control, section 6.2.
  Jacobians(
      [&](const Eigen::VectorXd& x, const Eigen::VectorXd& mu) {
        const Eigen::Vector2d r(x[0] - x[2] + l, x[1] - x[3]);
        const Eigen::Vector2d m(mu[0], l + mu[1]);
        const Eigen::Vector2d beta = 0.5 * (m + Eigen::Vector2d(-r.y(), r.x()));
        const double u = x[4], psi = x[5];
        Eigen::VectorXd d(6);
        d << beta.x(), beta.y() - l, mu[0], mu[1],
            (std::cos(psi) * beta.x() - std::sin(psi) * beta.y()) / rho,
            std::tan(u) * (std::sin(psi) * beta.x() + std::cos(psi) * beta.y()) / rho;
        return d;
      },
      6, 2, A, B);
  const StateControlLinearization s = SimultaneousLinearization(rho, l);
  CHECK((A - s.A).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((B - s.B).cwiseAbs().maxCoeff() < 1e-6);
  // Note's rows 5 and 6 with rho = l = 0.05.
  CHECK(s.A.row(4).isApprox(Rows(1, 6, {0, -10, 0, 10, 0, -1})));
  CHECK(s.A.row(5).isApprox(Rows(1, 6, {0, 0, 0, 0, 1, 0})));
  // Position control, section 4: exactly linear; (A, B) controllable.
  const StateControlLinearization p = PositionLinearization();
  Eigen::MatrixXd ctrb(4, 8);
  ctrb << p.B, p.A * p.B, p.A * p.A * p.B, p.A * p.A * p.A * p.B;
  CHECK(Eigen::FullPivLU<Eigen::MatrixXd>(ctrb).rank() == 4);
}

TEST_CASE("time-state form: position-control gains", "[ball_plate]") {
  const auto g = DesignTimeStateGains(PositionLinearization(), Eigen::MatrixXd::Identity(4, 4),
                                      0.03 * Eigen::MatrixXd::Identity(2, 2), 0.0);
  REQUIRE(g.ok());
  const Eigen::MatrixXd Kf = Rows(2, 4, {-4.9981475261, -4.0580802215, 4.1067405871, -4.0580802215,
                                         4.0580802215, -4.9981475261, 4.0580802215, 4.1067405871});
  const Eigen::MatrixXd Kb = Rows(2, 4, {4.9981475261, -4.0580802215, -4.1067405871, -4.0580802215,
                                         4.0580802215, 4.9981475261, 4.0580802215, -4.1067405871});
  CHECK(RelativeError(g->Kf, Kf) < 1e-8);
  CHECK(RelativeError(g->Kb, Kb) < 1e-8);
  const StateControlLinearization p = PositionLinearization();
  // eig = -0.49971 +- 0.50760i, -4.05274 +- 0.00760i per rad (5 digits), both directions.
  for (const Eigen::MatrixXd& M : {Eigen::MatrixXd(p.A - p.B * g->Kf),
                                   Eigen::MatrixXd(-p.A + p.B * g->Kb)}) {
    const std::vector<double> re = SortedRealParts(M);
    CHECK_THAT(re[0], WithinAbs(-4.05274, 1e-5));
    CHECK_THAT(re[3], WithinAbs(-0.49971, 1e-5));
  }
}

TEST_CASE("time-state form: orientation-control gains", "[ball_plate]") {
  Eigen::MatrixXd Q = Eigen::Vector3d(1, 1, 400).asDiagonal();
  const auto g = DesignTimeStateGains(OrientationLinearization(0.05), Q,
                                      Eigen::MatrixXd::Constant(1, 1, 0.1), 5.0);
  REQUIRE(g.ok());
  CHECK(RelativeError(g->Kf, Rows(1, 3, {0.9510375512, 7.4700515205, 104.305244498})) < 1e-8);
  CHECK(RelativeError(g->Kb, Rows(1, 3, {-0.9510375512, 7.4700515205, -104.305244498})) < 1e-8);
  const StateControlLinearization o = OrientationLinearization(0.05);
  // eig = -16.0681 +- 14.1190i, -91.1898 per metre of tau.
  for (const Eigen::MatrixXd& M : {Eigen::MatrixXd(o.A - o.B * g->Kf),
                                   Eigen::MatrixXd(-o.A + o.B * g->Kb)}) {
    const std::vector<double> re = SortedRealParts(M);
    CHECK_THAT(re[0], WithinAbs(-91.1898, 1e-4));
    CHECK_THAT(re[2], WithinAbs(-16.0681, 1e-4));
  }
}

TEST_CASE("time-state form: simultaneous-control gains", "[ball_plate]") {
  Eigen::VectorXd q(6);
  q << 400, 400, 400, 400, 1, 1;
  const auto g = DesignTimeStateGains(SimultaneousLinearization(0.05, 0.05), q.asDiagonal(),
                                      400 * Eigen::MatrixXd::Identity(2, 2), 0.5);
  REQUIRE(g.ok());
  const Eigen::MatrixXd Kf =
      Rows(2, 6, {3.321943618, -3.3633771139, 2.5040912008, 1.7093011942, -0.027537765, 0.4029520371,
                  11.006039322, 3.5281443727, -9.2294861877, 2.0156132204, 0.3754079164,
                  0.0373397929});
  const Eigen::MatrixXd Kb =
      Rows(2, 6, {-3.321943618, -3.3633771139, -2.5040912008, 1.7093011942, 0.027537765,
                  0.4029520371, 11.006039322, -3.5281443728, -9.2294861877, -2.0156132204,
                  0.3754079164, -0.0373397929});
  CHECK(RelativeError(g->Kf, Kf) < 1e-8);
  CHECK(RelativeError(g->Kb, Kb) < 1e-8);
  const StateControlLinearization s = SimultaneousLinearization(0.05, 0.05);
  // eig = -1.04855 +- 0.98207i, -1.02314 +- 0.56864i, -1.76300 +- 0.08321i per rad; all real
  // parts below -alpha = -0.5.
  for (const Eigen::MatrixXd& M : {Eigen::MatrixXd(s.A - s.B * g->Kf),
                                   Eigen::MatrixXd(-s.A + s.B * g->Kb)}) {
    const std::vector<double> re = SortedRealParts(M);
    CHECK_THAT(re[0], WithinAbs(-1.76300, 1e-5));
    CHECK_THAT(re[2], WithinAbs(-1.04855, 1e-5));
    CHECK_THAT(re[4], WithinAbs(-1.02314, 1e-5));
  }
}
