#pragma once
// The ball between a fixed lower plate and a translating, rotating upper plate (ball-plate.md
// section 1): no slip at either contact, no spin about the vertical at the lower contact.
//
// State (14): xb, yb [m] ball centre; xp, yp [m] plate centre; phi [rad] plate angle; R (9
// numbers, row-major R00..R22), the ball attitude mapping chart-frame vectors to ground vectors.
// Inputs (3): xp_dot, yp_dot [m/s] plate-centre velocity (ground frame), phi_dot [rad/s].
// The plant uses the TRUE radius; controllers carry their own nominal one (section 1.3).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "rollout/core/ball_plate/chart.h"
#include "rollout/core/plant.h"

namespace rollout::core::ball_plate {

// Indices into the plant state.
enum BallPlateState : int { kXb = 0, kYb, kXp, kYp, kPhi, kR00, kNumBallPlateStates = 14 };
enum BallPlateInput : int { kXpDot = 0, kYpDot, kPhiDot, kNumBallPlateInputs };

class BallPlatePlant final : public Plant {
 public:
  // rho: the true ball radius [m] (> 0).
  explicit BallPlatePlant(double rho);

  double rho() const { return rho_; }
  double inv_rho() const { return inv_rho_; }  // 1 / rho, the factor of omega (section 1.2)

  int num_states() const override { return kNumBallPlateStates; }
  int num_inputs() const override { return kNumBallPlateInputs; }
  std::vector<std::string> state_names() const override;
  // Section 1.2: b_dot = (p_dot + phi_dot J (b - p)) / 2, omega = (-yb_dot, xb_dot, 0) / rho,
  // R_dot = skew(omega) R, p_dot and phi_dot are the inputs.
  void CalcDerivatives(double t, const ConstVecRef& x, const ConstVecRef& u,
                       VecRef xdot) const override;
  // Re-orthonormalises R to its polar factor (section 1.3) when max |R R^T - I| >= 1e-13 (below
  // that R is left as it is: after an RK4 step the defect is rounding and the method's ~1e-14).
  // Near SO(3) one Newton-Schulz step (3 I - R R^T) R / 2 reaches the polar factor to rounding;
  // far from it (a user set an entry of R directly) the polar factor U V^T of the SVD is used.
  void Project(VecRef x) const override;
  // Plant::AdvanceRk4 on scalars with the derivatives and the projection inlined (the same
  // arithmetic on every number the derivatives read, so the same bits as the generic version).
  void AdvanceRk4(double t, double h, int substeps, const ConstVecRef& u, VecRef x,
                  Rk4Workspace& work) const override;
  // Accepts the state names and the chart angles "u", "v", "psi", which are converted through the
  // chart (the other two angles are kept), so that a disturbance can set the attitude.
  Status SetNamed(VecRef x, const std::string& name, double value) const override;
  // xb, yb, xp, yp, phi, u, v, psi.
  std::vector<std::string> settable_names() const override;

  // A full state from the physical quantities.
  static Eigen::VectorXd MakeState(const Eigen::Vector2d& b, const Eigen::Vector2d& p, double phi,
                                   const Eigen::Matrix3d& R);

 private:
  double rho_;
  double inv_rho_;  // 1 / rho_, for omega
};

// Views of a plant state: the attitude as a matrix (row-major storage), b and p.
Eigen::Matrix3d AttitudeOf(const ConstVecRef& x);
void SetAttitude(VecRef x, const Eigen::Matrix3d& R);
inline Eigen::Vector2d BallOf(const ConstVecRef& x) { return {x[kXb], x[kYb]}; }
inline Eigen::Vector2d PlateOf(const ConstVecRef& x) { return {x[kXp], x[kYp]}; }

// Ball-centre velocity (section 1.2): (p_dot + phi_dot J (b - p)) / 2 [m/s].
Eigen::Vector2d BallVelocity(const Eigen::Vector2d& b, const Eigen::Vector2d& p, double phi_dot,
                             const Eigen::Vector2d& p_dot);

}  // namespace rollout::core::ball_plate
