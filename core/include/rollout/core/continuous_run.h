#pragma once
// The simulation loops' shared plumbing (RunOutput) and the continuous loop as a template on the
// state type and the closed-loop right-hand side (simulate.h describes the loops). simulate.cc
// instantiates it once for every law (virtual calls on a dynamic-size state); a law may instantiate
// it on its concrete type and its plant's, with a fixed-size state and the right-hand side inlined,
// and return that instance from FeedbackLaw::specialized_run (type erasure once per run).
// Internal to the core: include it only from core sources.
#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <time.h>

#include <boost/numeric/odeint.hpp>

#include "rollout/core/format.h"
#include "rollout/core/simulate.h"

namespace rollout::core::detail {

// CPU time of the calling thread [s] (POSIX thread clock; the run happens on one thread).
inline double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <class State>
State StateFrom(const Eigen::VectorXd& x0) {
  if constexpr (std::is_same_v<State, std::vector<double>>) {
    return State(x0.data(), x0.data() + x0.size());
  } else {
    State s{};
    assert(static_cast<Eigen::Index>(s.size()) == x0.size());
    std::copy(x0.data(), x0.data() + x0.size(), s.begin());
    return s;
  }
}

// Shared plumbing of both loops: events, samples, divergence checks, the final status.
class RunOutput {
 public:
  RunOutput(const SimulationModel& model, Sink& sink)
      : model_(model),
        sink_(sink),
        summarizer_(model.controller().MakeSummarizer()),
        state_names_(model.plant->state_names()),
        channels_(model.controller().channels()),
        row_(static_cast<Eigen::Index>(channels_.size()) + 1),
        cpu_start_(ThreadCpuSeconds()) {}

  void Flush(std::vector<Event>& events) {
    for (const auto& e : events) {
      summarizer_->OnEvent(e);
      sink_.OnEvent(e);
    }
    events.clear();
  }

  // Computes and emits one row; returns false (and fills `status`) if it is not finite.
  bool Emit(double t, const ConstVecRef& x, const ConstVecRef& u, const ControllerMemory& mem,
            SimStatus& status) {
    row_[0] = t;
    model_.controller().CalcOutputs(t, x, u, mem, row_.tail(row_.size() - 1));
    for (Eigen::Index i = 1; i < row_.size(); ++i) {
      if (!std::isfinite(row_[i])) {
        status.reason = EndReason::kDiverged;
        status.t = t;
        status.state_index = -1;
        status.state_name = channels_[static_cast<size_t>(i - 1)].name;
        status.message = "diverged at t = " + FormatNumber(t) + " s: output channel '" +
                         status.state_name + "' is not finite";
        return false;
      }
    }
    summarizer_->OnSample(row_);
    sink_.OnSample(row_);
    return true;
  }

  // Finite-state check (STYLE.md 8).
  bool CheckState(double t, const ConstVecRef& x, SimStatus& status) const {
    const double limit = model_.integration.divergence_limit;
    // One comparison per component on the common path: !(|x| <= limit) is also true for NaN and
    // infinities.
    bool all_within = true;
    for (Eigen::Index i = 0; i < x.size(); ++i) all_within &= std::abs(x[i]) <= limit;
    if (all_within) return true;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      if (!std::isfinite(x[i]) || std::abs(x[i]) > limit) {
        status.reason = EndReason::kDiverged;
        status.t = t;
        status.state_index = static_cast<int>(i);
        status.state_name = state_names_[static_cast<size_t>(i)];
        status.message = "diverged at t = " + FormatNumber(t) + " s in state " + std::to_string(i) +
                         " (" + status.state_name + " = " + FormatNumber(x[i]) + ")";
        return false;
      }
    }
    return true;
  }

  // Applies resets; each accepted one becomes a "disturbance" event.
  void ApplyResets(double t, const std::vector<std::pair<std::string, double>>& assignments,
                   VecRef x, std::vector<Event>& events, bool scheduled) const {
    Event e{t, "disturbance", scheduled ? "scheduled state reset" : "live state reset", {}};
    for (const auto& [name, value] : assignments) {
      const Status s = model_.plant->SetNamed(x, name, value);
      if (s.ok()) {
        e.values.emplace_back(name, value);
      } else {
        events.push_back({t, "disturbance_rejected", s.message(), {}});
      }
    }
    if (!e.values.empty()) events.push_back(std::move(e));
  }

