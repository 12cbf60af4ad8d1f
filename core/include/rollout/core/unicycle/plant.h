#pragma once
// The unicycle-like vehicle (tbg-arm-unicycle.md section 5.1, eq. 54),
//   x' = v cos theta,  y' = v sin theta,  theta' = w,
// optionally with the time base generator integrated alongside (section 6).
//
// TBG state: the two-sided clock of TimeBaseGenerator (z1 = xi^(1-beta1), z2 = (1-xi)^(1-beta2)),
// not xi itself. Why (section 2.4, pitfall 2, and pitfall 3): the simulator's error control is
// abs_tol + rel_tol |x| per component with abs_tol = 1e-10, and the unicycle holds at
// xi_sw = 1e-12, so xi itself would be unresolved; ln xi and s = -p ln xi are resolved relatively
// but run to infinity at t_c (they cannot be integrated into the terminal hold). z1 and z2 have
// bounded, smooth rates; z1 resolves xi relatively near t_f, z2 resolves 1 - xi ~ eps relatively
// near t = 0, which keeps the whole schedule within ~1e-12 s of the closed form (one clock alone
// shifts it by 3e-9 to 3e-8 s). The plant integrates the clock itself (it holds the TBG): the
// inputs stay the physical (v, w), and the clock keeps running, harmlessly, through the hold.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rollout/core/plant.h"
#include "rollout/core/time_base_generator.h"

namespace rollout::core::unicycle {

class UnicyclePlant final : public Plant {
 public:
  static constexpr int kX = 0, kY = 1, kTheta = 2, kZ1 = 3, kZ2 = 4;

  // Without a TBG (Canudas de Wit law): state (x, y, theta). With one: (x, y, theta, z1, z2).
  explicit UnicyclePlant(std::optional<TimeBaseGenerator> tbg = std::nullopt);

  const std::optional<TimeBaseGenerator>& tbg() const { return tbg_; }
  // (x0, y0, theta0) and, with a TBG, its clock at t = 0.
  Eigen::VectorXd InitialState(double x, double y, double theta) const;

  int num_states() const override { return tbg_ ? 5 : 3; }
  int num_inputs() const override { return 2; }  // (v [m/s], w [rad/s])
  // "x" [m], "y" [m], "theta" [rad], and with a TBG "tbg_z1", "tbg_z2" [1].
  std::vector<std::string> state_names() const override;
  void CalcDerivatives(double t, const ConstVecRef& x, const ConstVecRef& u,
                       VecRef xdot) const override;
  // Disturbances reset the pose only: "x", "y", "theta".
  Status SetNamed(VecRef x, const std::string& name, double value) const override;
  std::vector<std::string> settable_names() const override;

 private:
  std::optional<TimeBaseGenerator> tbg_;
};

}  // namespace rollout::core::unicycle
