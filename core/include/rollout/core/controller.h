#pragma once
// Feedback laws u = k(t, x_measured, memory). The controller object is const; whatever it must
// remember between calls (phase, time-scale reference, supervisor bookkeeping, terminal-hold
// posture) is explicit ControllerMemory owned by the simulator (STYLE.md 1).
//
// Two kinds, both first-class:
//  * SampledController: evaluated every period() seconds; its inputs are held constant (zero-order
//    hold) in between and the plant is integrated with fixed RK4 steps (ball-plate controllers).
//  * FeedbackLaw: a continuous law evaluated inside the right-hand side of an adaptive
//    Dormand-Prince integration, with switching surfaces located exactly (TBG laws).
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "rollout/core/channels.h"
#include "rollout/core/measurement.h"
#include "rollout/core/plant.h"

namespace rollout::core {

struct SimStatus;
struct SimulationModel;
class Sink;
class RunControl;

// A whole run specialised on concrete plant and controller types (continuous_run.h,
// sampled_run.h): the type erasure happens once per run instead of at every right-hand side or
// control period.
using SpecializedRun = SimStatus (*)(const SimulationModel& model, Sink& sink, RunControl* control);

struct ControllerMemory {
  virtual ~ControllerMemory() = default;
};

// Collects the per-run figures of merit while samples and events pass by.
class Summarizer {
 public:
  virtual ~Summarizer() = default;
  // `row` is a full output row: row[0] = t, then the controller's channels in order.
  virtual void OnSample(const ConstVecRef& row) = 0;
  virtual void OnEvent(const Event& /*event*/) {}
  // `end_t` is the time the run ended.
  virtual Summary Finish(double end_t) = 0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Output channels, excluding "t" (the simulator prepends it).
  virtual std::vector<ChannelInfo> channels() const = 0;
  // Fresh memory for a run starting at t = 0 from the true state x0.
  virtual std::unique_ptr<ControllerMemory> MakeMemory(const ConstVecRef& x0) const = 0;
  // One output row (size channels().size()) at time t for plant state x, current input u.
  virtual void CalcOutputs(double t, const ConstVecRef& x, const ConstVecRef& u,
                           const ControllerMemory& memory, VecRef out) const = 0;
  virtual std::unique_ptr<Summarizer> MakeSummarizer() const = 0;
};

// What a sampled controller tells the simulator after an update.
enum class SampledDecision {
  kContinue,  // hold the new input for one period
  kFinished,  // the supervisor stopped: this instant is logged and the run ends
};

class SampledController : public Controller {
 public:
  // Control period Ts [s] (> 0). The integrator step must divide it.
  virtual double period() const = 0;
  // Called at t = k * Ts with the TRUE plant state; the controller forms its measurement from it
  // (adding noise drawn from `noise`, using its own nominal parameters) and writes the input `u`
  // to hold over [t, t + Ts). It may append events (reversal, coordinate change, stop).
  virtual SampledDecision Update(double t, const ConstVecRef& x, NoiseSource& noise,
                                 ControllerMemory& memory, VecRef u,
                                 std::vector<Event>& events) const = 0;
  // The run specialised on this controller's concrete type and its plant's (fixed-size state and
  // input, its update and the plant's steps called directly, not through the interfaces;
  // sampled_run.h), or nullptr for the generic loop. Simulate asks once per run with the model's
  // plant; return nullptr if it is not the type specialised for. The specialised run must give
  // the same results as the generic one.
  virtual SpecializedRun specialized_run(const Plant& /*plant*/) const { return nullptr; }
};

class FeedbackLaw : public Controller {
 public:
  // u = k(t, x, memory), evaluated inside the right-hand side. Must not allocate nor modify memory.
  virtual void CalcInput(double t, const ConstVecRef& x, const ControllerMemory& memory,
                         VecRef u) const = 0;
  // Switching function: while it is > 0 nothing happens; the simulator locates (by bisection on
  // the dense output) the first time it becomes <= 0 and calls OnSwitch there. Default: never.
  virtual double SwitchingFunction(double /*t*/, const ConstVecRef& /*x*/,
                                   const ControllerMemory& /*memory*/) const {
    return 1.0;
  }
  // Change mode at the located switching time (e.g. enter the terminal hold); may emit events.
  virtual void OnSwitch(double /*t*/, const ConstVecRef& /*x*/, ControllerMemory& /*memory*/,
                        std::vector<Event>& /*events*/) const {}
  // After every accepted step (t is its end): bookkeeping such as branch tracking of an angle,
  // and marker events ("t_f_reached"). Return a non-empty reason to stop the run with a numerical
  // failure (e.g. "b1 = 3e-13: heading perpendicular to the line of sight").
  virtual std::string AfterStep(double /*t_prev*/, double /*t*/, const ConstVecRef& /*x*/,
                                ControllerMemory& /*memory*/,
                                std::vector<Event>& /*events*/) const {
    return {};
  }
  // The run specialised on this law's concrete type and its plant's (a fixed-size state, the
  // right-hand side inlined; continuous_run.h), or nullptr for the generic loop. Simulate asks
  // once per run with the model's plant; return nullptr if it is not the type specialised for.
  // The specialised run must give the generic one's results: the same bits, or the same to
  // rounding where it uses an exact identity of its concrete plant that the generic loop cannot
  // (the arm's matched model, tbg_arm_controller.h), with a test of each (specialized_run_test).
  virtual SpecializedRun specialized_run(const Plant& /*plant*/) const { return nullptr; }
};

}  // namespace rollout::core
