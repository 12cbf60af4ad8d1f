// The fast paths give the same bits as the generic loop: a law's specialized_run (a fixed-size
// state, the closed loop inlined; continuous_run.h), a sampled controller's specialized_run (the
// period's update and RK4 steps inlined; sampled_run.h) and a plant's AdvanceRk4 override (rk4.h)
// are compared with the same model run through forwarding wrappers that keep only the generic,
// virtual-per-evaluation interfaces. Every sample, event value and summary value must match
// exactly: the fast paths are the same arithmetic, not an approximation of it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "recording_sink.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

namespace {

using rollout::core::ConstVecRef;
using rollout::core::ControllerMemory;
using rollout::core::VecRef;

// Forwards every FeedbackLaw call except specialized_run, so Simulate takes the generic loop.
class GenericPathLaw final : public rollout::core::FeedbackLaw {
 public:
  explicit GenericPathLaw(std::shared_ptr<const rollout::core::FeedbackLaw> law)
      : law_(std::move(law)) {}
  std::vector<rollout::core::ChannelInfo> channels() const override { return law_->channels(); }
  std::unique_ptr<ControllerMemory> MakeMemory(const ConstVecRef& x0) const override {
    return law_->MakeMemory(x0);
  }
  void CalcOutputs(double t, const ConstVecRef& x, const ConstVecRef& u,
                   const ControllerMemory& memory, VecRef out) const override {
    law_->CalcOutputs(t, x, u, memory, out);
  }
  std::unique_ptr<rollout::core::Summarizer> MakeSummarizer() const override {
    return law_->MakeSummarizer();
  }
  void CalcInput(double t, const ConstVecRef& x, const ControllerMemory& memory,
                 VecRef u) const override {
    law_->CalcInput(t, x, memory, u);
  }
  double SwitchingFunction(double t, const ConstVecRef& x,
                           const ControllerMemory& memory) const override {
    return law_->SwitchingFunction(t, x, memory);
  }
  void OnSwitch(double t, const ConstVecRef& x, ControllerMemory& memory,
                std::vector<rollout::core::Event>& events) const override {
    law_->OnSwitch(t, x, memory, events);
  }
  std::string AfterStep(double t_prev, double t, const ConstVecRef& x, ControllerMemory& memory,
                        std::vector<rollout::core::Event>& events) const override {
    return law_->AfterStep(t_prev, t, x, memory, events);
  }

 private:
  std::shared_ptr<const rollout::core::FeedbackLaw> law_;
};

// Forwards every SampledController call except specialized_run, so Simulate takes the generic
// sampled loop (with the plant's own AdvanceRk4).
class GenericPathSampled final : public rollout::core::SampledController {
 public:
  explicit GenericPathSampled(std::shared_ptr<const rollout::core::SampledController> ctl)
      : ctl_(std::move(ctl)) {}
  double period() const override { return ctl_->period(); }
  std::vector<rollout::core::ChannelInfo> channels() const override { return ctl_->channels(); }
  std::unique_ptr<ControllerMemory> MakeMemory(const ConstVecRef& x0) const override {
    return ctl_->MakeMemory(x0);
  }
  void CalcOutputs(double t, const ConstVecRef& x, const ConstVecRef& u,
                   const ControllerMemory& memory, VecRef out) const override {
    ctl_->CalcOutputs(t, x, u, memory, out);
  }
  std::unique_ptr<rollout::core::Summarizer> MakeSummarizer() const override {
    return ctl_->MakeSummarizer();
  }
  rollout::core::SampledDecision Update(double t, const ConstVecRef& x,
                                        rollout::core::NoiseSource& noise,
                                        ControllerMemory& memory, VecRef u,
                                        std::vector<rollout::core::Event>& events) const override {
    return ctl_->Update(t, x, noise, memory, u, events);
  }

 private:
  std::shared_ptr<const rollout::core::SampledController> ctl_;
};

// Forwards every Plant call except AdvanceRk4, so sampled runs take the generic loop (a sampled
// controller's specialised run is for its concrete plant type) and the generic RK4 steps.
class GenericPathPlant final : public rollout::core::Plant {
 public:
  explicit GenericPathPlant(std::shared_ptr<const rollout::core::Plant> plant)
      : plant_(std::move(plant)) {}
  int num_states() const override { return plant_->num_states(); }
  int num_inputs() const override { return plant_->num_inputs(); }
  std::vector<std::string> state_names() const override { return plant_->state_names(); }
  void CalcDerivatives(double t, const ConstVecRef& x, const ConstVecRef& u,
                       VecRef xdot) const override {
    plant_->CalcDerivatives(t, x, u, xdot);
  }
  void Project(VecRef x) const override { plant_->Project(x); }
  rollout::core::Status SetNamed(VecRef x, const std::string& name,
                                 double value) const override {
    return plant_->SetNamed(x, name, value);
  }
  std::vector<std::string> settable_names() const override { return plant_->settable_names(); }

