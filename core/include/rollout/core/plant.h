#pragma once
// A continuous plant x' = f(t, x, u). The object is immutable during a run (STYLE.md 1): the state
// lives in the simulator. State components have names so that resets ("set x to 8 m") and
// divergence reports can refer to them.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "rollout/core/status.h"

namespace rollout::core {

using VecRef = Eigen::Ref<Eigen::VectorXd>;
using ConstVecRef = Eigen::Ref<const Eigen::VectorXd>;

// Work vectors of Plant::AdvanceRk4's generic version, sized once per run by the simulator.
struct Rk4Workspace {
  Eigen::VectorXd k1, k2, k3, k4, tmp;
  void Resize(Eigen::Index n);
};

class Plant {
 public:
  virtual ~Plant() = default;
  virtual int num_states() const = 0;
  virtual int num_inputs() const = 0;
  // One name per state component, in order (size num_states()).
  virtual std::vector<std::string> state_names() const = 0;
  // xdot = f(t, x, u). Must not allocate (it runs inside the integrator's stages).
  virtual void CalcDerivatives(double t, const ConstVecRef& x, const ConstVecRef& u,
                               VecRef xdot) const = 0;
  // Called after every completed step: project the state back onto its manifold (e.g.
  // re-orthonormalise a rotation matrix). Default: nothing.
  virtual void Project(VecRef /*x*/) const {}
  // The inner work of a sampled run (ball-plate.md 1.3): `substeps` classical RK4 steps (rk4.h)
  // of size h from time t with the input u held, each followed by Project. The default calls
  // CalcDerivatives and Project through this interface on `work`; a plant with a fixed-size
  // state may override it with the same arithmetic on fixed-size vectors and its derivatives
  // inlined, so that a control period costs one virtual call instead of five per step (the
  // results are the same bits). Must not allocate.
  virtual void AdvanceRk4(double t, double h, int substeps, const ConstVecRef& u, VecRef x,
                          Rk4Workspace& work) const;
  // Sets a named quantity of the physical state (a state reset / disturbance). The default
  // accepts the names of state_names(); a plant may accept derived names too (e.g. a chart
  // angle it converts into its rotation matrix). Returns an error naming `name` otherwise.
  virtual Status SetNamed(VecRef x, const std::string& name, double value) const;
  // The names SetNamed accepts (for the API and the viewer's disturbance form).
  virtual std::vector<std::string> settable_names() const { return state_names(); }
};

}  // namespace rollout::core
