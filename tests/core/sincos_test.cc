// The core's SinCos (core/include/rollout/core/elementary/sincos.h) against std::sin and std::cos:
// the largest error in ulp over dense sweeps, next to the multiples of pi/2 (where the reduction
// cancels), random angles up to the reduced range's limit, tiny angles, beyond the reduced range
// and at infinities and NaN (then the library's bits); SinCosPair / SinCosArray against SinCos
// bit for bit.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>

#include "rollout/core/elementary/sincos.h"

using rollout::core::kSinCosReducedLimit;
using rollout::core::SinCos;

namespace {

// |value - reference| in units of the reference's last place (the spacing above |reference|).
double SinCosUlpError(double value, double reference) {
  if (value == reference) return 0.0;
  const double a = std::abs(reference);
  const double ulp = std::nextafter(a, std::numeric_limits<double>::infinity()) - a;
  return std::abs(value - reference) / ulp;
}

// Distance in units in the last place of the larger magnitude (0 for equal values).
double LargerUlpDistance(double a, double b) {
  if (a == b) return 0.0;
  const double m = std::max(std::abs(a), std::abs(b));
  return std::abs(a - b) / (std::nextafter(m, INFINITY) - m);
}

struct SinCosWorst {
  double sin_ulp = 0.0, cos_ulp = 0.0;
  long points = 0;
  void Check(double x) {
    double s = 0.0, c = 0.0;
    SinCos(x, s, c);
    sin_ulp = std::max(sin_ulp, SinCosUlpError(s, std::sin(x)));
    cos_ulp = std::max(cos_ulp, SinCosUlpError(c, std::cos(x)));
    ++points;
  }
};

}  // namespace

TEST_CASE("SinCos is within 1 ulp of std::sin and std::cos over dense sweeps") {
  SinCosWorst worst;
  // The link angles' range and far beyond it, a million points each.
  for (const double range : {4.0, 40.0, kSinCosReducedLimit}) {
    const long n = 1'000'000;
    for (long i = 0; i <= n; ++i) worst.Check(-range + 2.0 * range * static_cast<double>(i) / n);
  }
  // Tiny arguments and subnormals.
  for (double x = 1e-300; x < 1e-3; x *= 1.37) {
    worst.Check(x);
    worst.Check(-x);
  }
  worst.Check(0.0);
  worst.Check(-0.0);
  INFO("points " << worst.points);
  CHECK(worst.sin_ulp <= 1.0);
  CHECK(worst.cos_ulp <= 1.0);
}

TEST_CASE("SinCos stays within 1 ulp next to the multiples of pi/2") {
  // k pi/2 rounded and its 64 neighbours on each side: sin or cos is tiny there, so the
  // reduction's cancellation shows in the relative error.
  SinCosWorst worst;
  for (int k = -10000; k <= 10000; ++k) {
    const double center = k * 1.5707963267948966;
    double up = center, down = center;
    for (int j = 0; j < 64; ++j) {
      worst.Check(up);
      worst.Check(down);
      up = std::nextafter(up, std::numeric_limits<double>::infinity());
      down = std::nextafter(down, -std::numeric_limits<double>::infinity());
    }
  }
  CHECK(worst.sin_ulp <= 1.0);
  CHECK(worst.cos_ulp <= 1.0);
}

TEST_CASE("SinCos takes the library beyond the reduced range and at non-finite arguments") {
  for (const double x : {1.0000001e5, -3e5, 1e22, -1e300}) {
    double s = 0.0, c = 0.0;
    SinCos(x, s, c);
    CHECK(s == std::sin(x));
    CHECK(c == std::cos(x));
  }
  for (const double x : {std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::quiet_NaN()}) {
    double s = 0.0, c = 0.0;
    SinCos(x, s, c);
    CHECK(std::isnan(s));
    CHECK(std::isnan(c));
  }
  // The quadrants' signs: sin and cos of 0, pi/2, pi, 3 pi/2 to the nearest double.
  double s = 0.0, c = 0.0;
  SinCos(1.5707963267948966, s, c);
  CHECK(s == 1.0);
  CHECK(std::abs(c) < 1e-16);
  SinCos(3.141592653589793, s, c);
  CHECK(c == -1.0);
  CHECK(s > 0.0);
  CHECK(s < 1.3e-16);
  SinCos(-1.5707963267948966, s, c);
  CHECK(s == -1.0);
}

