#pragma once
// Orientation control (ball-plate.md section 5, paper Sec. V): the plate only translates
// (phi_dot = 0), the ball velocity w is the input (plate p_dot = 2 w). In the controller frame:
// tau = yb_c, mu = w1 / w2, xi = (u, psi, xb_c), neglected eta = yb_c + rho_n v (Control
// Strategy 2 with Lemma-4 changes). Supervisor errors: e_c = max(|u|, |psi|, |xb_c| / rho_n),
// e_u = |eta| / rho_n.
#include <Eigen/Core>
#include <memory>

#include "rollout/core/ball_plate/time_state_controller.h"

namespace rollout::core::ball_plate {

class OrientationController final : public TimeStateController {
 public:
  // Gains from the LQ design of section 3 on OrientationLinearization(rho_n); Q 3x3, R 1x1,
  // alpha [1/m] >= 0. Errors name "Q", "R" or "alpha".
  static Result<std::shared_ptr<const OrientationController>> Create(
      const TimeStateConfig& config, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
      double alpha);
  OrientationController(const TimeStateConfig& config, const TimeStateGains& gains);

  // max(|xb|, |yb|) / rho_n and theta_att (section 8; no plate term).
  double PhysicalError(const ConstVecRef& x) const override;

  static constexpr int kNumMu = 1, kNumXi = 3;  // the sizes of mu and xi above
  // The generic Update with this controller's hooks inlined (time_state_update.h).
  SampledDecision Update(double t, const ConstVecRef& x, NoiseSource& noise,
                         ControllerMemory& memory, VecRef u,
                         std::vector<Event>& events) const override;
  // The sampled run specialised on this controller and the ball-plate plant (time_state_run.h).
  SpecializedRun specialized_run(const Plant& plant) const override;

 private:
  friend class TimeStateController;  // UpdateAs calls the hooks below directly
  bool has_neglected_variable() const override { return true; }
  bool time_scale_jumps_at_change() const override { return true; }
  const char* tau_unit() const override { return "m"; }
  void FormStateControl(const ControllerFrameCoordinates& q, StateControlValues& s) const override;
  SupervisorErrors CalcErrors(const XiVector& xi, double eta) const override;
  // At tau = 0 (yb_c = 0): u = xi_0, v = eta / rho_n (section 7).
  Chart EstimateContactPoint(const XiVector& xi, double eta) const override;
  void CalcPhysicalInputs(const ControllerFrameCoordinates& q, const StateControlValues& s,
                          double u0, const MuVector& mu, const Eigen::Matrix2d& rot_minus_A,
                          VecRef u) const override;
};

}  // namespace rollout::core::ball_plate
