// The built-in scenarios: one line per preset (ARCHITECTURE.md). Each system keeps its
// schemas and factories next to its controllers; this file only lists them, in the order the
// API and the viewer show them.
#include "rollout/core/scenario.h"
#include "rollout/core/scenarios/builtin_list.h"

namespace rollout::core {

const std::vector<Scenario>& Scenarios() {
  static const std::vector<Scenario> all = [] {
    std::vector<Scenario> list;
    // ball-plate (ball-plate.md section 13)
    // -- BALL-PLATE SCENARIOS --
    list.push_back(ball_plate::PositionScenario());
    list.push_back(ball_plate::OrientationScenario());
    list.push_back(ball_plate::SimultaneousScenario());
    list.push_back(ball_plate::SimultaneousRadiusErrorScenario());
    list.push_back(ball_plate::SimultaneousPerturbedScenario());
    // arm (tbg-arm-unicycle.md section 7)
    // -- ARM SCENARIOS --
    list.push_back(arm::NoSubtaskScenario());
    list.push_back(arm::JointTargetScenario());
    list.push_back(arm::ManipulabilityScenario());
    list.push_back(arm::PolarCircleScenario());
    // unicycle (tbg-arm-unicycle.md section 7)
    // -- UNICYCLE SCENARIOS --
    list.push_back(unicycle::StraightScenario());
    list.push_back(unicycle::CircleStartScenario());
    list.push_back(unicycle::TbgShapeScenario());
    list.push_back(unicycle::CanudasDeWitScenario());
    list.push_back(unicycle::DisturbanceScenario());
    return list;
  }();
  return all;
}

}  // namespace rollout::core
