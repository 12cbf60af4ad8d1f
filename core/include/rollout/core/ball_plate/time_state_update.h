#pragma once
// The body of TimeStateController::Update (time_state_controller.h) as a template on the
// concrete controller, so that each final controller's source instantiates it with its own
// hooks inlined (see UpdateAs). Included only by the controllers' sources.
#include <cassert>
#include <vector>

#include "rollout/core/ball_plate/time_state_controller.h"
#include "rollout/core/measurement.h"

namespace rollout::core::ball_plate {

// mu = -K xi as plain sums over xi's 3 to 6 entries, each row in order from xi_0: Eigen's
// product of these run-time sized (fixed-capacity) operands goes through its general
// matrix-vector kernel, whose set-up costs more than the 3 to 12 products. With the sizes known
// at compile time (kMu, kXi > 0, a concrete controller's) the sums are unrolled and read xi's
// entries one by one, as FormStateControl stored them (a packed load of two entries just stored
// one by one would wait for the stores to retire instead of forwarding them).
template <int kMu, int kXi>
inline void StateFeedback(const GainMatrix& K, const XiVector& xi, MuVector& mu) {
  if constexpr (kMu > 0 && kXi > 0) {
    assert(K.rows() == kMu && K.cols() == kXi);
    mu.resize(kMu);
    for (int i = 0; i < kMu; ++i) {
      double sum = K(i, 0) * xi[0];
      for (int j = 1; j < kXi; ++j) sum += K(i, j) * xi[j];
      mu[i] = -sum;
    }
  } else {
    const Eigen::Index n = K.cols();
    mu.resize(K.rows());
    if (K.rows() == 2) {
      double s0 = K(0, 0) * xi[0], s1 = K(1, 0) * xi[0];
      for (Eigen::Index j = 1; j < n; ++j) {
        s0 += K(0, j) * xi[j];
        s1 += K(1, j) * xi[j];
      }
      mu[0] = -s0;
      mu[1] = -s1;
      return;
    }
    // A law has at least one input: row 0 always written (so mu is seen to be set).
    assert(K.rows() >= 1);
    for (Eigen::Index i = 0; i == 0 || i < K.rows(); ++i) {
      double sum = K(i, 0) * xi[0];
      for (Eigen::Index j = 1; j < n; ++j) sum += K(i, j) * xi[j];
      mu[i] = -sum;
    }
  }
}

// Flattened: the chart's two Atan2 (elementary/atan2.h) and the hooks are inlined whatever the
// inliner's budget in the including source (left to it, the controllers' sources called Atan2
// out of line), so the chain from the state to xi and the errors stays in registers.
template <class Derived>
[[gnu::flatten]] inline ControllerFrameCoordinates TimeStateController::MeasureAs(
    const ConstVecRef& x, NoiseSource& noise, TimeStateMemory& m) const {
  const Derived& self = static_cast<const Derived&>(*this);
  const bool chart = self.uses_attitude();
  const ControllerFrameCoordinates truth =
      ToControllerFrameInline(x, m.cos_A, m.sin_A, m.v_c_ref, chart);
  if (chart) m.v_c_ref = truth.v;
  // Section 9: independent zero-mean Gaussian noise on each of the 8 coordinates, in this order.
  const double s = config_.noise_std;
  ControllerFrameCoordinates& q = m.measured;
  q.xb = truth.xb + noise.Gaussian(s);
  q.yb = truth.yb + noise.Gaussian(s);
  q.xp = truth.xp + noise.Gaussian(s);
  q.yp = truth.yp + noise.Gaussian(s);
  q.phi = truth.phi + noise.Gaussian(s);
  q.u = truth.u + noise.Gaussian(s);
  q.v = truth.v + noise.Gaussian(s);
  q.psi = truth.psi + noise.Gaussian(s);
  self.FormStateControl(q, m.values);
  m.errors = self.CalcErrors(m.values.xi, m.values.eta);
  return truth;
}

template <class Derived>
inline SampledDecision TimeStateController::UpdateAs(double t, const ConstVecRef& x,
                                                    NoiseSource& noise, ControllerMemory& memory,
                                                    VecRef u, std::vector<Event>& events) const {
  const Derived& self = static_cast<const Derived&>(*this);
  auto& m = static_cast<TimeStateMemory&>(memory);
  if (m.phase == Phase::kStopped) {
    u.setZero();
    return SampledDecision::kFinished;
  }

  const bool starting = m.phase == Phase::kNotStarted;
  SupervisorStep step;
  if (!starting) {
    ++m.steps_in_phase;
    m.tau_ref = m.tau_start + m.u0 * config_.Ts * static_cast<double>(m.steps_in_phase);
    if (m.steps_in_phase == steps_per_phase_) step = EndPhase(t, m, events);
  } else if (config_.change_at_start) {
    // Section 5, last paragraph: one Lemma-4 change at t = 0 makes v0 = 0.
    MeasureAs<Derived>(x, noise, m);
    step.change_angle = Lemma4Angle(m.measured.u, m.measured.v);
    step.errors = m.errors;
    step.changed = true;
  }

  if (step.changed) {
    SetCoordinateAngle(m.A + step.change_angle, m);
    m.v_c_ref = 0.0;  // v' = 0 after the change (section 7)
  }
  const ControllerFrameCoordinates truth = MeasureAs<Derived>(x, noise, m);

  if (step.stop) {
    Stop(t, step, m, u, events);
    return SampledDecision::kFinished;
  }
  if (step.changed) {
    events.push_back({t, "coordinate_change", "Lemma 4",
                      {{"angle", step.change_angle},
                       {"A", m.A},
                       {"e_c", step.errors.e_c},
                       {"e_u", step.errors.e_u},
                       {"u_after", m.measured.u},
                       {"v_after", m.measured.v},
                       {"e_u_after", m.errors.e_u}}});
  }
  if (starting) {
    // tau_ref(0) = tau of the state: the feed-forward is noise-free (section 9).
    StateControlValues s0;
    s0.xi = XiVector::Zero(xi_size());
    self.FormStateControl(truth, s0);
    StartForwardPhase(s0.tau, m);
  } else if (step.decided) {
    // Orientation control: the time scale yb_c was rotated; restart from its measured value.
    StartForwardPhase(step.changed && self.time_scale_jumps_at_change() ? m.values.tau : 0.0, m);
    events.push_back({t, "reversal", "tau = 0",
                      {{"tau_ref", m.tau_ref},
                       {"e_c", step.errors.e_c},
                       {"e_u", step.errors.e_u},
                       {"cycle", static_cast<double>(m.cycle)}}});
  }

  // mu = -Kf xi (tau increasing) or -Kb xi (tau decreasing), section 3.
  MuVector mu;
  StateFeedback<Derived::kNumMu, Derived::kNumXi>(m.phase == Phase::kForward ? Kf_ : Kb_,
                                                  m.values.xi, mu);
  self.CalcPhysicalInputs(m.measured, m.values, m.u0, mu, m.rot_minus_A, u);
  // The last T_avg of a backward phase feeds the tau = 0 estimate (section 8.2).
  if (m.phase == Phase::kBackward && steps_per_phase_ - m.steps_in_phase <= fit_window_) {
    Accumulate(m);
  }
  return SampledDecision::kContinue;
}

}  // namespace rollout::core::ball_plate
