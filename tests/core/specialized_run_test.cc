// The fast paths give the same bits as the generic loop: a law's specialized_run (a fixed-size
// state, the closed loop inlined; continuous_run.h) and a plant's AdvanceRk4 override (rk4.h) are
// compared with the same model run through forwarding wrappers that keep only the generic,
// virtual-per-evaluation interfaces. Every sample, event value and summary value must match
// exactly: the fast paths are the same arithmetic, not an approximation of it.
#include <catch2/catch.hpp>

#include <cstring>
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

// Forwards every Plant call except AdvanceRk4, so sampled runs take the generic RK4 loop.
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

// Every number a run produced, in order: samples, event times and values, the summary.
std::vector<double> EveryNumberOfRun(const rollout::core::SimulationModel& model) {
  rollout::test::RecordingSink sink;
  rollout::core::Simulate(model, sink);
  REQUIRE(sink.status.ok());
  std::vector<double> all;
  for (const auto& row : sink.rows) all.insert(all.end(), row.data(), row.data() + row.size());
  for (const auto& e : sink.events) {
    all.push_back(e.t);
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
    CHECK(SameBits(EveryNumberOfRun(*model), EveryNumberOfRun(generic)));
  }
  // Every built-in scenario has one: the unicycle and arm laws' specialised runs, the ball-plate
  // plant's AdvanceRk4.
  CHECK(fast_paths == static_cast<int>(rollout::core::Scenarios().size()));
}
