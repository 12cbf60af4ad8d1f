#pragma once
// atan2 for the chart angles (ball-plate.md section 2): two calls per control period (v and psi)
// made glibc's atan2 (~135 instructions on these arguments) the largest single item of a
// ball-plate run. This one reduces to atan(t) on |t| <= 0.66 and evaluates the Cephes library's
// rational approximation there (relative error below 2.4e-16); against std::atan2 it is within
// 2 ulp (tests/core/ball_plate_chart_test.cc sweeps every quadrant and scale).
#include <cmath>
#include <limits>

namespace rollout::core::ball_plate {

namespace chart_atan2 {

// atan(t) for |t| <= 0.66: t + t z P(z) / Q(z), z = t^2, P of degree 4 over a monic Q of degree 5.
inline double AtanSmall(double t) {
  const double z = t * t;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z -
                     7.500855792314704667340e1) * z - 1.228866684490136173410e2) * z -
                   6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z +
                     4.328810604912902668951e2) * z + 4.853903996359136964868e2) * z +
                   1.945506571482613964425e2;
  return t + t * (z * p / q);
}

// pi/4 and pi/2 in two parts (the low part is added last, so the sums keep their digits).
constexpr double kPio4Hi = 7.8539816339744827900e-01, kPio4Lo = 3.061616997868383018e-17;
constexpr double kPio2Hi = 1.5707963267948965580e+00, kPio2Lo = 6.123233995736766036e-17;

}  // namespace chart_atan2

// atan2(y, x) in [-pi, pi]. Zeros, infinities and NaN take std::atan2 (signed zeros, the
// +-pi of a negative zero x); every finite non-zero pair takes the reduction below.
inline double ChartAtan2(double y, double x) {
  using namespace chart_atan2;
  const double ax = std::abs(x), ay = std::abs(y);
  constexpr double kMax = std::numeric_limits<double>::max();
  if (!(ax > 0.0 && ay > 0.0 && ax <= kMax && ay <= kMax)) return std::atan2(y, x);
  // The first octant: a = atan(num / den) with num <= den, then reflected.
  const bool steep = ay > ax;
  const double num = steep ? ax : ay, den = steep ? ay : ax;
  double a;
  if (num <= 0.66 * den) {
    a = AtanSmall(num / den);
  } else {
    // atan(z) = pi/4 + atan((z - 1) / (z + 1)), here (num - den) / (num + den) in (-0.21, 0].
    a = kPio4Hi + (AtanSmall((num - den) / (num + den)) + kPio4Lo);
  }
  if (steep) a = (kPio2Hi - a) + kPio2Lo;               // atan(den / num) = pi/2 - a
  if (x < 0.0) a = (2.0 * kPio2Hi - a) + 2.0 * kPio2Lo;  // the left half-plane: pi - a
  return std::copysign(a, y);
}

}  // namespace rollout::core::ball_plate
