#pragma once
// A planar arm of n revolute joints with relative angles (tbg-arm-unicycle.md sections 4.1, 4.2):
// forward kinematics, the position Jacobian J_p and its drift J_p' q', dJ_p/dq_k, Yoshikawa's
// manipulability w = sqrt(det(J_p J_p^T)) and its gradient, and the dynamics
// M(q) q'' + h(q, q') + g(q) = tau by the planar recursive Newton-Euler algorithm (RNEA).
// The object is immutable (STYLE.md 1); workspaces are fixed-capacity stack objects
// (arm_types.h), so no evaluation allocates.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "rollout/core/arm/arm_types.h"
#include "rollout/core/plant.h"
#include "rollout/core/status.h"

namespace rollout::core::arm {

// Link i: length l_i [m], mass m_i [kg], centre of mass at lc_i [m] from joint i along the link,
// inertia I_i [kg m^2] about the centre of mass (Tables I and II of the paper).
struct LinkTable {
  std::vector<double> l, m, lc, I;

  int num_links() const { return static_cast<int>(l.size()); }
  // Same lengths (2..kMaxLinks), l > 0, m > 0, 0 <= lc <= l, I >= 0. The Status names the
  // parameter ("l", "m", "lc", "I"; an element as "lc/1").
  Status Validate() const;
};

// Kinematic quantities at one state (q, q'), computed together because they share the absolute
// angles th_i = q_1 + ... + q_i (section 4.1). N: arm_types.h.
template <int N>
struct ArmKinematicsN {
  JointVectorN<N> cos_th, sin_th;  // cos, sin of the absolute link angles
  JointVectorN<N> th_dot;          // th_i' = q_1' + ... + q_i' [rad/s]
  // tail_k = sum_{m >= k} l_m u(th_m): vector from joint k to the end effector [m].
  Eigen::Matrix<double, 2, N, 0, 2, kLinkCapacity<N>> tail;
  Eigen::Vector2d p_ee;            // end-effector position [m]
  TaskJacobianN<N> J;              // J_p: column j = sum_{k >= j} l_k u_perp(th_k) [m/rad]
  Eigen::Vector2d Jdot_qdot;       // J_p' q' = -sum_k l_k (th_k')^2 u(th_k) [m/s^2]
};
using ArmKinematics = ArmKinematicsN<Eigen::Dynamic>;

class PlanarArm {
 public:
  // Precondition: links.Validate().ok(). g0 [m/s^2] is gravity along -y (0: horizontal plane).
  PlanarArm(LinkTable links, double g0);

  int num_links() const { return n_; }
  const LinkTable& links() const { return links_; }
  double g0() const { return g0_; }

  // Forward kinematics, Jacobian and drift at (q, q') (section 4.1).
  void CalcKinematics(const ConstVecRef& q, const ConstVecRef& qdot, ArmKinematics& kin) const;
  // The same on N links (num_links() == N unless N is Eigen::Dynamic); q and q' hold n values.
  // Defined for N = 3, 4 and Eigen::Dynamic (planar_arm.cc), which give the same bits.
  template <int N>
  void CalcKinematics(const double* q, const double* qdot, ArmKinematicsN<N>& kin) const;
  // p_ee alone; the bits of CalcKinematics' p_ee at the same q.
  Eigen::Vector2d EndEffector(const ConstVecRef& q) const;
  // dJ_p/dq_k (k is 0-based): column j = -sum_{m >= max(j, k)} l_m u(th_m) (section 4.1).
  void CalcJacobianDerivative(const ArmKinematics& kin, int k, TaskJacobian& dJ) const;

