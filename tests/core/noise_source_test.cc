// NoiseSource draws a block of polar-method pairs ahead (measurement.h). The values must be those
// of the plain attempt-by-attempt polar method on the same engine, bit for bit, whatever the
// sigmas of the calls: a stored seed reproduces its run.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "rollout/core/measurement.h"

namespace {

// The polar method one attempt at a time, as the sampler was written before it drew ahead.
class PolarOneAtATime {
 public:
  explicit PolarOneAtATime(std::uint64_t seed) : engine_(seed) {}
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
    const double m = std::sqrt(-2.0 * std::log(s) / s);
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
  bool has_spare_ = false;
  double spare_ = 0.0;
};

bool SameBits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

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

TEST_CASE("NoiseSource with sigma 0 only returns exact zeros") {
  rollout::core::NoiseSource noise(7);
  PolarOneAtATime reference(7);
  for (int i = 0; i < 1000; ++i) CHECK(SameBits(noise.Gaussian(0.0), 0.0));
  // Nothing was consumed: the next values are the sequence's first.
  for (int i = 0; i < 10; ++i) CHECK(SameBits(noise.Gaussian(1.0), reference.Gaussian(1.0)));
}
