#pragma once
// The time-state control form controllers of Date et al. 2004 (ball-plate.md sections 3-9): the
// common part of position, orientation and simultaneous control as one SampledController.
//
// Every period Ts (zero-order hold) Update receives the TRUE plant state and
//   measures -> maps it to the controller frame of cumulative angle A (section 7) and adds the
//   measurement noise (section 9) -> forms tau, xi, eta -> mu = -Kf xi or -Kb xi by phase ->
//   physical inputs; inside the last T_avg of a backward phase it accumulates the regression of
//   (xi, eta) on tau_ref; at a phase end it reverses the time scale or, at tau_ref = 0, runs the
//   supervisor of section 8 (stop, Lemma-4 coordinate change, next cycle).
// Everything that changes lives in TimeStateMemory (preallocated; Update does not allocate except
// for the events it appends at phase ends).
//
// Concrete controllers (position_control.h, orientation_control.h, simultaneous_control.h) supply
// the coordinates of the state-control part, the error measures and the physical inputs.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "rollout/core/ball_plate/chart.h"
#include "rollout/core/ball_plate/coordinate_change.h"
#include "rollout/core/ball_plate/time_state_form.h"
#include "rollout/core/controller.h"

namespace rollout::core::ball_plate {

inline constexpr int kMaxXi = 6;  // largest state-control part (simultaneous control)
inline constexpr int kMaxMu = 2;
using XiVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxXi, 1>;
using MuVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxMu, 1>;
using GainMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxMu, kMaxXi>;

// Settings common to the three controllers (sections 3, 8, 9). Validated by the scenario factory.
struct TimeStateConfig {
  double Ts = 1e-3;        // control period [s]
  double Th = 5.0;         // duration of each forward and backward phase [s], a multiple of Ts
  double L = 5.0;          // time-scale amplitude [unit of tau: rad or m]
  double rho_n = 0.05;     // the controller's nominal ball radius [m]
  double T_avg = 0.2;      // regression window at the end of a backward phase [s], >= 2 Ts
  double eps_stop = 1e-3;  // stop when max(e_c, e_u) < eps_stop at tau = 0
  int max_cycles = 30;     // ... or after this many cycles
  int n_min = 2;           // cycles between two coordinate changes (at least)
  double noise_std = 0.0;  // std of the Gaussian noise on the 8 controller-frame coordinates
  bool change_at_start = false;  // one Lemma-4 change at t = 0 (orientation control, v0 != 0)
};

// What the supervisor decides on (section 8.3).
struct SupervisorErrors {
  double e_c = 0.0;  // controllable part
  double e_u = 0.0;  // neglected variable
};

// The state-control coordinates formed from one measurement.
struct StateControlValues {
  double tau = 0.0;  // time scale (measured)
  XiVector xi;       // controllable part
  double eta = 0.0;  // neglected variable (0 if none)
  // cos and sin of the measured plate angle phi where FormStateControl reads them (simultaneous
  // control, section 6.3), so that CalcPhysicalInputs of the same period reuses them.
  double cos_phi = 1.0, sin_phi = 0.0;
};

// Phase codes, also the value of the "phase" channel.
enum class Phase : int { kStopped = 0, kForward = 1, kBackward = -1, kNotStarted = 2 };

// Stop reason codes ("stop" event, summary "stop_reason").
inline constexpr double kStopConverged = 1.0;
inline constexpr double kStopMaxCycles = 2.0;

struct TimeStateMemory final : ControllerMemory {
  Phase phase = Phase::kNotStarted;
  long steps_in_phase = 0;    // periods completed in the current phase
  double tau_start = 0.0;     // tau_ref at the start of the phase
  double tau_ref = 0.0;       // feed-forward time scale at this instant
  double u0 = 0.0;            // time-control input d(tau)/dt of the phase
  double A = 0.0;             // cumulative coordinate-change angle [rad]
  // cos A, sin A and Rot(-A), used every period and recomputed only when A changes.
  double cos_A = 1.0, sin_A = 0.0;
  Eigen::Matrix2d rot_minus_A = Eigen::Matrix2d::Identity();
  int cycle = 0;              // completed cycles
  int last_change = 0;        // cycle of the last coordinate change
  // Least-squares line through (tau_ref, value) for xi_0..xi_{n-1} and eta (section 8.2).
  int fit_n = 0;
  double fit_sx = 0.0, fit_sxx = 0.0;
  std::array<double, kMaxXi + 1> fit_sy{}, fit_sxy{};
  // The latest measurement and what was formed from it (logged by CalcOutputs).
  ControllerFrameCoordinates measured;
  StateControlValues values;
  SupervisorErrors errors;    // instantaneous e_c, e_u of `values`
  // Branch reference for unwrapping the controller-frame v by continuity (noise-free): along the
  // nominal motion v_c follows the time scale (v = -yb_c / rho) beyond +-pi.
  double v_c_ref = 0.0;
};

// What the supervisor did at one control instant (section 8).
struct SupervisorStep {
  bool decided = false;       // a tau = 0 decision was taken
  bool stop = false;          // ... and it stops the run
  bool changed = false;       // a Lemma 4 coordinate change by change_angle (section 7)
  double change_angle = 0.0;
  SupervisorErrors errors;    // the errors the decision was taken on
};

class TimeStateController : public SampledController {
 public:
  const TimeStateConfig& config() const { return config_; }
  const GainMatrix& Kf() const { return Kf_; }
  const GainMatrix& Kb() const { return Kb_; }

