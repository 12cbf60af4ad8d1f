#pragma once
// Measurement noise. A controller sees the plant through a measurement; the noise it adds comes
// from a NoiseSource seeded by the run's seed, so the same request gives the same samples bit for
// bit (STYLE.md 5). No global random state.
#include <array>
#include <cstdint>
#include <random>

namespace rollout::core {

class NoiseSource {
 public:
  explicit NoiseSource(std::uint64_t seed) : engine_(seed) {}
  // A zero-mean Gaussian sample with standard deviation `sigma` (Marsaglia polar method, so the
  // sequence depends only on the 64-bit Mersenne Twister, not on the standard library's
  // distribution implementation). sigma == 0 returns 0 without consuming randomness.
  double Gaussian(double sigma) {
    if (sigma == 0.0) return 0.0;
    if (next_ == kBlock) Refill();
    // (sigma a) m for the first of a pair, (sigma (b m)) 1 for the second: the polar method's
    // two values with its own operation order.
    const double g = sigma * factor_[next_] * scale_[next_];
    ++next_;
    return g;
  }

 private:
  // Draws per refill (pairs of the polar method). The draws do not depend on the run, so they are
  // made a block ahead: the rejection loop then runs without a branch per attempt, and the
  // logarithms of a block are independent of each other and of the simulation's dependency chain.
  static constexpr int kBlock = 128;
  static_assert(kBlock % 2 == 0);
  void Refill();
  std::mt19937_64 engine_;
  // Gaussian i of the block is sigma * factor_[i] * scale_[i].
  std::array<double, kBlock> factor_{}, scale_{};
  int next_ = kBlock;
};

}  // namespace rollout::core
