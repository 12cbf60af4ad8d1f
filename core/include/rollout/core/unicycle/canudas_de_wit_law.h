#pragma once
// Comparison law of Canudas de Wit and Sordalen (1992), reconstructed in tbg-arm-unicycle.md
// section 5.4:
//   a_arc = r g(theta_d),  g(phi) = (phi/2) / sin(phi/2)     (arc length along the circle)
//   b1c   = g b1 - r g'(theta_d) b2                          (= grad a_arc . (cos theta, sin theta))
//   v = -k1 b1c a_arc,   w = -b2 v - k2 alpha
// so a_arc' = -k1 b1c^2 a_arc and alpha' = -k2 alpha: exponential, not finite-time. Evaluated as
// v = -k1 g (g d - 2 g' n) (d = r b1, n = r^2 b2 / 2), which needs no division by r.
// a_arc is singular on the negative x axis (theta_d -> +-2 pi); a step ending there stops the run
// with a numerical failure.
//
// The law has no TBG; `t_f` is only the comparison time at which "t_f_reached" logs the
// arrival figures (default 1 s, the TBG runs' t_f). Channels: x, y, theta, v, w, r, alpha, b1,
// a_arc, phase (always 0).
#include <memory>
#include <string>
#include <vector>

#include "rollout/core/controller.h"
#include "rollout/core/unicycle/coordinates.h"

namespace rollout::core::unicycle {

struct ArcLength {
  double g = 1.0;       // g(theta_d)
  double g_prime = 0;   // g'(theta_d)
  double a_arc = 0.0;   // r g [m]
  double b1c = 0.0;     // g b1 - r g' b2 [1]
};

// g(phi) = (phi/2)/sin(phi/2), g'(phi) = (sin(phi/2) - (phi/2) cos(phi/2)) / (2 sin^2(phi/2));
// series 1 + (phi/2)^2/6 and phi/12 for |phi/2| < 1e-4 (section 5.4).
double ArcFactor(double phi);
double ArcFactorDerivative(double phi);
ArcLength CalcArcLength(double x, double y, double theta);

class CanudasDeWitLaw final : public FeedbackLaw {
 public:
  // Preconditions: k1, k2 > 0, t_f > 0. The plant is a UnicyclePlant without a TBG.
  CanudasDeWitLaw(double k1, double k2, double t_f);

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
  // With a UnicyclePlant without TBG: the run on a fixed-size state with the law and the plant
  // inlined into one right-hand side.
  SpecializedRun specialized_run(const Plant& plant) const override;

  // The law at one state (section 5.4 reference values).
  void Law(double x, double y, double theta, double& v, double& w) const;
  // The same with ct = cos theta and st = sin theta given (the plant needs them too).
  void LawWithTrig(double x, double y, double theta, double ct, double st, double& v,
                   double& w) const;
  // The same from h = atan2(y, x), r^2 = x^2 + y^2 and the coordinates d, n, alpha.
  void LawFromCoordinates(double x, double y, double h, double r2, double d, double n,
                          double alpha, double& v, double& w) const;

 private:
  static SimStatus RunSpecialized(const SimulationModel& model, Sink& sink, RunControl* control);
  // A sample of the specialised run: CalcInput's u and CalcOutputs' channels (the same bits) from
  // one evaluation of the coordinates.
  void Sample(const ConstVecRef& x, VecRef u, VecRef out) const;
  static void WriteChannels(const ConstVecRef& x, double v, double w, const Coordinates& c,
                            VecRef out);

  // The channel list (channels() returns a copy).
  static std::vector<ChannelInfo> BuildChannels();

  double k1_, k2_, t_f_;
  std::vector<ChannelInfo> channels_;
};

}  // namespace rollout::core::unicycle
