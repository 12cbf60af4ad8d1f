#include "rollout/core/simulate.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "rollout/core/continuous_run.h"
#include "rollout/core/format.h"
#include "rollout/core/sampled_run.h"

namespace rollout::core {
namespace {

using detail::Ended;
using detail::SimulateContinuousWith;
using OdeState = std::vector<double>;

// The generic sampled instance (sampled_run.h): the controller's Update and the plant's
// AdvanceRk4 through their interfaces, on dynamic-size vectors.
SimStatus SimulateSampled(const SimulationModel& model, Sink& sink, RunControl* control) {
  const Plant& plant = *model.plant;
  const SampledController& ctl = *model.sampled;
  Rk4Workspace work;
  work.Resize(model.x0.size());
  auto update = [&ctl](double t, const ConstVecRef& x, NoiseSource& noise, ControllerMemory& mem,
                       VecRef u, std::vector<Event>& events) {
    return ctl.Update(t, x, noise, mem, u, events);
  };
  auto advance = [&](double t, double h, int substeps, const ConstVecRef& u, VecRef x) {
    plant.AdvanceRk4(t, h, substeps, u, x, work);
  };
  return detail::SimulateSampledWith<Eigen::VectorXd, Eigen::VectorXd>(model, sink, control,
                                                                        update, advance);
}

// The generic instance: virtual calls per right-hand side on a dynamic-size state.
SimStatus SimulateContinuous(const SimulationModel& model, Sink& sink, RunControl* control) {
  const Plant& plant = *model.plant;
  const FeedbackLaw& law = *model.law;
  const auto n = static_cast<Eigen::Index>(model.x0.size());
  Eigen::VectorXd u = Eigen::VectorXd::Zero(plant.num_inputs());
  auto closed_loop = [&](const OdeState& s, OdeState& ds, double t, const ControllerMemory& mem) {
    Eigen::Map<const Eigen::VectorXd> sx(s.data(), n);
    Eigen::Map<Eigen::VectorXd> dx(ds.data(), n);
    law.CalcInput(t, sx, mem, u);
    plant.CalcDerivatives(t, sx, u, dx);
  };
  return SimulateContinuousWith<OdeState>(model, sink, control, closed_loop);
}

}  // namespace

Status IntegrationOptions::Validate() const {
  if (!(fixed_step > 0)) return Status::Invalid("fixed_step", "must be > 0 s");
  if (!(abs_tol > 0)) return Status::Invalid("abs_tol", "must be > 0");
  if (!(rel_tol > 0)) return Status::Invalid("rel_tol", "must be > 0");
  if (!(max_step > 0)) return Status::Invalid("max_step", "must be > 0 s");
  if (!(first_step > 0)) return Status::Invalid("first_step", "must be > 0 s");
  if (!(output_dt >= 0)) return Status::Invalid("output_dt", "must be >= 0 s");
  if (!(divergence_limit > 0)) return Status::Invalid("divergence_limit", "must be > 0");
  return Status::Ok();
}

const Controller& SimulationModel::controller() const {
  assert((sampled != nullptr) != (law != nullptr));
  if (sampled) return *sampled;
  return *law;
}

Status SimulationModel::Validate() const {
  if (!plant) return Status::Failed("model has no plant");
  if ((sampled != nullptr) == (law != nullptr)) {
    return Status::Failed("model needs exactly one controller (sampled or continuous)");
  }
  if (x0.size() != plant->num_states()) return Status::Failed("x0 has the wrong size");
  if (!(t_end > 0) || !std::isfinite(t_end)) return Status::Invalid("duration", "must be > 0 s");
  if (Status s = integration.Validate(); !s.ok()) return s;
  if (sampled) {
    const double Ts = sampled->period();
    if (!(Ts > 0)) return Status::Invalid("Ts", "must be > 0 s");
    const double ratio = Ts / integration.fixed_step;
    if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio || std::round(ratio) < 1) {
      return Status::Invalid("fixed_step", "must divide the control period Ts");
    }
  } else if (!(integration.output_dt > 0)) {
    return Status::Invalid("output_dt", "must be > 0 s for a continuous law");
  }
  Eigen::VectorXd probe = x0;
  for (const auto& r : resets) {
    for (const auto& [name, value] : r.assignments) {
      if (Status s = plant->SetNamed(probe, name, value); !s.ok()) return s;
    }
  }
  return Status::Ok();
}

RunLayout SimulationModel::Layout() const {
  RunLayout layout;
  layout.channels.push_back({"t", "s", "time"});
  for (auto& c : controller().channels()) layout.channels.push_back(c);
  layout.settable_states = plant->settable_names();
  if (sampled) {
    const double Ts = sampled->period();
    layout.output_dt = integration.output_dt > 0
                           ? Ts * std::max(1L, std::lround(integration.output_dt / Ts))
                           : Ts;
  } else {
    layout.output_dt = integration.output_dt;
  }
  layout.t_end = t_end;
  return layout;
}

const char* ToString(EndReason reason) {
  switch (reason) {
    case EndReason::kReachedEnd: return "reached_end";
    case EndReason::kCancelled: return "cancelled";
    case EndReason::kDiverged: return "diverged";
    case EndReason::kStepFailed: return "step_failed";
    case EndReason::kNumericalFailure: return "numerical_failure";
    case EndReason::kInvalid: return "invalid";
  }
  return "unknown";
}

SimStatus Simulate(const SimulationModel& model, Sink& sink, RunControl* control) {
  if (Status s = model.Validate(); !s.ok()) {
    SimStatus st = Ended(EndReason::kInvalid, 0.0, s.message());
    st.state_name = s.field();
    sink.OnFinish(st, {});
    return st;
  }
  sink.OnStart(model.Layout());
  if (model.sampled) {
    if (const SpecializedRun run = model.sampled->specialized_run(*model.plant)) {
      return run(model, sink, control);
    }
    return SimulateSampled(model, sink, control);
  }
  if (const SpecializedRun run = model.law->specialized_run(*model.plant)) {
    return run(model, sink, control);
  }
  return SimulateContinuous(model, sink, control);
}

}  // namespace rollout::core
