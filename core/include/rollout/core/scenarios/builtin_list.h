#pragma once
// Declarations of every built-in scenario factory (one per preset), listed by builtin.cc.
#include "rollout/core/scenario.h"

namespace rollout::core {
// -- BALL-PLATE --
// -- ARM --
namespace arm {  // tbg-arm-unicycle.md sections 4.5, 7; core/src/arm/arm_scenarios.cc
Scenario NoSubtaskScenario();       // arm3.no_subtask     (Q1; Figs. 6(a), 7, 8)
Scenario JointTargetScenario();     // arm3.joint1_target  (Q2; Figs. 6(b), 7(a))
Scenario ManipulabilityScenario();  // arm3.manipulability (Q3; Figs. 6(c), 7(b))
Scenario PolarCircleScenario();     // arm4.polar_circle   (polar task, Q3; Fig. 9)
}  // namespace arm
// -- UNICYCLE --
}  // namespace rollout::core
