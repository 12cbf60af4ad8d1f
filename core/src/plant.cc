#include "rollout/core/plant.h"

#include "rollout/core/rk4.h"

namespace rollout::core {

void Rk4Workspace::Resize(Eigen::Index n) {
  for (Eigen::VectorXd* v : {&k1, &k2, &k3, &k4, &tmp}) v->setZero(n);
}

void Plant::AdvanceRk4(double t, double h, int substeps, const ConstVecRef& u, VecRef x,
                       Rk4Workspace& work) const {
  auto f = [&](const auto& s, Eigen::VectorXd& sdot, double ts) { CalcDerivatives(ts, s, u, sdot); };
  for (int i = 0; i < substeps; ++i) {
    Rk4Step(f, t + i * h, h, x, work.k1, work.k2, work.k3, work.k4, work.tmp);
    Project(x);
  }
}

Status Plant::SetNamed(VecRef x, const std::string& name, double value) const {
  const auto names = state_names();
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) {
      x[static_cast<Eigen::Index>(i)] = value;
      return Status::Ok();
    }
  }
  std::string known;
  for (const auto& n : settable_names()) known += (known.empty() ? "" : ", ") + n;
  return Status::NotFound(name, "unknown state component '" + name + "' (known: " + known + ")");
}

}  // namespace rollout::core
