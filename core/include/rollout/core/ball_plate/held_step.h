#pragma once
// The ball-plate plant's RK4 steps under a held input, on scalars (ball-plate.md 1.3;
// BallPlatePlant::AdvanceRk4), in a header so that a specialised sampled run inlines them into
// its control period (ball_plate/time_state_run.h) and the plant's own AdvanceRk4 runs the same
// code. Internal to the core: include it only from core sources.
#include "rollout/core/ball_plate/plant.h"

namespace rollout::core::ball_plate {

// The body of BallPlatePlant::Project on the attitude's 9 numbers (row-major): re-orthonormalises
// once max |R R^T - I| >= 1e-13 (plant.h). Out of line: inlined into the steps, its stage values
// were spilled.
void ProjectAttitude(double* r);

// One RK4 step of BallPlateDerivatives with the input held over the step, on scalars. It is
// Rk4Step's arithmetic with three changes that keep every result bit: the final sum x + dt/6 k1 +
// dt/3 k2 + dt/3 k3 + dt/6 k4 is accumulated left to right as each stage is known (the same
// additions in the same order, but no stage is stored); the plate's rates are the input in every
// stage, so its stage values are p + dh u and p + dt u; phi (never read by the derivatives)
// needs only the final sum.
//
// Every member is always inlined: a period's steps are one block of scalar arithmetic whose stage
// values stay in registers, wherever the steps are instantiated (the plant's AdvanceRk4 or a
// specialised run, whose source the inliner would otherwise leave them out of line in).
struct HeldStep {
  double b[2], p[2], phi, R[9];  // the state (R row-major)
  double pd[2], phid, inv_rho;   // the held input, 1 / the true radius

