#pragma once
// Time base generator (Tsuji et al.; tbg-arm-unicycle.md section 2).
//   xi' = f(xi) = -gamma xi^beta1 (1 - xi)^beta2,   xi(0) = 1 - eps            (eq. 6 / 83)
// gamma from the requested arrival time t_f (section 2.2), the time-scale function
// a = -p xi'/xi (eq. 12) and a'/a (section 2.3), the closed-form inverse via the incomplete Beta
// function. All functions clamp xi to [0, 1] before fractional powers (section 2.4, pitfall 1).
#include <algorithm>
#include <cmath>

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

  // The fixed powers of the functions above that right-hand sides read, as a policy type P for
  // the *With templates below: RuntimePowers reads the generator's Power objects (power.h);
  // QuarterPowers<B1, B2> evaluates them for beta1 = B1/4, beta2 = B2/4 with the exponents known
  // at compile time (the presets' beta = 0.75: B1 = B2 = 3). Both run the same operations, so
  // XiFromClock(c) == XiFromClockWith(QuarterPowers<3, 3>(g), c) bit for bit when the
  // generator's exponents are 0.75, and so on for the others.
  class RuntimePowers;
  template <int B1, int B2>
  class QuarterPowers;
  // True if beta1 = B1/4 and beta2 = B2/4 exactly (QuarterPowers<B1, B2> applies).
  template <int B1, int B2>
  bool HasQuarterExponents() const {
    return params_.beta1 == B1 / 4.0 && params_.beta2 == B2 / 4.0;
  }
  template <class P>
  XiPair XiFromClockWith(const P& pw, const Clock& clock) const;
  template <class P>
  Clock ClockRateWith(const P& pw, const XiPair& xi) const;
  template <class P>
  double TimeScaleWith(const P& pw, const XiPair& xi, double p) const;
  template <class P>
  XiPair XiFromSmoothClockWith(const P& pw, double w) const;
  template <class P>
  double SmoothClockRateWith(const P& pw, const XiPair& xi) const;

  // The smooth clock as the unicycle's law and plant read it: xi and the two small variables
  // u = xi^(1 - beta1), v = (1 - xi)^(1 - beta2) (so w = u + 1 - v), from which the time scale
  // and the clock's rate follow without further powers when beta1 = beta2 = 3/4:
  //   a = p gamma v^3 / u (eq. 12),   w' = -gamma (u^3 + v^3) / 4.
  // Two readers with the same three functions (Read, TimeScale, Rate), as policies for a
  // specialised run: NewtonSmoothClock<P> (any exponents: XiFromSmoothClockWith and the powers P,
  // the same bits as those functions; u and v are not filled) and QuarterSmoothClock
  // (beta1 = beta2 = 3/4: a constant table, no Newton step and no root; last bits differ from
  // Newton's). ReadSmoothClock, SmoothClockTimeScale and SmoothClockRateAt use the second for
  // beta1 = beta2 = 3/4 and NewtonSmoothClock<RuntimePowers> otherwise.
  struct SmoothClockReading {
    XiPair xi;
    double u = 0.0;
    double v = 1.0;
  };
  template <class P>
  class NewtonSmoothClock;
  class QuarterSmoothClock;
  SmoothClockReading ReadSmoothClock(double w) const;
  double SmoothClockTimeScale(const SmoothClockReading& r, double p) const;
  double SmoothClockRateAt(const SmoothClockReading& r) const;
  // xi' at a reading: Rate(r.xi.xi), for beta1 = beta2 = 3/4 from u and v (no powers; last bits
  // differ from Rate's).
  double SmoothClockXiRate(const SmoothClockReading& r) const;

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
  // beta1 = beta2 = 0.75 (every preset): the functions above run with QuarterPowers<3, 3>, the
  // same operations without Power's run-time switch.
  bool quarter_33_ = false;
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
  template <class P>
  double SolveSmoothClockWith(const P& pw, bool end_half, double ww, double q,
                              double* slope) const;
  void BuildSmoothClockTable();
};

