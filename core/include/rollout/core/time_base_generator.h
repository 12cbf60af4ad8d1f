#pragma once
// Time base generator (Tsuji et al.; tbg-arm-unicycle.md section 2).
//   xi' = f(xi) = -gamma xi^beta1 (1 - xi)^beta2,   xi(0) = 1 - eps            (eq. 6 / 83)
// gamma from the requested arrival time t_f (section 2.2), the time-scale function
// a = -p xi'/xi (eq. 12) and a'/a (section 2.3), the closed-form inverse via the incomplete Beta
// function. All functions clamp xi to [0, 1] before fractional powers (section 2.4, pitfall 1).
#include "rollout/core/power.h"
#include "rollout/core/status.h"

namespace rollout::core {

enum class GammaMode {
  kExact,  // gamma = I(1 - eps) / t_f: xi reaches 0 at exactly t_f (default, every preset)
  kPaper,  // gamma = B(1 - beta1, 1 - beta2) / t_f (eq. 8): xi reaches 0 slightly early
};

struct TbgParams {
  double t_f = 1.0;     // requested arrival time [s], > 0
  double beta1 = 0.75;  // exponent governing the end (xi -> 0), in (0, 1)
  double beta2 = 0.75;  // exponent governing the start (xi -> 1), in (0, 1)
  double eps = 1e-4;    // xi(0) = 1 - eps, in (0, 0.5)
  GammaMode gamma_mode = GammaMode::kExact;
  // Names the offending field ("t_f", "beta1", "beta2", "eps").
  Status Validate() const;
};

class TimeBaseGenerator {
 public:
  // Precondition: params.Validate().ok().
  explicit TimeBaseGenerator(const TbgParams& params);

  const TbgParams& params() const { return params_; }
  double gamma() const { return gamma_; }
  double xi0() const { return 1.0 - params_.eps; }
  // Time at which xi reaches 0: t_c = I(xi0) / gamma (= t_f in exact mode).
  double t_c() const { return t_c_; }

  // f(xi) = xi' (<= 0), and f'(xi) = d f / d xi.
  double Rate(double xi) const;
  double RateDerivative(double xi) const;
  // xi'' = f'(xi) f(xi) (eq. 9 for the symmetric TBG).
  double Acceleration(double xi) const;
  // xi''' = (f''(xi) f(xi) + f'(xi)^2) f(xi) (eq. 10 for the symmetric TBG), evaluated with the
  // powers of xi and 1 - xi combined so that the ends give 0 / inf rather than 0 * inf.
  double Jerk(double xi) const;
  // Complement form c = 1 - xi: c' = -f(1 - c) = gamma (1 - c)^beta1 c^beta2 (section 2.4,
  // pitfall 3), for integrating small eps without losing the digits of 1 - xi.
  double ComplementRate(double c) const;
  // a(xi) = -p f(xi)/xi = p gamma xi^(beta1-1) (1-xi)^beta2 (eq. 12). Infinite at xi = 0: never
  // evaluate a law there (section 2.4, pitfall 4).
  double TimeScale(double xi, double p) const;
  // a'/a = gamma xi^(beta1-1) (1-xi)^(beta2-1) [(1-beta1)(1-xi) + beta2 xi] (section 2.3).
  double TimeScaleRateRatio(double xi) const;
  // One-sided clock z = xi^(1 - beta1) (used by the arm plant; section 2.4, pitfall 2):
  //   z' = (1 - beta1) xi^-beta1 xi' = -(1 - beta1) gamma (1 - xi)^beta2,
  // bounded and smooth, almost linear near t_c, where it reaches 0; below 0 it means xi = 0.
  // It resolves xi relatively near t_c but 1 - xi near t = 0 only to abs_tol (see below).
  double ClockFromXi(double xi) const;
  double XiFromClock(double z) const;          // max(z, 0)^(1 / (1 - beta1))
  double OneMinusXiFromClock(double z) const;  // 1 - xi without cancellation near xi = 1
  double ClockRate(double z) const;            // z'
  // a = p gamma (1 - xi)^beta2 / z (eq. 12 in the clock form); infinite for z <= 0.
  double TimeScaleFromClock(double z, double p) const;

