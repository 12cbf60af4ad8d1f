// The loops' output check (continuous_run.h, RunOutput::EmitWith): a sample whose channels are
// not all finite ends the run as diverged at that sample, naming the first such channel, and is
// not emitted; every earlier sample is.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "recording_sink.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"
#include "rollout/core/summary.h"

using namespace rollout;

namespace {

// x' = u, one state.
class HoldPlant : public core::Plant {
 public:
  int num_states() const override { return 1; }
  int num_inputs() const override { return 1; }
  std::vector<std::string> state_names() const override { return {"x"}; }
  void CalcDerivatives(double, const core::ConstVecRef&, const core::ConstVecRef& u,
                       core::VecRef xdot) const override {
    xdot[0] = u[0];
  }
};

struct HoldMemory : core::ControllerMemory {};

// u = 0; channels x, b, c: b is NaN from t_b on, c is +infinity from t_c on (finite before).
class BadChannelLaw : public core::FeedbackLaw {
 public:
  BadChannelLaw(double t_b, double t_c) : t_b_(t_b), t_c_(t_c) {}
  std::vector<core::ChannelInfo> channels() const override {
    return {{"x", "m", ""}, {"b", "1", ""}, {"c", "1", ""}};
  }
  std::unique_ptr<core::ControllerMemory> MakeMemory(const core::ConstVecRef&) const override {
    return std::make_unique<HoldMemory>();
  }
  void CalcOutputs(double t, const core::ConstVecRef& x, const core::ConstVecRef&,
                   const core::ControllerMemory&, core::VecRef out) const override {
    out[0] = x[0];
    out[1] = t >= t_b_ ? std::numeric_limits<double>::quiet_NaN() : -1e308;
    out[2] = t >= t_c_ ? std::numeric_limits<double>::infinity() : 1e308;
  }
  std::unique_ptr<core::Summarizer> MakeSummarizer() const override {
    return std::make_unique<core::StandardSummarizer>(channels(), std::vector<std::string>{},
                                                      std::vector<std::string>{"x"},
                                                      std::vector<std::string>{});
  }
  void CalcInput(double, const core::ConstVecRef&, const core::ControllerMemory&,
                 core::VecRef u) const override {
    u[0] = 0.0;
  }

 private:
  double t_b_, t_c_;
};

core::SimulationModel BadChannelModel(double t_b, double t_c) {
  core::SimulationModel m;
  m.plant = std::make_shared<HoldPlant>();
  m.law = std::make_shared<BadChannelLaw>(t_b, t_c);
  m.x0 = Eigen::VectorXd::Constant(1, 1.0);
  m.t_end = 1.0;
  m.integration.output_dt = 0.125;  // samples at exact multiples: k / 8
  m.integration.max_step = 0.125;
  return m;
}

}  // namespace

TEST_CASE("a non-finite output channel ends the run as diverged and names that channel") {
  test::RecordingSink sink;
  const auto st = core::Simulate(BadChannelModel(2.0, 0.5), sink);
  CHECK(st.reason == core::EndReason::kDiverged);
  CHECK(st.t == 0.5);
  CHECK(st.state_index == -1);
  CHECK(st.state_name == "c");
  CHECK(st.message == "diverged at t = 0.5 s: output channel 'c' is not finite");
  // The samples at 0, 1/8, 2/8, 3/8 are emitted (huge but finite values pass), the bad one not.
  REQUIRE(sink.rows.size() == 4);
  CHECK(sink.rows.back()[0] == 0.375);
  CHECK(sink.rows.back()[3] == 1e308);
}

TEST_CASE("of two non-finite output channels the first one is named") {
  test::RecordingSink sink;
  const auto st = core::Simulate(BadChannelModel(0.25, 0.25), sink);
  CHECK(st.reason == core::EndReason::kDiverged);
  CHECK(st.t == 0.25);
  CHECK(st.state_name == "b");
  CHECK(sink.rows.size() == 2);
}
