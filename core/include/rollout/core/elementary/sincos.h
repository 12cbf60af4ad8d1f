#pragma once
// sin x and cos x together for the core's angles: the arm's link angles (tbg-arm-unicycle.md
// section 4.1; n of them at every right-hand side, sample and check) and the unicycle's heading
// (eqs. 57-66 and the plant x' = v cos theta, y' = v sin theta). glibc's sincos (its general
// entry with a range test for every magnitude and a rounding-mode save and restore, ~110-125
// instructions a call) was about a quarter of an arm run and the head of the dependent chain of
// every unicycle right-hand side. The angles are moderate, so this version keeps only the
// medium-size argument path (fdlibm's):
//  * |x| <= pi/4 needs no reduction (k = 0 below, so r = x exactly: the same bits);
//  * otherwise r = x - k pi/2 (k = nearest integer to 2x/pi) in up to three Cody-Waite stages,
//    with pi/2 split as fdlibm's __ieee754_rem_pio2 does (33 + 33 + 33 bits and tails), the later
//    stages only when the first one cancels (more than 16, then 49 bits of exponent lost); r is
//    kept as a double-double (hi + lo), so it is accurate to far below an ulp for
//    |x| <= kSinCosReducedLimit;
//  * fdlibm's minimax kernels __kernel_sin and __kernel_cos on [-pi/4, pi/4] (coefficients of
//    k_sin.c and k_cos.c, error below 2^-58 relative), then the quadrant k mod 4.
// The result is within 1 ulp of the correctly rounded value (tests/core/sincos_test.cc checks it
// against std::sin and std::cos over dense sweeps); larger arguments, infinities and NaN take
// std::sin and std::cos, so those special cases are the library's. SinCosPair runs the same
// operations on two lanes of an SSE2 register and gives the same bits as two SinCos calls.
#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