TEST_CASE("SinCosArray gives the bits of SinCos on every element") {
  // Pairs in one register and the odd one alone; pairs with a lane that needs the later
  // reduction stages or the library take SinCos for both lanes.
  long mismatches = 0, points = 0;
  const double specials[] = {1.5707963267948966, 3.141592653589793, 2e5, -1e-300};
  for (long i = 0; i < 200'000; ++i) {
    double x[5] = {-20.0 + 2e-4 * static_cast<double>(i), 7.3 - 1.1e-4 * static_cast<double>(i),
                   0.01 * static_cast<double>(i % 977), specials[i % 4],
                   -3.0 + 3e-5 * static_cast<double>(i)};
    x[2] = (i % 2 == 0) ? x[2] : 0.785 * std::sin(1e-3 * static_cast<double>(i));
    double s[5], c[5];
    rollout::core::SinCosArray(x, 5, s, c);
    for (int j = 0; j < 5; ++j) {
      double sj = 0.0, cj = 0.0;
      SinCos(x[j], sj, cj);
      mismatches += std::memcmp(&sj, &s[j], sizeof(double)) != 0 ||
                    std::memcmp(&cj, &c[j], sizeof(double)) != 0;
      ++points;
    }
  }
  INFO("points " << points);
  CHECK(mismatches == 0);
}

// Against std::sin / std::cos, ulp of the larger magnitude: a dense
// sweep of |theta| < 100, random angles up to the reduction's limit 1e5, the 30 doubles either
// side of every multiple of pi/2 up to 4 10^4 pi (where the reduction's second and third parts
// act), tiny angles, and the special cases it hands to the library (then the library's bits).
TEST_CASE("SinCos is within 1 ulp on headings, random angles and next to k pi/2") {
  double worst_s = 0.0, worst_c = 0.0;
  auto check = [&](double t) {
    double s = 0.0, c = 0.0;
    SinCos(t, s, c);
    worst_s = std::max(worst_s, LargerUlpDistance(s, std::sin(t)));
    worst_c = std::max(worst_c, LargerUlpDistance(c, std::cos(t)));
  };
  for (int i = -1'000'000; i <= 1'000'000; ++i) check(1e-4 * i + 0.3e-4);
  uint64_t state = 88172645463325252ULL;  // xorshift64: a fixed set of angles in (-1e5, 1e5)
  for (int i = 0; i < 300'000; ++i) {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    check(2e5 * (static_cast<double>(state >> 11) * 0x1p-53 - 0.5));
  }
  for (int k = -80'000; k <= 80'000; k += 7) {
    const double b = k * (std::numbers::pi / 2);
    double up = b, down = b;
    for (int j = 0; j < 30; ++j) {
      check(up);
      check(down);
      up = std::nextafter(up, INFINITY);
      down = std::nextafter(down, -INFINITY);
    }
  }
  for (double t = 1e-300; t < 2.0; t *= 1.001) {
    check(t);
    check(-t);
  }
  CHECK(worst_s <= 1.0);
  CHECK(worst_c <= 1.0);
  // Special cases: the library's bits (signed zeros, subnormals, the limit 1e5, huge, infinite).
  for (double t :
       {0.0, -0.0, 5e-324, -1e-310, 0x1p-27, 1e5, -1e5, 1e300, -1e300, double{INFINITY}}) {
    INFO("theta = " << t);
    double s = 0.0, c = 0.0;
    SinCos(t, s, c);
    CHECK(std::signbit(s) == std::signbit(std::sin(t)));
    CHECK((s == std::sin(t) || std::isnan(s)));
    CHECK((c == std::cos(t) || std::isnan(c)));
  }
  double s = 0.0, c = 0.0;
  SinCos(NAN, s, c);
  CHECK(std::isnan(s));
  CHECK(std::isnan(c));
  SinCos(-INFINITY, s, c);
  CHECK(std::isnan(s));
  CHECK(std::isnan(c));
}
