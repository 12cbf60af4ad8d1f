#include "rollout/core/unicycle/coordinates.h"

#include <cmath>
#include <numbers>

#include "rollout/core/format.h"
#include "rollout/core/elementary/atan2.h"
#include "rollout/core/elementary/sincos.h"

namespace rollout::core::unicycle {

double WrapAngleFormula(double phi) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double w = phi - kTwoPi * std::floor((phi + std::numbers::pi) / kTwoPi);
  // Rounding can land exactly on +pi; the interval is half-open.
  return w >= std::numbers::pi ? w - kTwoPi : w;
}

double CalcB1(double x, double y, double theta) {
  double ct = 0.0, st = 0.0;
  SinCos(theta, st, ct);
  const double r2 = x * x + y * y;
  if (!(r2 > 0.0)) return 0.0;
  return (x * ct + y * st) / std::sqrt(r2);
}

Status CheckStart(double x, double y, double theta, const std::string& field) {
  const Coordinates c = CalcCoordinates(x, y, theta);
  if (!(c.r > 0.0)) return Status::Invalid(field, "the start is at the target (r = 0)");
  if (!(std::abs(c.b1) >= kStartB1Min)) {
    return Status::Invalid(field, "singular start: heading perpendicular to the line of sight (b1 = " +
                                      FormatNumber(c.b1) + ", |b1| must be >= 1e-9)");
  }
  return Status::Ok();
}

void AppendPoseAndInputChannels(std::vector<ChannelInfo>& channels) {
  // Each entry built in place from the literals (one block for each description longer than the
  // strings' inline buffer, no temporaries).
  channels.push_back({"x", "m", "position x"});
  channels.push_back({"y", "m", "position y"});
  channels.push_back({"theta", "rad", "heading"});
  channels.push_back({"v", "m/s", "forward speed input"});
  channels.push_back({"w", "rad/s", "turn rate input"});
  channels.push_back({"r", "m", "distance to the target (eq. 57)"});
  channels.push_back(
      {"alpha", "rad", "heading error about theta_d, wrapped to [-pi, pi) (eq. 61)"});
  channels.push_back({"b1", "1", "b1 = cos(theta - atan2(y, x)) (eq. 65)"});
}

}  // namespace rollout::core::unicycle
