// Rigid-body kinematics of the ball between two plates (ball-plate.md sections 1.2-1.3).
#include "rollout/core/ball_plate/plant.h"

#include <Eigen/SVD>

#include "rollout/core/rk4.h"

namespace rollout::core::ball_plate {
namespace {

using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// Beyond this orthonormality defect max|R^T R - I| the one-step Newton-Schulz update is no longer
// accurate to rounding (its error is ~ defect^2), so the SVD is used.
constexpr double kNewtonSchulzDefect = 1e-6;

}  // namespace

BallPlatePlant::BallPlatePlant(double rho) : rho_(rho) { assert(rho > 0.0); }

std::vector<std::string> BallPlatePlant::state_names() const {
  return {"xb", "yb", "xp", "yp", "phi", "R00", "R01", "R02",
          "R10", "R11", "R12", "R20", "R21", "R22"};
}

std::vector<std::string> BallPlatePlant::settable_names() const {
  return {"xb", "yb", "xp", "yp", "phi", "u", "v", "psi"};
}

Eigen::Vector2d BallVelocity(const Eigen::Vector2d& b, const Eigen::Vector2d& p, double phi_dot,
                             const Eigen::Vector2d& p_dot) {
  const Eigen::Vector2d r = b - p;
  return {0.5 * (p_dot.x() - phi_dot * r.y()), 0.5 * (p_dot.y() + phi_dot * r.x())};
}

namespace {

// The body of CalcDerivatives, for any vector types: CalcDerivatives runs it on Eigen::Ref,
// AdvanceRk4 inlined on fixed-size vectors (the same operations, so the same bits).
template <class X, class U, class XDot>
inline void BallPlateDerivatives(double rho, const X& x, const U& u, XDot& xdot) {
  const double w1 = 0.5 * (u[kXpDot] - u[kPhiDot] * (x[kYb] - x[kYp]));
  const double w2 = 0.5 * (u[kYpDot] + u[kPhiDot] * (x[kXb] - x[kXp]));
  xdot[kXb] = w1;
  xdot[kYb] = w2;
  xdot[kXp] = u[kXpDot];
  xdot[kYp] = u[kYpDot];
  xdot[kPhi] = u[kPhiDot];
  // omega = (-w2, w1, 0) / rho; skew(omega) R row by row, with omega_z = 0:
  //   row0 = -omega_z row1 + omega_y row2 = omega_y row2
  //   row1 =  omega_z row0 - omega_x row2 = -omega_x row2
  //   row2 = -omega_y row0 + omega_x row1
  const double ox = -w2 / rho, oy = w1 / rho;
  const Eigen::Map<const RowMajor3d> R(x.data() + kR00);
  Eigen::Map<RowMajor3d> Rdot(xdot.data() + kR00);
  Rdot.row(0) = oy * R.row(2);
  Rdot.row(1) = -ox * R.row(2);
  Rdot.row(2) = ox * R.row(1) - oy * R.row(0);
}

// The body of Project on the attitude's 9 numbers (row-major), shared with AdvanceRk4.
inline void ProjectAttitude(double* r) {
  Eigen::Map<RowMajor3d> R(r);
  const Eigen::Matrix3d defect = R.transpose() * R - Eigen::Matrix3d::Identity();
  if (defect.cwiseAbs().maxCoeff() < kNewtonSchulzDefect) {
    const Eigen::Matrix3d polar = R * (Eigen::Matrix3d::Identity() - 0.5 * defect);
    R = polar;
    return;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Eigen::Matrix3d(R),
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d polar = svd.matrixU() * svd.matrixV().transpose();
  R = polar;
}

}  // namespace

void BallPlatePlant::CalcDerivatives(double /*t*/, const ConstVecRef& x, const ConstVecRef& u,
                                     VecRef xdot) const {
  BallPlateDerivatives(rho_, x, u, xdot);
}

void BallPlatePlant::AdvanceRk4(double t, double h, int substeps, const ConstVecRef& u, VecRef x,
                                Rk4Workspace& /*work*/) const {
  using State = Eigen::Matrix<double, kNumBallPlateStates, 1>;
  using Input = Eigen::Matrix<double, kNumBallPlateInputs, 1>;
  State xs = x;
  State k1, k2, k3, k4, tmp;
  const Input uu = u;
  // No virtual dispatch; the derivatives inlined on fixed-size vectors.
  auto f = [&](const State& s, State& sdot, double /*ts*/) {
    BallPlateDerivatives(rho_, s, uu, sdot);
  };
  for (int i = 0; i < substeps; ++i) {
    Rk4Step(f, t + i * h, h, xs, k1, k2, k3, k4, tmp);
    ProjectAttitude(xs.data() + kR00);
  }
  x = xs;
}

void BallPlatePlant::Project(VecRef x) const { ProjectAttitude(x.data() + kR00); }

Status BallPlatePlant::SetNamed(VecRef x, const std::string& name, double value) const {
  if (name == "u" || name == "v" || name == "psi") {
    Chart c = ChartFromR(AttitudeOf(x));
    (name == "u" ? c.u : name == "v" ? c.v : c.psi) = value;
    SetAttitude(x, RFromChart(c));
    return Status::Ok();
  }
  return Plant::SetNamed(x, name, value);
}

Eigen::VectorXd BallPlatePlant::MakeState(const Eigen::Vector2d& b, const Eigen::Vector2d& p,
                                          double phi, const Eigen::Matrix3d& R) {
  Eigen::VectorXd x(kNumBallPlateStates);
  x[kXb] = b.x();
  x[kYb] = b.y();
  x[kXp] = p.x();
  x[kYp] = p.y();
  x[kPhi] = phi;
  SetAttitude(x, R);
  return x;
}

Eigen::Matrix3d AttitudeOf(const ConstVecRef& x) {
  return Eigen::Map<const RowMajor3d>(x.data() + kR00);
}

void SetAttitude(VecRef x, const Eigen::Matrix3d& R) {
  Eigen::Map<RowMajor3d>(x.data() + kR00) = R;
}

}  // namespace rollout::core::ball_plate
