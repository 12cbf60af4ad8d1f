#pragma once
// Declarations of every built-in scenario factory (one per preset), listed by builtin.cc.
#include "rollout/core/scenario.h"

namespace rollout::core {
// -- BALL-PLATE --
namespace ball_plate {  // ball-plate.md section 13; core/src/ball_plate/scenarios.cc
Scenario PositionScenario();                 // ball_plate.position
Scenario OrientationScenario();              // ball_plate.orientation
Scenario SimultaneousScenario();             // ball_plate.simultaneous
Scenario SimultaneousRadiusErrorScenario();  // ball_plate.simultaneous_radius_error
Scenario SimultaneousPerturbedScenario();    // ball_plate.simultaneous_perturbed
}  // namespace ball_plate
// -- ARM --
namespace arm {  // tbg-arm-unicycle.md sections 4.5, 7; core/src/arm/arm_scenarios.cc
Scenario NoSubtaskScenario();       // arm3.no_subtask     (Q1; Figs. 6(a), 7, 8)
Scenario JointTargetScenario();     // arm3.joint1_target  (Q2; Figs. 6(b), 7(a))
Scenario ManipulabilityScenario();  // arm3.manipulability (Q3; Figs. 6(c), 7(b))
Scenario PolarCircleScenario();     // arm4.polar_circle   (polar task, Q3; Fig. 9)
}  // namespace arm
// -- UNICYCLE --
namespace unicycle {  // tbg-arm-unicycle.md sections 5.5, 7; core/src/unicycle/scenarios.cc
Scenario StraightScenario();      // unicycle.straight      (Figs. 12-13)
Scenario CircleStartScenario();   // unicycle.circle_start  (Figs. 14-15)
Scenario TbgShapeScenario();      // unicycle.tbg_shape     (Figs. 16-18)
Scenario CanudasDeWitScenario();  // unicycle.canudas_de_wit (Fig. 17 comparison)
Scenario DisturbanceScenario();   // unicycle.disturbance   (Fig. 19)
// The start of unicycle.circle_start (near-singular replacement of section 5.5), for tests.
void CircleStart(double radius, double angle_deg, double theta0, double& x, double& y);
}  // namespace unicycle
}  // namespace rollout::core
