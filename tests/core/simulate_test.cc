// The simulation loop on systems with closed-form solutions.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "recording_sink.h"
#include "rollout/core/continuous_run.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"
#include "rollout/core/summary.h"

using namespace rollout;
using core::ConstVecRef;
using core::VecRef;

namespace {

// x' = u (a single integrator).
class Integrator : public core::Plant {
 public:
  int num_states() const override { return 1; }
  int num_inputs() const override { return 1; }
  std::vector<std::string> state_names() const override { return {"x"}; }
  void CalcDerivatives(double, const ConstVecRef&, const ConstVecRef& u,
                       VecRef xdot) const override {
    xdot[0] = u[0];
  }
};

struct NoMemory : core::ControllerMemory {};

// u = -k x, continuous: x(t) = x0 exp(-k t).
class DecayLaw : public core::FeedbackLaw {
 public:
  explicit DecayLaw(double k) : k_(k) {}
  std::vector<core::ChannelInfo> channels() const override { return {{"x", "m", ""}, {"u", "m/s", ""}}; }
  std::unique_ptr<core::ControllerMemory> MakeMemory(const ConstVecRef&) const override {
    return std::make_unique<NoMemory>();
  }
  void CalcOutputs(double, const ConstVecRef& x, const ConstVecRef& u,
                   const core::ControllerMemory&, VecRef out) const override {
    out[0] = x[0];
    out[1] = u[0];
  }
  std::unique_ptr<core::Summarizer> MakeSummarizer() const override {
    return std::make_unique<core::StandardSummarizer>(channels(), std::vector<std::string>{"u"},
                                                      std::vector<std::string>{"x"},
                                                      std::vector<std::string>{"disturbance"});
  }
  void CalcInput(double, const ConstVecRef& x, const core::ControllerMemory&,
                 VecRef u) const override {
    u[0] = -k_ * x[0];
  }

 private:
  double k_;
};

// Sampled u = -k x with ZOH: x_{n+1} = (1 - k Ts) x_n exactly (RK4 is exact for constant u).
class SampledDecay : public core::SampledController {
 public:
  SampledDecay(double k, double Ts) : k_(k), Ts_(Ts) {}
  std::vector<core::ChannelInfo> channels() const override { return {{"x", "m", ""}}; }
  std::unique_ptr<core::ControllerMemory> MakeMemory(const ConstVecRef&) const override {
    return std::make_unique<NoMemory>();
  }
  void CalcOutputs(double, const ConstVecRef& x, const ConstVecRef&,
                   const core::ControllerMemory&, VecRef out) const override {
    out[0] = x[0];
  }
  std::unique_ptr<core::Summarizer> MakeSummarizer() const override {
    return std::make_unique<core::StandardSummarizer>(channels(), std::vector<std::string>{},
                                                      std::vector<std::string>{"x"},
                                                      std::vector<std::string>{});
  }
  double period() const override { return Ts_; }
  core::SampledDecision Update(double, const ConstVecRef& x, core::NoiseSource&,
                               core::ControllerMemory&, VecRef u,
                               std::vector<core::Event>&) const override {
    u[0] = -k_ * x[0];
    return core::SampledDecision::kContinue;
  }

 private:
  double k_, Ts_;
};

core::SimulationModel DecayModel(double k) {
  core::SimulationModel m;
  m.plant = std::make_shared<Integrator>();
  m.law = std::make_shared<DecayLaw>(k);
  m.x0 = Eigen::VectorXd::Constant(1, 2.0);
  m.t_end = 1.0;
  m.integration.output_dt = 0.01;
  m.integration.max_step = 0.01;
  return m;
}

}  // namespace

TEST_CASE("continuous law matches exp(-k t) at every dense-output sample") {
  test::RecordingSink sink;
  const auto st = core::Simulate(DecayModel(3.0), sink);
  REQUIRE(st.reason == core::EndReason::kReachedEnd);
  REQUIRE(sink.rows.size() == 101);
  for (const auto& r : sink.rows) {
    // rtol = atol = 1e-10 per step; the interpolant is 4th order: 1e-9 leaves a margin of 10.
    CHECK(std::abs(r[1] - 2.0 * std::exp(-3.0 * r[0])) < 1e-9);
  }
  CHECK(sink.rows.back()[0] == Approx(1.0).epsilon(1e-15));
}

TEST_CASE("sampled controller with zero-order hold matches the difference equation") {
  core::SimulationModel m;
  m.plant = std::make_shared<Integrator>();
  m.sampled = std::make_shared<SampledDecay>(2.0, 0.01);
  m.x0 = Eigen::VectorXd::Constant(1, 1.0);
  m.t_end = 0.5;
  m.integration.fixed_step = 0.005;
  test::RecordingSink sink;
  const auto st = core::Simulate(m, sink);
  REQUIRE(st.ok());
  REQUIRE(sink.rows.size() == 51);
  for (size_t n = 0; n < sink.rows.size(); ++n) {
    CHECK(sink.rows[n][1] == Approx(std::pow(1.0 - 0.02, n)).epsilon(1e-13));
  }
}

