#pragma once
// sin and cos of the heading theta for the unicycle's right-hand sides, samples and step checks
// (eqs. 57-66 and the plant x' = v cos theta, y' = v sin theta), written out because glibc's
// sincos (~110 instructions, with a rounding-mode save and restore, more beyond |theta| > 0.855)
// was the largest item and the head of the dependent chain of every right-hand side.
//
// Method (fdlibm's, Sun Microsystems 1993, as in FreeBSD's msun):
// - reduction theta = n pi/2 + (y + yy), |y| <= ~pi/4, with pi/2 in three parts of 33 bits
//   (Cody-Waite; fn * part is exact for |n| < 2^20) and the second and third part only when the
//   leading bits cancel (e_rem_pio2.c's test on the exponent loss, > 16 and > 49 bits);
// - the kernels __kernel_sin / __kernel_cos (k_sin.c, k_cos.c): odd and even minimax polynomials
//   of degree 13 and 14 on [-pi/4, pi/4] with the tail yy carried to first order;
// - the quadrant n mod 4 picks and signs the kernels.
// |theta| < 2^-27 gives sin = theta, cos = 1 (the correctly rounded values); |theta| >= 1e5,
// infinities and NaN go to std::sin / std::cos, so every special case is the library's.
// Accuracy (tests/core/unicycle_law_test.cc, dense sweeps against std::sin / std::cos): within
// 1 ulp.
#include <bit>
#include <cmath>
#include <cstdint>

namespace rollout::core::unicycle {

namespace sincos_detail {
// k_sin.c: sin(x) ~ x + S1 x^3 + ... + S6 x^13 on [-pi/4, pi/4].
inline constexpr double kS1 = -1.66666666666666324348e-01;
inline constexpr double kS2 = 8.33333333332248946124e-03;
inline constexpr double kS3 = -1.98412698298579493134e-04;
inline constexpr double kS4 = 2.75573137070700676789e-06;
inline constexpr double kS5 = -2.50507602534068634195e-08;
inline constexpr double kS6 = 1.58969099521155010221e-10;
// k_cos.c: cos(x) ~ 1 - x^2/2 + C1 x^4 + ... + C6 x^14 on [-pi/4, pi/4].
inline constexpr double kC1 = 4.16666666666666019037e-02;
inline constexpr double kC2 = -1.38888888888741095749e-03;
inline constexpr double kC3 = 2.48015872894767294178e-05;
inline constexpr double kC4 = -2.75573143513906633035e-07;
inline constexpr double kC5 = 2.08757232129817482790e-09;
inline constexpr double kC6 = -1.13596475577881948265e-11;
// e_rem_pio2.c: 2/pi, and pi/2 = p1 + p2 + p3 + p3t (33-bit parts), p1t = pi/2 - p1 and
// p2t = pi/2 - p1 - p2 rounded.
inline constexpr double kInvPio2 = 0x1.45f306dc9c883p-1;
inline constexpr double kPio2_1 = 0x1.921fb544p+0;
inline constexpr double kPio2_1t = 0x1.0b4611a626331p-34;
inline constexpr double kPio2_2 = 0x1.0b4611a6p-34;
inline constexpr double kPio2_2t = 0x1.3198a2e037073p-69;
inline constexpr double kPio2_3 = 0x1.3198a2ep-69;
inline constexpr double kPio2_3t = 0x1.b839a252049c1p-104;
// Adding and subtracting 1.5 * 2^52 rounds a double of magnitude below 2^51 to an integer.
inline constexpr double kRoundShift = 0x1.8p52;

inline int Exponent(double x) { return static_cast<int>((std::bit_cast<uint64_t>(x) >> 52) & 0x7ff); }

// sin(x + y) for |x| <= ~pi/4, |y| <= ulp(x) / 2 (k_sin.c with iy = 1).
inline double KernelSin(double x, double y) {
  const double z = x * x, w = z * z;
  const double r = kS2 + z * (kS3 + z * kS4) + z * w * (kS5 + z * kS6);
  const double v = z * x;
  return x - ((z * (0.5 * y - v * r) - y) - v * kS1);
}

// sin(x) for |x| <= pi/4 (k_sin.c with iy = 0).
inline double KernelSin(double x) {
  const double z = x * x, w = z * z;
  const double r = kS2 + z * (kS3 + z * kS4) + z * w * (kS5 + z * kS6);
  const double v = z * x;
  return x + v * (kS1 + z * r);
}

// cos(x + y) for |x| <= ~pi/4, |y| <= ulp(x) / 2 (k_cos.c).
inline double KernelCos(double x, double y) {
  const double z = x * x, w = z * z;
  const double r = z * (kC1 + z * (kC2 + z * kC3)) + w * w * (kC4 + z * (kC5 + z * kC6));
  const double hz = 0.5 * z;
  const double one_minus = 1.0 - hz;
  return one_minus + (((1.0 - one_minus) - hz) + (z * r - x * y));
}

// theta = n pi/2 + y + yy for pi/4 < |theta| < 1e5 (e_rem_pio2.c's medium case); returns n.
inline long ReducePio2(double theta, double& y, double& yy) {
  const double fn = (theta * kInvPio2 + kRoundShift) - kRoundShift;
  const int j = Exponent(theta);
  double r = theta - fn * kPio2_1;  // exact: fn has at most 17 bits, kPio2_1 33
  double w = fn * kPio2_1t;
  y = r - w;
  if (j - Exponent(y) > 16) {  // more than 16 bits cancelled: the next 33 bits of pi/2
    double t = r;
    w = fn * kPio2_2;
    r = t - w;
    w = fn * kPio2_2t - ((t - r) - w);
    y = r - w;
    if (j - Exponent(y) > 49) {  // and again (|y| within 2^-49 |theta| of a multiple of pi/2)
      t = r;
      w = fn * kPio2_3;
      r = t - w;
      w = fn * kPio2_3t - ((t - r) - w);
      y = r - w;
    }
  }
  yy = (r - y) - w;
  return static_cast<long>(fn);
}
}  // namespace sincos_detail

// s = sin(theta), c = cos(theta), each within 1 ulp of std::sin / std::cos; always inlined (the
// TBG law's right-hand side, where the call showed: SinCos below leaves the choice to the
// compiler, which is better for Canudas de Wit's larger right-hand side).
[[gnu::always_inline]] inline void SinCosInline(double theta, double& s, double& c) {
  using namespace sincos_detail;
  const double a = std::abs(theta);
  if (a <= 0x1.921fb54442d18p-1) {  // |theta| <= pi/4: no reduction
    if (a < 0x1p-27) {
      s = theta;
      c = 1.0;
      return;
    }
    s = KernelSin(theta);
    c = KernelCos(theta, 0.0);
    return;
  }
  if (!(a < 1e5)) {  // large, infinite or NaN: the library's
    s = std::sin(theta);
    c = std::cos(theta);
    return;
  }
  double y = 0.0, yy = 0.0;
  const long n = ReducePio2(theta, y, yy);
  const double ks = KernelSin(y, yy), kc = KernelCos(y, yy);
  switch (n & 3) {
    case 0: s = ks; c = kc; break;
    case 1: s = kc; c = -ks; break;
    case 2: s = -ks; c = -kc; break;
    default: s = -kc; c = ks; break;
  }
}

// SinCosInline's operations (the same values), inlined where the compiler chooses.
inline void SinCos(double theta, double& s, double& c) { SinCosInline(theta, s, c); }

}  // namespace rollout::core::unicycle
