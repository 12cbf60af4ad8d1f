#pragma once
// The unicycle-like vehicle (tbg-arm-unicycle.md section 5.1, eq. 54),
//   x' = v cos theta,  y' = v sin theta,  theta' = w,
// optionally with the time base generator integrated alongside (section 6).
//
// TBG state: the smooth clock w = xi^(1-beta1) + 1 - (1-xi)^(1-beta2) of TimeBaseGenerator, not
// xi itself. Why (section 2.4, pitfalls 2 and 3): the simulator's error control is
// abs_tol + rel_tol |x| per component with abs_tol = 1e-10, and the unicycle holds at
// xi_sw = 1e-12, so xi itself would be unresolved; ln xi and s = -p ln xi are resolved relatively
// but run to infinity at t_c (they cannot be integrated into the terminal hold); z = xi^(1-beta1)
// alone resolves xi near t_f but 1 - xi ~ eps near t = 0 only to ~1e-6 relative, which the
// unstable start (xi = 1) turns into a 3e-9 to 3e-8 s shift of the whole schedule; the pair
// (z1, z2) fixes that but its two halves drift apart and xi jumps by ~1e-10 where the reading
// switches, which breaks r = r0 (xi/xi0)^(p/2) at 1e-10. w has a bounded, nearly constant rate,
// resolves both ends, and keeps the schedule within ~1e-14 s of the closed form. The plant
// integrates the clock itself (it holds the TBG): the inputs stay the physical (v, w), and the
// clock keeps running, harmlessly, through the hold and past t_c (w < 0 means xi = 0).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rollout/core/plant.h"
#include "rollout/core/time_base_generator.h"

namespace rollout::core::unicycle {

class UnicyclePlant final : public Plant {
 public:
  static constexpr int kX = 0, kY = 1, kTheta = 2, kClock = 3;

  // Without a TBG (Canudas de Wit law): state (x, y, theta). With one: (x, y, theta, w).
  explicit UnicyclePlant(std::optional<TimeBaseGenerator> tbg = std::nullopt);

  const std::optional<TimeBaseGenerator>& tbg() const { return tbg_; }
  // (x0, y0, theta0) and, with a TBG, its clock at t = 0.
  Eigen::VectorXd InitialState(double x, double y, double theta) const;

  int num_states() const override { return tbg_ ? 4 : 3; }
  int num_inputs() const override { return 2; }  // (v [m/s], w [rad/s])
  // "x" [m], "y" [m], "theta" [rad], and with a TBG "tbg_clock" (w) [1].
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
