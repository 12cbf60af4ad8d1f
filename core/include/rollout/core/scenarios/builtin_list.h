#pragma once
// The built-in scenarios: the one list a new preset is added to (ARCHITECTURE.md). Each line
// names a factory `Scenario NAME()` in its system's namespace, defined next to the system's
// controllers; the declarations below and the registry's order (core/src/scenarios/builtin.cc,
// the order the API and the viewer show) are both made from this list.
#include "rollout/core/scenario.h"

// X(system namespace, factory)                           scenario id, paper figures
#define ROLLOUT_BUILTIN_SCENARIOS(X)                                                            \
  /* ball-plate.md section 13; core/src/ball_plate/scenarios.cc */                            \
  X(ball_plate, PositionScenario)                /* ball_plate.position */                    \
  X(ball_plate, OrientationScenario)             /* ball_plate.orientation */                 \
  X(ball_plate, SimultaneousScenario)            /* ball_plate.simultaneous */                \
  X(ball_plate, SimultaneousRadiusErrorScenario) /* ball_plate.simultaneous_radius_error */   \
  X(ball_plate, SimultaneousPerturbedScenario)   /* ball_plate.simultaneous_perturbed */      \
  /* tbg-arm-unicycle.md sections 4.5, 7; core/src/arm/arm_scenarios.cc */                    \
  X(arm, NoSubtaskScenario)      /* arm3.no_subtask     (Q1; Figs. 6(a), 7, 8) */             \
  X(arm, JointTargetScenario)    /* arm3.joint1_target  (Q2; Figs. 6(b), 7(a)) */             \
  X(arm, ManipulabilityScenario) /* arm3.manipulability (Q3; Figs. 6(c), 7(b)) */             \
  X(arm, PolarCircleScenario)    /* arm4.polar_circle   (polar task, Q3; Fig. 9) */           \
  /* tbg-arm-unicycle.md sections 5.5, 7; core/src/unicycle/scenarios.cc */                   \
  X(unicycle, StraightScenario)     /* unicycle.straight       (Figs. 12-13) */               \
  X(unicycle, CircleStartScenario)  /* unicycle.circle_start   (Figs. 14-15) */               \
  X(unicycle, TbgShapeScenario)     /* unicycle.tbg_shape      (Figs. 16-18) */               \
  X(unicycle, CanudasDeWitScenario) /* unicycle.canudas_de_wit (Fig. 17 comparison) */        \
  X(unicycle, DisturbanceScenario)  /* unicycle.disturbance    (Fig. 19) */

namespace rollout::core {
#define ROLLOUT_DECLARE_SCENARIO(ns, factory) \
  namespace ns {                              \
  Scenario factory();                         \
  }
ROLLOUT_BUILTIN_SCENARIOS(ROLLOUT_DECLARE_SCENARIO)
#undef ROLLOUT_DECLARE_SCENARIO

namespace unicycle {
// The start of unicycle.circle_start (near-singular replacement of section 5.5), for tests.
void CircleStart(double radius, double angle_deg, double theta0, double& x, double& y);
}  // namespace unicycle
}  // namespace rollout::core