class TimeBaseGenerator::RuntimePowers {
 public:
  explicit RuntimePowers(const TimeBaseGenerator& g) : g_(g) {}
  double beta1(double x) const { return g_.pow_beta1_(x); }
  double beta2(double x) const { return g_.pow_beta2_(x); }
  double beta1_minus_1(double x) const { return g_.pow_beta1_minus_1_(x); }
  double inv_m1(double x) const { return g_.pow_inv_m1_(x); }  // x^(1 / (1 - beta1))
  double inv_m2(double x) const { return g_.pow_inv_m2_(x); }  // x^(1 / (1 - beta2))
  double one_minus_m1(double x) const { return g_.one_minus_pow_m1_(x); }  // 1 - (1-x)^(1-beta1)
  double one_minus_m2(double x) const { return g_.one_minus_pow_m2_(x); }  // 1 - (1-x)^(1-beta2)

 private:
  const TimeBaseGenerator& g_;
};

template <int B1, int B2>
class TimeBaseGenerator::QuarterPowers {
  // 1 / (1 - B/4) = 4 / (4 - B) quarters... times 4: a multiple of 1/4 only for B = 2, 3.
  static_assert((B1 == 2 || B1 == 3) && (B2 == 2 || B2 == 3),
                "the square-root path needs 1 / (1 - beta) to be a multiple of 1/4");

 public:
  explicit QuarterPowers(const TimeBaseGenerator& /*g*/) {}
  static double beta1(double x) { return QuarterPower<B1>(x); }
  static double beta2(double x) { return QuarterPower<B2>(x); }
  static double beta1_minus_1(double x) { return QuarterPower<B1 - 4>(x); }
  static double inv_m1(double x) { return QuarterPower<16 / (4 - B1)>(x); }
  static double inv_m2(double x) { return QuarterPower<16 / (4 - B2)>(x); }
  static double one_minus_m1(double x) { return OneMinusQuarterPower<4 - B1>(x); }
  static double one_minus_m2(double x) { return OneMinusQuarterPower<4 - B2>(x); }
};

// The bodies of XiFromClock, ClockRate, TimeScale (two-sided clock), XiFromSmoothClock and
// SmoothClockRate (section 2.4); the non-template functions run them with QuarterPowers<3, 3>
// when beta1 = beta2 = 0.75 and with RuntimePowers otherwise (the same bits either way).
template <class P>
TimeBaseGenerator::XiPair TimeBaseGenerator::XiFromClockWith(const P& pw,
                                                             const Clock& clock) const {
  const double xi_end = clock.z1 > 0.0 ? pw.inv_m1(clock.z1) : 0.0;
  if (xi_end < 0.5) return {xi_end, 1.0 - xi_end};
  const double c = clock.z2 > 0.0 ? pw.inv_m2(clock.z2) : 0.0;
  const double c_clamped = std::min(c, 0.5);  // both parts agree to the integration error
  return {1.0 - c_clamped, c_clamped};
}

template <class P>
TimeBaseGenerator::Clock TimeBaseGenerator::ClockRateWith(const P& pw, const XiPair& xi) const {
  // Section 2.4, pitfall 1: a trial stage may step below 0; fractional powers need [0, 1].
  const double x = std::clamp(xi.xi, 0.0, 1.0), c = std::clamp(xi.one_minus_xi, 0.0, 1.0);
  return {-(1.0 - params_.beta1) * gamma_ * pw.beta2(c),
          (1.0 - params_.beta2) * gamma_ * pw.beta1(x)};
}

template <class P>
double TimeBaseGenerator::TimeScaleWith(const P& pw, const XiPair& xi, double p) const {
  const double x = std::clamp(xi.xi, 0.0, 1.0), c = std::clamp(xi.one_minus_xi, 0.0, 1.0);
  return p * gamma_ * pw.beta1_minus_1(x) * pw.beta2(c);
}

