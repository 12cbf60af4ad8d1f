#pragma once
// The arm plant with its time base generator (tbg-arm-unicycle.md sections 4.2, 2.1, 6):
//   M(q) q'' = tau - h(q, q') - g(q),   and the TBG clock.
//
// State: (q_1..q_n, q_1'..q_n', z1, z2), the TBG in its two-sided clock form
// (TimeBaseGenerator::Clock: z1 = xi^(1 - beta1), z2 = (1 - xi)^(1 - beta2)) instead of xi.
// Why (section 2.4, pitfalls 2 and 3): the simulator's error control is abs_tol + rel_tol |x| on
// every component, and xi must be resolved with an error far below xi_sw = 1e-6 while it behaves
// like tau^4 near t_f. ln xi or s = -p ln xi would be resolved relatively but run to -infinity
// (+infinity) at t_c, so they cannot be integrated through the terminal hold. The clock rates
//   z1' = -(1 - beta1) gamma (1 - xi)^beta2,   z2' = (1 - beta2) gamma xi^beta1
// are bounded and smooth; z1 decreases almost linearly to 0 at t_c (below 0 it means xi = 0), so
// xi = z1^(1/(1 - beta1)) has relative error abs_tol / ((1 - beta1) z1), 1.3e-8 at xi_sw = 1e-6;
// z2 does the same for 1 - xi near t = 0, where the unstable start would otherwise turn a 1e-6
// relative error in 1 - xi ~ eps into a shift of the whole schedule.
#include <string>
#include <vector>

#include "rollout/core/arm/planar_arm.h"
#include "rollout/core/plant.h"
#include "rollout/core/time_base_generator.h"

namespace rollout::core::arm {

class TbgArmPlant final : public Plant {
 public:
  // `arm` is the true arm (its g0 is the true gravity); `tbg` drives the clock.
  TbgArmPlant(PlanarArm arm, const TimeBaseGenerator& tbg);

  const PlanarArm& arm() const { return arm_; }
  const TimeBaseGenerator& tbg() const { return tbg_; }
  int num_links() const { return arm_.num_links(); }
  // Index of z1 in the state vector (= 2 n); z2 follows.
  int clock_index() const { return 2 * arm_.num_links(); }
  // xi (and 1 - xi) from a state vector.
  TimeBaseGenerator::XiPair XiOf(const ConstVecRef& x) const;
  // The state at t = 0: (q0, qdot0, clock(xi0)).
  Eigen::VectorXd InitialState(const ConstVecRef& q0, const ConstVecRef& qdot0) const;

  int num_states() const override { return 2 * arm_.num_links() + 2; }
  int num_inputs() const override { return arm_.num_links(); }
  // "q1".."qn" [rad], "dq1".."dqn" [rad/s], "z1_tbg", "z2_tbg" [1].
  std::vector<std::string> state_names() const override;
  // q'' = M^-1 (tau - h - g) by an L D L^T factorization; the clock as above. No allocation.
  void CalcDerivatives(double t, const ConstVecRef& x, const ConstVecRef& u,
                       VecRef xdot) const override;
  // Accepts the state names and "xi" (converted to the clock; must be in [0, 1]).
  Status SetNamed(VecRef x, const std::string& name, double value) const override;
  std::vector<std::string> settable_names() const override;

 private:
  PlanarArm arm_;
  TimeBaseGenerator tbg_;
};

}  // namespace rollout::core::arm
