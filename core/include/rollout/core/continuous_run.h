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
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <time.h>

#include "rollout/core/dormand_prince.h"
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
        within_sq_(WithinSquared(model.integration.divergence_limit)),
        cpu_start_(ThreadCpuSeconds()) {}

  // Called after every control period and integrator step, almost always with no event: the
  // empty case returns before the call that walks the events.
  void Flush(std::vector<Event>& events) {
    if (!events.empty()) FlushEvents(events);
  }

  // Computes and emits one row; returns false (and fills `status`) if it is not finite.
  bool Emit(double t, const ConstVecRef& x, const ConstVecRef& u, const ControllerMemory& mem,
            SimStatus& status) {
    return EmitWith(
        t, [&](VecRef channels) { model_.controller().CalcOutputs(t, x, u, mem, channels); },
        status);
  }

  // Emit with the channels written by fill(channels) (a specialised run's sample, which computes
  // the input and the channels together).
  template <class Fill>
  bool EmitWith(double t, Fill&& fill, SimStatus& status) {
    row_[0] = t;
    fill(row_.tail(row_.size() - 1));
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
    // The common path is one vectorised sum of squares: every x_i^2 is at most the sum, so
    // sum <= limit^2 (1 - 1e-9) implies |x_i| < limit for every i with a margin far above the
    // sum's rounding (n u, u = 2^-53, for any state size below 10^6); a NaN or an infinity makes
    // the sum NaN or infinite and fails the test. Anything else takes the exact check below.
    if (x.size() < 1'000'000 && x.squaredNorm() <= within_sq_) return true;
    const double limit = model_.integration.divergence_limit;
    // One comparison per component: !(|x| <= limit) is also true for NaN and infinities.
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

  // CheckState on a contiguous state (std::array or std::vector; the continuous loop checks one
  // after every step): the same sum-of-squares test inline, summed in plain order, then
  // CheckState itself when it fails. The order of the sum cannot change the outcome: the test is
  // a sufficient condition with a margin far above any order's rounding, and every state it does
  // not pass goes to the exact check.
  template <class State>
  bool CheckStateOf(double t, const State& x, SimStatus& status) const {
    const std::size_t n = x.size();
    if (n < 1'000'000) {
      double sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) sum += x[i] * x[i];
      if (sum <= within_sq_) return true;
    }
    return CheckState(t, Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(n)),
                      status);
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
  void FlushEvents(std::vector<Event>& events) {
    for (const auto& e : events) {
      summarizer_->OnEvent(e);
      sink_.OnEvent(e);
    }
    events.clear();
  }

  const SimulationModel& model_;
  Sink& sink_;
  std::unique_ptr<Summarizer> summarizer_;
  std::vector<std::string> state_names_;
  // limit^2 (1 - 1e-9) for CheckState's sum of squares, where limit^2 is a normal number;
  // otherwise -1 (every check takes the exact path).
  static double WithinSquared(double limit) {
    return limit >= 1e-100 && limit <= 1e100 ? limit * limit * (1.0 - 1e-9) : -1.0;
  }

  std::vector<ChannelInfo> channels_;
  Eigen::VectorXd row_;
  double within_sq_;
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

// A sample of the continuous loop: the law's input at the sample, then its channels
// (Controller::CalcOutputs). A specialised run may pass its own sampler that computes both from
// one evaluation of the law; it must give these bits.
struct LawSampler {
  const FeedbackLaw& law;
  void operator()(double t, const ConstVecRef& x, const ControllerMemory& mem, VecRef u,
                  VecRef channels) const {
    law.CalcInput(t, x, mem, u);
    law.CalcOutputs(t, x, u, mem, channels);
  }
};

// The continuous loop of one run (SimulateContinuousWith below): adaptive Dormand-Prince 5(4)
// with dense output; samples at exactly k * output_dt; switching surfaces and scheduled resets
// cut the integration exactly (tbg-arm-unicycle.md 6). Each step is one method; every method that
// can end the run returns its final (finished) status, nullopt while it goes on.
template <class State, class Rhs, class Sampler = LawSampler>
class ContinuousLoop {
 public:
  ContinuousLoop(const SimulationModel& model, Sink& sink, RunControl* control, Rhs& closed_loop,
                 Sampler sampler)
      : law_(*model.law),
        sampler_(std::move(sampler)),
        opt_(model.integration),
        t_end_(model.t_end),
        control_(control),
        closed_loop_(closed_loop),
        out_(model, sink),
        mem_(law_.MakeMemory(model.x0)),
        n_(static_cast<Eigen::Index>(model.x0.size())),
        xs_(StateFrom<State>(model.x0)),
        xtmp_(xs_),
        xt_(xtmp_.data(), n_),
        u_out_(Eigen::VectorXd::Zero(model.plant->num_inputs())),
        resets_(model.resets),
        dense_(opt_.abs_tol, opt_.rel_tol, opt_.max_step, static_cast<std::size_t>(n_)),
        n_out_(static_cast<long>(std::floor(t_end_ / opt_.output_dt + 1e-9))),
        last_k_(std::abs(n_out_ * opt_.output_dt - t_end_) > 1e-9 * opt_.output_dt ? n_out_ + 1
                                                                                    : n_out_) {}
  ContinuousLoop(const ContinuousLoop&) = delete;  // xt_ views xtmp_'s storage
  ContinuousLoop& operator=(const ContinuousLoop&) = delete;

