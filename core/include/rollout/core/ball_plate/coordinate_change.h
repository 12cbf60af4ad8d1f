#pragma once
// Coordinate changes of Lemma 4 and the controller frame (ball-plate.md section 7).
//
// With the cumulative change angle A, the controller sees b_c = Rot(A) b, p_c = Rot(A) p,
// R_c = Rz(A) R Rx(A) and (u, v, psi) = chart(R_c); phi is unchanged. Rotations about the same
// body axis and the same vertical compose additively, so one angle A describes any sequence of
// changes, and Rz(a) R0 Rx(a) = R0 keeps the target at u = v = psi = 0.
#include <Eigen/Core>

#include "rollout/core/ball_plate/chart.h"
#include "rollout/core/ball_plate/plant.h"
#include "rollout/core/plant.h"

namespace rollout::core::ball_plate {

Eigen::Matrix2d Rot(double a);  // planar rotation by a [rad]
Eigen::Matrix3d Rz(double a);   // rotation by a about the ground z axis
Eigen::Matrix3d Rx(double a);   // rotation by a about the x axis

// Lemma 4 angle: the rotation about the chart x-axis (centre -> desired contact point Q) that
// brings the contact point (u, v) onto the prime meridian, a = atan2(cos u sin v, sin u), taken
// on the |a| <= pi/2 branch (a in (-pi/2, pi/2]). After A <- A + a, v' = 0.
double Lemma4Angle(double u, double v);

// The 8 coordinates the controllers work with (section 9 adds noise to exactly these).
struct ControllerFrameCoordinates {
  double xb = 0, yb = 0;  // b_c [m]
  double xp = 0, yp = 0;  // p_c [m]
  double phi = 0;         // plate angle [rad] (not changed by coordinate changes)
  double u = 0, v = 0, psi = 0;  // chart(R_c) [rad]
};

// The coordinates of plant state x in the controller frame of cumulative angle A. v is unwrapped
// to the branch nearest v_ref (continuity along a run, section 5); psi is the chart inversion's
// value in (-pi, pi] (sections 1.3 and 2: the attitude is integrated as R, no wrapping).
ControllerFrameCoordinates ToControllerFrame(const ConstVecRef& x, double A, double v_ref);
// The same with cos A and sin A given (the controller keeps them between coordinate changes).
// with_chart = false leaves u, v, psi at 0 (for controllers that do not use the attitude).
ControllerFrameCoordinates ToControllerFrame(const ConstVecRef& x, double cos_A, double sin_A,
                                             double v_ref, bool with_chart);
// The same, always inlined, for the measurement of every control period (its result and the chart
// stay in registers on the period's dependency chain).
[[gnu::always_inline]] inline ControllerFrameCoordinates ToControllerFrameInline(
    const ConstVecRef& x, double c, double s, double v_ref, bool with_chart) {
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
  const Chart chart = ChartFromRInline(R_c);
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
