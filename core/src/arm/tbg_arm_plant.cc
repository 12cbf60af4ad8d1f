#include "rollout/core/arm/tbg_arm_plant.h"

#include <Eigen/Cholesky>
#include <cassert>
#include <cmath>
#include <utility>

#include "rollout/core/format.h"

namespace rollout::core::arm {

double XiFromClock(double z, double beta1) {
  if (!(z > 0)) return 0.0;
  return std::pow(z, 1.0 / (1.0 - beta1));
}

double OneMinusXiFromClock(double z, double beta1) {
  if (!(z > 0)) return 1.0;
  return -std::expm1(std::log(z) / (1.0 - beta1));
}

double ClockFromXi(double xi, double beta1) {
  if (!(xi > 0)) return 0.0;
  return std::pow(xi, 1.0 - beta1);
}

TbgArmPlant::TbgArmPlant(PlanarArm arm, const TimeBaseGenerator& tbg)
    : arm_(std::move(arm)), tbg_(tbg) {}

Eigen::VectorXd TbgArmPlant::InitialState(const ConstVecRef& q0, const ConstVecRef& qdot0) const {
  const int n = arm_.num_links();
  assert(q0.size() == n && qdot0.size() == n);
  Eigen::VectorXd x(num_states());
  x.head(n) = q0;
  x.segment(n, n) = qdot0;
  // z0 = (1 - eps)^(1 - beta1), computed without forming 1 - eps twice.
  x[clock_index()] = std::exp((1.0 - tbg_.params().beta1) * std::log1p(-tbg_.params().eps));
  return x;
}

std::vector<std::string> TbgArmPlant::state_names() const {
  const int n = arm_.num_links();
  std::vector<std::string> names;
  for (int i = 1; i <= n; ++i) names.push_back("q" + std::to_string(i));
  for (int i = 1; i <= n; ++i) names.push_back("dq" + std::to_string(i));
  names.push_back("z_tbg");
  return names;
}

void TbgArmPlant::CalcDerivatives(double /*t*/, const ConstVecRef& x, const ConstVecRef& u,
                                  VecRef xdot) const {
  const int n = arm_.num_links();
  const JointVector q = x.head(n);
  const JointVector qdot = x.segment(n, n);
  JointMatrix M(n, n);
  arm_.CalcMassMatrix(q, M);
  JointVector hg(n);
  arm_.CalcBiasForces(q, qdot, hg);
  JointVector rhs = u.head(n);
  rhs -= hg;
  const Eigen::LDLT<JointMatrix> ldlt(M);
  const JointVector qddot = ldlt.solve(rhs);
  xdot.head(n) = qdot;
  xdot.segment(n, n) = qddot;
  const double beta1 = tbg_.params().beta1;
  const double one_minus_xi = OneMinusXiFromClock(x[clock_index()], beta1);
  xdot[clock_index()] =
      -(1.0 - beta1) * tbg_.gamma() * std::pow(one_minus_xi, tbg_.params().beta2);
}

Status TbgArmPlant::SetNamed(VecRef x, const std::string& name, double value) const {
  if (name == "xi") {
    if (!(value >= 0.0 && value <= 1.0)) return Status::Invalid(name, "must be in [0, 1]");
    x[clock_index()] = ClockFromXi(value, tbg_.params().beta1);
    return Status::Ok();
  }
  return Plant::SetNamed(x, name, value);
}

std::vector<std::string> TbgArmPlant::settable_names() const {
  std::vector<std::string> names = state_names();
  names.push_back("xi");
  return names;
}

}  // namespace rollout::core::arm
