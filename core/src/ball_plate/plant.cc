// Rigid-body kinematics of the ball between two plates (ball-plate.md sections 1.2-1.3).
#include "rollout/core/ball_plate/plant.h"
#include "rollout/core/ball_plate/held_step.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace rollout::core::ball_plate {
namespace {

using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// Beyond this orthonormality defect max|R R^T - I| the one-step Newton-Schulz update is no longer
// accurate to rounding (its error is ~ defect^2), so the SVD is used.
constexpr double kNewtonSchulzDefect = 1e-6;

}  // namespace

BallPlatePlant::BallPlatePlant(double rho) : rho_(rho), inv_rho_(1.0 / rho) {
  assert(rho > 0.0);
}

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
inline void BallPlateDerivatives(double inv_rho, const X& x, const U& u, XDot& xdot) {
  const double w1 = 0.5 * (u[kXpDot] - u[kPhiDot] * (x[kYb] - x[kYp]));
  const double w2 = 0.5 * (u[kYpDot] + u[kPhiDot] * (x[kXb] - x[kXp]));
  xdot[kXb] = w1;
  xdot[kYb] = w2;
  xdot[kXp] = u[kXpDot];
  xdot[kYp] = u[kYpDot];
  xdot[kPhi] = u[kPhiDot];
  // omega = (-w2, w1, 0) / rho, as a product with 1 / rho (a division is ~4 times the latency
  // of a product, and omega is on every stage's dependency chain); skew(omega) R row by row,
  // with omega_z = 0:
  //   row0 = -omega_z row1 + omega_y row2 = omega_y row2
  //   row1 =  omega_z row0 - omega_x row2 = -omega_x row2
  //   row2 = -omega_y row0 + omega_x row1
  const double ox = -w2 * inv_rho, oy = w1 * inv_rho;
  const Eigen::Map<const RowMajor3d> R(x.data() + kR00);
  Eigen::Map<RowMajor3d> Rdot(xdot.data() + kR00);
  Rdot.row(0) = oy * R.row(2);
  Rdot.row(1) = -ox * R.row(2);
  Rdot.row(2) = ox * R.row(1) - oy * R.row(0);
}

// Below this orthonormality defect max |R R^T - I| the attitude is left as it is. An RK4 step on
// R' = skew(omega) R shrinks R across omega by ~(h |omega|)^6 / 144 (7e-15 at |omega| = 10 rad/s)
// and rounding adds a few ulps, so a projection after every step would move R by about that much;
// section 1.3 allows any good re-orthonormalisation (differences ~1e-12). R is projected once its
// defect has grown to this bound, so it stays within 1e-13 of a rotation.
constexpr double kOrthonormalDefect = 1e-13;

// Two doubles in one SSE2 register (GCC's and Clang's vector extension), for the defect check.
using Pair = double __attribute__((vector_size(16)));

// The sum of (R R^T - I)_ij^2 over the 6 distinct entries (the rows' dot products), two entries
// per operation: (g00, g11), (g02, g12), (g01, g22). It bounds max |R R^T - I|^2 from above, and
// R R^T and R^T R have the same eigenvalues, so it measures the defect as R^T R does. A NaN or
// infinity in R makes it NaN or infinite (never small), so such a state is projected as before.
inline double SquaredRowDefect(const double* r) {
  Pair d0011 = {-1.0, -1.0}, d0212 = {0.0, 0.0}, d0122 = {0.0, -1.0};
  for (int k = 0; k < 3; ++k) {
    const Pair rows01 = {r[k], r[3 + k]};
    const Pair row2 = {r[6 + k], r[6 + k]};
    const Pair rows02 = {r[k], r[6 + k]};
    const Pair rows12 = {r[3 + k], r[6 + k]};
    d0011 += rows01 * rows01;
    d0212 += rows01 * row2;
    d0122 += rows02 * rows12;
  }
  const Pair sum = d0011 * d0011 + d0212 * d0212 + d0122 * d0122;
  return sum[0] + sum[1];
}

// G = R R^T - I from the rows' dot products.
Eigen::Matrix3d RowGram(const double* r) {
  const Eigen::Map<const RowMajor3d> R(r);
  Eigen::Matrix3d G;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) G(i, j) = R.row(i).dot(R.row(j)) - (i == j ? 1.0 : 0.0);
  }
  return G;
}

// The projection proper (rare: once the defect has grown to kOrthonormalDefect, or after a user
// set R), out of line so that the common path stays short.
[[gnu::noinline]] void ReorthonormaliseAttitude(double* r) {
  Eigen::Map<RowMajor3d> R(r);
  const Eigen::Matrix3d G = RowGram(r);
  if (G.cwiseAbs().maxCoeff() < kNewtonSchulzDefect) {
    // One Newton-Schulz step from the left, (3 I - R R^T) R / 2 = R - G R / 2: the polar factor
    // U V^T of R = U S V^T to O(defect^2), as the step from the right.
    const Eigen::Matrix3d polar = R - 0.5 * (G * R);
    R = polar;
    return;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Eigen::Matrix3d(R),
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d polar = svd.matrixU() * svd.matrixV().transpose();
  R = polar;
}


}  // namespace

[[gnu::noinline]] void ProjectAttitude(double* r) {
  // The common case is a comparison (a predicted branch), so the next period's measurement does
  // not wait for a projection.
  if (SquaredRowDefect(r) < kOrthonormalDefect * kOrthonormalDefect) return;
  ReorthonormaliseAttitude(r);
}

void BallPlatePlant::CalcDerivatives(double /*t*/, const ConstVecRef& x, const ConstVecRef& u,
                                     VecRef xdot) const {
  BallPlateDerivatives(inv_rho_, x, u, xdot);
}

void BallPlatePlant::AdvanceRk4(double /*t*/, double h, int substeps, const ConstVecRef& u,
                                VecRef x, Rk4Workspace& /*work*/) const {
  AdvanceHeldRk4(inv_rho_, h, substeps, u, x);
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
