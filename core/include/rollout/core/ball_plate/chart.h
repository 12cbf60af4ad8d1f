#pragma once
// The ball orientation chart (u, v, psi) of ball-plate.md section 2: latitude u and west longitude
// v of the lower contact point P on the ball, and psi, the angle on the ground from +x to the image
// of the northward meridian at P (clockwise seen from above). R maps ball-fixed chart-frame vectors
// to ground vectors. Singular only at the poles |u| = pi/2.
#include <Eigen/Core>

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
