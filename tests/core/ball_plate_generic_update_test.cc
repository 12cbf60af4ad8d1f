// Each ball-plate controller overrides Update with the generic body instantiated on itself
// (time_state_update.h), so no preset reaches TimeStateController::Update, the body with
// virtual hooks that a new controller gets when it does not override. This runs every preset
// once more with that generic body and asserts the same rows, events and summary bit for bit.
#include <catch2/catch.hpp>

#include <cstring>
#include <memory>
#include <string>

#include "recording_sink.h"
#include "rollout/core/ball_plate/time_state_controller.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

namespace core = rollout::core;
using rollout::test::RecordingSink;

namespace {

// Forwards everything to a time-state controller, but Update to the base class's generic body.
class GenericUpdateOf final : public core::SampledController {
 public:
  explicit GenericUpdateOf(std::shared_ptr<const core::ball_plate::TimeStateController> inner)
      : inner_(std::move(inner)) {}
  double period() const override { return inner_->period(); }
  std::vector<core::ChannelInfo> channels() const override { return inner_->channels(); }
  std::unique_ptr<core::ControllerMemory> MakeMemory(const core::ConstVecRef& x0) const override {
    return inner_->MakeMemory(x0);
  }
  void CalcOutputs(double t, const core::ConstVecRef& x, const core::ConstVecRef& u,
                   const core::ControllerMemory& memory, core::VecRef out) const override {
    inner_->CalcOutputs(t, x, u, memory, out);
  }
  std::unique_ptr<core::Summarizer> MakeSummarizer() const override {
    return inner_->MakeSummarizer();
  }
  core::SampledDecision Update(double t, const core::ConstVecRef& x, core::NoiseSource& noise,
                               core::ControllerMemory& memory, core::VecRef u,
                               std::vector<core::Event>& events) const override {
    return inner_->core::ball_plate::TimeStateController::Update(t, x, noise, memory, u, events);
  }

 private:
  std::shared_ptr<const core::ball_plate::TimeStateController> inner_;
};

bool SameBits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())) == 0;
}

void RequireSameRun(const RecordingSink& own, const RecordingSink& generic) {
  REQUIRE(own.rows.size() == generic.rows.size());
  REQUIRE(own.rows.size() > 100);
  for (size_t i = 0; i < own.rows.size(); ++i) {
    INFO("row " << i);
    REQUIRE(SameBits(own.rows[i], generic.rows[i]));
  }
  REQUIRE(own.events.size() == generic.events.size());
  for (size_t i = 0; i < own.events.size(); ++i) {
    CHECK(own.events[i].type == generic.events[i].type);
    CHECK(std::memcmp(&own.events[i].t, &generic.events[i].t, sizeof(double)) == 0);
    REQUIRE(own.events[i].values.size() == generic.events[i].values.size());
    for (size_t k = 0; k < own.events[i].values.size(); ++k) {
      CHECK(std::memcmp(&own.events[i].values[k].second, &generic.events[i].values[k].second,
                        sizeof(double)) == 0);
    }
  }
  CHECK(own.status.reason == generic.status.reason);
  CHECK(std::memcmp(&own.status.t, &generic.status.t, sizeof(double)) == 0);
}

}  // namespace

TEST_CASE("ball-plate: the generic time-state Update gives each controller's own bits") {
  for (const std::string id :
       {"ball_plate.position", "ball_plate.orientation", "ball_plate.simultaneous",
        "ball_plate.simultaneous_radius_error", "ball_plate.simultaneous_perturbed"}) {
    INFO(id);
    auto model = core::BuildScenario(id, {{"output_dt", 0.0}});
    REQUIRE(model.ok());
    RecordingSink own;
    core::Simulate(*model, own);

    auto time_state =
        std::dynamic_pointer_cast<const core::ball_plate::TimeStateController>(model->sampled);
    REQUIRE(time_state != nullptr);
    core::SimulationModel generic_model = *model;
    generic_model.sampled = std::make_shared<GenericUpdateOf>(time_state);
    RecordingSink generic;
    core::Simulate(generic_model, generic);

    CHECK(own.status.reason == core::EndReason::kReachedEnd);
    RequireSameRun(own, generic);
  }
}