  SimStatus Finish(SimStatus status) {
    const Summary summary = summarizer_->Finish(status.t);
    status.cpu_time_s = ThreadCpuSeconds() - cpu_start_;
    sink_.OnFinish(status, summary);
    return status;
  }

 private:
  const SimulationModel& model_;
  Sink& sink_;
  std::unique_ptr<Summarizer> summarizer_;
  std::vector<std::string> state_names_;
  std::vector<ChannelInfo> channels_;
  Eigen::VectorXd row_;
  double cpu_start_;
};

inline SimStatus Ended(EndReason reason, double t, std::string message) {
  SimStatus s;
  s.reason = reason;
  s.t = t;
  s.message = std::move(message);
  return s;
}

// The model's scheduled state resets (simulate.h, StateReset) in time order, and which of them
// have acted: both loops apply every reset due by an instant, at a period's start (sampled) or at
// a cut of the integration (continuous).
class ResetSchedule {
 public:
  explicit ResetSchedule(std::vector<StateReset> resets) : resets_(std::move(resets)) {
    std::sort(resets_.begin(), resets_.end(),
              [](const StateReset& a, const StateReset& b) { return a.t < b.t; });
  }

  // The time of the next reset not yet applied (+infinity when none is left).
  double next_time() const {
    return next_ < resets_.size() ? resets_[next_].t : std::numeric_limits<double>::infinity();
  }

  // Applies, in time order and at the instant t, every reset not yet applied whose time is at
  // or before `due` (a tolerance above t for a period's start).
  void ApplyDue(double due, double t, const RunOutput& out, VecRef x, std::vector<Event>& events) {
    for (; next_ < resets_.size() && resets_[next_].t <= due; ++next_) {
      out.ApplyResets(t, resets_[next_].assignments, x, events, true);
    }
  }

 private:
  std::vector<StateReset> resets_;
  std::size_t next_ = 0;
};

