#pragma once
// The ball-plate presets of ball-plate.md section 13. Every preset value is a parameter with its
// unit and bounds, defaulting to the verified value:
//   xb0, yb0, xp0, yp0 [m], phi0 [rad], u0, v0, psi0 [rad]  initial state (chart of the attitude)
//   rho_n [m] controller's radius, rho_true [m] plant's radius, l [m] virtual-centre offset
//     (simultaneous control only)
//   Q (vector: the diagonal of the LQ state weight, length = size of xi), R (vector: the diagonal
//     of the input weight), alpha [1/rad or 1/m] prescribed degree of stability (per unit tau)
//   L [rad or m] time-scale amplitude, Th [s] phase duration, Ts [s] control period
//   eps_stop, max_cycles, n_min, T_avg [s]: supervisor (section 8)
//   noise_std [m and rad] measurement-noise std (section 9), seed: its generator's seed
//   duration [s]: the run ends at the supervisor's stop or here, whichever comes first
//   output_dt [s]: logged sample spacing, a multiple of Ts (0 = every period)
// Cross-field checks (errors name the field): Th a multiple of Ts; 2 Ts <= T_avg <= Th;
// output_dt a multiple of Ts; the initial time scale below L; duration <= 1e7 Ts; the LQ design
// must succeed ("Q"). The RK4 step is the largest h <= 1 ms that divides Ts.
#include "rollout/core/scenario.h"

namespace rollout::core::ball_plate {

Scenario PositionScenario();                 // ball_plate.position (section 4)
Scenario OrientationScenario();              // ball_plate.orientation (section 5)
Scenario SimultaneousScenario();             // ball_plate.simultaneous (section 6.4)
Scenario SimultaneousRadiusErrorScenario();  // ball_plate.simultaneous_radius_error (section 9)
Scenario SimultaneousPerturbedScenario();    // ball_plate.simultaneous_perturbed (section 9)

}  // namespace rollout::core::ball_plate
