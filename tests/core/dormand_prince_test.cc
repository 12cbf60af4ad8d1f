// The continuous loop's Dormand-Prince 5(4) stepper (core/include/rollout/core/dormand_prince.h)
// against Boost.Odeint's make_dense_output(abs, rel, max_dt, runge_kutta_dopri5<State>()), which
// it reproduces operation for operation: on a harmonic oscillator, Van der Pol (mu = 5) and a
// 4-state unicycle-like closed loop, with std::array and std::vector states, every right-hand
// side call (its time and state: so every rejected try too), every accepted step's times, state
// and next trial step, and the dense output at interior points must be bit-equal; so must the
// restarts the loop makes at cuts (initialize with a new state and step) and the failure after
// 500 rejections in a row.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/numeric/odeint.hpp>

#include "rollout/core/dormand_prince.h"

namespace {

namespace odeint = boost::numeric::odeint;
using rollout::core::detail::DormandPrince45;

// Bitwise equality of two doubles (distinguishes -0 from +0; no NaN is expected).
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <class State>
State DopriStateOf(std::initializer_list<double> values) {
  State s{};
  if constexpr (std::is_same_v<State, std::vector<double>>) s.resize(values.size());
  std::size_t i = 0;
  for (double v : values) s[i++] = v;
  return s;
}

// x'' = -omega^2 x as (x, x').
struct Oscillator {
  template <class State>
  void operator()(const State& s, State& ds, double /*t*/) const {
    ds[0] = s[1];
    ds[1] = -4.0 * s[0];
  }
};

// Van der Pol, x'' = mu (1 - x^2) x' - x with mu = 5 (mildly stiff: many rejections).
struct VanDerPol {
  template <class State>
  void operator()(const State& s, State& ds, double /*t*/) const {
    ds[0] = s[1];
    ds[1] = 5.0 * (1.0 - s[0] * s[0]) * s[1] - s[0];
  }
};

// x' = 0.
struct Still {
  template <class State>
  void operator()(const State& /*s*/, State& ds, double /*t*/) const {
    ds[0] = 0.0;
    ds[1] = 0.0;
  }
};

// x' = (cos t, sin 3t): bounded stages whatever the step.
struct Forced {
  template <class State>
  void operator()(const State& /*s*/, State& ds, double t) const {
    ds[0] = std::cos(t);
    ds[1] = std::sin(3.0 * t);
  }
};

// A unicycle (x, y, theta, v) steered toward a moving point with a speed loop, time-varying.
struct UnicycleLike {
  template <class State>
  void operator()(const State& s, State& ds, double t) const {
    const double gx = std::cos(0.5 * t) - s[0];
    const double gy = std::sin(0.5 * t) - s[1];
    const double heading = std::atan2(gy, gx);
    ds[0] = s[3] * std::cos(s[2]);
    ds[1] = s[3] * std::sin(s[2]);
    ds[2] = 3.0 * std::sin(heading - s[2]);
    ds[3] = 2.0 * std::hypot(gx, gy) - 1.5 * s[3];
  }
};

// Every right-hand side call, as (t, state...) appended to a log.
template <class Rhs>
struct LoggedRhs {
  Rhs rhs;
  std::vector<double>* log;
  template <class State>
  void operator()(const State& s, State& ds, double t) const {
    log->push_back(t);
    for (double v : s) log->push_back(v);
    rhs(s, ds, t);
  }
};

// What a run records: the right-hand side calls, then per accepted step (t0, t1, next trial
// step, state) and the dense output at 5 interior points and both ends.
struct DopriTrace {
  std::vector<double> calls;
  std::vector<double> steps;
  std::string failure;
};

struct DopriSetup {
  double abs_tol, rel_tol, max_dt, first_dt, t_end;
  // At this time (if positive) the run restarts, as the loop does at a cut: the state's first
  // component halved, the step min(current, max_dt).
  double restart_t;
};

template <class State, class Stepper>
void RecordStep(const Stepper& stepper, std::pair<double, double> span, DopriTrace& trace,
                const State& like) {
  trace.steps.push_back(span.first);
  trace.steps.push_back(span.second);
  trace.steps.push_back(stepper.current_time_step());
  for (double v : stepper.current_state()) trace.steps.push_back(v);
  State x = like;
  for (double theta : {0.0, 0.125, 0.3, 0.5, 0.77, 0.9999, 1.0}) {
    const double t = span.first + theta * (span.second - span.first);
    if constexpr (requires { stepper.calc_state(t, x); }) {
      stepper.calc_state(t, x);
    } else {
      stepper.CalcState(t, x);
    }
    trace.steps.push_back(t);
    for (double v : x) trace.steps.push_back(v);
  }
}

// Runs either stepper through the same protocol (odeint's names or ours).
template <class State, class Rhs, class Stepper>
DopriTrace RunDopri(Stepper& stepper, const Rhs& rhs, const State& x0, const DopriSetup& setup) {
  DopriTrace trace;
  LoggedRhs<Rhs> system{rhs, &trace.calls};
  auto init = [&](const State& x, double t, double dt) {
    if constexpr (requires { stepper.initialize(x, t, dt); }) {
      stepper.initialize(x, t, dt);
    } else {
      stepper.Initialize(x, t, dt);
    }
  };
  auto step = [&]() {
    if constexpr (requires { stepper.do_step(system); }) {
      return stepper.do_step(system);
    } else {
      return stepper.DoStep(system);
    }
  };
  init(x0, 0.0, setup.first_dt);
  bool restarted = false;
  try {
    for (int i = 0; i < 100000; ++i) {
      const auto span = step();
      RecordStep(stepper, span, trace, x0);
      if (span.second >= setup.t_end) break;
      if (!restarted && setup.restart_t > 0.0 && span.second >= setup.restart_t) {
        restarted = true;
        State x = stepper.current_state();
        x[0] *= 0.5;
        init(x, span.second, std::min(stepper.current_time_step(), setup.max_dt));
      }
    }
  } catch (const std::exception& e) {
    trace.failure = e.what();
  }
  return trace;
}

template <class State, class Rhs>
void CheckDopriAgainstOdeint(const Rhs& rhs, const State& x0, const DopriSetup& setup) {
  auto reference = odeint::make_dense_output(setup.abs_tol, setup.rel_tol, setup.max_dt,
                                             odeint::runge_kutta_dopri5<State>());
  DormandPrince45<State> ours(setup.abs_tol, setup.rel_tol, setup.max_dt, x0.size());
  const DopriTrace want = RunDopri(reference, rhs, x0, setup);
  const DopriTrace got = RunDopri(ours, rhs, x0, setup);
  CHECK(got.failure == want.failure);
  REQUIRE(got.calls.size() == want.calls.size());
  REQUIRE(got.steps.size() == want.steps.size());
  std::size_t call_mismatches = 0, step_mismatches = 0;
  for (std::size_t i = 0; i < want.calls.size(); ++i) {
    call_mismatches += !SameBits(got.calls[i], want.calls[i]);
  }
  for (std::size_t i = 0; i < want.steps.size(); ++i) {
    step_mismatches += !SameBits(got.steps[i], want.steps[i]);
  }
  CHECK(call_mismatches == 0);
  CHECK(step_mismatches == 0);
}

// The right-hand side calls that are not the accepted steps' 6 (plus the initial derivative's
// 1 per start) are rejected tries: each costs 6 calls.
std::size_t DopriRejectedTries(std::size_t calls, std::size_t accepted, std::size_t starts) {
  return (calls - 6 * accepted - starts) / 6;
}

template <class State>
void CheckAllSystems() {
  const std::size_t n2 = 2 + 3 + 7 * 3;  // steps record length for 2 states
  SECTION("harmonic oscillator, tight tolerances, max_dt active, a restart") {
    const DopriSetup setup{1e-10, 1e-10, 0.05, 1e-3, 10.0, 4.0};
    CheckDopriAgainstOdeint(Oscillator{}, DopriStateOf<State>({1.0, 0.0}), setup);
  }
  SECTION("harmonic oscillator, loose tolerances, a large first step rejected") {
    const DopriSetup setup{1e-6, 1e-6, 10.0, 2.0, 20.0, 0.0};
    CheckDopriAgainstOdeint(Oscillator{}, DopriStateOf<State>({1.0, 0.0}), setup);
  }
  SECTION("Van der Pol mu = 5, many rejections") {
    const DopriSetup setup{1e-8, 1e-8, 1.0, 0.5, 30.0, 12.0};
    const State x0 = DopriStateOf<State>({2.0, 0.0});
    CheckDopriAgainstOdeint(VanDerPol{}, x0, setup);
    // The run really rejects steps (else the retry loop would be untested).
    DormandPrince45<State> ours(setup.abs_tol, setup.rel_tol, setup.max_dt, x0.size());
    DopriTrace trace = RunDopri(ours, VanDerPol{}, x0, setup);
    const std::size_t accepted = trace.steps.size() / n2;
    const std::size_t calls = trace.calls.size() / 3;
    CHECK(DopriRejectedTries(calls, accepted, 2) >= 10);
  }
  SECTION("a zero error estimate grows the step by the floor's factor, as odeint does") {
    // x' = (0, 0): every error is 0, floored at 5^-5, so every accepted step grows the trial
    // step by 0.9 (5^-5)^(-1/5) (= 4.5 up to rounding) with no max_dt.
    const DopriSetup setup{1e-10, 1e-10, 0.0, 1e-6, 1e6, 0.0};
    CheckDopriAgainstOdeint(Still{}, DopriStateOf<State>({1.0, -2.0}), setup);
    DormandPrince45<State> ours(1e-10, 1e-10, 0.0, 2);
    const DopriTrace trace = RunDopri(ours, Still{}, DopriStateOf<State>({1.0, -2.0}), setup);
    volatile double floor = 5.0;
    const double factor = 0.9 * std::pow(std::pow(floor, -5.0), -0.2);
    REQUIRE(trace.steps.size() >= 2 * n2);
    CHECK(SameBits(trace.steps[2], 1e-6 * factor));
    CHECK(SameBits(trace.steps[n2 + 2], 1e-6 * factor * factor));
  }
  SECTION("500 rejections in a row fail with odeint's message") {
    // Zero tolerances make every nonzero error estimate infinite: each try shrinks the step
    // by 5 until the retry loop gives up (the forcing keeps every stage finite and the
    // estimate nonzero down to the last try's step, 1e200 5^-500 ~ 3e-150).
    const DopriSetup setup{0.0, 0.0, 0.0, 1e200, 1.0, 0.0};
    CheckDopriAgainstOdeint(Forced{}, DopriStateOf<State>({2.0, 1.0}), setup);
    DormandPrince45<State> ours(0.0, 0.0, 0.0, 2);
    const DopriTrace trace = RunDopri(ours, Forced{}, DopriStateOf<State>({2.0, 1.0}), setup);
    CHECK(trace.failure ==
          "Max number of iterations exceeded (500). A new step size was not found.");
  }
}

}  // namespace

