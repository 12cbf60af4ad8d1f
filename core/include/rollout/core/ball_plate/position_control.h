#pragma once
// Position control (ball-plate.md section 4, paper Sec. IV): (xb, yb, xp, yp, phi) -> 0 with the
// time scale tau = phi, xi = (ex, ey, xb, yb) with e = b - p, mu = (xp_dot, yp_dot) / phi_dot.
// The state-control part is exactly linear, so convergence is global; the attitude is carried
// along but not controlled. Supervisor errors: e_c = max|xi_i| / rho_n, e_u = 0.
#include <Eigen/Core>
#include <memory>

#include "rollout/core/ball_plate/time_state_controller.h"

namespace rollout::core::ball_plate {

class PositionController final : public TimeStateController {
 public:
  // Gains from the LQ design of section 3 on PositionLinearization(); Q is 4x4, R 2x2, alpha
  // [1/rad] >= 0. Errors name "Q", "R" or "alpha".
  static Result<std::shared_ptr<const PositionController>> Create(const TimeStateConfig& config,
                                                                  const Eigen::MatrixXd& Q,
                                                                  const Eigen::MatrixXd& R,
                                                                  double alpha);
  PositionController(const TimeStateConfig& config, const TimeStateGains& gains);

  // max(|xb|, |yb|, |xp|, |yp|) / rho_n and |phi| (section 8; no attitude term).
  double PhysicalError(const ConstVecRef& x) const override;

  static constexpr int kNumMu = 2, kNumXi = 4;  // the sizes of mu and xi above
  // The generic Update with this controller's hooks inlined (time_state_update.h).
  SampledDecision Update(double t, const ConstVecRef& x, NoiseSource& noise,
                         ControllerMemory& memory, VecRef u,
                         std::vector<Event>& events) const override;
  // The sampled run specialised on this controller and the ball-plate plant (time_state_run.h).
  SpecializedRun specialized_run(const Plant& plant) const override;

 private:
  friend class TimeStateController;  // UpdateAs calls the hooks below directly
  bool has_neglected_variable() const override { return false; }
  bool uses_attitude() const override { return false; }
  void FormStateControl(const ControllerFrameCoordinates& q, StateControlValues& s) const override;
  SupervisorErrors CalcErrors(const XiVector& xi, double eta) const override;
  void CalcPhysicalInputs(const ControllerFrameCoordinates& q, const StateControlValues& s,
                          double u0, const MuVector& mu, const Eigen::Matrix2d& rot_minus_A,
                          VecRef u) const override;
};

}  // namespace rollout::core::ball_plate
