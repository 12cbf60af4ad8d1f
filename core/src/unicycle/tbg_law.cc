#include "rollout/core/unicycle/tbg_law.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "rollout/core/continuous_run.h"
#include "rollout/core/format.h"
#include "rollout/core/elementary/atan2.h"
#include "rollout/core/unicycle/coordinates.h"
#include "rollout/core/unicycle/plant.h"
#include "rollout/core/elementary/sincos.h"
#include "rollout/core/unicycle/summarizer.h"

namespace rollout::core::unicycle {
namespace {

enum class Stage { kLaw, kHold, kAfterTf };

// The pose of the specialised run's last right-hand side under the law with its
// d = x cos theta + y sin theta and r^2 = x^2 + y^2. The stepper's last stage is evaluated at the
// accepted state (Dormand-Prince, first same as last), so AfterStep's b1 check finds them there
// (keyed on the pose's bits) instead of a second SinCos. NaN until a right-hand side stores it:
// CalcB1 of a NaN pose is 0, and so is the memo's b1 (r^2 NaN).
struct B1Memo {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  std::array<double, 3> pose = {kUnset, kUnset, kUnset};
  double d = kUnset;
  double r2 = kUnset;
};

struct TbgLawMemory final : ControllerMemory {
  Stage stage = Stage::kLaw;
  double xi_hold = 0.0;  // xi and s at the terminal hold (the channels show the TBG stopped)
  double s_hold = 0.0;
  mutable B1Memo b1_memo;  // written by the specialised right-hand side (const memory)
};

const TbgLawMemory& Mem(const ControllerMemory& m) { return static_cast<const TbgLawMemory&>(m); }
TbgLawMemory& Mem(ControllerMemory& m) { return static_cast<TbgLawMemory&>(m); }

constexpr int kClock = UnicyclePlant::kClock;

}  // namespace

UnicycleTbgLaw::UnicycleTbgLaw(const TimeBaseGenerator& tbg, double p, double xi_sw)
    : tbg_(tbg),
      p_(p),
      xi_sw_(xi_sw),
      w_sw_(tbg.SmoothClockFromXi(xi_sw)),
      channels_(BuildChannels()) {
  assert(p > 0.0 && xi_sw > 0.0 && xi_sw < tbg.xi0());
}

void UnicycleTbgLaw::Law(double x, double y, double theta, double a, double& v, double& w) {
  double ct = 0.0, st = 0.0;
  SinCos(theta, st, ct);
  LawWithTrig(x, y, theta, ct, st, a, v, w);
}

namespace {
// LawWithTrig's body, inlined into the specialised right-hand side (a call there costs a tenth of
// the law).
// d and r^2 are returned for the b1 memo.
[[gnu::always_inline]] inline void TbgLawWithTrig(double x, double y, double theta, double ct,
                                                  double st, double a, double& v, double& w,
                                                  double& d, double& r2) {
  // The d, n and alpha of CalcCoordinates (the same operations, so the samples' alpha is the
  // law's), without r, b1 and b2.
  d = x * ct + y * st;
  const double n = y * ct - x * st;
  const double alpha = WrapAngle(theta - 2.0 * Atan2(y, x));
  r2 = x * x + y * y;
  UnicycleTbgLaw::LawFromCoordinates(a, r2, d, n, alpha, v, w);
}

// CalcB1's value from d and r^2 (the same operations after its SinCos).
double B1FromMemo(const B1Memo& m) { return m.r2 > 0.0 ? m.d / std::sqrt(m.r2) : 0.0; }
}  // namespace

void UnicycleTbgLaw::LawWithTrig(double x, double y, double theta, double ct, double st, double a,
                                 double& v, double& w) {
  double d = 0.0, r2 = 0.0;
  TbgLawWithTrig(x, y, theta, ct, st, a, v, w, d, r2);
}

void UnicycleTbgLaw::LawFromCoordinates(double a, double r2, double d, double n, double alpha,
                                        double& v, double& w) {
  // v = -(a/2) r / b1 = -(a/2) r^2 / d;  -b2 v = a n / d  (eq. 72). The quotients by d first:
  // they need only the pose, so they run while the clock gives a (the longer chain).
  const double r2_d = r2 / d, n_d = n / d;
  v = -0.5 * a * r2_d;
  w = a * n_d - 0.5 * a * alpha;
}

// A run asks for the list three times (the layout, the output row, the summarizer): a copy of
// the list built with the law costs about half of building it from the literals again.
std::vector<ChannelInfo> UnicycleTbgLaw::channels() const { return channels_; }

std::vector<ChannelInfo> UnicycleTbgLaw::BuildChannels() {
  // Built in place with the final size reserved.
  std::vector<ChannelInfo> channels;
  channels.reserve(5 + kPoseAndInputCount);
  channels.push_back({"xi", "1", "TBG variable xi (eq. 83)"});
  channels.push_back({"xi_dot", "1/s", "TBG rate xi'"});
  channels.push_back({"a", "1/s", "time-scale function a = -p xi'/xi (eq. 12)"});
  channels.push_back({"s", "1", "virtual time s = -p ln xi (eq. 13)"});
  AppendPoseAndInputChannels(channels);
  channels.push_back({"phase", "1", "0 TBG law, 1 terminal hold"});
  return channels;
}

std::unique_ptr<ControllerMemory> UnicycleTbgLaw::MakeMemory(const ConstVecRef& /*x0*/) const {
  return std::make_unique<TbgLawMemory>();
}

void UnicycleTbgLaw::CalcInput(double /*t*/, const ConstVecRef& x, const ControllerMemory& memory,
                               VecRef u) const {
  if (Mem(memory).stage != Stage::kLaw) {
    u[0] = 0.0;
    u[1] = 0.0;
    return;
  }
  // Only trial stages of the step that crosses the terminal-hold surface get beyond it; keep
  // them away from xi = 0, where a is infinite (section 2.4, pitfall 4).
  const double a =
      tbg_.SmoothClockTimeScale(tbg_.ReadSmoothClock(std::max(x[kClock], 0.5 * w_sw_)), p_);
  Law(x[UnicyclePlant::kX], x[UnicyclePlant::kY], x[UnicyclePlant::kTheta], a, u[0], u[1]);
}

bool SameTbgParams(const TbgParams& a, const TbgParams& b) {
  return a.t_f == b.t_f && a.beta1 == b.beta1 && a.beta2 == b.beta2 && a.eps == b.eps &&
         a.gamma_mode == b.gamma_mode;
}

SpecializedRun UnicycleTbgLaw::specialized_run(const Plant& plant) const {
  const auto* unicycle = dynamic_cast<const UnicyclePlant*>(&plant);
  if (unicycle == nullptr || !unicycle->tbg() ||
      !SameTbgParams(unicycle->tbg()->params(), tbg_.params())) {
    return nullptr;
  }
  // beta1 = beta2 = 0.75 (every preset): the clock read from the generator's constant table
  // (ReadSmoothClock and friends use the same reader, so the same bits as the generic loop).
  if (tbg_.HasQuarterExponents<3, 3>()) {
    return &UnicycleTbgLaw::RunSpecialized<TimeBaseGenerator::QuarterSmoothClock>;
  }
  return &UnicycleTbgLaw::RunSpecialized<
      TimeBaseGenerator::NewtonSmoothClock<TimeBaseGenerator::RuntimePowers>>;
}

template <class C>
SimStatus UnicycleTbgLaw::RunSpecialized(const SimulationModel& model, Sink& sink,
                                         RunControl* control) {
  const auto& law = static_cast<const UnicycleTbgLaw&>(*model.law);
  const TimeBaseGenerator& tbg = law.tbg_;
  const C clock(tbg);
  const double w_floor = 0.5 * law.w_sw_;
  using State = std::array<double, 4>;
  // CalcInput and UnicyclePlant::CalcDerivatives, with ReadSmoothClock evaluated once when both
  // read the same clock value (the law's floor only acts on trial stages past the hold).
  // Flattened: Atan2's body is inlined too (the compiler's size limits kept it a call), the same
  // operations without the call and the register saves around it.
  auto closed_loop = [&](const State& s, State& ds, double /*t*/,
                         const ControllerMemory& memory) __attribute__((flatten)) {
    const double w = s[kClock];
    const TimeBaseGenerator::SmoothClockReading reading = clock.Read(w);
    ds[kClock] = clock.Rate(reading);
    if (Mem(memory).stage != Stage::kLaw) {
      // The hold: v = w = 0, so the pose stands still. The plant's v cos(theta) is a zero too
      // (only its sign may differ, and x + (-0) = x + 0 for every x but -0), so no trig here.
      ds[UnicyclePlant::kX] = 0.0;
      ds[UnicyclePlant::kY] = 0.0;
      ds[UnicyclePlant::kTheta] = 0.0;
      return;
    }
    // One cos and sin of theta for the law and the plant (the same values as their own calls).
    double ct = 0.0, st = 0.0;
    SinCosInline(s[UnicyclePlant::kTheta], st, ct);
    const double w_law = std::max(w, w_floor);
    const double a = clock.TimeScale(w_law == w ? reading : clock.Read(w_law), law.p_);
    double v = 0.0, omega = 0.0;
    B1Memo& memo = Mem(memory).b1_memo;
    TbgLawWithTrig(s[UnicyclePlant::kX], s[UnicyclePlant::kY], s[UnicyclePlant::kTheta], ct, st, a,
                   v, omega, memo.d, memo.r2);
    memo.pose = {s[UnicyclePlant::kX], s[UnicyclePlant::kY], s[UnicyclePlant::kTheta]};
    ds[UnicyclePlant::kX] = v * ct;
    ds[UnicyclePlant::kY] = v * st;
    ds[UnicyclePlant::kTheta] = omega;
  };
  // Flattened like the right-hand side (the coordinates' SinCos and Atan2 inlined).
  auto sample = [&law, &clock](double /*t*/, const ConstVecRef& x, const ControllerMemory& memory,
                               VecRef u, VecRef channels) __attribute__((flatten)) {
    law.Sample(clock, x, memory, u, channels);
  };
  return detail::SimulateContinuousWith<State>(model, sink, control, closed_loop, sample);
}

void UnicycleTbgLaw::CalcOutputs(double /*t*/, const ConstVecRef& x, const ConstVecRef& u,
                                 const ControllerMemory& memory, VecRef out) const {
  const TbgLawMemory& m = Mem(memory);
  const Coordinates c = CalcCoordinates(x[UnicyclePlant::kX], x[UnicyclePlant::kY], x[UnicyclePlant::kTheta]);
  if (m.stage == Stage::kLaw) {
    const TimeBaseGenerator::SmoothClockReading r =
        tbg_.ReadSmoothClock(std::max(x[kClock], 0.5 * w_sw_));
    WriteChannels(x, u[0], u[1], c, &r, tbg_.SmoothClockTimeScale(r, p_),
                  tbg_.SmoothClockXiRate(r), m, out);
  } else {
    WriteChannels(x, u[0], u[1], c, nullptr, 0.0, 0.0, m, out);
  }
}

template <class C>
void UnicycleTbgLaw::Sample(const C& clock, const ConstVecRef& x, const ControllerMemory& memory,
                            VecRef u, VecRef out) const {
  // CalcInput then CalcOutputs from one set of coordinates and one clock reading: the law's d, n
  // and alpha are CalcCoordinates' (the same operations as LawWithTrig's), its r^2 the same sum.
  const TbgLawMemory& m = Mem(memory);
  const double px = x[UnicyclePlant::kX], py = x[UnicyclePlant::kY];
  const Coordinates c = CalcCoordinates(px, py, x[UnicyclePlant::kTheta]);
  if (m.stage != Stage::kLaw) {
    u[0] = 0.0;
    u[1] = 0.0;
    WriteChannels(x, 0.0, 0.0, c, nullptr, 0.0, 0.0, m, out);
    return;
  }
  const TimeBaseGenerator::SmoothClockReading r = clock.Read(std::max(x[kClock], 0.5 * w_sw_));
  const double a = clock.TimeScale(r, p_);
  double v = 0.0, w = 0.0;
  LawFromCoordinates(a, px * px + py * py, c.d, c.n, c.alpha, v, w);
  u[0] = v;
  u[1] = w;
  WriteChannels(x, v, w, c, &r, a, clock.XiRate(r), m, out);
}

void UnicycleTbgLaw::WriteChannels(const ConstVecRef& x, double v, double w, const Coordinates& c,
                                   const TimeBaseGenerator::SmoothClockReading* reading, double a,
                                   double xi_rate, const ControllerMemory& memory,
                                   VecRef out) const {
  const TbgLawMemory& m = Mem(memory);
  if (reading != nullptr) {
    out[0] = reading->xi.xi;
    out[1] = xi_rate;
    out[2] = a;  // the a of CalcInput
    out[3] = TimeBaseGenerator::VirtualTime(reading->xi.xi, p_);
  } else {
    out[0] = m.xi_hold;
    out[1] = 0.0;
    out[2] = 0.0;
    out[3] = m.s_hold;
  }
  WritePoseAndInputs(x[UnicyclePlant::kX], x[UnicyclePlant::kY], x[UnicyclePlant::kTheta], v, w,
                     c, &out[4]);
  out[4 + kPoseAndInputCount] = m.stage == Stage::kLaw ? 0.0 : 1.0;  // phase
}

std::unique_ptr<Summarizer> UnicycleTbgLaw::MakeSummarizer() const {
  return std::make_unique<UnicycleSummarizer>(channels());
}

double UnicycleTbgLaw::SwitchingFunction(double t, const ConstVecRef& x,
                                         const ControllerMemory& memory) const {
  const double t_f = tbg_.params().t_f;
  switch (Mem(memory).stage) {
    case Stage::kLaw: return std::min(x[kClock] - w_sw_, t_f - t);
    case Stage::kHold: return t_f - t;
    case Stage::kAfterTf: return 1.0;
  }
  return 1.0;
}

void UnicycleTbgLaw::OnSwitch(double t, const ConstVecRef& x, ControllerMemory& memory,
                              std::vector<Event>& events) const {
  TbgLawMemory& m = Mem(memory);
  const Coordinates c = CalcCoordinates(x[UnicyclePlant::kX], x[UnicyclePlant::kY], x[UnicyclePlant::kTheta]);
  const double t_f = tbg_.params().t_f;
  // The hold normally comes first (t_sw < t_c <= t_f); reaching t_f still under the law (not
  // possible with an exact run) enters it too.
  if (m.stage == Stage::kLaw && (x[kClock] <= w_sw_ || t >= t_f)) {
    m.stage = Stage::kHold;
    m.xi_hold = tbg_.ReadSmoothClock(x[kClock]).xi.xi;
    m.s_hold = TimeBaseGenerator::VirtualTime(m.xi_hold, p_);
    events.push_back({t, "terminal_hold", "xi reached xi_sw: v = w = 0 from now on (section 2.5)",
                      {{"xi", m.xi_hold}, {"r", c.r}}});
  }
  if (m.stage == Stage::kHold && t >= t_f) {
    m.stage = Stage::kAfterTf;
    events.push_back({t, "t_f_reached", "planned arrival time",
                      {{"x", x[UnicyclePlant::kX]},
                       {"y", x[UnicyclePlant::kY]},
                       {"theta", x[UnicyclePlant::kTheta]},
                       {"r", c.r},
                       {"heading_error", std::abs(WrapAngle(x[UnicyclePlant::kTheta]))}}});
  }
}

std::string UnicycleTbgLaw::AfterStep(double /*t_prev*/, double t, const ConstVecRef& x,
                                      ControllerMemory& memory,
                                      std::vector<Event>& /*events*/) const {
  const TbgLawMemory& m = Mem(memory);
  if (m.stage != Stage::kLaw) return {};
  const double pose[3] = {x[UnicyclePlant::kX], x[UnicyclePlant::kY], x[UnicyclePlant::kTheta]};
  const double b1 = std::memcmp(pose, m.b1_memo.pose.data(), sizeof(pose)) == 0
                        ? B1FromMemo(m.b1_memo)
                        : CalcB1(pose[0], pose[1], pose[2]);
  if (!(std::abs(b1) >= kFailureB1)) {
    return "b1 = " + FormatNumber(b1) + " at t = " + FormatNumber(t) +
           " s: heading perpendicular to the line of sight (section 5.2)";
  }
  return {};
}

}  // namespace rollout::core::unicycle
