// Virtual-time oracle (tbg-arm-unicycle.md sections 5.2, 6): in s = -p ln xi the closed loop is
// autonomous and non-singular,
//   d(x, y, theta)/ds = (cos theta v_s, sin theta v_s, w_s),
//   v_s = -(r/2) / b1 = -(r^2/2) / d,   w_s = -b2 v_s - alpha/2 = n/d - alpha/2,
// with no TBG in it. Integrating it independently and comparing with the real-time run at equal
// s checks the TBG, the clock and the law together.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include <boost/numeric/odeint.hpp>

#include "rollout/core/unicycle/coordinates.h"
#include "unicycle_test_support.h"

using namespace rollout;
using rollout::test::unicycle::Run;
using rollout::test::unicycle::RunScenario;

namespace {

namespace odeint = boost::numeric::odeint;
using State = std::vector<double>;

void VirtualTimeRhs(const State& q, State& dq, double /*s*/) {
  const core::unicycle::Coordinates c = core::unicycle::CalcCoordinates(q[0], q[1], q[2]);
  const double v_s = -0.5 * (q[0] * q[0] + q[1] * q[1]) / c.d;
  dq[0] = std::cos(q[2]) * v_s;
  dq[1] = std::sin(q[2]) * v_s;
  dq[2] = c.n / c.d - 0.5 * c.alpha;
}

// Compares every law-phase sample with the oracle at the same s; returns the largest error.
// `reset_t` / `reset_x`: a scheduled jump of x, applied to the oracle at the same s.
double OracleError(const Run& run, double reset_t = -1, double reset_x = 0) {
  const auto t = run.column("t"), s = run.column("s"), phase = run.column("phase");
  const auto x = run.column("x"), y = run.column("y"), th = run.column("theta");
  State q{x[0], y[0], th[0]};
  double s_prev = s[0], worst = 0;
  auto stepper = odeint::make_controlled(1e-13, 1e-13, odeint::runge_kutta_dopri5<State>());
  for (size_t i = 1; i < t.size() && phase[i] == 0; ++i) {
    odeint::integrate_adaptive(stepper, VirtualTimeRhs, q, s_prev, s[i], 1e-10);
    s_prev = s[i];
    if (reset_t >= 0 && t[i] == reset_t) q[0] = reset_x;  // the sample is logged after the jump
    worst = std::max({worst, std::abs(q[0] - x[i]), std::abs(q[1] - y[i]),
                      std::abs(core::unicycle::WrapAngle(q[2] - th[i]))});
  }
  return worst;
}

}  // namespace

TEST_CASE("unicycle real-time runs match the virtual-time oracle at equal s", "[unicycle]") {
  const std::vector<std::pair<std::string, std::map<std::string, core::ParamValue>>> runs = {
      {"unicycle.straight", {}},
      {"unicycle.straight", {{"t_f", 3.0}, {"p", 4.0}}},
      {"unicycle.circle_start", {{"start_angle_deg", 30.0}}},
      {"unicycle.circle_start", {{"start_angle_deg", 150.0}}},
      {"unicycle.circle_start", {{"start_angle_deg", 0.0}}},  // near-singular (10, 1e-3, pi/2)
      {"unicycle.circle_start", {{"start_angle_deg", 90.0}, {"theta0", 0.0}}},  // alpha0 ~ -pi
      {"unicycle.circle_start", {{"start_angle_deg", 240.0}, {"theta0", 0.0}}},
      {"unicycle.tbg_shape", {{"beta1", 0.5}}},
      {"unicycle.tbg_shape", {{"p", 4.0}, {"gamma_mode", std::string("paper")}}},
      {"unicycle.circle_start", {{"start_angle_deg", 60.0}, {"theta0", -std::numbers::pi / 3}}},
  };
  for (const auto& [id, overrides] : runs) {
    CAPTURE(id, overrides.size());
    const Run run = RunScenario(id, overrides);
    // The path in s does not depend on the TBG, p or t_f (section 5.2); agreement to 1e-10 in
    // the note, 1e-8 required by section 5.6.
    CHECK(OracleError(run) < 1e-8);
  }
  const Run disturbed = RunScenario("unicycle.disturbance");
  CHECK(OracleError(disturbed, 0.5, 8.0) < 1e-8);
}
