#pragma once
// The ball orientation chart (u, v, psi) of ball-plate.md section 2: latitude u and west longitude
// v of the lower contact point P on the ball, and psi, the angle on the ground from +x to the image
// of the northward meridian at P (clockwise seen from above). R maps ball-fixed chart-frame vectors
// to ground vectors. Singular only at the poles |u| = pi/2.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "rollout/core/elementary/atan2.h"

namespace rollout::core::ball_plate {

struct Chart {
  double u = 0.0;    // latitude of P [rad], in [-pi/2, pi/2]
  double v = 0.0;    // west longitude of P [rad], in (-pi, pi] from ChartFromR
  double psi = 0.0;  // meridian angle on the ground [rad], in (-pi, pi] from ChartFromR
};

// n(u, v) = (cos u cos v, -cos u sin v, sin u): the sphere point (outward normal), section 2.
Eigen::Vector3d ChartNormal(double u, double v);
// e_u = dn/du (northward along the meridian).
Eigen::Vector3d ChartNorth(double u, double v);
// e_v = (dn/dv) / cos u; (e_u, e_v, n) is right-handed.
Eigen::Vector3d ChartWest(double u, double v);

// R = G(psi) E(u, v)^T with E = [e_u | e_v | n] (section 2).
Eigen::Matrix3d RFromChart(const Chart& c);
// n = -(third row of R), u = asin(n_z), v = atan2(-n_y, n_x), a = R e_u, psi = atan2(-a_y, a_x).
Chart ChartFromR(const Eigen::Matrix3d& R);
// The same, always inlined: the controller frame's measurement (coordinate_change.h) keeps R and
// the angles in registers on the control period's dependency chain.
[[gnu::always_inline]] inline Chart ChartFromRInline(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d n = -R.row(2).transpose();
  Chart c;
  c.u = std::asin(std::clamp(n.z(), -1.0, 1.0));
  c.v = Atan2(-n.y(), n.x());
  // psi = atan2(-a_y, a_x) with a = R e_u is unchanged when e_u is scaled by cos u > 0, so
  // a = R (cos u e_u) with cos u e_u = (-n_z n_x, -n_z n_y, cos^2 u) and cos^2 u = n_x^2 + n_y^2:
  // no square root and no division on the way to psi. At the poles (cos u = 0, here cos u <=
  // 1e-8) e_u comes from the angles instead.
  const double cos_u_sq = n.x() * n.x() + n.y() * n.y();
  const Eigen::Vector3d e_u = cos_u_sq > 1e-16
                                  ? Eigen::Vector3d(-n.z() * n.x(), -n.z() * n.y(), cos_u_sq)
                                  : ChartNorth(c.u, c.v);
  const Eigen::Vector3d a = R * e_u;
  c.psi = Atan2(-a.y(), a.x());
  return c;
}

// Chart kinematics for ball-centre velocity w = (xb_dot, yb_dot) [m/s] and radius rho [m]
// (section 2): returns (u_dot, v_dot, psi_dot) [rad/s]. Precondition |u| < pi/2.
Eigen::Vector3d ChartRates(const Chart& c, const Eigen::Vector2d& w, double rho);

// Target attitude u = v = psi = 0: R0 = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]] (section 2).
Eigen::Matrix3d TargetAttitude();

// theta_att = angle of R R0^T [rad] in [0, pi] (section 8), computed as atan2(|sin|, cos) from
// the skew and trace parts so that it stays accurate near 0 (arccos loses half the digits there).
double AttitudeError(const Eigen::Matrix3d& R);

// The value of `angle` + 2 pi k closest to `reference` (unwrapping by continuity, section 2).
double UnwrapNear(double angle, double reference);

}  // namespace rollout::core::ball_plate
