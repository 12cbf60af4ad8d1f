#pragma once
// atan2(y, x) for the core's angles: the polar task map's phi (tbg-arm-unicycle.md section 4.1),
// the unicycle's bearing psi (section 5.1) and the ball-plate chart angles (ball-plate.md
// section 2). Each takes one or two at every right-hand side, sample or control period, where
// glibc's atan2 (~135-205 instructions on these arguments, with a rounding-mode save and
// restore) was a leading item of the run.
//
// Method: reduce to the first octant, a = atan(num / den) with num = min(|x|, |y|) and
// den = max(|x|, |y|); for num / den <= 0.66 evaluate atan t = t + t z P(z) / Q(z), z = t^2, the
// Cephes library's rational approximation (P of degree 4 over a monic Q of degree 5, relative
// error below 2.4e-16 there), otherwise atan(t) = pi/4 + atan((num - den) / (num + den)) with
// the argument in (-0.21, 0]; then pi/2 - a above the diagonal and pi - a in the left
// half-plane, the constants in two parts with the low part added last. Why this reduction: it
// takes fewer instructions per call (~71 over a sweep of the circle) than fdlibm's s_atan.c
// (breakpoints 1/2 and 1, ~82) or a five-interval reduction to |u| < 7/16 with one division and
// a degree-10 polynomial (~89); the arm and unicycle presets take fewer instructions with it.
// Accuracy (tests/core/atan2_test.cc, dense sweeps against std::atan2): within 2 ulp.
// Special cases: zeros, infinities, NaN and magnitudes outside [1e-300, 1e300] (where num + den
// could overflow or the quotient lose its bits to subnormals) leave the main path by one test;
// there atan2(+-0, x) for finite x != 0 is answered at once (+-0 or +-pi, the library's values;
// the straight unicycle presets run on the x axis) and the rest take std::atan2, so every
// special case is the library's.
#include <cmath>

namespace rollout::core {

namespace atan2_detail {

// atan(t) for |t| <= 0.66: t + t z P(z) / Q(z), z = t^2.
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
inline constexpr double kPio4Hi = 7.8539816339744827900e-01, kPio4Lo = 3.061616997868383018e-17;
inline constexpr double kPio2Hi = 1.5707963267948965580e+00, kPio2Lo = 6.123233995736766036e-17;

}  // namespace atan2_detail

// atan2(y, x) in [-pi, pi], within 2 ulp of std::atan2.
inline double Atan2(double y, double x) {
  using namespace atan2_detail;
  const double ax = std::abs(x), ay = std::abs(y);
  // NaN fails every comparison.
  if (!(ax >= 1e-300 && ay >= 1e-300 && ax <= 1e300 && ay <= 1e300)) {
    // On the x axis: +-0 for x > 0, +-pi for x < 0, the library's values.
    if (y == 0.0 && x != 0.0 && std::isfinite(x)) {
      return x > 0.0 ? y : std::copysign(2.0 * kPio2Hi, y);
    }
    return std::atan2(y, x);
  }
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

}  // namespace rollout::core
