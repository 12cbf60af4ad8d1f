#include "rollout/core/unicycle/plant.h"

#include <cmath>

#include "rollout/core/elementary/sincos.h"

namespace rollout::core::unicycle {

UnicyclePlant::UnicyclePlant(std::optional<TimeBaseGenerator> tbg) : tbg_(std::move(tbg)) {}

Eigen::VectorXd UnicyclePlant::InitialState(double x, double y, double theta) const {
  Eigen::VectorXd s(num_states());
  s[kX] = x;
  s[kY] = y;
  s[kTheta] = theta;
  if (tbg_) {
    s[kClock] = tbg_->SmoothClockStart();
  }
  return s;
}

std::vector<std::string> UnicyclePlant::state_names() const {
  if (tbg_) return {"x", "y", "theta", "tbg_clock"};
  return {"x", "y", "theta"};
}

void UnicyclePlant::CalcDerivatives(double /*t*/, const ConstVecRef& x, const ConstVecRef& u,
                                    VecRef xdot) const {
  const double v = u[0], w = u[1];
  double ct = 0.0, st = 0.0;
  SinCos(x[kTheta], st, ct);  // sincos.h: the values the specialised runs use
  xdot[kX] = v * ct;
  xdot[kY] = v * st;
  xdot[kTheta] = w;
  if (tbg_) {
    xdot[kClock] = tbg_->SmoothClockRateAt(tbg_->ReadSmoothClock(x[kClock]));
  }
}

Status UnicyclePlant::SetNamed(VecRef x, const std::string& name, double value) const {
  if (name == "x") {
    x[kX] = value;
  } else if (name == "y") {
    x[kY] = value;
  } else if (name == "theta") {
    x[kTheta] = value;
  } else {
    return Status::NotFound(name, "unknown or non-settable state component '" + name +
                                      "' (settable: x, y, theta)");
  }
  return Status::Ok();
}

std::vector<std::string> UnicyclePlant::settable_names() const { return {"x", "y", "theta"}; }

}  // namespace rollout::core::unicycle
