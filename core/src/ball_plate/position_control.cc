// Position control (ball-plate.md section 4).
#include "rollout/core/ball_plate/position_control.h"

#include <algorithm>
#include <cmath>

#include "rollout/core/ball_plate/plant.h"
#include "rollout/core/ball_plate/time_state_run.h"
#include "rollout/core/ball_plate/time_state_update.h"

namespace rollout::core::ball_plate {

Result<std::shared_ptr<const PositionController>> PositionController::Create(
    const TimeStateConfig& config, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
    double alpha) {
  Result<TimeStateGains> gains = DesignTimeStateGains(PositionLinearization(), Q, R, alpha);
  if (!gains.ok()) return gains.status();
  return std::shared_ptr<const PositionController>(
      std::make_shared<PositionController>(config, *gains));
}

PositionController::PositionController(const TimeStateConfig& config,
                                       const TimeStateGains& gains)
    : TimeStateController(config, gains) {}

void PositionController::FormStateControl(const ControllerFrameCoordinates& q,
                                          StateControlValues& s) const {
  s.tau = q.phi;
  s.xi[0] = q.xb - q.xp;
  s.xi[1] = q.yb - q.yp;
  s.xi[2] = q.xb;
  s.xi[3] = q.yb;
  s.eta = 0.0;
}

SupervisorErrors PositionController::CalcErrors(const XiVector& xi, double /*eta*/) const {
  return {xi.cwiseAbs().maxCoeff() / config().rho_n, 0.0};
}

void PositionController::CalcPhysicalInputs(const ControllerFrameCoordinates& /*q*/,
                                            const StateControlValues& /*s*/, double u0,
                                            const MuVector& mu,
                                            const Eigen::Matrix2d& rot_minus_A, VecRef u) const {
  // phi_dot = u0, p_dot = u0 mu (in the controller frame, mapped back with Rot(-A)).
  const Eigen::Vector2d p_dot = rot_minus_A * (u0 * Eigen::Vector2d(mu[0], mu[1]));
  u[kXpDot] = p_dot.x();
  u[kYpDot] = p_dot.y();
  u[kPhiDot] = u0;
}

double PositionController::PhysicalError(const ConstVecRef& x) const {
  const double bp = std::max({std::abs(x[kXb]), std::abs(x[kYb]), std::abs(x[kXp]),
                              std::abs(x[kYp])});
  return std::max(bp / config().rho_n, std::abs(x[kPhi]));
}

SampledDecision PositionController::Update(double t, const ConstVecRef& x, NoiseSource& noise,
                                          ControllerMemory& memory, VecRef u,
                                          std::vector<Event>& events) const {
  return UpdateAs<PositionController>(t, x, noise, memory, u, events);
}

SpecializedRun PositionController::specialized_run(const Plant& plant) const {
  return SpecializedRunAs<PositionController>(plant);
}

}  // namespace rollout::core::ball_plate
