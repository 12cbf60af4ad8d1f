#pragma once
// Measurement noise. A controller sees the plant through a measurement; the noise it adds comes
// from a NoiseSource seeded by the run's seed, so the same request gives the same samples bit for
// bit (STYLE.md 5). No global random state.
#include <cstdint>
#include <random>

namespace rollout::core {

class NoiseSource {
 public:
  explicit NoiseSource(std::uint64_t seed) : engine_(seed) {}
  // A zero-mean Gaussian sample with standard deviation `sigma` (Marsaglia polar method, so the
  // sequence depends only on the 64-bit Mersenne Twister, not on the standard library's
  // distribution implementation). sigma == 0 returns 0 without consuming randomness.
  double Gaussian(double sigma) { return sigma == 0.0 ? 0.0 : Draw(sigma); }

 private:
  double Draw(double sigma);  // Gaussian for sigma != 0
  double Uniform();  // in (-1, 1)
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace rollout::core
