#include "rollout/core/time_base_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <boost/math/special_functions/beta.hpp>

namespace rollout::core {
namespace {

// The inputs are validated before any Boost call, so no error policy can trigger; ignore_error
// keeps the core free of exceptions should a corner case (x = 0 or 1) report one anyway.
using BetaPolicy = boost::math::policies::policy<
    boost::math::policies::domain_error<boost::math::policies::ignore_error>,
    boost::math::policies::overflow_error<boost::math::policies::ignore_error>,
    boost::math::policies::evaluation_error<boost::math::policies::ignore_error>>;

// Section 2.4, pitfall 1: a trial stage may step below 0; fractional powers need xi in [0, 1].
double Clamp01(double xi) { return std::clamp(xi, 0.0, 1.0); }

bool InOpenUnit(double v) { return v > 0.0 && v < 1.0; }

}  // namespace

Status TbgParams::Validate() const {
  if (!(t_f > 0.0) || !std::isfinite(t_f)) return Status::Invalid("t_f", "must be > 0 s");
  if (!InOpenUnit(beta1)) return Status::Invalid("beta1", "must be in (0, 1)");
  if (!InOpenUnit(beta2)) return Status::Invalid("beta2", "must be in (0, 1)");
  if (!(eps > 0.0 && eps < 0.5)) return Status::Invalid("eps", "must be in (0, 0.5)");
  return Status::Ok();
}

TimeBaseGenerator::TimeBaseGenerator(const TbgParams& params) : params_(params) {
  assert(params_.Validate().ok());
  const double a = 1.0 - params_.beta1;
  const double b = 1.0 - params_.beta2;
  beta_complete_ = boost::math::beta(a, b, BetaPolicy());
  i_xi0_ = IncompleteBeta(xi0());
  // Section 2.2: exact mode puts xi = 0 at t_f; paper mode uses eq. (8).
  gamma_ = (params_.gamma_mode == GammaMode::kExact ? i_xi0_ : beta_complete_) / params_.t_f;
  t_c_ = i_xi0_ / gamma_;
  clock_q_mid_end_ = std::pow(0.5, a);
  clock_q_mid_start_ = std::pow(0.5, b);
  clock_w_mid_ = clock_q_mid_end_ + 1.0 - clock_q_mid_start_;
  pow_beta1_ = Power(params_.beta1);
  pow_beta2_ = Power(params_.beta2);
  pow_beta1_minus_1_ = Power(params_.beta1 - 1.0);
  pow_inv_m1_ = Power(1.0 / a);
  pow_inv_m2_ = Power(1.0 / b);
  one_minus_pow_m1_ = OneMinusPower(a);
  one_minus_pow_m2_ = OneMinusPower(b);
  quarter_33_ = HasQuarterExponents<3, 3>();
  BuildSmoothClockTable();
}

double TimeBaseGenerator::Rate(double xi) const {
  const double x = Clamp01(xi);
  return -gamma_ * pow_beta1_(x) * pow_beta2_(1.0 - x);
}

double TimeBaseGenerator::RateDerivative(double xi) const {
  // f' = -gamma xi^(b1-1) (1-xi)^(b2-1) [b1 (1 - xi) - b2 xi].
  const double x = Clamp01(xi);
  const double b1 = params_.beta1, b2 = params_.beta2;
  return -gamma_ * std::pow(x, b1 - 1.0) * std::pow(1.0 - x, b2 - 1.0) *
         (b1 * (1.0 - x) - b2 * x);
}

double TimeBaseGenerator::Acceleration(double xi) const {
  // f' f = gamma^2 xi^(2b1-1) (1-xi)^(2b2-1) [b1 (1 - xi) - b2 xi]  (eq. 9 generalised).
  const double x = Clamp01(xi);
  const double b1 = params_.beta1, b2 = params_.beta2;
  return gamma_ * gamma_ * std::pow(x, 2.0 * b1 - 1.0) * std::pow(1.0 - x, 2.0 * b2 - 1.0) *
         (b1 * (1.0 - x) - b2 * x);
}

double TimeBaseGenerator::Jerk(double xi) const {
  // (f'' f + f'^2) f = -gamma^3 xi^(3b1-2) (1-xi)^(3b2-2)
  //   [k^2 + ((b1-1)(1-xi) - (b2-1) xi) k - (b1+b2) xi (1-xi)],  k = b1 (1-xi) - b2 xi
  // which reduces to eq. (10) for b1 = b2.
  const double x = Clamp01(xi);
  const double b1 = params_.beta1, b2 = params_.beta2;
  const double k = b1 * (1.0 - x) - b2 * x;
  const double bracket =
      k * k + ((b1 - 1.0) * (1.0 - x) - (b2 - 1.0) * x) * k - (b1 + b2) * x * (1.0 - x);
  return -gamma_ * gamma_ * gamma_ * std::pow(x, 3.0 * b1 - 2.0) *
         std::pow(1.0 - x, 3.0 * b2 - 2.0) * bracket;
}

double TimeBaseGenerator::ComplementRate(double c) const {
  const double cc = Clamp01(c);
  return gamma_ * std::pow(1.0 - cc, params_.beta1) * std::pow(cc, params_.beta2);
}

double TimeBaseGenerator::TimeScale(double xi, double p) const {
  const double x = Clamp01(xi);
  return p * gamma_ * pow_beta1_minus_1_(x) * pow_beta2_(1.0 - x);
}

double TimeBaseGenerator::TimeScaleRateRatio(double xi) const {
  const double x = Clamp01(xi);
  const double b1 = params_.beta1, b2 = params_.beta2;
  return gamma_ * std::pow(x, b1 - 1.0) * std::pow(1.0 - x, b2 - 1.0) *
         ((1.0 - b1) * (1.0 - x) + b2 * x);
}

double TimeBaseGenerator::ClockFromXi(double xi) const {
  return std::pow(Clamp01(xi), 1.0 - params_.beta1);
}

double TimeBaseGenerator::XiFromClock(double z) const {
  return z > 0.0 ? std::min(std::pow(z, 1.0 / (1.0 - params_.beta1)), 1.0) : 0.0;
}

double TimeBaseGenerator::OneMinusXiFromClock(double z) const {
  if (!(z > 0.0)) return 1.0;
  // 1 - z^(1/(1-beta1)) = -expm1(ln z / (1 - beta1)): no cancellation when xi is near 1.
  return std::max(-std::expm1(std::log(z) / (1.0 - params_.beta1)), 0.0);
}

double TimeBaseGenerator::ClockRate(double z) const {
  return -(1.0 - params_.beta1) * gamma_ * std::pow(OneMinusXiFromClock(z), params_.beta2);
}

double TimeBaseGenerator::TimeScaleFromClock(double z, double p) const {
  if (!(z > 0.0)) return std::numeric_limits<double>::infinity();
  return p * gamma_ * std::pow(OneMinusXiFromClock(z), params_.beta2) / z;
}

TimeBaseGenerator::Clock TimeBaseGenerator::InitialClock() const {
  return {std::pow(xi0(), 1.0 - params_.beta1), std::pow(params_.eps, 1.0 - params_.beta2)};
}

TimeBaseGenerator::XiPair TimeBaseGenerator::XiFromClock(const Clock& clock) const {
  if (quarter_33_) return XiFromClockWith(QuarterPowers<3, 3>(*this), clock);
  return XiFromClockWith(RuntimePowers(*this), clock);
}

TimeBaseGenerator::Clock TimeBaseGenerator::ClockRate(const XiPair& xi) const {
  if (quarter_33_) return ClockRateWith(QuarterPowers<3, 3>(*this), xi);
  return ClockRateWith(RuntimePowers(*this), xi);
}

double TimeBaseGenerator::TimeScale(const XiPair& xi, double p) const {
  if (quarter_33_) return TimeScaleWith(QuarterPowers<3, 3>(*this), xi, p);
  return TimeScaleWith(RuntimePowers(*this), xi, p);
}

namespace {

// 1 - (1 - x)^m without cancellation for small x.
double OneMinusPow(double x, double m) { return -std::expm1(m * std::log1p(-x)); }

}  // namespace

double TimeBaseGenerator::SmoothClockFromXi(double xi) const {
  const double x = Clamp01(xi);
  return std::pow(x, 1.0 - params_.beta1) + OneMinusPow(x, 1.0 - params_.beta2);
}

double TimeBaseGenerator::SmoothClockStart() const {
  // (1 - eps)^m1 + 1 - eps^m2, with 2 - w = eps^m2 + (1 - (1 - eps)^m1) kept apart.
  return 2.0 - (std::pow(params_.eps, 1.0 - params_.beta2) +
                OneMinusPow(params_.eps, 1.0 - params_.beta1));
}

double TimeBaseGenerator::SolveSmoothClock(bool end_half, double ww, double q,
                                           double* slope) const {
  return SolveSmoothClockWith(RuntimePowers(*this), end_half, ww, q, slope);
}

void TimeBaseGenerator::BuildSmoothClockTable() {
  // Nodes ww_i = i W / N of each half (W = w_mid, 2 - w_mid), each solved from the previous
  // node's tangent (a cold start from q = ww takes 3-5 Newton steps, this 1-2).
  for (int half = 0; half < 2; ++half) {
    const bool end_half = half == 0;
    const double width = end_half ? clock_w_mid_ : 2.0 - clock_w_mid_;
    const double spacing = width / kClockNodes;
    ClockTable& table = clock_table_[half];
    table.inv_spacing = kClockNodes / width;
    table.spacing = spacing;
    table.q[0] = 0.0;
    table.dq[0] = 1.0;  // G'(0) = 1 (k > 1)
    for (int i = 1; i <= kClockNodes; ++i) {
      const double start = table.q[i - 1] + spacing * table.dq[i - 1];
      table.q[i] = SolveSmoothClock(end_half, spacing * i, std::min(start, spacing * i),
                                    &table.dq[i]);
    }
  }
}

TimeBaseGenerator::XiPair TimeBaseGenerator::XiFromSmoothClock(double w) const {
  if (quarter_33_) return XiFromSmoothClockWith(QuarterPowers<3, 3>(*this), w);
  return XiFromSmoothClockWith(RuntimePowers(*this), w);
}

double TimeBaseGenerator::SmoothClockRate(const XiPair& xi) const {
  if (quarter_33_) return SmoothClockRateWith(QuarterPowers<3, 3>(*this), xi);
  return SmoothClockRateWith(RuntimePowers(*this), xi);
}

TimeBaseGenerator::SmoothClockReading TimeBaseGenerator::ReadSmoothClock(double w) const {
  if (quarter_33_) return QuarterSmoothClock::Read(w);
  return NewtonSmoothClock<RuntimePowers>(*this).Read(w);
}

double TimeBaseGenerator::SmoothClockTimeScale(const SmoothClockReading& r, double p) const {
  if (quarter_33_) return QuarterSmoothClock(*this).TimeScale(r, p);
  return NewtonSmoothClock<RuntimePowers>(*this).TimeScale(r, p);
}

double TimeBaseGenerator::SmoothClockRateAt(const SmoothClockReading& r) const {
  if (quarter_33_) return QuarterSmoothClock(*this).Rate(r);
  return NewtonSmoothClock<RuntimePowers>(*this).Rate(r);
}

double TimeBaseGenerator::SmoothClockXiRate(const SmoothClockReading& r) const {
  if (quarter_33_) return QuarterSmoothClock(*this).XiRate(r);
  return NewtonSmoothClock<RuntimePowers>(*this).XiRate(r);
}

double TimeBaseGenerator::VirtualTime(double xi, double p) { return -p * std::log(xi); }

double TimeBaseGenerator::IncompleteBeta(double x) const {
  const double xc = Clamp01(x);
  if (xc == 0.0) return 0.0;
  // boost::math::beta(a, b, x) is the non-regularised incomplete Beta function.
  return boost::math::beta(1.0 - params_.beta1, 1.0 - params_.beta2, xc, BetaPolicy());
}

double TimeBaseGenerator::CompleteBeta() const { return beta_complete_; }

double TimeBaseGenerator::XiAt(double t) const {
  if (t <= 0.0) return xi0();
  const double remaining = i_xi0_ - gamma_ * t;  // I(xi(t))
  if (t >= t_c_ || remaining <= 0.0) return 0.0;
  // ibeta_inv inverts the regularised function I(x)/B.
  return boost::math::ibeta_inv(1.0 - params_.beta1, 1.0 - params_.beta2,
                                remaining / beta_complete_, BetaPolicy());
}

double TimeBaseGenerator::TimeAt(double xi) const {
  return (i_xi0_ - IncompleteBeta(xi)) / gamma_;
}

namespace detail {

const double kQuarterClockGap[kQuarterClockIntervals][kQuarterClockDegree + 1] = {
#include "quarter_clock_table.inc"
};

}  // namespace detail
}  // namespace rollout::core
