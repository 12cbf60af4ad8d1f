#pragma once
// Coordinate changes of Lemma 4 and the controller frame (ball-plate.md section 7).
//
// With the cumulative change angle A, the controller sees b_c = Rot(A) b, p_c = Rot(A) p,
// R_c = Rz(A) R Rx(A) and (u, v, psi) = chart(R_c); phi is unchanged. Rotations about the same
// body axis and the same vertical compose additively, so one angle A describes any sequence of
// changes, and Rz(a) R0 Rx(a) = R0 keeps the target at u = v = psi = 0.
#include <Eigen/Core>

#include "rollout/core/ball_plate/chart.h"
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

}  // namespace rollout::core::ball_plate
