// Chart conversions and kinematics (ball-plate.md section 2).
#include "rollout/core/ball_plate/chart.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rollout/core/elementary/atan2.h"

namespace rollout::core::ball_plate {

Eigen::Vector3d ChartNormal(double u, double v) {
  return {std::cos(u) * std::cos(v), -std::cos(u) * std::sin(v), std::sin(u)};
}

Eigen::Vector3d ChartNorth(double u, double v) {
  return {-std::sin(u) * std::cos(v), std::sin(u) * std::sin(v), std::cos(u)};
}

Eigen::Vector3d ChartWest(double /*u*/, double v) { return {-std::sin(v), -std::cos(v), 0.0}; }

Eigen::Matrix3d RFromChart(const Chart& c) {
  Eigen::Matrix3d E;
  E.col(0) = ChartNorth(c.u, c.v);
  E.col(1) = ChartWest(c.u, c.v);
  E.col(2) = ChartNormal(c.u, c.v);
  const double cp = std::cos(c.psi), sp = std::sin(c.psi);
  Eigen::Matrix3d G;
  G << cp, -sp, 0.0,  //
      -sp, -cp, 0.0,  //
      0.0, 0.0, -1.0;
  return G * E.transpose();
}

Chart ChartFromR(const Eigen::Matrix3d& R) { return ChartFromRInline(R); }

Eigen::Vector3d ChartRates(const Chart& c, const Eigen::Vector2d& w, double rho) {
  const double cp = std::cos(c.psi), sp = std::sin(c.psi);
  const double along = sp * w.x() + cp * w.y();  // velocity component along the -e_v image
  return {(cp * w.x() - sp * w.y()) / rho, -along / (rho * std::cos(c.u)),
          std::tan(c.u) * along / rho};
}

Eigen::Matrix3d TargetAttitude() {
  Eigen::Matrix3d R0;
  R0 << 0.0, 0.0, 1.0,  //
      0.0, 1.0, 0.0,    //
      -1.0, 0.0, 0.0;
  return R0;
}

double AttitudeError(const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d M = R * TargetAttitude().transpose();
  const double cos_theta = 0.5 * (M.trace() - 1.0);
  const Eigen::Vector3d axial(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
  return Atan2(0.5 * axial.norm(), cos_theta);
}

double UnwrapNear(double angle, double reference) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double turns = (reference - angle) / kTwoPi;
  // The common case (angle on the reference's branch) without the call to round: there
  // round(turns) is 0 and angle + 2 pi * 0 is angle.
  if (std::abs(turns) < 0.5) return angle;
  return angle + kTwoPi * std::round(turns);
}

}  // namespace rollout::core::ball_plate
