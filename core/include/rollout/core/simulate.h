#pragma once
// The simulation loop: integrates a Plant under a Controller, with scheduled and live state
// resets, cancellation checked between steps, and a finite-state check every step (STYLE.md 8).
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rollout/core/controller.h"
#include "rollout/core/plant.h"
#include "rollout/core/sink.h"
#include "rollout/core/status.h"

namespace rollout::core {

// Options are a struct with documented defaults and one validator (STYLE.md 4).
struct IntegrationOptions {
  // SampledController: classical RK4 with this fixed step [s]; it must divide the period.
  double fixed_step = 1e-3;
  // FeedbackLaw: Dormand-Prince 5(4) with these tolerances and step cap [s].
  double abs_tol = 1e-10;
  double rel_tol = 1e-10;
  double max_step = 0.01;
  double first_step = 1e-6;
  // Spacing of output samples [s]. Sampled controllers: a multiple of the period (0 = every
  // period). Feedback laws: dense output at exactly k * output_dt (must be > 0).
  double output_dt = 0.0;
  // A state component whose magnitude exceeds this (or is not finite) ends the run as diverged.
  double divergence_limit = 1e6;

  Status Validate() const;
};

// A scheduled state reset: at time t, set the named components (an event "disturbance").
struct StateReset {
  double t = 0.0;
  std::vector<std::pair<std::string, double>> assignments;
};

// Everything one run needs; built by a scenario factory, immutable, shareable across threads.
struct SimulationModel {
  std::shared_ptr<const Plant> plant;
  // Exactly one of the two is set.
  std::shared_ptr<const SampledController> sampled;
  std::shared_ptr<const FeedbackLaw> law;
  Eigen::VectorXd x0;
  double t_end = 0.0;
  IntegrationOptions integration;
  std::vector<StateReset> resets;
  std::uint64_t seed = 0;

  const Controller& controller() const;
  // Validates the pieces against each other (sizes, step vs period, reset names).
  Status Validate() const;
  // Channel layout as the sink will see it (t first).
  RunLayout Layout() const;
};

enum class EndReason {
  kReachedEnd,        // t_end reached, or the controller's supervisor finished
  kCancelled,         // the cancel token was set
  kDiverged,          // a state became non-finite or exceeded the divergence limit
  kStepFailed,        // the integrator could not make progress
  kNumericalFailure,  // the controller reported a failure (singular configuration, ...)
  kInvalid,           // the model did not validate; nothing was simulated
};

const char* ToString(EndReason reason);  // "reached_end", "cancelled", "diverged", ...

struct SimStatus {
  EndReason reason = EndReason::kReachedEnd;
  double t = 0.0;           // time at which the run ended
  int state_index = -1;     // kDiverged: the offending component
  std::string state_name;   // kDiverged: its name
  std::string message;      // human-readable reason
  // CPU time of the calling thread spent in the run, from the loop's start to its end, sink
  // calls included [s] (0 for an invalid model). Set before Sink::OnFinish sees the status.
  double cpu_time_s = 0.0;
  bool ok() const { return reason == EndReason::kReachedEnd; }
};

// Lets the outside world steer a running simulation between steps, without the core knowing
// about threads: the server implements it with its own synchronisation.
class RunControl {
 public:
  virtual ~RunControl() = default;
  virtual bool cancel_requested() const = 0;
  // State resets requested now (live disturbances), applied at the next step boundary. Called
  // between steps with the current time; usually returns nothing.
  virtual std::vector<std::pair<std::string, double>> TakeResets(double /*t*/) { return {}; }
};

// A cancel token only (batch runs, CLI).
class CancelToken final : public RunControl {
 public:
  void Cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancel_requested() const override { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> cancelled_{false};
};

// Runs the model from t = 0 to model.t_end (or until the controller finishes, the run is
// cancelled, or it fails), streaming into `sink`. Never throws for numerical trouble: the status
// says what happened, and no non-finite sample ever reaches the sink.
SimStatus Simulate(const SimulationModel& model, Sink& sink, RunControl* control = nullptr);

}  // namespace rollout::core