  template <class X, class U>
  [[gnu::always_inline]] void Load(const X& x, const U& u, double inv_rho_true) {
    b[0] = x[kXb];
    b[1] = x[kYb];
    p[0] = x[kXp];
    p[1] = x[kYp];
    phi = x[kPhi];
    for (int i = 0; i < 9; ++i) R[i] = x[kR00 + i];
    pd[0] = u[kXpDot];
    pd[1] = u[kYpDot];
    phid = u[kPhiDot];
    inv_rho = inv_rho_true;
  }
  template <class X>
  [[gnu::always_inline]] void Store(X& x) const {
    x[kXb] = b[0];
    x[kYb] = b[1];
    x[kXp] = p[0];
    x[kYp] = p[1];
    x[kPhi] = phi;
    for (int i = 0; i < 9; ++i) x[kR00 + i] = R[i];
  }
  // The ball's velocity kb and the attitude rate kR = skew(omega) Rs at the stage (bs, ps, Rs),
  // as in BallPlateDerivatives.
  [[gnu::always_inline]] void Rates(const double* bs, const double* ps, const double* Rs,
                                    double* kb, double* kR) const {
    BallRate(bs, ps, kb);
    AttitudeRate(-kb[1] * inv_rho, kb[0] * inv_rho, Rs, kR);
  }
  [[gnu::always_inline]] void BallRate(const double* bs, const double* ps, double* kb) const {
    kb[0] = 0.5 * (pd[0] - phid * (bs[1] - ps[1]));
    kb[1] = 0.5 * (pd[1] + phid * (bs[0] - ps[0]));
  }
  // skew(omega) Rs with omega = (ox, oy, 0).
  [[gnu::always_inline]] static void AttitudeRate(double ox, double oy, const double* Rs,
                                                  double* kR) {
    for (int j = 0; j < 3; ++j) {
      kR[j] = oy * Rs[6 + j];
      kR[3 + j] = -ox * Rs[6 + j];
      kR[6 + j] = ox * Rs[3 + j] - oy * Rs[j];
    }
  }
  // acc += c k (the next term of the final sum) and the next stage value s = x + cs k.
  [[gnu::always_inline]] void Next(double c, double cs, const double* kb, const double* kR,
                                   double* acc, double* bs, double* Rs) const {
    for (int i = 0; i < 2; ++i) {
      acc[i] = acc[i] + c * kb[i];
      bs[i] = b[i] + cs * kb[i];
    }
    for (int i = 0; i < 9; ++i) {
      acc[2 + i] = acc[2 + i] + c * kR[i];
      Rs[i] = R[i] + cs * kR[i];
    }
  }
  [[gnu::always_inline]] void Rk4(double dt) {
    if (phid == 0.0) {
      Rk4WithoutTurn(dt);
      return;
    }
    const double dh = dt / 2.0;
    const double dt6 = dt / 6.0;
    const double dt3 = dt / 3.0;
    const double p_half[2] = {p[0] + dh * pd[0], p[1] + dh * pd[1]};
    const double p_full[2] = {p[0] + dt * pd[0], p[1] + dt * pd[1]};
    double acc[11], kb[2], kR[9], bs[2], Rs[9];  // acc: the ball, then the attitude
    acc[0] = b[0];
    acc[1] = b[1];
    for (int i = 0; i < 9; ++i) acc[2 + i] = R[i];
    Rates(b, p, R, kb, kR);
    Next(dt6, dh, kb, kR, acc, bs, Rs);
    Rates(bs, p_half, Rs, kb, kR);
    Next(dt3, dh, kb, kR, acc, bs, Rs);
    Rates(bs, p_half, Rs, kb, kR);
    Next(dt3, dt, kb, kR, acc, bs, Rs);
    Rates(bs, p_full, Rs, kb, kR);
    for (int i = 0; i < 2; ++i) {
      b[i] = acc[i] + dt6 * kb[i];
      const double a6 = dt6 * pd[i], a3 = dt3 * pd[i];
      p[i] = p[i] + a6 + a3 + a3 + a6;
    }
    phi = phi + dt6 * phid + dt3 * phid + dt3 * phid + dt6 * phid;
    for (int i = 0; i < 9; ++i) R[i] = acc[2 + i] + dt6 * kR[i];
  }
  // The same step when the plate does not turn (phi_dot = 0, e.g. orientation control): then
  // phid * (anything finite) is a zero, so every stage computes the same ball velocity
  // w = p_dot / 2 and the same omega as the first one (up to the sign of a zero velocity
  // component), and they are computed once. This takes the ball's velocity off the stages'
  // dependency chain.
  [[gnu::always_inline]] void Rk4WithoutTurn(double dt) {
    const double dh = dt / 2.0;
    const double dt6 = dt / 6.0;
    const double dt3 = dt / 3.0;
    double kb[2], kR[9], Rs[9], accR[9];
    BallRate(b, p, kb);
    const double ox = -kb[1] * inv_rho, oy = kb[0] * inv_rho;
    for (int i = 0; i < 9; ++i) accR[i] = R[i];
    AttitudeRate(ox, oy, R, kR);
    for (int i = 0; i < 9; ++i) {
      accR[i] = accR[i] + dt6 * kR[i];
      Rs[i] = R[i] + dh * kR[i];
    }
    AttitudeRate(ox, oy, Rs, kR);
    for (int i = 0; i < 9; ++i) {
      accR[i] = accR[i] + dt3 * kR[i];
      Rs[i] = R[i] + dh * kR[i];
    }
    AttitudeRate(ox, oy, Rs, kR);
    for (int i = 0; i < 9; ++i) {
      accR[i] = accR[i] + dt3 * kR[i];
      Rs[i] = R[i] + dt * kR[i];
    }
    AttitudeRate(ox, oy, Rs, kR);
    for (int i = 0; i < 9; ++i) R[i] = accR[i] + dt6 * kR[i];
    for (int i = 0; i < 2; ++i) {
      b[i] = b[i] + dt6 * kb[i] + dt3 * kb[i] + dt3 * kb[i] + dt6 * kb[i];
      const double a6 = dt6 * pd[i], a3 = dt3 * pd[i];
      p[i] = p[i] + a6 + a3 + a3 + a6;
    }
    phi = phi + dt6 * phid + dt3 * phid + dt3 * phid + dt6 * phid;
  }
};


// `substeps` RK4 steps of size h with the input u held, each followed by the projection, on the
// 14-state x (BallPlatePlant::AdvanceRk4). The derivatives do not depend on time, so the steps
// need only h. X and U: anything indexable (Eigen vectors, fixed or dynamic size).
template <class U, class X>
[[gnu::always_inline]] inline void AdvanceHeldRk4(double inv_rho, double h, int substeps,
                                                  const U& u, X& x) {
  HeldStep s{};
  s.Load(x, u, inv_rho);
  for (int i = 0; i < substeps; ++i) {
    s.Rk4(h);
    ProjectAttitude(s.R);
  }
  s.Store(x);
}

}  // namespace rollout::core::ball_plate