template <class P>
double TimeBaseGenerator::SolveSmoothClockWith(const P& pw, bool end_half, double ww, double q,
                                               double* slope) const {
  // Solve G(q) = q + (1 - (1 - q^k)^m) - ww = 0 for the small variable q:
  //   xi <= 1/2:  q = xi^m1,       (k, m) = (1/m1, m2), ww = w;
  //   xi >  1/2:  q = (1-xi)^m2,   (k, m) = (1/m2, m1), ww = 2 - w.
  // G is increasing and convex, so Newton converges quadratically from a start near the root on
  // either side (from below, the first step lands above it; from above, it decreases
  // monotonically): a step below 1e-9 q leaves an error far below one ulp.
  const double m1 = 1.0 - params_.beta1, m2 = 1.0 - params_.beta2;
  const double k = end_half ? 1.0 / m1 : 1.0 / m2;
  const double m = end_half ? m2 : m1;
  double dg = 1.0;
  for (int it = 0; it < 60; ++it) {
    const double qk = end_half ? pw.inv_m1(q) : pw.inv_m2(q);
    const double e = -(end_half ? pw.one_minus_m2(qk) : pw.one_minus_m1(qk));  // (1-q^k)^m - 1
    const double g = q - e - ww;
    dg = 1.0 + m * k * (1.0 + e) / (1.0 - qk) * (q > 0.0 ? qk / q : 0.0);
    const double step = g / dg;
    q = std::max(q - step, 0.0);
    if (!(std::abs(step) > 1e-9 * q)) break;  // converged (or NaN: give up)
  }
  if (slope != nullptr) *slope = 1.0 / dg;  // dq/dww = 1 / G'(q)
  return q;
}

template <class P>
TimeBaseGenerator::XiPair TimeBaseGenerator::XiFromSmoothClockWith(const P& pw, double w) const {
  if (!(w > 0.0)) return {0.0, 1.0};
  if (!(w < 2.0)) return {1.0, 0.0};
  const bool end_half = w <= clock_w_mid_;
  const double ww = end_half ? w : 2.0 - w;
  // Newton (SolveSmoothClock) from the cubic Hermite interpolant of the root over the table's
  // nodes (error ~1e-10 with 64 nodes, so mostly one step).
  const ClockTable& table = clock_table_[end_half ? 0 : 1];
  const double pos = ww * table.inv_spacing;
  const int i = std::min(static_cast<int>(pos), kClockNodes - 1);
  const double u = pos - i, v = 1.0 - u;
  const double q0 = (1.0 + 2.0 * u) * v * v * table.q[i] + u * v * v * table.spacing * table.dq[i] +
                    u * u * (3.0 - 2.0 * u) * table.q[i + 1] -
                    u * u * v * table.spacing * table.dq[i + 1];
  const double q = SolveSmoothClockWith(pw, end_half, ww, std::max(q0, 0.0), nullptr);
  const double small = end_half ? pw.inv_m1(q) : pw.inv_m2(q);  // xi (end half) or 1 - xi
  return end_half ? XiPair{small, 1.0 - small} : XiPair{1.0 - small, small};
}

template <class P>
double TimeBaseGenerator::SmoothClockRateWith(const P& pw, const XiPair& xi) const {
  const double x = std::clamp(xi.xi, 0.0, 1.0), c = std::clamp(xi.one_minus_xi, 0.0, 1.0);
  return -gamma_ * ((1.0 - params_.beta1) * pw.beta2(c) + (1.0 - params_.beta2) * pw.beta1(x));
}

template <class P>
class TimeBaseGenerator::NewtonSmoothClock {
 public:
  explicit NewtonSmoothClock(const TimeBaseGenerator& g) : g_(g), pw_(g) {}
  SmoothClockReading Read(double w) const { return {g_.XiFromSmoothClockWith(pw_, w)}; }
  double TimeScale(const SmoothClockReading& r, double p) const {
    return g_.TimeScaleWith(pw_, r.xi, p);
  }
  double Rate(const SmoothClockReading& r) const { return g_.SmoothClockRateWith(pw_, r.xi); }
  double XiRate(const SmoothClockReading& r) const { return g_.Rate(r.xi.xi); }

