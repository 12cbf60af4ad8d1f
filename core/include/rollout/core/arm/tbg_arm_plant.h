#pragma once
// The arm plant with its time base generator (tbg-arm-unicycle.md sections 4.2, 2.1, 6):
//   M(q) q'' = tau - h(q, q') - g(q),   and the TBG clock.
//
// State: (q_1..q_n, q_1'..q_n', z) with z = xi^(1 - beta1) instead of xi itself. Why (section 2.4,
// pitfall 2): the simulator's error control is abs_tol + rel_tol |x| on every component, and xi
// must be resolved with an error far below xi_sw = 1e-6 while it behaves like tau^4 near t_f.
// ln xi or s = -p ln xi would be resolved relatively but run to -infinity (+infinity) at t_c, so
// they cannot be integrated through the terminal hold. z has neither problem:
//   z' = (1 - beta1) xi^-beta1 xi' = -(1 - beta1) gamma (1 - xi)^beta2,
// bounded and smooth, decreasing linearly to 0 at t_c; xi = z^(1/(1 - beta1)) has relative error
// abs_tol / ((1 - beta1) z), i.e. 1.3e-8 at xi_sw = 1e-6 for beta1 = 0.75. After t_c, z continues
// linearly below 0, which means xi = 0 (no kink for the integrator to resolve).
#include <string>
#include <vector>

#include "rollout/core/arm/planar_arm.h"
#include "rollout/core/plant.h"
#include "rollout/core/time_base_generator.h"

namespace rollout::core::arm {

// xi from the clock state z: max(z, 0)^(1/(1 - beta1)).
double XiFromClock(double z, double beta1);
// 1 - xi from z, accurate while xi is near 1 (section 2.4, pitfall 3).
double OneMinusXiFromClock(double z, double beta1);
// z = xi^(1 - beta1) for xi in [0, 1].
double ClockFromXi(double xi, double beta1);

class TbgArmPlant final : public Plant {
 public:
  // `arm` is the true arm (its g0 is the true gravity); `tbg` drives the clock.
  TbgArmPlant(PlanarArm arm, const TimeBaseGenerator& tbg);

  const PlanarArm& arm() const { return arm_; }
  const TimeBaseGenerator& tbg() const { return tbg_; }
  int num_links() const { return arm_.num_links(); }
  // Index of z in the state vector (= 2 n).
  int clock_index() const { return 2 * arm_.num_links(); }
  // The state at t = 0: (q0, qdot0, z(xi0)).
  Eigen::VectorXd InitialState(const ConstVecRef& q0, const ConstVecRef& qdot0) const;

  int num_states() const override { return 2 * arm_.num_links() + 1; }
  int num_inputs() const override { return arm_.num_links(); }
  // "q1".."qn" [rad], "dq1".."dqn" [rad/s], "z_tbg" [1].
  std::vector<std::string> state_names() const override;
  // q'' = M^-1 (tau - h - g) by an LDLT factorization; z' as above. No allocation.
  void CalcDerivatives(double t, const ConstVecRef& x, const ConstVecRef& u,
                       VecRef xdot) const override;
  // Accepts the state names and "xi" (converted to z; must be in [0, 1]).
  Status SetNamed(VecRef x, const std::string& name, double value) const override;
  std::vector<std::string> settable_names() const override;

 private:
  PlanarArm arm_;
  TimeBaseGenerator tbg_;
};

}  // namespace rollout::core::arm
