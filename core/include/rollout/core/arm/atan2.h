#pragma once
// atan2(y, x) for the polar task map (tbg-arm-unicycle.md section 4.1), which takes one at every
// right-hand side, sample and step of a polar run (libm's atan2 and its wrapper: ~140
// instructions, ~5 % of arm4.polar_circle).
//
// The method is fdlibm's (e_atan2.c, s_atan.c): t = |y| / |x| or |x| / |y| (whichever is <= 1,
// so no infinite quotient), atan t by fdlibm's argument reduction to |t'| <= 7/16 about the
// breakpoints 1/2, 1 (atan of each as a double-double) and its degree-22 odd minimax polynomial,
// then the octant and quadrant from the signs with pi/2 and pi as double-doubles. The error is
// within 2 ulp of the correctly rounded value (tests/core/arm_atan2_test.cc measures it against
// std::atan2 over dense sweeps). Zeros, infinities, NaN and quotients outside [2^-60, 1] take
// std::atan2.
#include <cmath>

namespace rollout::core::arm {

namespace atan2_detail {

// atan t for 0 <= t <= 1 (fdlibm's s_atan.c on that range).
inline double AtanUnit(double t) {
  constexpr double aT0 = 3.33333333333329318027e-01, aT1 = -1.99999999998764832476e-01,
                   aT2 = 1.42857142725034663711e-01, aT3 = -1.11111104054623557880e-01,
                   aT4 = 9.09088713343650656196e-02, aT5 = -7.69187620504482999495e-02,
                   aT6 = 6.66107313738753120669e-02, aT7 = -5.83357013379057348645e-02,
                   aT8 = 4.97687799461593236017e-02, aT9 = -3.65315727442169155270e-02,
                   aT10 = 1.62858201153657823623e-02;
  double hi = 0.0, lo = 0.0, u = t;
  bool reduced = true;
  if (t < 0.4375) {
    reduced = false;
  } else if (t < 0.6875) {  // about 1/2: u = (2t - 1) / (2 + t)
    hi = 4.63647609000806093515e-01;
    lo = 2.26987774529616870924e-17;
    u = (2.0 * t - 1.0) / (2.0 + t);
  } else {  // about 1: u = (t - 1) / (t + 1)
    hi = 7.85398163397448278999e-01;
    lo = 3.06161699786838301793e-17;
    u = (t - 1.0) / (t + 1.0);
  }
  const double z = u * u;
  const double w = z * z;
  const double s1 = z * (aT0 + w * (aT2 + w * (aT4 + w * (aT6 + w * (aT8 + w * aT10)))));
  const double s2 = w * (aT1 + w * (aT3 + w * (aT5 + w * (aT7 + w * aT9))));
  if (!reduced) return u - u * (s1 + s2);
  return hi - ((u * (s1 + s2) - lo) - u);
}

}  // namespace atan2_detail

inline double Atan2(double y, double x) {
  using namespace atan2_detail;
  constexpr double pi_o_2 = 1.5707963267948965580e+00, pi = 3.1415926535897931160e+00,
                   pi_lo = 1.2246467991473531772e-16;  // pi = pi + pi_lo, pi/2 = pi_o_2 + pi_lo/2
  const double ax = std::abs(x), ay = std::abs(y);
  const bool steep = ay > ax;  // the octant above the diagonal: atan = pi/2 - atan(|x| / |y|)
  const double num = steep ? ax : ay, den = steep ? ay : ax;
  // A finite, nonzero, moderate quotient (NaN fails the tests): the library elsewhere.
  if (!(den > 0.0 && den <= 1e300 && num >= 1e-18 * den)) return std::atan2(y, x);
  const double t = num / den;  // in [1e-18, 1]
  const double a = AtanUnit(t);
  // |atan2| in [0, pi]: atan t, pi/2 - atan t, pi - atan t or pi/2 + atan t by the octant.
  double z;
  if (x >= 0.0) {
    z = steep ? pi_o_2 - (a - 0.5 * pi_lo) : a;
  } else {
    z = steep ? pi_o_2 + (a + 0.5 * pi_lo) : pi - (a - pi_lo);
  }
  return y < 0.0 ? -z : z;
}

}  // namespace rollout::core::arm
