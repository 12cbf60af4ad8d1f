#pragma once
// ln x for the measurement noise's polar method (measurement.cc): m = sqrt(-2 ln s / s) for the
// accepted s in (0, 1), about four a control period of the perturbed ball-plate preset. glibc's
// log there was the largest part of the noise's cost: a call per value, which no loop can
// vectorise. This one is a pure function of IEEE additions, multiplications and one division, in
// the same order whatever the vector width, so a loop of it vectorises (two or four lanes) and
// gives the same bits on every x86-64 and every C library, and the noise with it.
//
// Method (fdlibm's e_log.c): x = 2^k m with m in [sqrt(2)/2, sqrt(2)), found from the bits;
// f = m - 1 (exact), and with s = f / (2 + f), ln(1 + f) = 2 atanh s = f - f^2/2 + s (f^2/2 + R),
// where R(s^2) ~ 2 s^2/3 + 2 s^4/5 + ... is fdlibm's minimax polynomial Lg1 .. Lg7 (error below
// 2^-58.45 on the interval); then k ln 2 with ln 2 in two parts (ln2_hi k is exact for |k| < 2048),
// the small terms summed first. Accuracy (tests/core/log_test.cc, sweeps against std::log):
// within 1 ulp.
// Domain: positive normal finite x only (the polar method's s >= 2^-104); no special cases.
#include <bit>
#include <cstdint>

namespace rollout::core {

namespace log_detail {

inline constexpr double kLn2Hi = 6.93147180369123816490e-01;  // 0x3fe62e42fee00000
inline constexpr double kLn2Lo = 1.90821492927058770002e-10;  // 0x3dea39ef35793c76
inline constexpr double kLg1 = 6.666666666666735130e-01;
inline constexpr double kLg2 = 3.999999999940941908e-01;
inline constexpr double kLg3 = 2.857142874366239149e-01;
inline constexpr double kLg4 = 2.222219843214978396e-01;
inline constexpr double kLg5 = 1.818357216161805012e-01;
inline constexpr double kLg6 = 1.531383769920937332e-01;
inline constexpr double kLg7 = 1.479819860511658591e-01;

inline constexpr std::uint64_t kMantissa = 0x000fffffffffffffULL;
inline constexpr std::uint64_t kHidden = 0x0010000000000000ULL;  // 2^52, the exponent's lowest bit
// A mantissa at or above sqrt(2)'s (0x6a09e...) carries into bit 52 when this is added to it.
inline constexpr std::uint64_t kSqrt2Carry = 0x00095f6400000000ULL;
inline constexpr std::uint64_t kExponentOfOne = 0x3ff0000000000000ULL;
// 2^52 as bits: (2^52 + e) - (2^52 + 1023) = e - 1023 exactly, for an integer e < 2^52, with no
// integer-to-double conversion (which has no 64-bit lane form below AVX-512).
inline constexpr std::uint64_t kTwoTo52Bits = 0x4330000000000000ULL;
inline constexpr double kTwoTo52PlusBias = 4503599627371519.0;  // 2^52 + 1023

}  // namespace log_detail

// ln x for positive, normal, finite x, within 1 ulp of the correctly rounded value.
inline double LogPositiveNormal(double x) {
  using namespace log_detail;
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  const std::uint64_t mantissa = bits & kMantissa;
  // m >= sqrt(2): halve it (exponent of 1/2) and count one more power of two.
  const std::uint64_t carry = (mantissa + kSqrt2Carry) & kHidden;
  const double m = std::bit_cast<double>(mantissa | (carry ^ kExponentOfOne));
  const std::uint64_t biased_k = (bits >> 52) + (carry >> 52);
  const double k = std::bit_cast<double>(kTwoTo52Bits | biased_k) - kTwoTo52PlusBias;
  const double f = m - 1.0;
  const double s = f / (2.0 + f);
  const double z = s * s;
  const double w = z * z;
  // R in two interleaved halves (even and odd powers of w), as fdlibm sums it.
  const double t1 = w * (kLg2 + w * (kLg4 + w * kLg6));
  const double t2 = z * (kLg1 + w * (kLg3 + w * (kLg5 + w * kLg7)));
  const double r = t2 + t1;
  const double hfsq = 0.5 * f * f;
  return k * kLn2Hi - ((hfsq - (s * (hfsq + r) + k * kLn2Lo)) - f);
}

}  // namespace rollout::core
