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
  return ToControllerFrameInline(x, c, s, v_ref, with_chart);
}

}  // namespace rollout::core::ball_plate