TEST_CASE("a scheduled reset cuts the integration exactly and emits a disturbance event") {
  auto m = DecayModel(3.0);
  m.resets.push_back({0.505, {{"x", 5.0}}});
  test::RecordingSink sink;
  REQUIRE(core::Simulate(m, sink).ok());
  REQUIRE(sink.of_type("disturbance").size() == 1);
  CHECK(sink.of_type("disturbance")[0]->t == Approx(0.505));
  for (const auto& r : sink.rows) {
    const double expect = r[0] < 0.505 ? 2.0 * std::exp(-3.0 * r[0])
                                       : 5.0 * std::exp(-3.0 * (r[0] - 0.505));
    CHECK(std::abs(r[1] - expect) < 1e-9);
  }
  CHECK(sink.summary_value("disturbance_count") == 1.0);
}

TEST_CASE("an unstable law ends as diverged with no non-finite sample") {
  auto m = DecayModel(-200.0);  // x grows like exp(200 t)
  m.t_end = 10.0;
  test::RecordingSink sink;
  const auto st = core::Simulate(m, sink);
  CHECK(st.reason == core::EndReason::kDiverged);
  CHECK(st.state_name == "x");
  CHECK(st.state_index == 0);
  CHECK(st.t < 0.1);
  for (const auto& r : sink.rows) CHECK(std::isfinite(r[1]));
}

TEST_CASE("a cancelled run stops between steps with kCancelled") {
  core::CancelToken token;
  token.Cancel();
  test::RecordingSink sink;
  const auto st = core::Simulate(DecayModel(1.0), sink, &token);
  CHECK(st.reason == core::EndReason::kCancelled);
  CHECK(sink.rows.size() == 1);
}

// The run's own CPU time reaches the sink with the final status (rollout run --json shows it).
TEST_CASE("core: a run reports its CPU time to the sink and the caller", "[simulate]") {
  for (const char* id : {"unicycle.straight", "ball_plate.position"}) {
    auto model = core::BuildScenario(id, {});
    REQUIRE(model.ok());
    test::RecordingSink sink;
    const core::SimStatus status = core::Simulate(*model, sink);
    INFO(id);
    REQUIRE(status.ok());
    CHECK(status.cpu_time_s > 0.0);
    CHECK(status.cpu_time_s < 60.0);
    CHECK(sink.status.cpu_time_s == status.cpu_time_s);
  }
  core::SimulationModel invalid;
  test::RecordingSink sink;
  CHECK(core::Simulate(invalid, sink).cpu_time_s == 0.0);
}

// CheckState accepts the common case from a sum of squares (continuous_run.h); the exact test
// |x_i| <= divergence_limit must decide every state that sum does not clear, so the boundary,
// NaN, infinities and a sum that overflows while each component is within still come out right.
TEST_CASE("core: the finite-state check decides exactly at the divergence limit", "[simulate]") {
  auto model = core::BuildScenario("ball_plate.position", {});
  REQUIRE(model.ok());
  model->integration.divergence_limit = 1e6;
  core::NullSink sink;
  const core::detail::RunOutput out(*model, sink);
  const Eigen::Index n = model->x0.size();
  auto within = [&](const Eigen::VectorXd& x) {
    core::SimStatus status;
    const bool ok = out.CheckState(0.0, x, status);
    CHECK(ok == (status.reason != core::EndReason::kDiverged));
    return ok;
  };
  Eigen::VectorXd x = model->x0;
  CHECK(within(x));
  x[2] = 1e6;  // exactly at the limit: within
  CHECK(within(x));
  x[2] = std::nextafter(1e6, 2e6);
  CHECK_FALSE(within(x));
  x = Eigen::VectorXd::Constant(n, 1e6);  // the sum of squares is n times the limit's square
  CHECK(within(x));
  x[n - 1] = -1e6;
  CHECK(within(x));
  x[0] = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(within(x));
  x[0] = -std::numeric_limits<double>::infinity();
  CHECK_FALSE(within(x));
  model->integration.divergence_limit = 1e300;  // limit^2 overflows: the exact test only
  const core::detail::RunOutput wide(*model, sink);
  core::SimStatus status;
  CHECK(wide.CheckState(0.0, Eigen::VectorXd::Constant(n, 1e299), status));
  CHECK_FALSE(wide.CheckState(0.0, Eigen::VectorXd::Constant(n, 2e300), status));
}
