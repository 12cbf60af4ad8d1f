#include "rollout/core/arm/task_space.h"

#include <cmath>

#include <boost/math/constants/constants.hpp>

namespace rollout::core::arm {

double WrapAngle(double phi) {
  const double two_pi = boost::math::constants::two_pi<double>();
  return phi - two_pi * std::floor((phi + boost::math::constants::pi<double>()) / two_pi);
}

double TaskSpace::PolarAngle(const Eigen::Vector2d& p_ee, double phi_prev) const {
  const Eigen::Vector2d v = p_ee - pole_;
  return phi_prev + WrapAngle(std::atan2(v.y(), v.x()) - phi_prev);
}

double TaskSpace::InitialPhi(const Eigen::Vector2d& p_ee) const {
  if (kind_ == TaskKind::kCartesian) return 0.0;
  const Eigen::Vector2d v = p_ee - pole_;
  return std::atan2(v.y(), v.x());
}

Eigen::Vector2d TaskSpace::Position(const Eigen::Vector2d& p_ee, double phi_prev) const {
  if (kind_ == TaskKind::kCartesian) return p_ee;
  return {PolarAngle(p_ee, phi_prev), (p_ee - pole_).norm()};
}

void TaskSpace::Evaluate(const ArmKinematics& kin, const ConstVecRef& qdot, double phi_prev,
                         TaskValues& out) const {
  const Eigen::Vector2d ve = kin.J * qdot;  // Cartesian EE velocity
  if (kind_ == TaskKind::kCartesian) {
    out.x = kin.p_ee;
    out.x_dot = ve;
    out.drift = kin.Jdot_qdot;
    out.J = kin.J;
    return;
  }
  const Eigen::Vector2d v = kin.p_ee - pole_;
  const Eigen::Vector2d& ce = kin.Jdot_qdot;  // Cartesian drift
  const double d2 = v.squaredNorm();
  const double d = std::sqrt(d2);
  Eigen::Matrix2d T;
  T << -v.y() / d2, v.x() / d2, v.x() / d, v.y() / d;
  out.x = Eigen::Vector2d(PolarAngle(kin.p_ee, phi_prev), d);
  out.J = T * kin.J;
  out.x_dot = T * ve;
  // phi'' and d'' at q'' = 0 (section 4.1).
  const double v_dot_ve = v.dot(ve);
  const double v_cross_ve = v.x() * ve.y() - v.y() * ve.x();
  const double v_cross_ce = v.x() * ce.y() - v.y() * ce.x();
  out.drift.x() = v_cross_ce / d2 - 2.0 * v_cross_ve * v_dot_ve / (d2 * d2);
  out.drift.y() = (ve.squaredNorm() + v.dot(ce)) / d - v_dot_ve * v_dot_ve / (d2 * d);
}

}  // namespace rollout::core::arm
