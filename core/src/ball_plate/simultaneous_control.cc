// Simultaneous control with a virtual centre (ball-plate.md section 6).
#include "rollout/core/ball_plate/simultaneous_control.h"

#include <algorithm>
#include <cmath>

#include "rollout/core/ball_plate/plant.h"
#include "rollout/core/ball_plate/time_state_run.h"
#include "rollout/core/ball_plate/time_state_update.h"
#include "rollout/core/elementary/sincos.h"

namespace rollout::core::ball_plate {

Eigen::Vector2d RotationStepMinusIdentity(double d) {
  // |d| <= 1/32 (every preset: d = (L / Th) Ts = 2e-3 rad): the Taylor series to d^9 and d^10,
  // whose first omitted terms are below 2^-60 of the sums; beyond that the library's sincos.
  if (std::abs(d) > 0.03125) return {std::cos(d) - 1.0, std::sin(d)};
  const double z = d * d;
  const double cos_minus_1 =
      -z * (0.5 - z * (1.0 / 24 - z * (1.0 / 720 - z * (1.0 / 40320 - z * (1.0 / 3628800)))));
  const double sin =
      d * (1.0 - z * (1.0 / 6 - z * (1.0 / 120 - z * (1.0 / 5040 - z * (1.0 / 362880)))));
  return {cos_minus_1, sin};
}

Result<std::shared_ptr<const SimultaneousController>> SimultaneousController::Create(
    const TimeStateConfig& config, double l, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
    double alpha) {
  Result<TimeStateGains> gains =
      DesignTimeStateGains(SimultaneousLinearization(config.rho_n, l), Q, R, alpha);
  if (!gains.ok()) return gains.status();
  return std::shared_ptr<const SimultaneousController>(
      std::make_shared<SimultaneousController>(config, l, *gains));
}

SimultaneousController::SimultaneousController(const TimeStateConfig& config, double l,
                                               const TimeStateGains& gains)
    : TimeStateController(config, gains), l_(l) {}

void SimultaneousController::FormStateControl(const ControllerFrameCoordinates& q,
                                              StateControlValues& s) const {
  const double tau = q.phi;
  SinCos(q.phi, s.sin_phi, s.cos_phi);
  // c_c = p_c + Rot(phi) (-l, 0).
  const double cx = q.xp - l_ * s.cos_phi;
  const double cy = q.yp - l_ * s.sin_phi;
  s.tau = tau;
  s.xi[0] = q.xb;
  s.xi[1] = q.yb - l_ * tau;
  s.xi[2] = cx + l_;
  s.xi[3] = cy - l_ * tau;
  s.xi[4] = q.u;
  s.xi[5] = q.psi;
  s.eta = q.yb + config().rho_n * q.v;
}

SupervisorErrors SimultaneousController::CalcErrors(const XiVector& xi, double eta) const {
  const double rho = config().rho_n;
  const double positions = xi.head<4>().cwiseAbs().maxCoeff() / rho;
  return {std::max({positions, std::abs(xi[4]), std::abs(xi[5])}), std::abs(eta) / rho};
}

Chart SimultaneousController::EstimateContactPoint(const XiVector& xi, double eta) const {
  return {xi[4], (eta - xi[1]) / config().rho_n, xi[5]};
}

void SimultaneousController::CalcPhysicalInputs(const ControllerFrameCoordinates& /*q*/,
                                                const StateControlValues& s, double u0,
                                                const MuVector& mu,
                                                const Eigen::Matrix2d& rot_minus_A,
                                                VecRef u) const {
  // Section 6.3: c_c_dot = u0 ((0, l) + mu); the plate centre compensates the exact chord of the
  // offset's rotation over one period, [Rot(phi + u0 Ts) - Rot(phi)] (-l, 0) / Ts.
  const double Ts = config().Ts;
  const Eigen::Vector2d c_dot(u0 * mu[0], u0 * (l_ + mu[1]));
  // Rot(phi + d) - Rot(phi) = Rot(phi) [Rot(d) - I] with d = u0 Ts, the angle of one period: the
  // chord from cos d - 1 and sin d (no cancellation between two nearly equal cosines), cos phi and
  // sin phi from FormStateControl (the same q).
  const Eigen::Vector2d step = RotationStepMinusIdentity(u0 * Ts);  // (cos d - 1, sin d)
  const Eigen::Vector2d chord(-l_ * (s.cos_phi * step.x() - s.sin_phi * step.y()),
                              -l_ * (s.sin_phi * step.x() + s.cos_phi * step.y()));
  const Eigen::Vector2d p_c_dot = c_dot - chord / Ts;
  const Eigen::Vector2d p_dot = rot_minus_A * p_c_dot;
  u[kXpDot] = p_dot.x();
  u[kYpDot] = p_dot.y();
  u[kPhiDot] = u0;
}

Eigen::Vector2d SimultaneousController::VirtualCentre(const ConstVecRef& x, double A) const {
  const Eigen::Vector2d d = Rot(x[kPhi] - A) * Eigen::Vector2d(-l_, 0.0);
  return PlateOf(x) + d;
}

double SimultaneousController::PhysicalError(const ConstVecRef& x) const {
  const double bp = std::max({std::abs(x[kXb]), std::abs(x[kYb]), std::abs(x[kXp]),
                              std::abs(x[kYp])});
  return std::max({bp / config().rho_n, std::abs(x[kPhi]), AttitudeError(AttitudeOf(x))});
}

std::vector<ChannelInfo> SimultaneousController::extra_channels() const {
  return {{"cx", "m", "virtual centre x (ground frame)"},
          {"cy", "m", "virtual centre y (ground frame)"}};
}

void SimultaneousController::CalcExtraOutputs(const ConstVecRef& x, const TimeStateMemory& m,
                                              VecRef out) const {
  const Eigen::Vector2d c = VirtualCentre(x, m.A);
  out[0] = c.x();
  out[1] = c.y();
}

SampledDecision SimultaneousController::Update(double t, const ConstVecRef& x, NoiseSource& noise,
                                              ControllerMemory& memory, VecRef u,
                                              std::vector<Event>& events) const {
  return UpdateAs<SimultaneousController>(t, x, noise, memory, u, events);
}

SpecializedRun SimultaneousController::specialized_run(const Plant& plant) const {
  return SpecializedRunAs<SimultaneousController>(plant);
}

}  // namespace rollout::core::ball_plate