  // Two-sided clock, the TBG state a plant integrates (section 2.4, pitfalls 2 and 3):
  //   z1 = xi^(1 - beta1),        z1' = -(1 - beta1) gamma (1 - xi)^beta2
  //   z2 = (1 - xi)^(1 - beta2),  z2' =  (1 - beta2) gamma xi^beta1
  // Both rates are bounded and smooth; z1 is almost linear near t_c (where it reaches 0; below 0
  // it means xi = 0) and z2 near t = 0. xi is read from z1 while xi < 1/2 and 1 - xi from z2
  // otherwise, so an absolute error tolerance on (z1, z2) resolves xi relatively near t_c and
  // 1 - xi relatively near t = 0. Why not xi itself: with abs_tol = 1e-10, xi ~ 1e-12 is not
  // resolved; ln xi or s run to infinity at t_c; z1 alone (or xi with a pure relative tolerance)
  // resolves 1 - xi ~ eps only to ~1e-6 relative, and the unstable start (xi = 1) turns that into
  // a 3e-9 to 3e-8 s shift of the whole schedule.
  struct Clock {
    double z1 = 0.0;
    double z2 = 0.0;
  };
  struct XiPair {
    double xi = 0.0;
    double one_minus_xi = 1.0;
  };
  Clock InitialClock() const;                     // (xi0^(1-beta1), eps^(1-beta2))
  XiPair XiFromClock(const Clock& clock) const;
  Clock ClockRate(const XiPair& xi) const;        // (z1', z2')
  // a = p gamma xi^(beta1-1) (1-xi)^beta2 (eq. 12) from both parts; infinite at xi = 0.
  double TimeScale(const XiPair& xi, double p) const;
  // Note: z1 and z2 are integrated independently, so they drift apart by the integration error;
  // where the reading switches (xi = 1/2) xi jumps by that amount (~1e-10 relative under
  // abs_tol = rel_tol = 1e-10, measured on the unicycle). The smooth clock below has no switch.

  // Smooth clock, a single variable with both ends resolved (the unicycle plant's TBG state):
  //   w = xi^(1 - beta1) + 1 - (1 - xi)^(1 - beta2)  in (0, 2), increasing in xi,
  //   w' = -gamma [(1 - beta1) (1 - xi)^beta2 + (1 - beta2) xi^beta1],
  // bounded, smooth and nearly constant, so w is almost linear in t from w(xi0) to 0 at t_c
  // (below 0 it means xi = 0). Near t_c, w ~ xi^(1-beta1) carries xi with full relative
  // precision; near t = 0, 2 - w ~ (1-xi)^(1-beta2) carries 1 - xi. Under abs = rel = 1e-10
  // the schedule stays within ~1e-14 s of the closed form. Reading xi back takes one or two
  // Newton steps on the small variable (xi^(1-beta1) or (1-xi)^(1-beta2)) from a start
  // interpolated in a per-generator table (built with the generator); no allocation.
  double SmoothClockFromXi(double xi) const;
  double SmoothClockStart() const;  // w(xi0), with (1 - eps)^(1 - beta1) computed without rounding
  XiPair XiFromSmoothClock(double w) const;
  double SmoothClockRate(const XiPair& xi) const;

  // Virtual time s = -p ln xi (eq. 13; not shifted, so s(0) = -p ln(1 - eps)).
  static double VirtualTime(double xi, double p);

  // I(x) = int_0^x u^-beta1 (1-u)^-beta2 du, the non-regularised incomplete Beta function
  // B(x; 1 - beta1, 1 - beta2).
  double IncompleteBeta(double x) const;
  // Complete B(1 - beta1, 1 - beta2).
  double CompleteBeta() const;
  // Closed form xi(t) = I^-1(I(xi0) - gamma t) for t < t_c, 0 after (section 2.2).
  double XiAt(double t) const;
  // Time at which xi reaches the value x: t(x) = (I(xi0) - I(x)) / gamma.
  double TimeAt(double xi) const;

 private:
  TbgParams params_;
  double gamma_ = 0.0;
  double beta_complete_ = 0.0;
  double i_xi0_ = 0.0;
  double t_c_ = 0.0;
  // Smooth clock constants: w at xi = 1/2 and the small variables there, 0.5^(1-beta1|2).
  double clock_w_mid_ = 0.0;
  double clock_q_mid_end_ = 0.0;
  double clock_q_mid_start_ = 0.0;
  // The fixed powers of the functions read inside right-hand sides (power.h: square roots for
  // the presets' exponents): xi^beta1, (1-xi)^beta2, xi^(beta1-1), z^(1/(1-beta1|2)), and
  // 1 - (1-x)^(1-beta1|2).
  Power pow_beta1_, pow_beta2_, pow_beta1_minus_1_, pow_inv_m1_, pow_inv_m2_;
  OneMinusPower one_minus_pow_m1_, one_minus_pow_m2_;
  // XiFromSmoothClock's starting points: the root q of each half at kClockNodes + 1 equally
  // spaced values of its variable ww, with the slope dq/dww (cubic Hermite interpolation).
  static constexpr int kClockNodes = 64;
  struct ClockTable {
    double spacing = 0.0;
    double inv_spacing = 0.0;
    double q[kClockNodes + 1] = {};
    double dq[kClockNodes + 1] = {};
  };
  ClockTable clock_table_[2];  // end half (xi <= 1/2), start half
  // Newton on the small variable of a half from the start q (near the root, either side); the
  // slope dq/dww at the root if asked.
  double SolveSmoothClock(bool end_half, double ww, double q, double* slope) const;
  void BuildSmoothClockTable();
};

}  // namespace rollout::core
