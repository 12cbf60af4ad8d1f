#include "rollout/core/measurement.h"

#include <cmath>

namespace rollout::core {
namespace {

// 53 random bits -> [0, 1) -> (-1, 1).
double SignedUniform(std::mt19937_64& engine) {
  const double u = static_cast<double>(engine() >> 11) * 0x1.0p-53;
  return 2.0 * u - 1.0;
}

}  // namespace

void NoiseSource::Refill() {
  // Marsaglia's polar method: points (a, b) uniform in the square, kept if 0 < s = a^2 + b^2 < 1,
  // give the two independent N(0, 1) values a m and b m with m = sqrt(-2 ln s / s). Every attempt
  // is written to the next free slot and the slot is kept only if accepted (no branch on the
  // acceptance), so the accepted points and their order are those of the attempt-by-attempt loop.
  constexpr int kPairs = kBlock / 2;
  std::array<double, kPairs> a{}, b{}, s{};
  int kept = 0;
  while (kept < kPairs) {
    const double ai = SignedUniform(engine_);
    const double bi = SignedUniform(engine_);
    const double si = ai * ai + bi * bi;
    a[static_cast<size_t>(kept)] = ai;
    b[static_cast<size_t>(kept)] = bi;
    s[static_cast<size_t>(kept)] = si;
    kept += static_cast<int>(si < 1.0) & static_cast<int>(si != 0.0);
  }
  for (size_t i = 0; i < static_cast<size_t>(kPairs); ++i) {
    const double m = std::sqrt(-2.0 * std::log(s[i]) / s[i]);
    factor_[2 * i] = a[i];
    scale_[2 * i] = m;
    factor_[2 * i + 1] = b[i] * m;
    scale_[2 * i + 1] = 1.0;
  }
  next_ = 0;
}

}  // namespace rollout::core