  double period() const override { return config_.Ts; }
  // Section 13: xb, yb, xp, yp, phi, u, v, psi, att_err, xp_dot, yp_dot, phi_dot, tau, tau_ref,
  // eta, e_c, e_u, coord_angle, phase, [extra channels], e_phys.
  std::vector<ChannelInfo> channels() const override;
  std::unique_ptr<ControllerMemory> MakeMemory(const ConstVecRef& x0) const override;
  void CalcOutputs(double t, const ConstVecRef& x, const ConstVecRef& u,
                   const ControllerMemory& memory, VecRef out) const override;
  std::unique_ptr<Summarizer> MakeSummarizer() const override;
  SampledDecision Update(double t, const ConstVecRef& x, NoiseSource& noise,
                         ControllerMemory& memory, VecRef u,
                         std::vector<Event>& events) const override;

  // e_phys of section 8 for the true plant state in the original frame.
  virtual double PhysicalError(const ConstVecRef& x) const = 0;

 protected:
  TimeStateController(const TimeStateConfig& config, const TimeStateGains& gains);

  int xi_size() const { return static_cast<int>(Kf_.cols()); }
  // Update's body with the per-period hooks (FormStateControl, CalcErrors, CalcPhysicalInputs,
  // uses_attitude) called on Derived: a final controller instantiates it in its own source, so
  // the hooks are direct calls the compiler inlines and xi, mu and the inputs stay in registers
  // on the period's dependency chain. Derived = TimeStateController is the generic (virtual)
  // instance. Defined in time_state_update.h.
  // Sizes of mu and xi where known at compile time (a concrete controller's); -1: run time.
  static constexpr int kNumMu = -1, kNumXi = -1;
  template <class Derived>
  SampledDecision UpdateAs(double t, const ConstVecRef& x, NoiseSource& noise,
                           ControllerMemory& memory, VecRef u, std::vector<Event>& events) const;
  // The run specialised on Derived and BallPlatePlant (sampled_run.h: a fixed-size state and
  // input, UpdateAs<Derived> and the plant's RK4 steps called directly), for a final
  // controller's specialized_run; nullptr unless `plant` is a BallPlatePlant. Defined in
  // time_state_run.h.
  template <class Derived>
  static SpecializedRun SpecializedRunAs(const Plant& plant);

  // Whether a neglected variable eta exists (orientation, simultaneous: Control Strategy 2).
  virtual bool has_neglected_variable() const = 0;
  // tau, xi, eta from measured controller-frame coordinates (s.xi is already sized).
  virtual void FormStateControl(const ControllerFrameCoordinates& q,
                                StateControlValues& s) const = 0;
  // Section 8.3 from (estimated or instantaneous) xi and eta.
  virtual SupervisorErrors CalcErrors(const XiVector& xi, double eta) const = 0;
  // Contact point (u, v) in the current chart estimated at tau = 0 (section 7, last paragraph).
  virtual Chart EstimateContactPoint(const XiVector& xi, double eta) const;
  // Physical inputs (xp_dot, yp_dot, phi_dot) in the ground frame; rot_minus_A = Rot(-A). s is
  // FormStateControl's result for the same q.
  virtual void CalcPhysicalInputs(const ControllerFrameCoordinates& q,
                                  const StateControlValues& s, double u0,
                                  const MuVector& mu, const Eigen::Matrix2d& rot_minus_A,
                                  VecRef u) const = 0;
  // Whether the state-control part reads the chart (u, v, psi) of the measurement. Position
  // control does not: its measurement skips the chart's asin and two atan2 (the noise draws stay
  // the same, in the same order).
  virtual bool uses_attitude() const { return true; }
  // Whether tau jumps at a coordinate change (orientation control: tau = yb_c is rotated).
  virtual bool time_scale_jumps_at_change() const { return false; }
  // Unit of tau ("rad" for tau = phi, "m" for tau = yb_c).
  virtual const char* tau_unit() const { return "rad"; }
  // Channels between "phase" and "e_phys" (simultaneous control: cx, cy) and their values.
  virtual std::vector<ChannelInfo> extra_channels() const { return {}; }
  virtual void CalcExtraOutputs(const ConstVecRef& /*x*/, const TimeStateMemory& /*m*/,
                                VecRef /*out*/) const {}

 private:
  // Fills m.measured (noisy) and m.values; returns the noise-free coordinates.
  template <class Derived>
  ControllerFrameCoordinates MeasureAs(const ConstVecRef& x, NoiseSource& noise,
                                       TimeStateMemory& m) const;
  template <class Derived>
  static SimStatus RunAs(const SimulationModel& model, Sink& sink, RunControl* control);
  void StartForwardPhase(double tau_start, TimeStateMemory& m) const;
  // The end of a phase (section 3): the reversal at tau = L, or the decisions at tau = 0.
  SupervisorStep EndPhase(double t, TimeStateMemory& m, std::vector<Event>& events) const;
  void ReverseAtL(double t, TimeStateMemory& m, std::vector<Event>& events) const;
  SupervisorStep DecideAtTauZero(TimeStateMemory& m) const;
  // The run's end: inputs 0 and the "stop" event.
  void Stop(double t, const SupervisorStep& step, TimeStateMemory& m, VecRef u,
            std::vector<Event>& events) const;
  static void SetCoordinateAngle(double A, TimeStateMemory& m);
  void Accumulate(TimeStateMemory& m) const;
  StateControlValues Estimate(const TimeStateMemory& m) const;

  TimeStateConfig config_;
  GainMatrix Kf_, Kb_;
  long steps_per_phase_;  // Th / Ts
  long fit_window_;       // samples in the regression window
};

}  // namespace rollout::core::ball_plate