// Continuous feedback law: adaptive Dormand-Prince 5(4) with dense output; samples at exactly
// k * output_dt; switching surfaces and scheduled resets cut the integration exactly
// (tbg-arm-unicycle.md 6).
// State: std::vector<double> (any size) or std::array<double, N> (odeint gives the same bits for
// both: the same operations element by element). rhs(s, sdot, t, memory) evaluates the closed loop.
template <class State, class Rhs>
SimStatus SimulateContinuousWith(const SimulationModel& model, Sink& sink, RunControl* control,
                                 Rhs&& closed_loop) {
  namespace odeint = boost::numeric::odeint;
  const Plant& plant = *model.plant;
  const FeedbackLaw& law = *model.law;
  const IntegrationOptions& opt = model.integration;
  const double t_end = model.t_end;
  const double dt_out = opt.output_dt;
  const long n_out = static_cast<long>(std::floor(t_end / dt_out + 1e-9));

  RunOutput out(model, sink);
  auto mem = law.MakeMemory(model.x0);
  const auto n = static_cast<Eigen::Index>(model.x0.size());
  State xs = StateFrom<State>(model.x0);
  State xtmp = xs;
  Eigen::Map<Eigen::VectorXd> xt(xtmp.data(), n);
  Eigen::VectorXd u_out = Eigen::VectorXd::Zero(plant.num_inputs());
  std::vector<Event> events;
  ResetSchedule resets(model.resets);

  auto rhs = [&](const State& s, State& ds, double t) { closed_loop(s, ds, t, *mem); };
  auto dense = odeint::make_dense_output(opt.abs_tol, opt.rel_tol, opt.max_step,
                                         odeint::runge_kutta_dopri5<State>());
  SimStatus status;
  long k_out = 0;  // next output index
  auto emit_state = [&](double t, const ConstVecRef& x) {
    law.CalcInput(t, x, *mem, u_out);
    return out.Emit(t, x, u_out, *mem, status);
  };
  auto output_time = [&](long k) { return k >= n_out + 1 ? t_end : k * dt_out; };
  const bool extra_final = std::abs(n_out * dt_out - t_end) > 1e-9 * dt_out;
  const long last_k = extra_final ? n_out + 1 : n_out;

  // Scheduled resets at t = 0 act before the first sample.
  double t = 0.0;
  {
    Eigen::Map<Eigen::VectorXd> x(xs.data(), n);
    resets.ApplyDue(0.0, 0.0, out, x, events);
    out.Flush(events);
    if (!out.CheckState(0.0, x, status)) return out.Finish(status);
    if (!emit_state(0.0, x)) return out.Finish(status);
    k_out = 1;
  }
  dense.initialize(xs, t, std::min(opt.first_step, opt.max_step));
  long steps = 0;
  const long max_steps = 50'000'000;

  while (true) {
    if (control != nullptr) {
      if (control->cancel_requested()) {
        return out.Finish(Ended(EndReason::kCancelled, t, "cancelled at t = " + FormatNumber(t) + " s"));
      }
      auto live = control->TakeResets(t);
      if (!live.empty()) {
        xtmp = dense.current_state();
        out.ApplyResets(t, live, xt, events, false);
        out.Flush(events);
        dense.initialize(xtmp, t, dense.current_time_step());
      }
    }
    std::pair<double, double> span;
    try {
      span = dense.do_step(rhs);
    } catch (const std::exception& e) {
      return out.Finish(Ended(EndReason::kStepFailed, t,
                              std::string("step failed at t = ") + FormatNumber(t) + " s: " + e.what()));
    }
    if (++steps > max_steps || span.second - span.first < 1e-15 * std::max(1.0, t)) {
      return out.Finish(Ended(EndReason::kStepFailed, t,
                              "step failed at t = " + FormatNumber(t) + " s: no progress"));
    }
    const double t0 = span.first;
    const double t1 = span.second;
    {
      Eigen::Map<const Eigen::VectorXd> x1(dense.current_state().data(), n);
      if (!out.CheckState(t1, x1, status)) return out.Finish(status);
    }

    // The first cut inside (t0, t1]: a switching surface, a scheduled reset, or the end.
    double t_cut = t1;
    enum class Cut { kNone, kSwitch, kReset, kEnd } cut = Cut::kNone;
    {
      Eigen::Map<const Eigen::VectorXd> x1(dense.current_state().data(), n);
      if (law.SwitchingFunction(t1, x1, *mem) <= 0.0) {
        double lo = t0, hi = t1;  // g(lo) > 0 >= g(hi); bisection on the dense output
        for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, hi); ++it) {
          const double mid = 0.5 * (lo + hi);
          dense.calc_state(mid, xtmp);
          (law.SwitchingFunction(mid, xt, *mem) > 0.0 ? lo : hi) = mid;
        }
        t_cut = hi;
        cut = Cut::kSwitch;
      }
    }
    if (resets.next_time() <= t_cut) {
      t_cut = resets.next_time();
      cut = Cut::kReset;
    }
    if (t_end <= t_cut) {
      t_cut = t_end;
      cut = Cut::kEnd;
    }

    // Samples strictly before the cut (a cut's own instant is logged after its action).
    while (k_out <= last_k && output_time(k_out) < t_cut - 1e-12 * std::max(1.0, t_cut)) {
      const double to = output_time(k_out);
      dense.calc_state(to, xtmp);
      if (!emit_state(to, xt)) return out.Finish(status);
      ++k_out;
    }

    if (t_cut == t1 && cut == Cut::kNone) {
      xtmp = dense.current_state();
    } else {
      dense.calc_state(t_cut, xtmp);
    }
    const std::string failure = law.AfterStep(t0, t_cut, xt, *mem, events);
    out.Flush(events);
    if (!failure.empty()) {
      events.push_back({t_cut, "numerical_failure", failure, {}});
      out.Flush(events);
      return out.Finish(Ended(EndReason::kNumericalFailure, t_cut,
                              "numerical failure at t = " + FormatNumber(t_cut) + " s: " + failure));
    }
    if (cut == Cut::kSwitch) {
      law.OnSwitch(t_cut, xt, *mem, events);
    } else if (cut == Cut::kReset) {
      resets.ApplyDue(t_cut, t_cut, out, xt, events);
    }
    out.Flush(events);
    if (cut != Cut::kNone &&
        k_out <= last_k && std::abs(output_time(k_out) - t_cut) <= 1e-12 * std::max(1.0, t_cut)) {
      if (!emit_state(t_cut, xt)) return out.Finish(status);
      ++k_out;
    }
    if (cut == Cut::kEnd) {
      return out.Finish(Ended(EndReason::kReachedEnd, t_end, "reached the end"));
    }
    t = t_cut;
    if (cut != Cut::kNone) {
      // Restart the integrator at the cut with the (possibly reset) state.
      const double dt = std::min(dense.current_time_step(), opt.max_step);
      dense.initialize(xtmp, t, std::max(dt, 1e-12));
    }
  }
}

}  // namespace rollout::core::detail
