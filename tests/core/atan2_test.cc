// The core's Atan2 (core/include/rollout/core/elementary/atan2.h) against std::atan2: the largest
// error in ulp over dense sweeps (circles of every direction from tiny to huge radii, a grid
// through the axes and diagonals, random points and near-axis ratios, the ends of the reduction's
// intervals), and the library's bits on the arguments it hands over or answers at once (zeros,
// infinities, NaN, extreme magnitudes).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

#include "rollout/core/elementary/atan2.h"

using rollout::core::Atan2;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The number of doubles from value to reference (0 for equal values), through the ordered
// integer images of the two doubles: the strictest ulp count.
double Atan2UlpDistance(double value, double reference) {
  auto ordered = [](double d) {
    std::int64_t i;
    std::memcpy(&i, &d, sizeof i);
    return i < 0 ? std::numeric_limits<std::int64_t>::min() - i : i;
  };
  return std::abs(static_cast<double>(ordered(value) - ordered(reference)));
}

struct Atan2Worst {
  double ulp = 0.0;
  long points = 0, exact = 0;
  void Check(double y, double x) {
    const double d = Atan2UlpDistance(Atan2(y, x), std::atan2(y, x));
    ulp = std::max(ulp, d);
    exact += d == 0.0;
    ++points;
  }
};

}  // namespace

TEST_CASE("Atan2 is within 2 ulp of std::atan2 on circles of every radius") {
  Atan2Worst worst;
  // Every direction on circles from below the library's hand-over (1e-300) to 1e200: the polar
  // task's v = p_ee - P, the unicycle's bearing, the chart's angles.
  for (const double radius :
       {1e-300, 1e-8, 1e-5, 1e-3, 0.2, 0.37, 1.0, 7.0, 12.5, 1e3, 1e8, 1e200}) {
    const long n = 200'000;
    for (long i = 0; i <= n; ++i) {
      const double th = -3.2 + 6.4 * static_cast<double>(i) / n;
      worst.Check(radius * std::sin(th), radius * std::cos(th));
    }
  }
  INFO("points " << worst.points << ", exact " << worst.exact << ", worst " << worst.ulp << " ulp");
  CHECK(worst.ulp <= 2.0);
  CHECK(worst.exact > worst.points / 2);
}

TEST_CASE("Atan2 is within 2 ulp of std::atan2 on a grid, random points and interval ends") {
  Atan2Worst worst;
  // A grid through both axes and the diagonals.
  for (int i = -500; i <= 500; ++i) {
    for (int j = -500; j <= 500; ++j) worst.Check(0.0137 * i, 0.0091 * j);
  }
  // Random points of the square and the near-axis ratios (|y / x| down to 1e-12 and up to 1e12).
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 400'000; ++i) {
    const double x = unit(gen), y = unit(gen);
    worst.Check(y, x);
    worst.Check(1e-12 * y, x);
    worst.Check(y, 1e-12 * x);
  }
  // Either side of the ratios where reductions switch (7/16, 0.66, 11/16, 1, 19/16, 39/16, 1/0.66),
  // in all four quadrants.
  for (const double t : {7.0 / 16, 0.66, 11.0 / 16, 1.0, 19.0 / 16, 39.0 / 16, 1.0 / 0.66}) {
    for (const double f : {1.0 - 1e-15, 1.0, 1.0 + 1e-15, 1.0 - 1e-6, 1.0 + 1e-6}) {
      for (const double sx : {1.0, -1.0}) {
        for (const double sy : {1.0, -1.0}) worst.Check(sy * t * f * 3.0, sx * 3.0);
      }
    }
  }
  INFO("points " << worst.points << ", worst " << worst.ulp << " ulp");
  CHECK(worst.ulp <= 2.0);
}

TEST_CASE("Atan2 gives the library's bits on zeros, infinities, NaN and extreme magnitudes") {
  for (const double y : {0.0, -0.0, 1.0, -1.0, kInf, -kInf, 1e-310, 1e-300, 1e301, 1e305}) {
    for (const double x : {0.0, -0.0, 1.0, -1.0, kInf, -kInf, 1e-310, 1e-30, 1e301, -1e305}) {
      INFO("y = " << y << ", x = " << x);
      const double a = Atan2(y, x), r = std::atan2(y, x);
      CHECK(a == r);
      CHECK(std::signbit(a) == std::signbit(r));
    }
  }
  CHECK(std::isnan(Atan2(std::numeric_limits<double>::quiet_NaN(), 1.0)));
  CHECK(std::isnan(Atan2(1.0, std::numeric_limits<double>::quiet_NaN())));
  CHECK(std::isnan(Atan2(0.0, std::numeric_limits<double>::quiet_NaN())));
  // The octants' ends: the diagonals.
  CHECK(Atan2(1.0, 1.0) == std::atan2(1.0, 1.0));
  CHECK(Atan2(-1.0, -1.0) == std::atan2(-1.0, -1.0));
}
