#include "rollout/core/arm/task_space.h"

#include <cassert>
#include <cmath>

#include <boost/math/constants/constants.hpp>

#include "rollout/core/elementary/atan2.h"

namespace rollout::core::arm {

double WrapAngleFormula(double phi) {
  const double two_pi = boost::math::constants::two_pi<double>();
  return phi - two_pi * std::floor((phi + boost::math::constants::pi<double>()) / two_pi);
}

double TaskSpace::PolarAngle(const Eigen::Vector2d& p_ee, double phi_prev) const {
  const Eigen::Vector2d v = p_ee - pole_;
  return phi_prev + WrapAngle(Atan2(v.y(), v.x()) - phi_prev);
}

double TaskSpace::InitialPhi(const Eigen::Vector2d& p_ee) const {
  if (kind_ == TaskKind::kCartesian) return 0.0;
  const Eigen::Vector2d v = p_ee - pole_;
  return Atan2(v.y(), v.x());
}

Eigen::Vector2d TaskSpace::Position(const Eigen::Vector2d& p_ee, double phi_prev) const {
  if (kind_ == TaskKind::kCartesian) return p_ee;
  return {PolarAngle(p_ee, phi_prev), (p_ee - pole_).norm()};
}

void TaskSpace::Evaluate(const ArmKinematics& kin, const ConstVecRef& qdot, double phi_prev,
                         TaskValues& out) const {
  assert(qdot.size() == kin.J.cols());
  Evaluate<Eigen::Dynamic>(kin, qdot.data(), phi_prev, out);
}

template <int N>
void TaskSpace::Evaluate(const ArmKinematicsN<N>& kin, const double* qdot, double phi_prev,
                         TaskValuesN<N>& out) const {
  const Eigen::Index n = kin.J.cols();
  // Cartesian EE velocity J_p q', a loop over the links (the same operations for every N).
  double ve_x = 0.0, ve_y = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    ve_x += kin.J(0, j) * qdot[j];
    ve_y += kin.J(1, j) * qdot[j];
  }
  const Eigen::Vector2d ve(ve_x, ve_y);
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
  // 1/d and 1/d^2 once; every term of T and of the drift multiplies by them.
  const double inv_d = 1.0 / d, inv_d2 = 1.0 / d2;
  Eigen::Matrix2d T;
  T << -v.y() * inv_d2, v.x() * inv_d2, v.x() * inv_d, v.y() * inv_d;
  out.x = Eigen::Vector2d(PolarAngle(kin.p_ee, phi_prev), d);
  out.J.resize(2, n);
  for (Eigen::Index j = 0; j < n; ++j) {  // T J_p
    out.J(0, j) = T(0, 0) * kin.J(0, j) + T(0, 1) * kin.J(1, j);
    out.J(1, j) = T(1, 0) * kin.J(0, j) + T(1, 1) * kin.J(1, j);
  }
  out.x_dot = T * ve;
  // phi'' and d'' at q'' = 0 (section 4.1).
  const double v_dot_ve = v.dot(ve);
  const double v_cross_ve = v.x() * ve.y() - v.y() * ve.x();
  const double v_cross_ce = v.x() * ce.y() - v.y() * ce.x();
  out.drift.x() = v_cross_ce * inv_d2 - 2.0 * v_cross_ve * v_dot_ve * (inv_d2 * inv_d2);
  out.drift.y() = (ve.squaredNorm() + v.dot(ce)) * inv_d - v_dot_ve * v_dot_ve * (inv_d2 * inv_d);
}

template void TaskSpace::Evaluate<3>(const ArmKinematicsN<3>&, const double*, double,
                                     TaskValuesN<3>&) const;
template void TaskSpace::Evaluate<4>(const ArmKinematicsN<4>&, const double*, double,
                                     TaskValuesN<4>&) const;
template void TaskSpace::Evaluate<Eigen::Dynamic>(const ArmKinematics&, const double*, double,
                                                  TaskValues&) const;

}  // namespace rollout::core::arm
