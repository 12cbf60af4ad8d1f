#include "rollout/core/unicycle/canudas_de_wit_law.h"

#include <cmath>
#include <numbers>

#include "rollout/core/continuous_run.h"
#include "rollout/core/format.h"
#include "rollout/core/elementary/atan2.h"
#include "rollout/core/unicycle/coordinates.h"
#include "rollout/core/unicycle/plant.h"
#include "rollout/core/elementary/sincos.h"
#include "rollout/core/unicycle/summarizer.h"

namespace rollout::core::unicycle {
namespace {

struct CanudasMemory final : ControllerMemory {
  bool t_f_reached = false;
};

constexpr double kSeriesBelow = 1e-4;  // |phi/2| below which the series are used (section 5.4)
// |theta_d| beyond which a step is a numerical failure: within 1e-6 rad of the negative x axis.
constexpr double kAxisMargin = 1e-6;

}  // namespace

double ArcFactor(double phi) {
  const double h = 0.5 * phi;
  if (std::abs(h) < kSeriesBelow) return 1.0 + h * h / 6.0;
  double s = 0.0, c = 0.0;
  SinCos(h, s, c);
  return h / s;
}

double ArcFactorDerivative(double phi) {
  const double h = 0.5 * phi;
  if (std::abs(h) < kSeriesBelow) return phi / 12.0;
  double s = 0.0, c = 0.0;
  SinCos(h, s, c);
  return 0.5 * (s - h * c) / (s * s);
}

ArcLength CalcArcLength(double x, double y, double theta) {
  const Coordinates c = CalcCoordinates(x, y, theta);
  ArcLength a;
  a.g = ArcFactor(c.theta_d);
  a.g_prime = ArcFactorDerivative(c.theta_d);
  a.a_arc = c.r * a.g;
  a.b1c = a.g * c.b1 - c.r * a.g_prime * c.b2;
  return a;
}

CanudasDeWitLaw::CanudasDeWitLaw(double k1, double k2, double t_f)
    : k1_(k1), k2_(k2), t_f_(t_f), channels_(BuildChannels()) {
  assert(k1 > 0.0 && k2 > 0.0 && t_f > 0.0);
}

void CanudasDeWitLaw::Law(double x, double y, double theta, double& v, double& w) const {
  double ct = 0.0, st = 0.0;
  SinCos(theta, st, ct);
  LawWithTrig(x, y, theta, ct, st, v, w);
}

// Flattened so that Atan2's body is always inlined here (the compiler's choice changed with
// unrelated edits of this file: +2 % instructions per run when it kept the call).
[[gnu::flatten]] void CanudasDeWitLaw::LawWithTrig(double x, double y, double theta, double ct,
                                                   double st, double& v, double& w) const {
  // CalcCoordinates' d, n and alpha (the same operations), and g = h / sin h,
  // g' = (sin h - h cos h) / (2 sin^2 h) of ArcFactor(Derivative) at h = theta_d / 2 =
  // atan2(y, x), where sin h = y / r and cos h = x / r need no trigonometric call (the series
  // below 1e-4 as there).
  const double d = x * ct + y * st;
  const double n = y * ct - x * st;
  const double h = Atan2(y, x);
  const double alpha = WrapAngle(theta - 2.0 * h);
  const double r2 = x * x + y * y;
  LawFromCoordinates(x, y, h, r2, d, n, alpha, v, w);
}

void CanudasDeWitLaw::LawFromCoordinates(double x, double y, double h, double r2, double d,
                                         double n, double alpha, double& v, double& w) const {
  double g = 0.0, gp = 0.0;
  if (std::abs(h) < kSeriesBelow) {
    g = 1.0 + h * h / 6.0;
    gp = h / 6.0;
  } else {
    // The quotients need only the pose: they run beside Atan2, so h reaches g and g' through
    // multiplications only.
    const double r = std::sqrt(r2);
    const double sh = y / r, ch = x / r, inv_sh = r / y;
    g = h * inv_sh;
    gp = 0.5 * (sh - h * ch) * (inv_sh * inv_sh);
  }
  // v = -k1 b1c a_arc = -k1 (g d - 2 g' n) / r * r g;  b2 v = (2 n / r^2) v, the quotient again
  // beside the chain.
  v = -k1_ * g * (g * d - 2.0 * gp * n);
  const double b2 = r2 > 0.0 ? 2.0 * n / r2 : 0.0;
  w = -(b2 * v) - k2_ * alpha;
}

SpecializedRun CanudasDeWitLaw::specialized_run(const Plant& plant) const {
  const auto* unicycle = dynamic_cast<const UnicyclePlant*>(&plant);
  if (unicycle == nullptr || unicycle->tbg()) return nullptr;
  return &CanudasDeWitLaw::RunSpecialized;
}

SimStatus CanudasDeWitLaw::RunSpecialized(const SimulationModel& model, Sink& sink,
                                          RunControl* control) {
  const auto& law = static_cast<const CanudasDeWitLaw&>(*model.law);
  using State = std::array<double, 3>;
  // CalcInput and UnicyclePlant::CalcDerivatives without a TBG.
  auto closed_loop = [&](const State& s, State& ds, double /*t*/, const ControllerMemory&) {
    double v = 0.0, omega = 0.0;
    // One cos and sin of theta for the law and the plant (the same values as their own calls).
    double ct = 0.0, st = 0.0;
    SinCos(s[UnicyclePlant::kTheta], st, ct);
    law.LawWithTrig(s[UnicyclePlant::kX], s[UnicyclePlant::kY], s[UnicyclePlant::kTheta], ct, st,
                    v, omega);
    ds[UnicyclePlant::kX] = v * ct;
    ds[UnicyclePlant::kY] = v * st;
    ds[UnicyclePlant::kTheta] = omega;
  };
  auto sample = [&law](double /*t*/, const ConstVecRef& x, const ControllerMemory& /*memory*/,
                       VecRef u, VecRef channels) { law.Sample(x, u, channels); };
  return detail::SimulateContinuousWith<State>(model, sink, control, closed_loop, sample);
}

// A run asks for the list three times (the layout, the output row, the summarizer): a copy of
// the list built with the law costs about half of building it from the literals again.
std::vector<ChannelInfo> CanudasDeWitLaw::channels() const { return channels_; }

std::vector<ChannelInfo> CanudasDeWitLaw::BuildChannels() {
  // Built in place with the final size reserved.
  std::vector<ChannelInfo> channels;
  channels.reserve(kPoseAndInputCount + 2);
  AppendPoseAndInputChannels(channels);
  channels.push_back({"a_arc", "m", "arc length to the target along the circle (section 5.4)"});
  channels.push_back({"phase", "1", "always 0 (no terminal hold)"});
  return channels;
}

std::unique_ptr<ControllerMemory> CanudasDeWitLaw::MakeMemory(const ConstVecRef& /*x0*/) const {
  return std::make_unique<CanudasMemory>();
}

void CanudasDeWitLaw::CalcInput(double /*t*/, const ConstVecRef& x,
                                const ControllerMemory& /*memory*/, VecRef u) const {
  Law(x[UnicyclePlant::kX], x[UnicyclePlant::kY], x[UnicyclePlant::kTheta], u[0], u[1]);
}

void CanudasDeWitLaw::CalcOutputs(double /*t*/, const ConstVecRef& x, const ConstVecRef& u,
                                  const ControllerMemory& /*memory*/, VecRef out) const {
  const Coordinates c = CalcCoordinates(x[UnicyclePlant::kX], x[UnicyclePlant::kY], x[UnicyclePlant::kTheta]);
  WriteChannels(x, u[0], u[1], c, out);
}

void CanudasDeWitLaw::Sample(const ConstVecRef& x, VecRef u, VecRef out) const {
  // CalcInput then CalcOutputs from one set of coordinates: the law's d, n and alpha are
  // CalcCoordinates' (the same operations as LawWithTrig's), h = theta_d / 2 exactly (halving
  // 2 Atan2(y, x) gives it back), r^2 the same sum.
  const double px = x[UnicyclePlant::kX], py = x[UnicyclePlant::kY];
  const Coordinates c = CalcCoordinates(px, py, x[UnicyclePlant::kTheta]);
  double v = 0.0, w = 0.0;
  LawFromCoordinates(px, py, 0.5 * c.theta_d, px * px + py * py, c.d, c.n, c.alpha, v, w);
  u[0] = v;
  u[1] = w;
  WriteChannels(x, v, w, c, out);
}

void CanudasDeWitLaw::WriteChannels(const ConstVecRef& x, double v, double w,
                                    const Coordinates& c, VecRef out) {
  WritePoseAndInputs(x[UnicyclePlant::kX], x[UnicyclePlant::kY], x[UnicyclePlant::kTheta], v, w,
                     c, &out[0]);
  out[kPoseAndInputCount] = c.r * ArcFactor(c.theta_d);  // a_arc
  out[kPoseAndInputCount + 1] = 0.0;                     // phase
}

std::unique_ptr<Summarizer> CanudasDeWitLaw::MakeSummarizer() const {
  return std::make_unique<UnicycleSummarizer>(channels());
}

double CanudasDeWitLaw::SwitchingFunction(double t, const ConstVecRef& /*x*/,
                                          const ControllerMemory& memory) const {
  return static_cast<const CanudasMemory&>(memory).t_f_reached ? 1.0 : t_f_ - t;
}

void CanudasDeWitLaw::OnSwitch(double t, const ConstVecRef& x, ControllerMemory& memory,
                               std::vector<Event>& events) const {
  static_cast<CanudasMemory&>(memory).t_f_reached = true;
  const Coordinates c = CalcCoordinates(x[UnicyclePlant::kX], x[UnicyclePlant::kY], x[UnicyclePlant::kTheta]);
  events.push_back({t, "t_f_reached", "comparison time",
                    {{"x", x[UnicyclePlant::kX]},
                     {"y", x[UnicyclePlant::kY]},
                     {"theta", x[UnicyclePlant::kTheta]},
                     {"r", c.r},
                     {"heading_error", std::abs(WrapAngle(x[UnicyclePlant::kTheta]))},
                     {"a_arc", c.r * ArcFactor(c.theta_d)}}});
}

std::string CanudasDeWitLaw::AfterStep(double /*t_prev*/, double t, const ConstVecRef& x,
                                       ControllerMemory& /*memory*/,
                                       std::vector<Event>& /*events*/) const {
  // CalcCoordinates' r and theta_d (the same operations; the check needs no heading).
  const double px = x[UnicyclePlant::kX], py = x[UnicyclePlant::kY];
  const double r = std::sqrt(px * px + py * py);
  const double theta_d = 2.0 * Atan2(py, px);
  if (r > 0.0 && std::abs(theta_d) > 2.0 * std::numbers::pi - kAxisMargin) {
    return "a_arc is singular on the negative x axis (theta_d = " + FormatNumber(theta_d) +
           " at t = " + FormatNumber(t) + " s, section 5.4)";
  }
  return {};
}

}  // namespace rollout::core::unicycle
