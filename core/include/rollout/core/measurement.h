#pragma once
// Measurement noise. A controller sees the plant through a measurement; the noise it adds comes
// from a NoiseSource seeded by the run's seed, so the same request gives the same samples bit for
// bit (STYLE.md 5). No global random state.
#include <array>
#include <cstdint>

namespace rollout::core {

// The 64-bit Mersenne Twister, std::mt19937_64: the C++ standard fixes its output sequence
// ([rand.eng.mers], [rand.predef]), so this gives the standard engine's values from the same seed.
// It makes a whole twist's outputs at once (the state's 312 words twisted, then all tempered)
// in loops of independent 64-bit lane operations the compiler vectorises, instead of an index
// check and the tempering per call.
class MersenneTwister64 {
 public:
  static constexpr int kStateSize = 312;  // n
  using Block = std::array<std::uint64_t, kStateSize>;
  explicit MersenneTwister64(std::uint64_t seed);
  // The engine's next 312 outputs, in order (the standard engine's next 312 calls). On x86-64
  // with AVX2 the same integer operations run four lanes wide.
  void Generate(Block& out);
  // The same with the baseline instruction set only, whatever the processor (for the test that
  // holds both paths to the standard engine).
  void GenerateBaseline(Block& out);

 private:
  Block x_;  // the state X_{i-n} .. X_{i-1} after the last twist
};

// The polar method's scale m_i = sqrt(-2 ln s_i / s_i) for n values s_i in (0, 1), with
// LogPositiveNormal; on x86-64 with AVX2 four lanes wide. The Baseline form runs the baseline
// instruction set whatever the processor (the test holds both to the scalar formula, bit for bit).
void PolarScales(const double* s, double* m, int n);
void PolarScalesBaseline(const double* s, double* m, int n);

class NoiseSource {
 public:
  explicit NoiseSource(std::uint64_t seed) : engine_(seed) {}
  // A zero-mean Gaussian sample with standard deviation `sigma` (Marsaglia polar method, with the
  // core's own logarithm, elementary/log.h: the sequence depends only on the 64-bit Mersenne
  // Twister and IEEE arithmetic, not on the standard library's distributions or its libm).
  // sigma == 0 returns 0 without consuming randomness.
  double Gaussian(double sigma) {
    if (sigma == 0.0) return 0.0;
    if (next_ == count_) Refill();
    // (sigma a) m for the first of a pair, (sigma (b m)) 1 for the second: the polar method's
    // two values with its own operation order.
    const double g = sigma * factor_[next_] * scale_[next_];
    ++next_;
    return g;
  }

 private:
  // The attempts of the polar method one twist of the engine gives (two outputs each). The draws
  // do not depend on the run, so a whole twist's are made at once: the rejection then runs
  // without a branch per attempt, and the logarithms of a block are independent of each other
  // and of the simulation's dependency chain.
  static constexpr int kAttempts = MersenneTwister64::kStateSize / 2;
  static constexpr int kBlock = 2 * kAttempts;  // at most two Gaussians per attempt
  void Refill();
  MersenneTwister64 engine_;
  // Gaussian i of the block is sigma * factor_[i] * scale_[i], for i < count_.
  std::array<double, kBlock> factor_{}, scale_{};
  int next_ = 0, count_ = 0;
};

}  // namespace rollout::core