  // Planar RNEA (section 4.2): tau = M(q) qddot + h(q, qdot) + g(q) with gravity g0_override
  // (the base accelerates upward at g0 to model gravity).
  void InverseDynamics(const ConstVecRef& q, const ConstVecRef& qdot, const ConstVecRef& qddot,
                       double gravity, VecRef tau) const;
  // M(q): column k is RNEA(q, 0, e_k; g0 = 0), evaluated in the equivalent composite-rigid-body
  // form (exactly symmetric).
  void CalcMassMatrix(const ConstVecRef& q, Eigen::Ref<Eigen::MatrixXd> M) const;
  // h(q, q') + g(q) = RNEA(q, q', 0; g0) in one pass: the only combination the TBG laws and the
  // plant need (section 4.3).
  void CalcBiasForces(const ConstVecRef& q, const ConstVecRef& qdot, VecRef h_plus_g) const;
  // M(q) and h + g together, the link angles' cos/sin computed once (or taken from `kin`,
  // computed at the same q): what the law and the plant need at every evaluation.
  void CalcDynamics(const ConstVecRef& q, const ConstVecRef& qdot, Eigen::Ref<Eigen::MatrixXd> M,
                    VecRef h_plus_g) const;
  void CalcDynamics(const ArmKinematics& kin, const ConstVecRef& qdot,
                    Eigen::Ref<Eigen::MatrixXd> M, VecRef h_plus_g) const;
  // M(q) and h + g on N links from the link angles' cos/sin (of `kin` or of CalcTrig) and q'
  // (n values): the mass matrix's closed form and the RNEA with q'' = 0, whose angular
  // accelerations vanish (section 4.2). Defined for N = 3, 4 and Eigen::Dynamic.
  template <int N>
  void CalcDynamics(const JointVectorN<N>& cos_th, const JointVectorN<N>& sin_th,
                    const double* qdot, JointMatrixN<N>& M, JointVectorN<N>& h_plus_g) const;
  // Its two halves: M(q) alone, and h + g alone (a law whose plant shares its M and h + g needs
  // only M at a right-hand side).
  template <int N>
  void CalcMass(const JointVectorN<N>& cos_th, const JointVectorN<N>& sin_th,
                JointMatrixN<N>& M) const;
  template <int N>
  void CalcBias(const JointVectorN<N>& cos_th, const JointVectorN<N>& sin_th, const double* qdot,
                JointVectorN<N>& h_plus_g) const;
  // cos, sin of the absolute link angles th_i = q_1 + ... + q_i (q: n values).
  template <int N>
  void CalcTrig(const double* q, JointVectorN<N>& cos_th, JointVectorN<N>& sin_th) const;
  // h(q, q') alone (g0 = 0) and g(q) alone, for tests and outputs.
  void CalcCoriolis(const ConstVecRef& q, const ConstVecRef& qdot, VecRef h) const;
  void CalcGravity(const ConstVecRef& q, VecRef g) const;

  // Total mechanical energy T + U [J] (section 4.2), for the energy-conservation test.
  double Energy(const ConstVecRef& q, const ConstVecRef& qdot) const;

  // Yoshikawa's manipulability w = sqrt(det(J_p J_p^T)) (the subtask potential Q3, eq. 52).
  static double Manipulability(const ArmKinematics& kin);
  template <int N>
  static double Manipulability(const ArmKinematicsN<N>& kin);
  // w and dw/dq_k = w trace(J_p^T (J_p J_p^T)^-1 dJ_p/dq_k) (section 4.3). The gradient is set
  // to zero where w < 1e-9 (near a singularity it is ill-defined). Returns w.
  double CalcManipulabilityGradient(const ArmKinematics& kin, VecRef grad) const;
  template <int N>
  double CalcManipulabilityGradient(const ArmKinematicsN<N>& kin, JointVectorN<N>& grad) const;

 private:
  // The RNEA passes of section 4.2 given cos/sin of the absolute link angles.
  void Rnea(const JointVector& cos_th, const JointVector& sin_th, const ConstVecRef& qdot,
            const ConstVecRef& qddot, double gravity, VecRef tau) const;
  void MassFromTrig(const JointVector& cos_th, const JointVector& sin_th,
                    Eigen::Ref<Eigen::MatrixXd> M) const;

  // n as a compile-time constant where there is one (the loops over the links unroll).
  template <int N>
  int link_count() const {
    return N == Eigen::Dynamic ? n_ : N;
  }

  LinkTable links_;
  int n_ = 0;
  double g0_ = 0.0;
  // Per link j: a_j = m_j lc_j + S_{j+1} l_j and b_j = m_j lc_j^2 + I_j + S_{j+1} l_j^2, S_{j+1}
  // the mass outboard of link j (the mass matrix's composite recursion, planar_arm.cc).
  std::array<double, kMaxLinks> mass_a_{}, mass_b_{};
};

}  // namespace rollout::core::arm