 private:
  const TimeBaseGenerator& g_;
  P pw_;
};

namespace detail {
// e(ww) = (ww - q(ww)) / ww^4 on 32 intervals of [0, 1], degree 7 in t = 32 ww - j - 1/2, where
// q solves q + 1 - (1 - q^4)^(1/4) = ww (time_base_generator.cc; scripts/gen_quarter_clock_table.py).
inline constexpr int kQuarterClockIntervals = 32;
inline constexpr int kQuarterClockDegree = 7;
extern const double kQuarterClockGap[kQuarterClockIntervals][kQuarterClockDegree + 1];
}  // namespace detail

class TimeBaseGenerator::QuarterSmoothClock {
 public:
  // Precondition: g.HasQuarterExponents<3, 3>().
  explicit QuarterSmoothClock(const TimeBaseGenerator& g) : gamma_(g.gamma_) {}

  // For m = 1/4 both halves of the clock are one function of their variable ww (w on the end
  // half, 2 - w on the start half): the small variable is ww - d(ww) and the other one 1 - d(ww)
  // (w = u + 1 - v), d = ww^4 e(ww) from the table (within 6e-17 of q, relative, over [0, 1]).
  static SmoothClockReading Read(double w) {
    if (!(w > 0.0)) return {{0.0, 1.0}, 0.0, 1.0};
    if (!(w < 2.0)) return {{1.0, 0.0}, 1.0, 0.0};
    const bool end_half = w <= 1.0;
    const double ww = end_half ? w : 2.0 - w;
    const double d = Gap(ww);
    const double small = ww - d, large = 1.0 - d;
    const double s2 = small * small;
    const double s4 = s2 * s2;  // xi (end half) or 1 - xi
    if (end_half) return {{s4, 1.0 - s4}, small, large};
    return {{1.0 - s4, s4}, large, small};
  }
  // a = p gamma xi^(-1/4) (1 - xi)^(3/4) = p gamma v^3 / u (eq. 12); infinite at xi = 0.
  double TimeScale(const SmoothClockReading& r, double p) const {
    return p * gamma_ * (r.v * r.v * r.v) / r.u;
  }
  // w' = -gamma [(1/4) (1 - xi)^(3/4) + (1/4) xi^(3/4)] (the smooth clock's rate).
  double Rate(const SmoothClockReading& r) const {
    return -gamma_ * (0.25 * (r.v * r.v * r.v) + 0.25 * (r.u * r.u * r.u));
  }
  // xi' = f(xi) = -gamma xi^(3/4) (1 - xi)^(3/4) = -gamma u^3 v^3 (eq. 3), without Rate's powers.
  double XiRate(const SmoothClockReading& r) const {
    return -gamma_ * ((r.u * r.u * r.u) * (r.v * r.v * r.v));
  }

 private:
  static double Gap(double ww) {
    constexpr int n = detail::kQuarterClockIntervals;
    const double pos = ww * n;
    const int i = std::min(static_cast<int>(pos), n - 1);
    const double t = pos - i - 0.5;
    const double* c = detail::kQuarterClockGap[i];
    // Estrin's scheme rather than Horner's: the reading heads the right-hand side's longest
    // dependent chain (d -> u, v -> w', a -> the next stage), and the degree-7 polynomial then
    // takes three multiply-add levels instead of seven. Not Horner's rounding: the last bits of
    // e differ (d within a few ulp either way, the table's own error is 6e-17 relative).
    static_assert(detail::kQuarterClockDegree == 7, "Estrin's scheme below is for degree 7");
    const double t2 = t * t;
    const double e = ((c[0] + c[1] * t) + t2 * (c[2] + c[3] * t)) +
                     (t2 * t2) * ((c[4] + c[5] * t) + t2 * (c[6] + c[7] * t));
    const double w2 = ww * ww;
    return (w2 * w2) * e;
  }

  double gamma_;
};

}  // namespace rollout::core