  SimStatus Run() {
    if (auto end = Start()) return *end;
    while (true) {
      if (auto end = TakeLiveCommands()) return *end;
      if (auto end = Step()) return *end;
    }
  }

 private:
  enum class Cut { kNone, kSwitch, kReset, kEnd };
  struct CutPoint {
    double t;
    Cut kind;
  };
  static constexpr long kMaxSteps = 50'000'000;

  // Scheduled resets at t = 0 act before the first sample.
  std::optional<SimStatus> Start() {
    Eigen::Map<Eigen::VectorXd> x(xs_.data(), n_);
    resets_.ApplyDue(0.0, 0.0, out_, x, events_);
    out_.Flush(events_);
    if (!out_.CheckState(0.0, x, status_)) return out_.Finish(status_);
    if (!EmitState(0.0, x)) return out_.Finish(status_);
    k_out_ = 1;
    dense_.Initialize(xs_, t_, std::min(opt_.first_step, opt_.max_step));
    return std::nullopt;
  }

  // A cancel ends the run; live state resets act at once and restart the integrator there.
  std::optional<SimStatus> TakeLiveCommands() {
    if (control_ == nullptr) return std::nullopt;
    if (control_->cancel_requested()) {
      return out_.Finish(
          Ended(EndReason::kCancelled, t_, "cancelled at t = " + FormatNumber(t_) + " s"));
    }
    auto live = control_->TakeResets(t_);
    if (!live.empty()) {
      xtmp_ = dense_.current_state();
      out_.ApplyResets(t_, live, xt_, events_, false);
      out_.Flush(events_);
      dense_.Initialize(xtmp_, t_, dense_.current_time_step());
    }
    return std::nullopt;
  }

  // One integrator step, then the samples and the action of its first cut.
  std::optional<SimStatus> Step() {
    std::pair<double, double> span;
    try {
      span = dense_.DoStep([this](const State& s, State& ds, double t) {
        closed_loop_(s, ds, t, *mem_);
      });
    } catch (const std::exception& e) {
      return out_.Finish(Ended(EndReason::kStepFailed, t_,
                               std::string("step failed at t = ") + FormatNumber(t_) +
                                   " s: " + e.what()));
    }
    if (++steps_ > kMaxSteps || span.second - span.first < 1e-15 * std::max(1.0, t_)) {
      return out_.Finish(Ended(EndReason::kStepFailed, t_,
                               "step failed at t = " + FormatNumber(t_) + " s: no progress"));
    }
    const double t0 = span.first;
    const double t1 = span.second;
    if (!out_.CheckStateOf(t1, dense_.current_state(), status_)) return out_.Finish(status_);
    const CutPoint cut = FindCut(t0, t1);
    if (!EmitSamplesBefore(cut.t)) return out_.Finish(status_);
    return ActAtCut(t0, t1, cut);
  }

