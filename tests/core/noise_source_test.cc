// NoiseSource draws a whole twist of polar-method attempts ahead (measurement.h), from its own
// MersenneTwister64 and with the core's own logarithm. The engine must give std::mt19937_64's
// outputs, and the values those of the plain attempt-by-attempt polar method on the standard
// engine with that logarithm, bit for bit, whatever the sigmas of the calls: a stored seed
// reproduces its run. With the C library's log instead, the values may differ by its rounding
// only.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "rollout/core/elementary/log.h"
#include "rollout/core/measurement.h"

namespace {

// The polar method one attempt at a time, as the sampler was written before it drew ahead, with
// the logarithm `Log`.
double CoreLog(double x) { return rollout::core::LogPositiveNormal(x); }
double LibraryLog(double x) { return std::log(x); }

class PolarOneAtATime {
 public:
  explicit PolarOneAtATime(std::uint64_t seed, double (*log)(double) = CoreLog)
      : engine_(seed), log_(log) {}
  double Gaussian(double sigma) {
    if (sigma == 0.0) return 0.0;
    if (has_spare_) {
      has_spare_ = false;
      return sigma * spare_;
    }
    double a, b, s;
    do {
      a = Uniform();
      b = Uniform();
      s = a * a + b * b;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * log_(s) / s);
    spare_ = b * m;
    has_spare_ = true;
    return sigma * a * m;
  }

 private:
  double Uniform() {
    const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    return 2.0 * u - 1.0;
  }
  std::mt19937_64 engine_;
  double (*log_)(double);
  bool has_spare_ = false;
  double spare_ = 0.0;
};

bool SameBits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

// The number of doubles between x and y (0 for equal values), for values of one sign.
std::int64_t NoiseUlpDistance(double x, double y) {
  std::int64_t i, j;
  std::memcpy(&i, &x, sizeof i);
  std::memcpy(&j, &y, sizeof j);
  return i > j ? i - j : j - i;
}

}  // namespace

TEST_CASE("NoiseSource gives the one-at-a-time polar method's values bit for bit") {
  // Sigmas that change between the two values of a pair, zeros that must not consume randomness,
  // and a negative and a subnormal one (the products' rounding differs from sigma = 1).
  const double sigmas[] = {0.002, 1.0, 0.0, 3.7, 0.002, -0.5, 0.0, 0.0, 1e-310, 0.002, 7e12};
  constexpr int kSigmas = static_cast<int>(sizeof sigmas / sizeof sigmas[0]);
  for (const std::uint64_t seed : {0ULL, 1ULL, 2ULL, 3ULL, 42ULL, 0xFFFFFFFFFFFFFFFFULL}) {
    INFO("seed " << seed);
    rollout::core::NoiseSource noise(seed);
    PolarOneAtATime reference(seed);
    long mismatches = 0;
    // 300 000 calls: many refills of the block and many twists of the engine (312 outputs each).
    for (int i = 0; i < 300000; ++i) {
      const double sigma = sigmas[i % kSigmas];
      if (!SameBits(noise.Gaussian(sigma), reference.Gaussian(sigma))) ++mismatches;
    }
    CHECK(mismatches == 0);
  }
}

TEST_CASE("MersenneTwister64 gives std::mt19937_64's outputs") {
  // The standard fixes the engine's sequence; the own engine must give it exactly over many
  // twists, from seeds that exercise the seeding's full 64 bits (0, all ones, the default seed).
  for (const std::uint64_t seed :
       {0ULL, 1ULL, 5489ULL, 42ULL, 0x8000000000000000ULL, 0xFFFFFFFFFFFFFFFFULL}) {
    INFO("seed " << seed);
    rollout::core::MersenneTwister64 engine(seed);
    std::mt19937_64 reference(seed);
    rollout::core::MersenneTwister64::Block block;
    long mismatches = 0;
    // 3200 twists: 998 400 outputs per seed, through the processor's path (AVX2 where it has
    // it) and the baseline one in turns, so each twist starts from the other path's state.
    for (int twist = 0; twist < 3200; ++twist) {
      if (twist % 2 == 0) {
        engine.Generate(block);
      } else {
        engine.GenerateBaseline(block);
      }
      for (const std::uint64_t value : block) mismatches += value != reference() ? 1 : 0;
    }
    CHECK(mismatches == 0);
  }
  // [rand.predef]: the 10000th output of a default-constructed std::mt19937_64 (seed 5489).
  constexpr int kN = rollout::core::MersenneTwister64::kStateSize;
  rollout::core::MersenneTwister64 engine(5489);
  rollout::core::MersenneTwister64::Block block;
  for (int twist = 0; twist <= 9999 / kN; ++twist) engine.Generate(block);
  const std::uint64_t value = block[9999 % kN];
  CHECK(value == 9981545732273789042ULL);
}

TEST_CASE("NoiseSource with sigma 0 only returns exact zeros") {
  rollout::core::NoiseSource noise(7);
  PolarOneAtATime reference(7);
  for (int i = 0; i < 1000; ++i) CHECK(SameBits(noise.Gaussian(0.0), 0.0));
  // Nothing was consumed: the next values are the sequence's first.
  for (int i = 0; i < 10; ++i) CHECK(SameBits(noise.Gaussian(1.0), reference.Gaussian(1.0)));
}

TEST_CASE("NoiseSource differs from the polar method with the C library's log by rounding only") {
  // The same attempts are kept (the acceptance does not involve the log), so the values pair up;
  // each differs by the logarithms' last bit (halved by the square root), and by the roundings
  // of the quotient, the square root and the products after it, which that bit can tip.
  for (const std::uint64_t seed : {0ULL, 1ULL, 42ULL}) {
    INFO("seed " << seed);
    rollout::core::NoiseSource noise(seed);
    PolarOneAtATime library(seed, LibraryLog);
    std::int64_t worst = 0;
    long differing = 0;
    for (int i = 0; i < 200000; ++i) {
      const double g = noise.Gaussian(1.0), r = library.Gaussian(1.0);
      REQUIRE(std::signbit(g) == std::signbit(r));
      worst = std::max(worst, NoiseUlpDistance(g, r));
      differing += SameBits(g, r) ? 0 : 1;
    }
    INFO("differing " << differing << " of 200000, worst " << worst << " ulp");
    CHECK(worst <= 3);
    CHECK(differing < 200000 / 10);
  }
}

TEST_CASE("PolarScales gives the scalar formula's bits on both instruction sets") {
  // Every length from 0 to a twist's attempts (the loops' vector bodies and their remainders) and
  // the polar method's whole range of s, down to 2^-104.
  std::mt19937_64 gen(3);
  std::vector<double> s(156), fast(156), baseline(156);
  long mismatches = 0, values = 0;
  for (int round = 0; round < 400; ++round) {
    const int n = round % 157;
    for (int i = 0; i < n; ++i) {
      const double u = static_cast<double>(gen() >> 11) * 0x1.0p-53;
      s[i] = std::ldexp(0.5 + 0.5 * u, -static_cast<int>(gen() % 105));
    }
    rollout::core::PolarScales(s.data(), fast.data(), n);
    rollout::core::PolarScalesBaseline(s.data(), baseline.data(), n);
    for (int i = 0; i < n; ++i) {
      const double expected = std::sqrt(-2.0 * rollout::core::LogPositiveNormal(s[i]) / s[i]);
      mismatches += SameBits(fast[i], expected) ? 0 : 1;
      mismatches += SameBits(baseline[i], expected) ? 0 : 1;
      ++values;
    }
  }
  INFO(values << " values");
  CHECK(values > 25000);
  CHECK(mismatches == 0);
}
