// Lemma 4 coordinate change and the controller frame (ball-plate.md section 7).
#include "rollout/core/ball_plate/coordinate_change.h"

#include <cmath>
#include <numbers>

#include "rollout/core/ball_plate/plant.h"

namespace rollout::core::ball_plate {

Eigen::Matrix2d Rot(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix2d m;
  m << c, -s, s, c;
  return m;
}

Eigen::Matrix3d Rz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return m;
}

Eigen::Matrix3d Rx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << 1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c;
  return m;
}

double Lemma4Angle(double u, double v) {
  constexpr double kPi = std::numbers::pi;
  double a = std::atan2(std::cos(u) * std::sin(v), std::sin(u));
  if (a > kPi / 2) a -= kPi;
  if (a <= -kPi / 2) a += kPi;
  return a;
}

ControllerFrameCoordinates ToControllerFrame(const ConstVecRef& x, double A, double v_ref) {
  return ToControllerFrame(x, std::cos(A), std::sin(A), v_ref, true);
}

ControllerFrameCoordinates ToControllerFrame(const ConstVecRef& x, double c, double s,
                                             double v_ref, bool with_chart) {
  // One (cos A, sin A) for the three rotations by A.
  Eigen::Matrix2d rot;
  rot << c, -s, s, c;
  const Eigen::Vector2d b_c = rot * BallOf(x);
  const Eigen::Vector2d p_c = rot * PlateOf(x);
  ControllerFrameCoordinates q;
  q.xb = b_c.x();
  q.yb = b_c.y();
  q.xp = p_c.x();
  q.yp = p_c.y();
  q.phi = x[kPhi];
  if (!with_chart) return q;
  // R_c = Rz(A) R Rx(A) with the rotations' structure written out: Rz(A) mixes rows 0 and 1
  // of R, Rx(A) columns 1 and 2 of the result. The dense 3 x 3 products only add exact zeros
  // and multiply by exact ones besides these terms, so the bits are the same (24 products
  // instead of 54).
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(x.data() + kR00);
  Eigen::Matrix3d T;  // Rz(A) R
  for (int j = 0; j < 3; ++j) {
    T(0, j) = c * R(0, j) - s * R(1, j);
    T(1, j) = s * R(0, j) + c * R(1, j);
    T(2, j) = R(2, j);
  }
  Eigen::Matrix3d R_c;  // T Rx(A)
  for (int i = 0; i < 3; ++i) {
    R_c(i, 0) = T(i, 0);
    R_c(i, 1) = T(i, 1) * c + T(i, 2) * s;
    R_c(i, 2) = T(i, 2) * c - T(i, 1) * s;
  }
  const Chart chart = ChartFromR(R_c);
  q.u = chart.u;
  q.v = UnwrapNear(chart.v, v_ref);
  // psi is an angle of the attitude, not a coordinate that runs with the time scale: psi and
  // psi + 2 pi are the same R. Near a pole (|u| -> pi/2) psi swings fast; unwrapped by
  // continuity it runs on past +-pi, and mu = -K xi then turns it back the long way, towards the
  // far one of 0 and +-2 pi (the radius and large-state sweeps of section 10 then stall).
  q.psi = chart.psi;
  return q;
}

}  // namespace rollout::core::ball_plate
