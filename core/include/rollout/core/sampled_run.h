#pragma once
// The sampled loop (simulate.h: a SampledController's inputs held over each period, classical
// RK4 with a fixed step inside it, ball-plate.md 1.3) as a template on the state and input types
// and the period's two actions, the controller's update and the plant's steps. simulate.cc
// instantiates it once for every controller (virtual calls on dynamic-size vectors); a controller
// may instantiate it on its concrete type and its plant's, with fixed-size vectors and both
// actions called directly, and return that instance from SampledController::specialized_run (type
// erasure once per run). Both instances run this one loop, so the samples, events, resets, run
// control and noise are handled the same way; the two actions must give the same bits as the
// virtual calls. Internal to the core: include it only from core sources.
#include <algorithm>
#include <cmath>
#include <vector>

#include "rollout/core/continuous_run.h"
#include "rollout/core/format.h"
#include "rollout/core/measurement.h"
#include "rollout/core/simulate.h"

namespace rollout::core::detail {

// update(t, x, noise, memory, u, events) -> SampledDecision is SampledController::Update;
// advance(t, h, substeps, u, x) is Plant::AdvanceRk4. State and Input are Eigen column vectors
// (dynamic or fixed size; they bind to ConstVecRef and VecRef). Samples are logged at the start
// of each period after the update.
template <class State, class Input, class Update, class Advance>
SimStatus SimulateSampledWith(const SimulationModel& model, Sink& sink, RunControl* control,
                              Update&& update, Advance&& advance) {
  const SampledController& ctl = *model.sampled;
  const IntegrationOptions& opt = model.integration;
  const double Ts = ctl.period();
  const int substeps = std::max(1, static_cast<int>(std::lround(Ts / opt.fixed_step)));
  const double h = Ts / substeps;
  const long output_every =
      opt.output_dt > 0 ? std::max(1L, std::lround(opt.output_dt / Ts)) : 1L;
  const long last_period = static_cast<long>(std::ceil(model.t_end / Ts - 1e-9));

  RunOutput out(model, sink);
  NoiseSource noise(model.seed);
  auto mem = ctl.MakeMemory(model.x0);
  State x = model.x0;
  Input u;
  u.setZero(model.plant->num_inputs());
  std::vector<Event> events;
  ResetSchedule resets(model.resets);

  SimStatus status;
  // Periods until the next sample (k % output_every == 0 without a division per period).
  long until_output = 0;
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * Ts;
    resets.ApplyDue(t + 1e-9 * Ts, t, out, x, events);
    if (control != nullptr) {
      const auto live = control->TakeResets(t);
      if (!live.empty()) out.ApplyResets(t, live, x, events, false);
    }
    const SampledDecision decision = update(t, x, noise, *mem, u, events);
    out.Flush(events);
    const bool last = k >= last_period || decision == SampledDecision::kFinished;
    const bool sample = until_output == 0;
    until_output = sample ? output_every - 1 : until_output - 1;
    if (sample || last) {
      if (!out.Emit(t, x, u, *mem, status)) return out.Finish(status);
    }
    if (decision == SampledDecision::kFinished) {
      return out.Finish(Ended(EndReason::kReachedEnd, t,
                              "controller finished at t = " + FormatNumber(t) + " s"));
    }
    if (last) return out.Finish(Ended(EndReason::kReachedEnd, t, "reached the end"));
    if (control != nullptr && control->cancel_requested()) {
      return out.Finish(
          Ended(EndReason::kCancelled, t, "cancelled at t = " + FormatNumber(t) + " s"));
    }
    advance(t, h, substeps, u, x);
    if (!out.CheckStateOf(t + Ts, x, status)) return out.Finish(status);
  }
}

}  // namespace rollout::core::detail
