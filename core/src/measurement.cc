#include "rollout/core/measurement.h"

#include <cmath>
#include <cstddef>

#include "rollout/core/elementary/log.h"

namespace rollout::core {
namespace {

// std::mt19937_64's parameters ([rand.predef]): w = 64, n = 312, m = 156, r = 31, and a, u, d,
// s, b, t, c, l, f below.
constexpr std::size_t kN = MersenneTwister64::kStateSize;
constexpr std::size_t kM = 156;
constexpr std::uint64_t kLowerMask = (std::uint64_t{1} << 31) - 1;  // the low r bits
constexpr std::uint64_t kUpperMask = ~kLowerMask;
constexpr std::uint64_t kTwistA = 0xb5026f5aa96619e9ULL;
constexpr std::uint64_t kInitF = 6364136223846793005ULL;

// X_i = X_{i+m-n} xor (Y >> 1) xor (a if Y is odd) with Y = upper(X_{i-n}) | lower(X_{i+1-n})
// ([rand.eng.mers] 4); the odd case as a mask, so the loops have no branch.
inline std::uint64_t TwistWord(std::uint64_t x_i, std::uint64_t x_next, std::uint64_t x_m) {
  const std::uint64_t y = (x_i & kUpperMask) | (x_next & kLowerMask);
  return x_m ^ (y >> 1) ^ ((std::uint64_t{0} - (y & 1)) & kTwistA);
}

// The output transformation of [rand.eng.mers] 5.
inline std::uint64_t Temper(std::uint64_t z) {
  z ^= (z >> 29) & 0x5555555555555555ULL;
  z ^= (z << 17) & 0x71d67fffeda60000ULL;
  z ^= (z << 37) & 0xfff7eee000000000ULL;
  return z ^ (z >> 43);
}

// 53 random bits -> [0, 1) -> (-1, 1).
inline double SignedUniform(std::uint64_t bits) {
  const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;
  return 2.0 * u - 1.0;
}

}  // namespace

MersenneTwister64::MersenneTwister64(std::uint64_t seed) {
  // [rand.eng.mers] 8: X_{-n} = seed, X_i = f (X_{i-1} xor (X_{i-1} >> (w - 2))) + i.
  x_[0] = seed;
  for (std::size_t i = 1; i < kN; ++i) x_[i] = kInitF * (x_[i - 1] ^ (x_[i - 1] >> 62)) + i;
}

namespace {

// The twist in place in three runs: X_{i+m-n} is an old word for i < n - m and a new one after;
// the last word's successor is the new X_0. Within each run the words are independent lanes.
// Then the tempering of all 312.
[[gnu::always_inline]] inline void TwistAndTemper(MersenneTwister64::Block& x,
                                                  MersenneTwister64::Block& out) {
  for (std::size_t i = 0; i < kN - kM; ++i) x[i] = TwistWord(x[i], x[i + 1], x[i + kM]);
  for (std::size_t i = kN - kM; i < kN - 1; ++i) x[i] = TwistWord(x[i], x[i + 1], x[i + kM - kN]);
  x[kN - 1] = TwistWord(x[kN - 1], x[0], x[kM - 1]);
  for (std::size_t i = 0; i < kN; ++i) out[i] = Temper(x[i]);
}

void TwistAndTemperBaseline(MersenneTwister64::Block& x, MersenneTwister64::Block& out) {
  TwistAndTemper(x, out);
}

#if defined(__GNUC__) && defined(__x86_64__)
// The same integer operations on four 64-bit lanes where the processor has AVX2 (no floating
// point here, so nothing that could round differently).
[[gnu::target("avx2")]] void TwistAndTemperAvx2(MersenneTwister64::Block& x,
                                                MersenneTwister64::Block& out) {
  TwistAndTemper(x, out);
}
bool HasAvx2() {
  __builtin_cpu_init();  // this runs from a static initialiser, maybe before libgcc's own
  return __builtin_cpu_supports("avx2") != 0;
}
const bool kHasAvx2 = HasAvx2();
#endif

// m = sqrt(-2 ln s / s) for each s: independent lanes of IEEE operations (LogPositiveNormal, a
// division, a square root), so the two- and four-lane forms give the same bits. This file is
// compiled with -fno-math-errno (core/CMakeLists.txt): the square root of a positive value sets
// no errno, and without the flag its error path keeps the loop scalar.
[[gnu::always_inline]] inline void CalcPolarScales(const double* s, double* m, int n) {
  for (int i = 0; i < n; ++i) m[i] = std::sqrt(-2.0 * LogPositiveNormal(s[i]) / s[i]);
}

#if defined(__GNUC__) && defined(__x86_64__)
// "avx2" enables no FMA, so no multiply and add is fused into one rounding here.
[[gnu::target("avx2")]] void PolarScalesAvx2(const double* s, double* m, int n) {
  CalcPolarScales(s, m, n);
}
#endif

}  // namespace

void PolarScalesBaseline(const double* s, double* m, int n) { CalcPolarScales(s, m, n); }

void PolarScales(const double* s, double* m, int n) {
#if defined(__GNUC__) && defined(__x86_64__)
  if (kHasAvx2) {
    PolarScalesAvx2(s, m, n);
    return;
  }
#endif
  PolarScalesBaseline(s, m, n);
}

void MersenneTwister64::Generate(Block& out) {
#if defined(__GNUC__) && defined(__x86_64__)
  if (kHasAvx2) {
    TwistAndTemperAvx2(x_, out);
    return;
  }
#endif
  TwistAndTemperBaseline(x_, out);
}

void MersenneTwister64::GenerateBaseline(Block& out) { TwistAndTemperBaseline(x_, out); }

void NoiseSource::Refill() {
  // Marsaglia's polar method: points (a, b) uniform in the square, kept if 0 < s = a^2 + b^2 < 1,
  // give the two independent N(0, 1) values a m and b m with m = sqrt(-2 ln s / s). Every attempt
  // is written to the next free slot and the slot is kept only if accepted (no branch on the
  // acceptance), so the accepted points and their order are those of the attempt-by-attempt loop.
  // An attempt never spans two twists (n is even), so a twist's attempts are the next 156 of
  // that loop. A twist that keeps none (probability (1 - pi/4)^156) is followed by the next.
  // Not zeroed: slot i is written before it is kept, and only kept slots are read.
  std::array<double, kAttempts> a, b, s;
  std::size_t kept = 0;
  while (kept == 0) {
    MersenneTwister64::Block bits;
    engine_.Generate(bits);
    for (std::size_t i = 0; i < static_cast<std::size_t>(kAttempts); ++i) {
      const double ai = SignedUniform(bits[2 * i]);
      const double bi = SignedUniform(bits[2 * i + 1]);
      const double si = ai * ai + bi * bi;
      a[kept] = ai;
      b[kept] = bi;
      s[kept] = si;
      // s != 0 written as s > 0 (s >= 0 always): a comparison without the unordered case.
      kept += static_cast<std::size_t>(si < 1.0) & static_cast<std::size_t>(si > 0.0);
    }
  }
  std::array<double, kAttempts> m;
  PolarScales(s.data(), m.data(), static_cast<int>(kept));
  for (std::size_t i = 0; i < kept; ++i) {
    factor_[2 * i] = a[i];
    scale_[2 * i] = m[i];
    factor_[2 * i + 1] = b[i] * m[i];
    scale_[2 * i + 1] = 1.0;
  }
  next_ = 0;
  count_ = static_cast<int>(2 * kept);
}

}  // namespace rollout::core
