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
  // Sets a named quantity of the physical state (a state reset / disturbance). The default
  // accepts the names of state_names(); a plant may accept derived names too (e.g. a chart
  // angle it converts into its rotation matrix). Returns an error naming `name` otherwise.
  virtual Status SetNamed(VecRef x, const std::string& name, double value) const;
  // The names SetNamed accepts (for the API and the viewer's disturbance form).
  virtual std::vector<std::string> settable_names() const { return state_names(); }
};

}  // namespace rollout::core
