// The core's LogPositiveNormal (core/include/rollout/core/elementary/log.h) against the x87
// extended-precision logl (64-bit mantissa, so its rounding error is far below a double's ulp):
// the error in ulp of the result over the polar method's whole domain (s in [2^-104, 1)), around
// the reduction's switch at sqrt(2) and at 1, on every power of two and over the normal range.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "rollout/core/elementary/log.h"

using rollout::core::LogPositiveNormal;

namespace {

// |LogPositiveNormal(x) - ln x| in units of the last place of the result, with ln x from logl.
struct LogWorst {
  double ulp = 0.0;
  long points = 0, exact = 0;
  void Check(double x) {
    const double value = LogPositiveNormal(x);
    const long double reference = logl(static_cast<long double>(x));
    const double rounded = static_cast<double>(reference);
    exact += value == rounded;
    ++points;
    if (rounded == 0.0) {
      CHECK(value == 0.0);
      return;
    }
    const long double unit = std::nextafter(std::abs(rounded), INFINITY) - std::abs(rounded);
    ulp = std::max(ulp, static_cast<double>(std::abs(value - reference) / unit));
  }
};

}  // namespace

TEST_CASE("LogPositiveNormal is within 1 ulp of ln x on the polar method's domain") {
  LogWorst worst;
  // The polar method's s = a^2 + b^2 for a, b from 53-bit uniforms: uniform in (0, 1) below 1,
  // and points spread over every binade down to 2^-104.
  std::mt19937_64 gen(11);
  for (int i = 0; i < 2'000'000; ++i) {
    const double u = static_cast<double>(gen() >> 11) * 0x1.0p-53;
    if (u > 0.0) worst.Check(u);
    worst.Check(std::ldexp(0.5 + 0.5 * u, -static_cast<int>(gen() % 104)));
  }
  // Dense around m = sqrt(2)/2 and sqrt(2), where the reduction halves m, and around 1, where
  // ln x -> 0 and the result's ulp shrinks.
  for (const double centre : {std::sqrt(0.5), std::sqrt(2.0), 1.0, 0.5, 0.25}) {
    double x = centre;
    for (int i = 0; i < 20'000; ++i) x = std::nextafter(x, 0.0);
    for (int i = 0; i < 40'000; ++i, x = std::nextafter(x, 2.0)) worst.Check(x);
    for (int i = 1; i <= 200'000; ++i) worst.Check(centre * (1.0 + 1e-6 * (i - 100'000)));
  }
  INFO("points " << worst.points << ", equal to the rounded reference " << worst.exact
                 << ", worst " << worst.ulp << " ulp");
  CHECK(worst.ulp < 1.0);
  CHECK(worst.exact > worst.points * 9 / 10);
}

TEST_CASE("LogPositiveNormal is within 1 ulp of ln x on every binade and power of two") {
  LogWorst worst;
  for (int e = -1022; e <= 1023; ++e) {
    worst.Check(std::ldexp(1.0, e));
    for (int i = 1; i < 64; ++i) worst.Check(std::ldexp(1.0 + i / 64.0, e));
  }
  INFO("points " << worst.points << ", worst " << worst.ulp << " ulp");
  CHECK(worst.ulp < 1.0);
  // ln 1 is exactly 0 and ln 2 the library's correctly rounded value.
  CHECK(LogPositiveNormal(1.0) == 0.0);
  CHECK(LogPositiveNormal(2.0) == std::log(2.0));
  CHECK(LogPositiveNormal(0.5) == -std::log(2.0));
}