  // The first cut inside (t0, t1]: a switching surface, a scheduled reset, or the end.
  CutPoint FindCut(double t0, double t1) {
    CutPoint cut{t1, Cut::kNone};
    Eigen::Map<const Eigen::VectorXd> x1(dense_.current_state().data(), n_);
    if (law_.SwitchingFunction(t1, x1, *mem_) <= 0.0) {
      double lo = t0, hi = t1;  // g(lo) > 0 >= g(hi); bisection on the dense output
      for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        dense_.CalcState(mid, xtmp_);
        (law_.SwitchingFunction(mid, xt_, *mem_) > 0.0 ? lo : hi) = mid;
      }
      cut = {hi, Cut::kSwitch};
    }
    if (resets_.next_time() <= cut.t) cut = {resets_.next_time(), Cut::kReset};
    if (t_end_ <= cut.t) cut = {t_end_, Cut::kEnd};
    return cut;
  }

  // Samples strictly before the cut (a cut's own instant is logged after its action).
  bool EmitSamplesBefore(double t_cut) {
    const double before = t_cut - 1e-12 * std::max(1.0, t_cut);
    while (k_out_ <= last_k_) {
      const double to = OutputTime(k_out_);
      if (!(to < before)) break;
      dense_.CalcState(to, xtmp_);
      if (!EmitState(to, xt_)) return false;
      ++k_out_;
    }
    return true;
  }

  // The law's bookkeeping up to the cut, then the cut's action (a switch, the resets due, the
  // end), the sample at the cut's instant, and the integrator restarted there.
  std::optional<SimStatus> ActAtCut(double t0, double t1, const CutPoint& cut) {
    if (cut.t == t1 && cut.kind == Cut::kNone) {
      xtmp_ = dense_.current_state();
    } else {
      dense_.CalcState(cut.t, xtmp_);
    }
    const std::string failure = law_.AfterStep(t0, cut.t, xt_, *mem_, events_);
    out_.Flush(events_);
    if (!failure.empty()) {
      events_.push_back({cut.t, "numerical_failure", failure, {}});
      out_.Flush(events_);
      return out_.Finish(Ended(EndReason::kNumericalFailure, cut.t,
                               "numerical failure at t = " + FormatNumber(cut.t) + " s: " +
                                   failure));
    }
    if (cut.kind == Cut::kSwitch) {
      law_.OnSwitch(cut.t, xt_, *mem_, events_);
    } else if (cut.kind == Cut::kReset) {
      resets_.ApplyDue(cut.t, cut.t, out_, xt_, events_);
    }
    out_.Flush(events_);
    if (cut.kind != Cut::kNone && k_out_ <= last_k_ &&
        std::abs(OutputTime(k_out_) - cut.t) <= 1e-12 * std::max(1.0, cut.t)) {
      if (!EmitState(cut.t, xt_)) return out_.Finish(status_);
      ++k_out_;
    }
    if (cut.kind == Cut::kEnd) {
      return out_.Finish(Ended(EndReason::kReachedEnd, t_end_, "reached the end"));
    }
    t_ = cut.t;
    if (cut.kind != Cut::kNone) {
      // Restart the integrator at the cut with the (possibly reset) state.
      const double dt = std::min(dense_.current_time_step(), opt_.max_step);
      dense_.Initialize(xtmp_, t_, std::max(dt, 1e-12));
    }
    return std::nullopt;
  }

  bool EmitState(double t, const ConstVecRef& x) {
    return out_.EmitWith(
        t, [&](VecRef channels) { sampler_(t, x, *mem_, u_out_, channels); }, status_);
  }
  double OutputTime(long k) const { return k >= n_out_ + 1 ? t_end_ : k * opt_.output_dt; }

  const FeedbackLaw& law_;
  Sampler sampler_;  // sampler(t, x, memory, u, channels): the input and the channels at a sample
  const IntegrationOptions& opt_;
  const double t_end_;
  RunControl* control_;
  Rhs& closed_loop_;  // rhs(s, sdot, t, memory): the closed loop
  RunOutput out_;
  std::unique_ptr<ControllerMemory> mem_;
  const Eigen::Index n_;
  State xs_;
  State xtmp_;  // states at cuts and samples, seen through xt_
  Eigen::Map<Eigen::VectorXd> xt_;
  Eigen::VectorXd u_out_;
  std::vector<Event> events_;
  ResetSchedule resets_;
  DormandPrince45<State> dense_;
  const long n_out_;   // output instants k * output_dt <= t_end
  const long last_k_;  // n_out_, or n_out_ + 1 when t_end is not one of them (a final sample)
  SimStatus status_;
  double t_ = 0.0;     // where the integrator stands
  long k_out_ = 0;     // next output index
  long steps_ = 0;
};

// Runs a continuous feedback law. State: std::vector<double> (any size) or std::array<double, N>
// (DormandPrince45 gives the same bits for both: the same operations element by element).
// rhs(s, sdot, t, memory) evaluates the closed loop.
template <class State, class Rhs>
SimStatus SimulateContinuousWith(const SimulationModel& model, Sink& sink, RunControl* control,
                                 Rhs&& closed_loop) {
  ContinuousLoop<State, std::remove_reference_t<Rhs>> loop(model, sink, control, closed_loop,
                                                          LawSampler{*model.law});
  return loop.Run();
}

// The same with the samples' input and channels from sampler(t, x, memory, u, channels), which
// must give the bits of the law's CalcInput then CalcOutputs (LawSampler).
template <class State, class Rhs, class Sampler>
SimStatus SimulateContinuousWith(const SimulationModel& model, Sink& sink, RunControl* control,
                                 Rhs&& closed_loop, Sampler sampler) {
  ContinuousLoop<State, std::remove_reference_t<Rhs>, Sampler> loop(model, sink, control,
                                                                   closed_loop, std::move(sampler));
  return loop.Run();
}

}  // namespace rollout::core::detail
