#pragma once
// x^e for an exponent fixed at construction (the TBG's beta1, beta2, 1 - beta, 1 / (1 - beta)),
// evaluated without std::pow when e is a multiple of 1/4: x^(j + i/4) = x^j * (x^(1/4))^i with
// x^(1/2) = sqrt(x) and x^(1/4) = sqrt(sqrt(x)), i.e. at most two square roots, a few
// multiplications and, for a negative e, one division. The presets' exponents (beta = 0.5, 0.75) all take this path:
// std::pow costs ~150 instructions where a square root is one, and the TBG clock is read at every
// right-hand side. Every operation is correctly rounded, so the result is within a few ulp of
// x^e (std::pow is within one); other exponents use std::pow itself.
//
// OneMinusPower computes 1 - (1 - x)^m without cancellation for small x: for m = j/4,
//   1 - s^j = (1 - s)(1 + s + ... + s^(j-1)),  1 - s = x / ((1 + s)(1 + s^2)),  s = (1-x)^(1/4),
// which is the -expm1(m log1p(-x)) of the generic path with square roots instead of a log and an
// exp (x is exact, and s only enters a denominator near 4, so the relative error stays at a few
// ulp however small x is).
#include <cmath>

namespace rollout::core {

class Power {
 public:
  explicit Power(double e = 1.0) : e_(e) {
    const double n = 4.0 * std::abs(e);
    if (n == std::round(n) && n <= 16.0) {
      const int quarters = static_cast<int>(n);
      whole_ = quarters / 4;
      rest_ = quarters % 4;
      reciprocal_ = e < 0.0;
      quarter_ = true;
    }
  }

  double exponent() const { return e_; }

  // x >= 0 (the callers clamp); NaN and infinity propagate as with std::pow.
  double operator()(double x) const {
    if (!quarter_) return std::pow(x, e_);
    double r = 1.0;
    switch (rest_) {
      case 1: r = std::sqrt(std::sqrt(x)); break;
      case 2: r = std::sqrt(x); break;
      case 3: {
        const double h = std::sqrt(x);
        r = h * std::sqrt(h);
        break;
      }
      default: break;
    }
    for (int i = 0; i < whole_; ++i) r *= x;
    // x^-e = 1 / x^e: infinite at x = 0, as std::pow.
    return reciprocal_ ? 1.0 / r : r;
  }

 private:
  double e_;
  bool quarter_ = false;
  bool reciprocal_ = false;
  int whole_ = 0;
  int rest_ = 0;
};

class OneMinusPower {
 public:
  explicit OneMinusPower(double m = 1.0) : m_(m) {
    const double n = 4.0 * m;
    if (n == std::round(n) && n >= 1.0 && n <= 3.0) quarters_ = static_cast<int>(n);
  }

  // 1 - (1 - x)^m for x in [0, 1].
  double operator()(double x) const {
    switch (quarters_) {
      case 2: return x / (1.0 + std::sqrt(1.0 - x));
      case 1:
      case 3: {
        const double s = std::sqrt(std::sqrt(1.0 - x));
        const double one_minus_s = x / ((1.0 + s) * (1.0 + s * s));
        return quarters_ == 1 ? one_minus_s : one_minus_s * (1.0 + s + s * s);
      }
      default: return -std::expm1(m_ * std::log1p(-x));
    }
  }

 private:
  double m_;
  int quarters_ = 0;
};

// Power(Q / 4.0) and OneMinusPower(M / 4.0) with the exponent known at compile time: the same
// operations in the same order (so the same bits) without the run-time switch, for the
// specialised runs of the presets' exponents (time_base_generator.h, QuarterPowers).
template <int Q>
inline double QuarterPower(double x) {
  constexpr int quarters = Q < 0 ? -Q : Q;
  static_assert(quarters <= 16, "Power takes the square-root path up to |e| = 4 only");
  constexpr int whole = quarters / 4;
  constexpr int rest = quarters % 4;
  double r = 1.0;
  if constexpr (rest == 1) {
    r = std::sqrt(std::sqrt(x));
  } else if constexpr (rest == 2) {
    r = std::sqrt(x);
  } else if constexpr (rest == 3) {
    const double h = std::sqrt(x);
    r = h * std::sqrt(h);
  }
  for (int i = 0; i < whole; ++i) r *= x;
  if constexpr (Q < 0) {
    return 1.0 / r;
  } else {
    return r;
  }
}

template <int M>
inline double OneMinusQuarterPower(double x) {
  static_assert(M >= 1 && M <= 3, "OneMinusPower takes the square-root path for m = 1/4..3/4");
  if constexpr (M == 2) {
    return x / (1.0 + std::sqrt(1.0 - x));
  } else {
    const double s = std::sqrt(std::sqrt(1.0 - x));
    const double one_minus_s = x / ((1.0 + s) * (1.0 + s * s));
    if constexpr (M == 1) {
      return one_minus_s;
    } else {
      return one_minus_s * (1.0 + s + s * s);
    }
  }
}

}  // namespace rollout::core
