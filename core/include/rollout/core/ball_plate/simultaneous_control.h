#pragma once
// Simultaneous control of all 8 states (ball-plate.md section 6, paper Sec. VI): the plate turns
// about a virtual centre c at distance l from its centre, so that tau = phi drives both the
// position and the orientation time scales. In the controller frame:
//   c_c = p_c + Rot(phi) (-l, 0),  mu = c_c_dot / phi_dot - (0, l),
//   xi = (xb_c, yb_c - l tau, c_cx + l, c_cy - l tau, u, psi),  eta = yb_c + rho_n v.
// The plate-centre velocity uses the sample-exact hold of section 6.3, so that the virtual centre
// moves exactly c_c_dot Ts per period under the zero-order hold.
// Supervisor errors: e_c = max(max_{i<4} |xi_i| / rho_n, |u|, |psi|), e_u = |eta| / rho_n.
#include <Eigen/Core>
#include <memory>

#include "rollout/core/ball_plate/time_state_controller.h"

namespace rollout::core::ball_plate {

class SimultaneousController final : public TimeStateController {
 public:
  // Gains from the LQ design of section 3 on SimultaneousLinearization(rho_n, l); Q 6x6, R 2x2,
  // alpha [1/rad] >= 0, l [m] > 0. Errors name "Q", "R" or "alpha".
  static Result<std::shared_ptr<const SimultaneousController>> Create(
      const TimeStateConfig& config, double l, const Eigen::MatrixXd& Q,
      const Eigen::MatrixXd& R, double alpha);
  SimultaneousController(const TimeStateConfig& config, double l, const TimeStateGains& gains);

  double l() const { return l_; }
  // Virtual centre in the ground frame: c = p + Rot(phi) Rot(-A) (-l, 0) (section 6.1).
  Eigen::Vector2d VirtualCentre(const ConstVecRef& x, double A) const;
  // max(|xb|, |yb|, |xp|, |yp|) / rho_n, |phi| and theta_att (section 8).
  double PhysicalError(const ConstVecRef& x) const override;

  static constexpr int kNumMu = 2, kNumXi = 6;  // the sizes of mu and xi above
  // The generic Update with this controller's hooks inlined (time_state_update.h).
  SampledDecision Update(double t, const ConstVecRef& x, NoiseSource& noise,
                         ControllerMemory& memory, VecRef u,
                         std::vector<Event>& events) const override;
  // The sampled run specialised on this controller and the ball-plate plant (time_state_run.h).
  SpecializedRun specialized_run(const Plant& plant) const override;

 private:
  friend class TimeStateController;  // UpdateAs calls the hooks below directly
  bool has_neglected_variable() const override { return true; }
  void FormStateControl(const ControllerFrameCoordinates& q, StateControlValues& s) const override;
  SupervisorErrors CalcErrors(const XiVector& xi, double eta) const override;
  // At tau = 0: u = xi_4, v = (eta - xi_1) / rho_n (section 7).
  Chart EstimateContactPoint(const XiVector& xi, double eta) const override;
  void CalcPhysicalInputs(const ControllerFrameCoordinates& q, const StateControlValues& s,
                          double u0, const MuVector& mu, const Eigen::Matrix2d& rot_minus_A,
                          VecRef u) const override;
  std::vector<ChannelInfo> extra_channels() const override;
  void CalcExtraOutputs(const ConstVecRef& x, const TimeStateMemory& m,
                        VecRef out) const override;

  double l_;
};

// (cos d - 1, sin d) for the rotation Rot(d) - I of one control period (section 6.3's chord):
// a Taylor series for |d| <= 1/32, without the cancellation of cos d - 1 computed from cos d.
Eigen::Vector2d RotationStepMinusIdentity(double d);

}  // namespace rollout::core::ball_plate
