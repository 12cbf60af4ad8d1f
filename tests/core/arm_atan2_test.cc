// The polar task map's Atan2 (core/include/rollout/core/arm/atan2.h) against std::atan2: the
// largest error in ulp over dense sweeps of angles and of a grid, and the library's results on
// the arguments it hands over (zeros, infinities, NaN, extreme quotients).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "rollout/core/arm/atan2.h"

using rollout::core::arm::Atan2;

namespace {

// |value - reference| in units of the reference's last place (the spacing above |reference|).
double Atan2UlpError(double value, double reference) {
  if (value == reference) return 0.0;
  const double a = std::abs(reference);
  const double ulp = std::nextafter(a, std::numeric_limits<double>::infinity()) - a;
  return std::abs(value - reference) / ulp;
}

}  // namespace

TEST_CASE("Atan2 is within 2 ulp of std::atan2 on circles and on a grid") {
  double worst = 0.0;
  long points = 0;
  // Every direction on circles from 1e-3 m to 1e3 m (the polar task's v = p_ee - P).
  for (const double radius : {1e-3, 0.2, 1.0, 1e3}) {
    const long n = 500'000;
    for (long i = 0; i <= n; ++i) {
      const double th = -3.2 + 6.4 * static_cast<double>(i) / n;
      const double y = radius * std::sin(th), x = radius * std::cos(th);
      worst = std::max(worst, Atan2UlpError(Atan2(y, x), std::atan2(y, x)));
      ++points;
    }
  }
  // A grid through both axes and the diagonals.
  for (int i = -500; i <= 500; ++i) {
    for (int j = -500; j <= 500; ++j) {
      const double y = 0.0137 * i, x = 0.0091 * j;
      worst = std::max(worst, Atan2UlpError(Atan2(y, x), std::atan2(y, x)));
      ++points;
    }
  }
  INFO("points " << points << ", worst " << worst << " ulp");
  CHECK(worst <= 2.0);
}

TEST_CASE("Atan2 hands zeros, infinities, NaN and extreme quotients to the library") {
  const double inf = std::numeric_limits<double>::infinity();
  const double cases[][2] = {{0.0, 1.0},  {-0.0, 1.0}, {0.0, -1.0}, {-0.0, -1.0}, {0.0, 0.0},
                             {-0.0, -0.0}, {1.0, 0.0}, {-1.0, -0.0}, {inf, 1.0},  {1.0, -inf},
                             {inf, -inf}, {1e-300, 1.0}, {1.0, 1e-30}, {1e301, 1e301}};
  for (const auto& c : cases) {
    INFO("y = " << c[0] << ", x = " << c[1]);
    const double a = Atan2(c[0], c[1]), r = std::atan2(c[0], c[1]);
    CHECK(a == r);
    CHECK(std::signbit(a) == std::signbit(r));
  }
  CHECK(std::isnan(Atan2(std::numeric_limits<double>::quiet_NaN(), 1.0)));
  CHECK(std::isnan(Atan2(1.0, std::numeric_limits<double>::quiet_NaN())));
  // The octants' ends: the diagonal and the axes to within an ulp.
  CHECK(Atan2(1.0, 1.0) == std::atan2(1.0, 1.0));
  CHECK(Atan2(-1.0, -1.0) == std::atan2(-1.0, -1.0));
}
