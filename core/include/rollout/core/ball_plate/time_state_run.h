#pragma once
// The sampled run specialised on a final time-state controller and the ball-plate plant
// (TimeStateController::SpecializedRunAs): the loop of sampled_run.h on a fixed-size 14-state
// and 3-input held by the loop, with the controller's update body (time_state_update.h) and the
// plant's RK4 steps (held_step.h, inlined into one function) called directly instead of through
// two virtual calls on heap vectors every period. (Inlining the steps into the loop itself was
// measured 11 % slower, with 3 % fewer instructions.) The same operations as the virtual Update
// and BallPlatePlant::AdvanceRk4, so the same bits (tests/core/specialized_run_test.cc). Included
// only by the controllers' sources.
#include <Eigen/Core>
#include <vector>

#include "rollout/core/ball_plate/held_step.h"
#include "rollout/core/ball_plate/plant.h"
#include "rollout/core/ball_plate/time_state_controller.h"
#include "rollout/core/ball_plate/time_state_update.h"
#include "rollout/core/sampled_run.h"

namespace rollout::core::ball_plate {

template <class Derived>
SpecializedRun TimeStateController::SpecializedRunAs(const Plant& plant) {
  if (dynamic_cast<const BallPlatePlant*>(&plant) == nullptr) return nullptr;
  return &TimeStateController::RunAs<Derived>;
}

template <class Derived>
SimStatus TimeStateController::RunAs(const SimulationModel& model, Sink& sink,
                                     RunControl* control) {
  // Simulate calls the run with the model whose controller and plant chose it.
  const TimeStateController& ctl = static_cast<const Derived&>(*model.sampled);
  const double inv_rho = static_cast<const BallPlatePlant&>(*model.plant).inv_rho();
  using State = Eigen::Matrix<double, kNumBallPlateStates, 1>;
  using Input = Eigen::Matrix<double, kNumBallPlateInputs, 1>;
  auto update = [&ctl](double t, const State& x, NoiseSource& noise, ControllerMemory& memory,
                       Input& u, std::vector<Event>& events) {
    return ctl.UpdateAs<Derived>(t, x, noise, memory, u, events);
  };
  auto advance = [inv_rho](double /*t*/, double h, int substeps, const Input& u, State& x) {
    AdvanceHeldRk4(inv_rho, h, substeps, u, x);
  };
  return detail::SimulateSampledWith<State, Input>(model, sink, control, update, advance);
}

}  // namespace rollout::core::ball_plate
