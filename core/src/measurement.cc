#include "rollout/core/measurement.h"

#include <cmath>

namespace rollout::core {

double NoiseSource::Uniform() {
  // 53 random bits -> [0, 1) -> (-1, 1).
  const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  return 2.0 * u - 1.0;
}

double NoiseSource::Draw(double sigma) {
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

}  // namespace rollout::core
