#include "rollout/core/arm/tbg_arm_plant.h"

#include <cassert>
#include <cmath>
#include <utility>

#include "rollout/core/format.h"

namespace rollout::core::arm {

TbgArmPlant::TbgArmPlant(PlanarArm arm, const TimeBaseGenerator& tbg)
    : arm_(std::move(arm)), tbg_(tbg) {}

TimeBaseGenerator::XiPair TbgArmPlant::XiOf(const ConstVecRef& x) const {
  return tbg_.XiFromClock({x[clock_index()], x[clock_index() + 1]});
}

Eigen::VectorXd TbgArmPlant::InitialState(const ConstVecRef& q0, const ConstVecRef& qdot0) const {
  const int n = arm_.num_links();
  assert(q0.size() == n && qdot0.size() == n);
  Eigen::VectorXd x(num_states());
  x.head(n) = q0;
  x.segment(n, n) = qdot0;
  const TimeBaseGenerator::Clock clock = tbg_.InitialClock();
  x[clock_index()] = clock.z1;
  x[clock_index() + 1] = clock.z2;
  return x;
}

std::vector<std::string> TbgArmPlant::state_names() const {
  const int n = arm_.num_links();
  std::vector<std::string> names;
  for (int i = 1; i <= n; ++i) names.push_back(IndexedName("q", i));
  for (int i = 1; i <= n; ++i) names.push_back(IndexedName("dq", i));
  names.push_back("z1_tbg");
  names.push_back("z2_tbg");
  return names;
}

void TbgArmPlant::CalcDerivatives(double /*t*/, const ConstVecRef& x, const ConstVecRef& u,
                                  VecRef xdot) const {
  const int n = arm_.num_links();
  assert(x.size() == num_states() && u.size() >= n && xdot.size() == num_states());
  // Fixed-size N-link matrices for N = 3, 4 (arm_types.h); the specialised run
  // (tbg_arm_controller.cc) computes the same M, h + g and factor with the same functions.
  WithLinkCount(n, [&](auto links) {
    constexpr int N = decltype(links)::value;
    JointVectorN<N> c, s;
    arm_.CalcTrig<N>(x.data(), c, s);
    JointMatrixN<N> M;
    JointVectorN<N> hg;
    arm_.CalcDynamics<N>(c, s, x.data() + n, M, hg);
    JointVectorN<N> qddot(n);
    for (int i = 0; i < n; ++i) qddot[i] = u[i] - hg[i];
    SmallLdltN<N> chol;
    chol.Compute(M);
    chol.SolveInPlace(qddot);
    xdot.head(n) = x.segment(n, n);
    xdot.segment(n, n) = qddot;
  });
  const TimeBaseGenerator::Clock rate = tbg_.ClockRate(XiOf(x));
  xdot[clock_index()] = rate.z1;
  xdot[clock_index() + 1] = rate.z2;
}

Status TbgArmPlant::SetNamed(VecRef x, const std::string& name, double value) const {
  if (name == "xi") {
    if (!(value >= 0.0 && value <= 1.0)) return Status::Invalid(name, "must be in [0, 1]");
    const double b1 = tbg_.params().beta1, b2 = tbg_.params().beta2;
    x[clock_index()] = std::pow(value, 1.0 - b1);
    x[clock_index() + 1] = std::pow(1.0 - value, 1.0 - b2);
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