 private:
  std::shared_ptr<const rollout::core::Plant> plant_;
};

// Every number a run produced, in order: samples, event times and values, the end time and
// reason, the summary (the run under `control` if given).
std::vector<double> EveryNumberOfRun(const rollout::core::SimulationModel& model,
                                     rollout::core::RunControl* control = nullptr,
                                     bool require_ok = true) {
  rollout::test::RecordingSink sink;
  rollout::core::Simulate(model, sink, control);
  INFO(sink.status.message);
  if (require_ok) REQUIRE(sink.status.ok());
  std::vector<double> all;
  all.push_back(static_cast<double>(sink.status.reason));
  for (const auto& row : sink.rows) all.insert(all.end(), row.data(), row.data() + row.size());
  for (const auto& e : sink.events) {
    all.push_back(e.t);
    all.push_back(static_cast<double>(std::hash<std::string>{}(e.type + "|" + e.detail)));
    for (const auto& kv : e.values) all.push_back(kv.second);
  }
  all.push_back(sink.status.t);
  for (const auto& kv : sink.summary) all.push_back(kv.second);
  return all;
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("the specialised runs and plant steps give the generic loop's results bit for bit") {
  int fast_paths = 0;
  for (const auto& scenario : rollout::core::Scenarios()) {
    const std::string& id = scenario.info.id;
    INFO(id);
    auto model = rollout::core::BuildScenario(id, {});
    REQUIRE(model.ok());
    rollout::core::SimulationModel generic = *model;
    if (model->law) {
      if (model->law->specialized_run(*model->plant) == nullptr) continue;
      generic.law = std::make_shared<GenericPathLaw>(model->law);
    } else {
      generic.plant = std::make_shared<GenericPathPlant>(model->plant);
    }
    ++fast_paths;
    // The arm's run cancels the matched model's M and h + g (next test): equal to rounding.
    if (id.rfind("arm", 0) == 0) continue;
    CHECK(SameBits(EveryNumberOfRun(*model), EveryNumberOfRun(generic)));
  }
  // Every built-in scenario has one: the unicycle and arm laws' specialised runs, the ball-plate
  // controllers' specialised sampled runs (against the generic loop and the generic RK4 steps).
  CHECK(fast_paths == static_cast<int>(rollout::core::Scenarios().size()));
}

namespace {

// The largest |a - b| / max(1, |b|) over every sample value, event time and value, the end time
// and every summary value of two runs; +infinity if their shapes differ (rows, columns, event
// types and value names, summary keys, end reason).
double LargestScaledDifference(const rollout::test::RecordingSink& a,
                               const rollout::test::RecordingSink& b) {
  const double kDiffer = std::numeric_limits<double>::infinity();
  double worst = 0.0;
  auto take = [&worst](double x, double y) {
    const double d = std::abs(x - y) / std::max(1.0, std::abs(y));
    worst = std::max(worst, d == d ? d : std::numeric_limits<double>::infinity());
  };
  if (a.rows.size() != b.rows.size() || a.events.size() != b.events.size() ||
      a.summary.size() != b.summary.size() || a.status.reason != b.status.reason) {
    return kDiffer;
  }
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    if (a.rows[i].size() != b.rows[i].size()) return kDiffer;
    for (Eigen::Index j = 0; j < a.rows[i].size(); ++j) take(a.rows[i][j], b.rows[i][j]);
  }
  for (std::size_t i = 0; i < a.events.size(); ++i) {
    const auto& ea = a.events[i];
    const auto& eb = b.events[i];
    if (ea.type != eb.type || ea.values.size() != eb.values.size()) return kDiffer;
    take(ea.t, eb.t);
    for (std::size_t k = 0; k < ea.values.size(); ++k) {
      if (ea.values[k].first != eb.values[k].first) return kDiffer;
      take(ea.values[k].second, eb.values[k].second);
    }
  }
  take(a.status.t, b.status.t);
  for (std::size_t k = 0; k < a.summary.size(); ++k) {
    if (a.summary[k].first != b.summary[k].first) return kDiffer;
    take(a.summary[k].second, b.summary[k].second);
  }
  return worst;
}

}  // namespace

TEST_CASE("the arm's specialised runs equal the generic loop to rounding") {
  // Its right-hand side uses that the plant's M and h + g are the law's (the same arm): the
  // TBG law's q'' = M^-1 (tau - h - g) is r + M^-1 J^T f, the hold law's is its reference
  // acceleration. The generic loop forms the torques and solves the plant's dynamics, so the two
  // differ by rounding, integrated: every number within 1e-9 (relative above 1).
  for (const char* id :
       {"arm3.no_subtask", "arm3.joint1_target", "arm3.manipulability", "arm4.polar_circle"}) {
    INFO(id);
    auto model = rollout::core::BuildScenario(id, {});
    REQUIRE(model.ok());
    REQUIRE(model->law->specialized_run(*model->plant) != nullptr);
    rollout::core::SimulationModel generic = *model;
    generic.law = std::make_shared<GenericPathLaw>(model->law);
    rollout::test::RecordingSink fast_sink, generic_sink;
    rollout::core::Simulate(*model, fast_sink);
    rollout::core::Simulate(generic, generic_sink);
    REQUIRE(fast_sink.status.ok());
    REQUIRE(generic_sink.status.ok());
    const double worst = LargestScaledDifference(fast_sink, generic_sink);
    INFO("largest scaled difference " << worst);
    CHECK(worst <= 1e-9);  // 1.5e-11 to 3.3e-11 measured (torques near the hold, N m)
    CHECK(worst > 0.0);    // not the generic loop itself
  }
}

namespace {

const char* const kBallPlatePresets[] = {
    "ball_plate.position", "ball_plate.orientation", "ball_plate.simultaneous",
    "ball_plate.simultaneous_radius_error", "ball_plate.simultaneous_perturbed"};

// The same model with the controller behind GenericPathSampled: the generic sampled loop, the
// controller's own Update and the plant's own AdvanceRk4 through their interfaces.
rollout::core::SimulationModel GenericSampledLoopOf(const rollout::core::SimulationModel& model) {
  rollout::core::SimulationModel generic = model;
  generic.sampled = std::make_shared<GenericPathSampled>(model.sampled);
  return generic;
}

// A live disturbance at the first period at or after t_reset, then a cancel after `cancel_after`
// queries (the loop asks once per period).
class ResetThenCancel final : public rollout::core::RunControl {
 public:
  ResetThenCancel(double t_reset, long cancel_after)
      : t_reset_(t_reset), cancel_after_(cancel_after) {}
  bool cancel_requested() const override { return ++queries_ > cancel_after_; }
  std::vector<std::pair<std::string, double>> TakeResets(double t) override {
    if (done_ || t < t_reset_) return {};
    done_ = true;
    return {{"yb", 0.01}, {"v", 0.4}, {"no_such_state", 1.0}};
  }

