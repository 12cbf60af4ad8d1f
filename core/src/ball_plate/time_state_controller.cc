// The common part of the TSCF controllers: phases, feed-forward time scale, regression at
// tau = 0, supervisor and coordinate changes (ball-plate.md sections 3, 7, 8, 9).
#include "rollout/core/ball_plate/time_state_controller.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "rollout/core/ball_plate/plant.h"
#include "rollout/core/ball_plate/summary.h"
#include "rollout/core/ball_plate/time_state_update.h"

namespace rollout::core::ball_plate {
namespace {

// Output columns (section 13), before the controller's extra channels.
enum Column : int {
  kOutXb = 0, kOutYb, kOutXp, kOutYp, kOutPhi, kOutU, kOutV, kOutPsi, kOutAttErr,
  kOutXpDot, kOutYpDot, kOutPhiDot, kOutTau, kOutTauRef, kOutEta, kOutEc, kOutEu,
  kOutCoordAngle, kOutPhase, kNumCommonColumns
};

long Periods(double duration, double Ts) { return std::lround(duration / Ts); }

}  // namespace

TimeStateController::TimeStateController(const TimeStateConfig& config,
                                         const TimeStateGains& gains)
    : config_(config),
      Kf_(gains.Kf),
      Kb_(gains.Kb),
      steps_per_phase_(Periods(config.Th, config.Ts)),
      fit_window_(std::min(Periods(config.T_avg, config.Ts), Periods(config.Th, config.Ts))) {
  assert(Kf_.rows() == Kb_.rows() && Kf_.cols() == Kb_.cols());
  assert(steps_per_phase_ >= 1 && fit_window_ >= 2);
}

std::vector<ChannelInfo> TimeStateController::channels() const {
  const std::string tu = tau_unit();
  std::vector<ChannelInfo> c = {
      {"xb", "m", "ball centre x (ground frame)"},
      {"yb", "m", "ball centre y (ground frame)"},
      {"xp", "m", "plate centre x (ground frame)"},
      {"yp", "m", "plate centre y (ground frame)"},
      {"phi", "rad", "plate angle"},
      {"u", "rad", "latitude of the contact point (true attitude, original chart)"},
      {"v", "rad", "west longitude of the contact point, in (-pi, pi]"},
      {"psi", "rad", "meridian angle on the ground, in (-pi, pi]"},
      {"att_err", "rad", "attitude error theta_att = angle(R R0^T)"},
      {"xp_dot", "m/s", "plate-centre velocity x (input)"},
      {"yp_dot", "m/s", "plate-centre velocity y (input)"},
      {"phi_dot", "rad/s", "plate angular velocity (input)"},
      {"tau", tu, "time scale, measured (controller frame)"},
      {"tau_ref", tu, "feed-forward time scale"},
      {"eta", "m", "neglected variable yb_c + rho_n v_c (measured, v_c unwrapped; 0 if none)"},
      {"e_c", "1", "controllable-part error, instantaneous (section 8.3)"},
      {"e_u", "1", "neglected-variable error |eta| / rho_n, instantaneous"},
      {"coord_angle", "rad", "cumulative coordinate-change angle A"},
      {"phase", "1", "+1 forward, -1 backward, 0 stopped"},
  };
  for (auto& e : extra_channels()) c.push_back(std::move(e));
  c.push_back({"e_phys", "1", "physical error (true plant, original frame, section 8)"});
  return c;
}

std::unique_ptr<ControllerMemory> TimeStateController::MakeMemory(const ConstVecRef& x0) const {
  auto m = std::make_unique<TimeStateMemory>();
  const Chart c = ChartFromR(AttitudeOf(x0));
  m->v_c_ref = c.v;  // A = 0 at the start: the controller frame is the original one
  m->values.xi = XiVector::Zero(xi_size());
  SetCoordinateAngle(0.0, *m);
  return m;
}

void TimeStateController::SetCoordinateAngle(double A, TimeStateMemory& m) {
  m.A = A;
  m.cos_A = std::cos(A);
  m.sin_A = std::sin(A);
  m.rot_minus_A = Rot(-A);
}

std::unique_ptr<Summarizer> TimeStateController::MakeSummarizer() const {
  return std::make_unique<TimeStateSummarizer>(channels());
}

Chart TimeStateController::EstimateContactPoint(const XiVector& /*xi*/, double /*eta*/) const {
  return {};
}

void TimeStateController::StartForwardPhase(double tau_start, TimeStateMemory& m) const {
  m.phase = Phase::kForward;
  m.steps_in_phase = 0;
  m.tau_start = tau_start;
  m.tau_ref = tau_start;
  m.u0 = (config_.L - tau_start) / config_.Th;
}

void TimeStateController::Accumulate(TimeStateMemory& m) const {
  const double x = m.tau_ref;
  ++m.fit_n;
  m.fit_sx += x;
  m.fit_sxx += x * x;
  const int n = xi_size();
  for (int i = 0; i < n; ++i) {
    m.fit_sy[static_cast<size_t>(i)] += m.values.xi[i];
    m.fit_sxy[static_cast<size_t>(i)] += x * m.values.xi[i];
  }
  m.fit_sy[static_cast<size_t>(n)] += m.values.eta;
  m.fit_sxy[static_cast<size_t>(n)] += x * m.values.eta;
}

StateControlValues TimeStateController::Estimate(const TimeStateMemory& m) const {
  // Value at tau_ref = 0 of the least-squares line y = c0 + c1 tau_ref (section 8.2).
  const double n = m.fit_n;
  const double det = n * m.fit_sxx - m.fit_sx * m.fit_sx;
  auto intercept = [&](size_t k) {
    return (m.fit_sxx * m.fit_sy[k] - m.fit_sx * m.fit_sxy[k]) / det;
  };
  StateControlValues e;
  e.tau = 0.0;
  e.xi = XiVector::Zero(xi_size());
  for (int i = 0; i < xi_size(); ++i) e.xi[i] = intercept(static_cast<size_t>(i));
  e.eta = has_neglected_variable() ? intercept(static_cast<size_t>(xi_size())) : 0.0;
  return e;
}

SampledDecision TimeStateController::Update(double t, const ConstVecRef& x, NoiseSource& noise,
                                            ControllerMemory& memory, VecRef u,
                                            std::vector<Event>& events) const {
  return UpdateAs<TimeStateController>(t, x, noise, memory, u, events);
}

SupervisorStep TimeStateController::EndPhase(double t, TimeStateMemory& m,
                                             std::vector<Event>& events) const {
  if (m.phase == Phase::kForward) {
    ReverseAtL(t, m, events);
    return {};
  }
  return DecideAtTauZero(m);
}

// Reversal at tau = L (section 3, Control Strategy 1): the backward phase starts, and with it
// the regression of section 8.2.
void TimeStateController::ReverseAtL(double t, TimeStateMemory& m,
                                     std::vector<Event>& events) const {
  m.phase = Phase::kBackward;
  m.steps_in_phase = 0;
  m.tau_ref = config_.L;
  m.tau_start = config_.L;
  m.u0 = -config_.L / config_.Th;
  m.fit_n = 0;
  m.fit_sx = m.fit_sxx = 0.0;
  m.fit_sy.fill(0.0);
  m.fit_sxy.fill(0.0);
  events.push_back({t, "reversal", "tau = L", {{"tau_ref", m.tau_ref}}});
}

// tau_ref = 0: the supervisor of section 8 (steps 2-5) on the estimated xi and eta.
SupervisorStep TimeStateController::DecideAtTauZero(TimeStateMemory& m) const {
  m.tau_ref = 0.0;
  ++m.cycle;
  SupervisorStep step;
  step.decided = true;
  const StateControlValues est = Estimate(m);
  step.errors = CalcErrors(est.xi, est.eta);
  if (std::max(step.errors.e_c, step.errors.e_u) < config_.eps_stop ||
      m.cycle >= config_.max_cycles) {
    step.stop = true;
  } else if (has_neglected_variable() && m.cycle - m.last_change >= config_.n_min &&
             step.errors.e_u > step.errors.e_c) {
    const Chart p = EstimateContactPoint(est.xi, est.eta);
    step.change_angle = Lemma4Angle(p.u, p.v);
    step.changed = true;
    m.last_change = m.cycle;
  }
  return step;
}

void TimeStateController::Stop(double t, const SupervisorStep& step, TimeStateMemory& m,
                               VecRef u, std::vector<Event>& events) const {
  const bool converged = std::max(step.errors.e_c, step.errors.e_u) < config_.eps_stop;
  m.phase = Phase::kStopped;
  m.u0 = 0.0;
  u.setZero();
  events.push_back({t, "stop", converged ? "converged" : "max_cycles",
                    {{"e_c", step.errors.e_c},
                     {"e_u", step.errors.e_u},
                     {"cycle", static_cast<double>(m.cycle)},
                     {"reason", converged ? kStopConverged : kStopMaxCycles}}});
}

void TimeStateController::CalcOutputs(double /*t*/, const ConstVecRef& x, const ConstVecRef& u,
                                      const ControllerMemory& memory, VecRef out) const {
  const auto& m = static_cast<const TimeStateMemory&>(memory);
  const Eigen::Matrix3d R = AttitudeOf(x);
  const Chart c = ChartFromR(R);
  out[kOutXb] = x[kXb];
  out[kOutYb] = x[kYb];
  out[kOutXp] = x[kXp];
  out[kOutYp] = x[kYp];
  out[kOutPhi] = x[kPhi];
  out[kOutU] = c.u;
  out[kOutV] = c.v;
  out[kOutPsi] = c.psi;
  out[kOutAttErr] = AttitudeError(R);
  out[kOutXpDot] = u[kXpDot];
  out[kOutYpDot] = u[kYpDot];
  out[kOutPhiDot] = u[kPhiDot];
  out[kOutTau] = m.values.tau;
  out[kOutTauRef] = m.tau_ref;
  out[kOutEta] = m.values.eta;
  out[kOutEc] = m.errors.e_c;
  out[kOutEu] = m.errors.e_u;
  out[kOutCoordAngle] = m.A;
  out[kOutPhase] = m.phase == Phase::kNotStarted ? 0.0 : static_cast<double>(m.phase);
  const Eigen::Index n_extra = out.size() - kNumCommonColumns - 1;
  if (n_extra > 0) CalcExtraOutputs(x, m, out.segment(kNumCommonColumns, n_extra));
  out[out.size() - 1] = PhysicalError(x);
}

}  // namespace rollout::core::ball_plate
