// Orientation control (ball-plate.md section 5).
#include "rollout/core/ball_plate/orientation_control.h"

#include <algorithm>
#include <cmath>

#include "rollout/core/ball_plate/plant.h"
#include "rollout/core/ball_plate/time_state_run.h"
#include "rollout/core/ball_plate/time_state_update.h"

namespace rollout::core::ball_plate {

Result<std::shared_ptr<const OrientationController>> OrientationController::Create(
    const TimeStateConfig& config, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
    double alpha) {
  Result<TimeStateGains> gains =
      DesignTimeStateGains(OrientationLinearization(config.rho_n), Q, R, alpha);
  if (!gains.ok()) return gains.status();
  return std::shared_ptr<const OrientationController>(
      std::make_shared<OrientationController>(config, *gains));
}

OrientationController::OrientationController(const TimeStateConfig& config,
                                             const TimeStateGains& gains)
    : TimeStateController(config, gains) {}

void OrientationController::FormStateControl(const ControllerFrameCoordinates& q,
                                             StateControlValues& s) const {
  s.tau = q.yb;
  s.xi[0] = q.u;
  s.xi[1] = q.psi;
  s.xi[2] = q.xb;
  s.eta = q.yb + config().rho_n * q.v;
}

SupervisorErrors OrientationController::CalcErrors(const XiVector& xi, double eta) const {
  const double rho = config().rho_n;
  return {std::max({std::abs(xi[0]), std::abs(xi[1]), std::abs(xi[2]) / rho}),
          std::abs(eta) / rho};
}

Chart OrientationController::EstimateContactPoint(const XiVector& xi, double eta) const {
  return {xi[0], eta / config().rho_n, xi[1]};
}

void OrientationController::CalcPhysicalInputs(const ControllerFrameCoordinates& /*q*/,
                                               const StateControlValues& /*s*/, double u0,
                                               const MuVector& mu,
                                               const Eigen::Matrix2d& rot_minus_A,
                                               VecRef u) const {
  // w_c = (u0 mu, u0), w = Rot(-A) w_c, p_dot = 2 w, phi_dot = 0.
  const Eigen::Vector2d w = rot_minus_A * Eigen::Vector2d(u0 * mu[0], u0);
  u[kXpDot] = 2.0 * w.x();
  u[kYpDot] = 2.0 * w.y();
  u[kPhiDot] = 0.0;
}

double OrientationController::PhysicalError(const ConstVecRef& x) const {
  const double b = std::max(std::abs(x[kXb]), std::abs(x[kYb]));
  return std::max(b / config().rho_n, AttitudeError(AttitudeOf(x)));
}

SampledDecision OrientationController::Update(double t, const ConstVecRef& x, NoiseSource& noise,
                                             ControllerMemory& memory, VecRef u,
                                             std::vector<Event>& events) const {
  return UpdateAs<OrientationController>(t, x, noise, memory, u, events);
}

SpecializedRun OrientationController::specialized_run(const Plant& plant) const {
  return SpecializedRunAs<OrientationController>(plant);
}

}  // namespace rollout::core::ball_plate