 private:
  double t_reset_;
  long cancel_after_;
  mutable long queries_ = 0;
  bool done_ = false;
};

}  // namespace

TEST_CASE("the ball-plate specialised sampled runs give the generic sampled loop's bits") {
  for (const char* id : kBallPlatePresets) {
    INFO(id);
    // Samples every period (output_dt 0) and at the presets' 10 ms.
    for (const double output_dt : {0.0, 0.01}) {
      INFO("output_dt " << output_dt);
      auto model = rollout::core::BuildScenario(id, {{"output_dt", output_dt}});
      REQUIRE(model.ok());
      REQUIRE(model->sampled->specialized_run(*model->plant) != nullptr);
      const std::vector<double> fast = EveryNumberOfRun(*model);
      CHECK(fast.size() > 10'000);
      CHECK(SameBits(fast, EveryNumberOfRun(GenericSampledLoopOf(*model))));
    }
  }
}

TEST_CASE("the perturbed ball-plate preset's specialised run equals the generic loop for seeds") {
  for (const double seed : {0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 123456789.0}) {
    INFO("seed " << seed);
    auto model = rollout::core::BuildScenario("ball_plate.simultaneous_perturbed",
                                              {{"seed", seed}, {"duration", 30.0}});
    REQUIRE(model.ok());
    CHECK(SameBits(EveryNumberOfRun(*model), EveryNumberOfRun(GenericSampledLoopOf(*model))));
  }
}

TEST_CASE("ball-plate specialised runs: scheduled and live resets and a cancel as generic") {
  for (const char* id : kBallPlatePresets) {
    INFO(id);
    auto model = rollout::core::BuildScenario(id, {{"duration", 12.0}});
    REQUIRE(model.ok());
    // Scheduled resets at the start, at a period's start and between periods (acting at the
    // next one); the chart angle goes through the plant's SetNamed. The live reset also has a
    // rejected name (a "disturbance_rejected" event).
    model->resets = {{0.0, {{"xb", 0.03}}},
                     {2.5, {{"psi", 0.2}}},
                     {4.0005, {{"xp", -0.01}, {"phi", 0.05}}}};
    CHECK(SameBits(EveryNumberOfRun(*model), EveryNumberOfRun(GenericSampledLoopOf(*model))));
    ResetThenCancel fast_control(3.0, 9000), generic_control(3.0, 9000);
    const std::vector<double> fast = EveryNumberOfRun(*model, &fast_control, false);
    CHECK(fast.front() == static_cast<double>(rollout::core::EndReason::kCancelled));
    CHECK(SameBits(fast, EveryNumberOfRun(GenericSampledLoopOf(*model), &generic_control, false)));
  }
}
