#pragma once
// The TBG law for the unicycle, eq. (72) (tbg-arm-unicycle.md section 5.2):
//   v = -(a/2) r / b1,   w = -b2 v - (a/2) alpha,   a = -p xi'/xi (eq. 12),
// so that r' = -(a/2) r and alpha' = -(a/2) alpha: r = r0 (xi/xi0)^(p/2), alpha likewise.
// Evaluated as v = -(a/2) r^2 / d and w = a n / d - (a/2) alpha (d = r b1, n = r^2 b2 / 2), which
// is the same law without dividing by r (b2 ~ 1/r as r -> 0 while b2 v stays finite).
//
// Phases (section 2.5): the law runs while xi > xi_sw, then the terminal hold v = w = 0 for good
// (event "terminal_hold", located exactly as a switching surface on the plant's clock w). The time
// t_f is a second switching surface, so "t_f_reached" is logged at t_f itself (not at the end of
// the step that crosses it) with the arrival error and heading error as values. A step ending
// with |b1| < 1e-12 stops the run with a numerical failure.
//
// Channels: xi, xi_dot, a, s, x, y, theta, v, w, r, alpha, b1, phase. In the hold the TBG no
// longer drives anything and the channels show it stopped: xi and s keep their values at the
// switch, xi_dot = a = 0 (so s' = a still holds), phase = 1.
#include <memory>
#include <string>
#include <vector>

#include "rollout/core/controller.h"
#include "rollout/core/time_base_generator.h"
#include "rollout/core/unicycle/coordinates.h"

namespace rollout::core::unicycle {

class UnicycleTbgLaw final : public FeedbackLaw {
 public:
  // The plant must be a UnicyclePlant built with the same `tbg` (state x, y, theta, w).
  // Preconditions: p > 0, 0 < xi_sw < xi0 (the scenario validates them and names the field).
  UnicycleTbgLaw(const TimeBaseGenerator& tbg, double p, double xi_sw);

  const TimeBaseGenerator& tbg() const { return tbg_; }
  double p() const { return p_; }
  double xi_sw() const { return xi_sw_; }

  std::vector<ChannelInfo> channels() const override;
  std::unique_ptr<ControllerMemory> MakeMemory(const ConstVecRef& x0) const override;
  void CalcOutputs(double t, const ConstVecRef& x, const ConstVecRef& u,
                   const ControllerMemory& memory, VecRef out) const override;
  std::unique_ptr<Summarizer> MakeSummarizer() const override;
  void CalcInput(double t, const ConstVecRef& x, const ControllerMemory& memory,
                 VecRef u) const override;
  double SwitchingFunction(double t, const ConstVecRef& x,
                           const ControllerMemory& memory) const override;
  void OnSwitch(double t, const ConstVecRef& x, ControllerMemory& memory,
                std::vector<Event>& events) const override;
  std::string AfterStep(double t_prev, double t, const ConstVecRef& x, ControllerMemory& memory,
                        std::vector<Event>& events) const override;
  // With a UnicyclePlant of the same TBG: the run on a fixed-size state whose right-hand side
  // reads xi from the clock once for the law and the plant (the same formulas, the same bits).
  SpecializedRun specialized_run(const Plant& plant) const override;

  // Eq. (72) at one state, for a given time scale a (exposed for the tests of section 5.4).
  static void Law(double x, double y, double theta, double a, double& v, double& w);
  // The same with ct = cos theta and st = sin theta given (the plant needs them too).
  static void LawWithTrig(double x, double y, double theta, double ct, double st, double a,
                          double& v, double& w);
  // The same from r^2 = x^2 + y^2 and the coordinates d, n, alpha (coordinates.h).
  static void LawFromCoordinates(double a, double r2, double d, double n, double alpha, double& v,
                                 double& w);

 private:
  // C: the smooth clock's reader (time_base_generator.h), QuarterSmoothClock for the presets'
  // exponents.
  template <class C>
  static SimStatus RunSpecialized(const SimulationModel& model, Sink& sink, RunControl* control);
  // A sample of the specialised run: CalcInput's u and CalcOutputs' channels (the same bits) from
  // one evaluation of the coordinates and the clock, read by the run's reader C (the one
  // ReadSmoothClock and friends dispatch to for this generator).
  template <class C>
  void Sample(const C& clock, const ConstVecRef& x, const ControllerMemory& memory, VecRef u,
              VecRef out) const;
  // The channels from the inputs, the coordinates and, under the law, the clock reading, a and
  // xi' (reading nullptr in the hold: the values kept at the switch).
  void WriteChannels(const ConstVecRef& x, double v, double w, const Coordinates& c,
                     const TimeBaseGenerator::SmoothClockReading* reading, double a,
                     double xi_rate, const ControllerMemory& memory, VecRef out) const;

  // The channel list (channels() returns a copy).
  static std::vector<ChannelInfo> BuildChannels();

  TimeBaseGenerator tbg_;
  double p_;
  double xi_sw_;
  double w_sw_;  // the switching surface xi = xi_sw in the clock variable w
  std::vector<ChannelInfo> channels_;
};

}  // namespace rollout::core::unicycle