namespace rollout::core {

inline constexpr double kSinCosReducedLimit = 1e5;  // |x| beyond it: std::sin, std::cos

namespace sincos_detail {

// pi/2 = pio2_1 + pio2_2 + pio2_3 + pio2_3t, each of the first three 33 bits long, so k pio2_i
// is exact for |k| < 2^20; pio2_it = pi/2 - (pio2_1 + ... + pio2_i).
inline constexpr double kInvPio2 = 6.36619772367581382433e-01;
inline constexpr double pio2_1 = 1.57079632673412561417e+00, pio2_1t = 6.07710050650619224932e-11;
inline constexpr double pio2_2 = 6.07710050630396597660e-11, pio2_2t = 2.02226624879595063154e-21;
inline constexpr double pio2_3 = 2.02226624871116645580e-21, pio2_3t = 8.47842766036889956997e-32;
// Round to nearest by the 1.5 * 2^52 shift (|x| 2/pi < 2^51; the default rounding mode).
inline constexpr double kShift = 6755399441055744.0;
// pi/4 rounded down (2x/pi rounds to k = 0 on |x| <= kPio4).
inline constexpr double kPio4 = 0x1.921fb54442d18p-1;

// Two doubles in one SSE2 register (every x86-64 has it; GCC's and Clang's vector extension):
// SinCosPair runs the same operations as SinCos on two arguments at once.
using Pair = double __attribute__((vector_size(16)));

// v in every lane of T (a constant vector in memory rather than a broadcast at each use).
template <class T>
constexpr T Splat(double v) {
  if constexpr (std::is_same_v<T, double>) {
    return v;
  } else {
    return T{v, v};
  }
}

// The biased exponent of x (bits 52..62).
inline int BiasedExponent(double x) {
  return static_cast<int>((std::bit_cast<std::uint64_t>(x) >> 52) & 0x7ff);
}

// sin(x + y) on |x + y| <= pi/4, |y| << ulp(x) (fdlibm __kernel_sin). T: double or Pair, the
// same operations on each lane.
template <class T>
[[gnu::always_inline]] inline T KernelSin(T x, T y) {
  constexpr T S1 = Splat<T>(-1.66666666666666324348e-01), S2 = Splat<T>(8.33333333332248946124e-03),
              S3 = Splat<T>(-1.98412698298579493134e-04), S4 = Splat<T>(2.75573137070700676789e-06),
              S5 = Splat<T>(-2.50507602534068634195e-08), S6 = Splat<T>(1.58969099521155010221e-10);
  constexpr T half = Splat<T>(0.5);
  const T z = x * x;
  const T w = z * z;
  const T r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  const T v = z * x;
  return x - ((z * (half * y - v * r) - y) - v * S1);
}

// cos(x + y) on |x + y| <= pi/4, |y| << ulp(x) (fdlibm __kernel_cos).
template <class T>
[[gnu::always_inline]] inline T KernelCos(T x, T y) {
  constexpr T C1 = Splat<T>(4.16666666666666019037e-02), C2 = Splat<T>(-1.38888888888741095749e-03),
              C3 = Splat<T>(2.48015872894767294178e-05), C4 = Splat<T>(-2.75573143513906633035e-07),
              C5 = Splat<T>(2.08757232129817482790e-09), C6 = Splat<T>(-1.13596475577881948265e-11);
  constexpr T half = Splat<T>(0.5), one = Splat<T>(1.0);
  const T z = x * x;
  const T w = z * z;
  const T r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const T hz = half * z;
  const T one_minus_hz = one - hz;
  return one_minus_hz + (((one - one_minus_hz) - hz) + (z * r - x * y));
}

// sin x and cos x from sin r and cos r, x = r + k pi/2 (quadrant = k mod 4).
inline void FromQuadrant(double k, double sr, double cr, double& s, double& c) {
  switch (static_cast<int>(static_cast<std::int64_t>(k) & 3)) {
    case 0: s = sr; c = cr; break;
    case 1: s = cr; c = -sr; break;
    case 2: s = -sr; c = -cr; break;
    default: s = -cr; c = sr; break;
  }
}

}  // namespace sincos_detail

// s = sin x, c = cos x, always inlined (the unicycle TBG law's right-hand side, where the call
// showed; SinCos below leaves the choice to the compiler).
[[gnu::always_inline]] inline void SinCosInline(double x, double& s, double& c) {
  using namespace sincos_detail;
  const double a = std::abs(x);
  if (a <= kPio4) {  // k = 0: r = x, no reduction (the same operations as below with k = 0)
    if (a < 0x1p-27) {  // the kernels round to x and 1 here (x^3 / 6 < ulp(x) / 2)
      s = x;
      c = 1.0;
      return;
    }
    s = KernelSin(x, 0.0);
    c = KernelCos(x, 0.0);
    return;
  }
  if (!(a <= kSinCosReducedLimit)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  const double k = (x * kInvPio2 + kShift) - kShift;
  double r = x - k * pio2_1;
  double w = k * pio2_1t;
  double hi = r - w;
  const int ex = BiasedExponent(x);
  if (ex - BiasedExponent(hi) > 16) {  // cancellation: the next 33 bits of pi/2
    double t = r;
    w = k * pio2_2;
    r = t - w;
    w = k * pio2_2t - ((t - r) - w);
    hi = r - w;
    if (ex - BiasedExponent(hi) > 49) {  // and the last ones
      t = r;
      w = k * pio2_3;
      r = t - w;
      w = k * pio2_3t - ((t - r) - w);
      hi = r - w;
    }
  }
  const double lo = (r - hi) - w;
  FromQuadrant(k, KernelSin(hi, lo), KernelCos(hi, lo), s, c);
}

// SinCosInline's operations (the same values), inlined where the compiler chooses.
inline void SinCos(double x, double& s, double& c) { SinCosInline(x, s, c); }

// SinCos of x[0] and x[1] at once, the same bits as two SinCos calls: the same operations on
// each lane of a Pair. Either argument outside the first reduction stage (a cancellation or a
// large or non-finite argument) takes SinCos for both.
inline void SinCosPair(const double* x, double* s, double* c) {
  using namespace sincos_detail;
  constexpr Pair inv_pio2 = Splat<Pair>(kInvPio2), shift = Splat<Pair>(kShift);
  constexpr Pair p1 = Splat<Pair>(pio2_1), p1t = Splat<Pair>(pio2_1t);
  const Pair xv = {x[0], x[1]};
  const Pair k = (xv * inv_pio2 + shift) - shift;
  const Pair r = xv - k * p1;
  const Pair w = k * p1t;
  const Pair hi = r - w;
  if (!(std::abs(x[0]) <= kSinCosReducedLimit && std::abs(x[1]) <= kSinCosReducedLimit) ||
      BiasedExponent(x[0]) - BiasedExponent(hi[0]) > 16 ||
      BiasedExponent(x[1]) - BiasedExponent(hi[1]) > 16) {
    SinCos(x[0], s[0], c[0]);
    SinCos(x[1], s[1], c[1]);
    return;
  }
  const Pair lo = (r - hi) - w;
  const Pair sr = KernelSin(hi, lo), cr = KernelCos(hi, lo);
  FromQuadrant(k[0], sr[0], cr[0], s[0], c[0]);
  FromQuadrant(k[1], sr[1], cr[1], s[1], c[1]);
}

// s_i = sin x_i, c_i = cos x_i for i < n, two at a time.
inline void SinCosArray(const double* x, int n, double* s, double* c) {
  int i = 0;
  for (; i + 1 < n; i += 2) SinCosPair(x + i, s + i, c + i);
  if (i < n) SinCos(x[i], s[i], c[i]);
}

}  // namespace rollout::core