TEST_CASE("DormandPrince45 on std::array gives odeint's bits in steps and rejected tries and dense output") {
  CheckAllSystems<std::array<double, 2>>();
}

TEST_CASE("DormandPrince45 on std::vector gives odeint's bits in steps and rejected tries and dense output") {
  CheckAllSystems<std::vector<double>>();
}

TEST_CASE("the step growth's error floor 5^-5 is one double whether folded or computed at run time or written 0.00032") {
  // odeint's pow(5, -5) may be folded by the compiler or computed by the library; both must agree
  // for the stepper's floor (and its constant growth factor) to give odeint's bits.
  // The stepper's literal 0.00032 is 5^-5 exactly in decimal, so it must be that double too.
  volatile double five = 5.0;
  CHECK(SameBits(std::pow(five, -5.0), std::pow(5.0, -5.0)));
  CHECK(SameBits(std::pow(five, -5.0), 0.00032));
}

TEST_CASE("DormandPrince45 on a 4-state unicycle-like loop gives odeint's bits with both state kinds") {
  const DopriSetup setup{1e-10, 1e-10, 0.01, 1e-4, 8.0, 3.3};
  const DopriSetup loose{1e-5, 1e-5, 0.5, 0.3, 20.0, 0.0};
  CheckDopriAgainstOdeint(UnicycleLike{}, std::array<double, 4>{0.2, -0.4, 1.0, 0.0}, setup);
  CheckDopriAgainstOdeint(UnicycleLike{}, std::array<double, 4>{3.0, 2.0, -2.0, 0.5}, loose);
  CheckDopriAgainstOdeint(UnicycleLike{}, std::vector<double>{0.2, -0.4, 1.0, 0.0}, setup);
  CheckDopriAgainstOdeint(UnicycleLike{}, std::vector<double>{3.0, 2.0, -2.0, 0.5}, loose);
}
