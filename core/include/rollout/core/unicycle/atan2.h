#pragma once
// atan2(y, x) for the laws' right-hand sides (the bearing psi = atan2(y, x) of section 5.1), written
// out because glibc's atan2 (~200 instructions off the axes, with a rounding-mode save and
// restore) was the largest item of a right-hand side once the TBG clock became cheap.
//
// Method: with a = |y|, b = |x|, the angle atan(a / b) in [0, pi/2] is c_i + atan(u_i) with
//   a/b < 7/16:            u = a / b,                        c = 0
//   a/b < 11/16:           u = (2a - b) / (2b + a),          c = atan(1/2)
//   a/b < 19/16:           u = (a - b) / (a + b),            c = pi/4
//   a/b < 39/16:           u = (2a - 3b) / (2b + 3a),        c = atan(3/2)
//   otherwise:             u = -b / a,                       c = pi/2
// (tan(c + atan u) = a/b in each case), so |u| < 7/16 and one division; then
// atan(u) = u - u z G(z), z = u^2, G a degree-10 polynomial (Chebyshev interpolation of
// (1 - atan(u)/u) / z on [0, (7/16)^2] at 40 digits, mpmath; its error is below 2e-18 there) and
// c in two parts (hi + lo) so that c + atan(u) keeps the low bits. The quadrant follows from the
// signs (pi - angle for x < 0, the sign of y). y = +-0 gives the library's +-0 or +-pi at once;
// x = 0, infinities, NaN and magnitudes beyond [1e-300, 1e300] go to std::atan2, so every special
// case is the library's.
// Accuracy (tests/core/unicycle_law_test.cc, a dense sweep of angles and radii against
// std::atan2): within 2 ulp.
#include <cmath>

namespace rollout::core::unicycle {

namespace atan2_detail {
// G(z) = c0 + c1 z + ... + c10 z^10, evaluated as E(z^2) + z O(z^2) (two short chains).
inline constexpr double kG[11] = {
    0.33333333333333326,   -0.1999999999998777,  0.1428571428314864,   -0.11111110900560475,
    0.09090900195560148,   -0.07692087348767168, 0.06663239299107136,  -0.05847724720645106,
    0.05033942776485848,   -0.03782521866106712, 0.017547235157290005};
// atan(1/2), pi/4, atan(3/2), pi/2 as hi + lo.
inline constexpr double kHi[4] = {0.4636476090008061, 0.7853981633974483, 0.982793723247329,
                                  1.5707963267948966};
inline constexpr double kLo[4] = {2.2698777452961687e-17, 3.061616997868383e-17,
                                  1.3903311031230998e-17, 6.123233995736766e-17};
inline constexpr double kPiHi = 3.141592653589793;
inline constexpr double kPiLo = 1.2246467991473532e-16;

// u z G(z) for |u| < 7/16.
inline double Tail(double u) {
  const double z = u * u, w = z * z;
  const double even = kG[0] + w * (kG[2] + w * (kG[4] + w * (kG[6] + w * (kG[8] + w * kG[10]))));
  const double odd = kG[1] + w * (kG[3] + w * (kG[5] + w * (kG[7] + w * kG[9])));
  return u * (z * (even + z * odd));
}
}  // namespace atan2_detail

inline double Atan2(double y, double x) {
  namespace d = atan2_detail;
  // On the x axis (the straight presets run on it): atan2(+-0, x) is +-0 for x > 0 and +-pi
  // for x < 0, as the library gives them.
  if (y == 0.0 && x != 0.0 && std::isfinite(x)) return x > 0.0 ? y : std::copysign(d::kPiHi, y);
  const double a = std::abs(y), b = std::abs(x);
  // Also far from 1 in magnitude (no product or sum below can overflow or lose its low bits to
  // subnormals); NaN fails every comparison.
  if (!(a >= 1e-300 && a <= 1e300 && b >= 1e-300 && b <= 1e300)) return std::atan2(y, x);
  double angle = 0.0;  // atan(a / b) in [0, pi/2]
  if (16.0 * a < 7.0 * b) {
    const double u = a / b;
    angle = u - d::Tail(u);
  } else {
    int i = 0;
    double u = 0.0;
    if (16.0 * a < 11.0 * b) {
      u = (2.0 * a - b) / (2.0 * b + a);
    } else if (16.0 * a < 19.0 * b) {
      i = 1;
      u = (a - b) / (a + b);
    } else if (16.0 * a < 39.0 * b) {
      i = 2;
      u = (2.0 * a - 3.0 * b) / (2.0 * b + 3.0 * a);
    } else {
      i = 3;
      u = -b / a;
    }
    angle = d::kHi[i] - ((d::Tail(u) - d::kLo[i]) - u);
  }
  if (x < 0.0) angle = d::kPiHi - (angle - d::kPiLo);
  return y < 0.0 ? -angle : angle;
}

}  // namespace rollout::core::unicycle
