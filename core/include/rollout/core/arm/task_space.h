#pragma once
// Task coordinates x of the arm's end effector (tbg-arm-unicycle.md section 4.1):
//  * Cartesian: x = p_ee, J = J_p, drift J' q' = J_p' q';
//  * polar about a pole P: v = p_ee - P, x = (phi, d) with d = |v| and phi = atan2(v_y, v_x) made
//    continuous by taking, at every evaluation, the branch nearest the previous accepted value
//    phi_prev: phi = phi_prev + wrap(atan2(v_y, v_x) - phi_prev). J = T J_p with
//    T = [[-v_y/d^2, v_x/d^2], [v_x/d, v_y/d]].
#include <Eigen/Core>
#include <numbers>

#include "rollout/core/arm/arm_types.h"
#include "rollout/core/arm/planar_arm.h"

namespace rollout::core::arm {

enum class TaskKind { kCartesian, kPolar };

// Task values at one state (N: arm_types.h).
template <int N>
struct TaskValuesN {
  Eigen::Vector2d x;      // task coordinates (m, m) or (rad, m)
  Eigen::Vector2d x_dot;  // J q'
  Eigen::Vector2d drift;  // J' q': the task acceleration when q'' = 0
  TaskJacobianN<N> J;     // dx/dq
};
using TaskValues = TaskValuesN<Eigen::Dynamic>;

// wrap(phi) = phi - 2 pi floor((phi + pi) / (2 pi)), in [-pi, pi) (section 1), evaluated as
// written.
double WrapAngleFormula(double phi);

// WrapAngleFormula with the branch tracking's common case inline (the polar law wraps
// atan2 - phi_prev, near 0, at every right-hand side): for phi in [-pi, 3], (phi + pi) / (2 pi)
// is in [0, 0.98], the floor +0 and the result phi - 2 pi * 0 = phi, the same bits without the
// division and the floor.
inline double WrapAngle(double phi) {
  if (phi >= -std::numbers::pi && phi <= 3.0) return phi;
  return WrapAngleFormula(phi);
}

class TaskSpace {
 public:
  static TaskSpace Cartesian() { return TaskSpace(TaskKind::kCartesian, Eigen::Vector2d::Zero()); }
  static TaskSpace Polar(const Eigen::Vector2d& pole) { return TaskSpace(TaskKind::kPolar, pole); }

  TaskKind kind() const { return kind_; }
  const Eigen::Vector2d& pole() const { return pole_; }

  // The polar angle of p_ee about the pole on the branch nearest phi_prev [rad].
  double PolarAngle(const Eigen::Vector2d& p_ee, double phi_prev) const;
  // The angle to start branch tracking with at t = 0: atan2 itself (section 4.1). 0 for the
  // Cartesian task (unused).
  double InitialPhi(const Eigen::Vector2d& p_ee) const;
  // Task position only (no Jacobian).
  Eigen::Vector2d Position(const Eigen::Vector2d& p_ee, double phi_prev) const;
  // x, x', J and J' q' from the arm's kinematics at (q, q'). phi_prev is ignored by the
  // Cartesian task. The polar task is singular at the pole (d = 0).
  void Evaluate(const ArmKinematics& kin, const ConstVecRef& qdot, double phi_prev,
                TaskValues& out) const;
  // The same on N links (q': n values). Defined for N = 3, 4 and Eigen::Dynamic, which give the
  // same bits.
  template <int N>
  void Evaluate(const ArmKinematicsN<N>& kin, const double* qdot, double phi_prev,
                TaskValuesN<N>& out) const;

 private:
  TaskSpace(TaskKind kind, const Eigen::Vector2d& pole) : kind_(kind), pole_(pole) {}
  TaskKind kind_;
  Eigen::Vector2d pole_;
};

}  // namespace rollout::core::arm
