#pragma once
// Time base generator (Tsuji et al.; tbg-arm-unicycle.md section 2).
//   xi' = f(xi) = -gamma xi^beta1 (1 - xi)^beta2,   xi(0) = 1 - eps            (eq. 6 / 83)
// gamma from the requested arrival time t_f (section 2.2), the time-scale function
// a = -p xi'/xi (eq. 12) and a'/a (section 2.3), the closed-form inverse via the incomplete Beta
// function. All functions clamp xi to [0, 1] before fractional powers (section 2.4, pitfall 1).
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
};

}  // namespace rollout::core
