#pragma once
// Unicycle coordinates about the target (origin, heading 0), tbg-arm-unicycle.md section 5.1,
// eqs. (57)-(66):
//   r = sqrt(x^2 + y^2),  theta_d = 2 atan2(y, x),  alpha = wrap(theta - theta_d),
//   b1 = (x cos theta + y sin theta) / r,  b2 = 2 (y cos theta - x sin theta) / r^2,
//   r' = b1 v,  alpha' = b2 v + w.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "rollout/core/channels.h"
#include "rollout/core/elementary/atan2.h"
#include "rollout/core/elementary/sincos.h"
#include "rollout/core/status.h"

namespace rollout::core::unicycle {

// wrap(phi) = phi - 2 pi floor((phi + pi) / (2 pi)), in [-pi, pi) (section 1), evaluated as
// written.
double WrapAngleFormula(double phi);

// WrapAngleFormula with the common cases inline, the same bits without the division and the
// floor (the laws wrap theta - theta_d on every right-hand side): for phi in [-pi, 3],
// (phi + pi) / (2 pi) is in [0, 0.98], the floor +0 and the result phi - 2 pi * 0 = phi; for phi
// in [-9, -3.5] (theta - theta_d near -2 pi: a start behind the target) it is in [-0.94, -0.05],
// the floor -1 and the result phi + 2 pi, in [-2.8, 2.8]; both below pi.
inline double WrapAngle(double phi) {
  if (phi >= -std::numbers::pi && phi <= 3.0) return phi;
  if (phi >= -9.0 && phi <= -3.5) return phi + 2.0 * std::numbers::pi;
  return WrapAngleFormula(phi);
}

struct Coordinates {
  double r = 0.0;        // distance to the target [m]
  double theta_d = 0.0;  // tangent direction of the circle through vehicle and target [rad]
  double alpha = 0.0;    // heading error about theta_d, wrapped to [-pi, pi) [rad]
  double b1 = 0.0;       // cos(theta - psi), psi = atan2(y, x) [1]; 0 at r = 0
  double b2 = 0.0;       // -2 sin(theta - psi) / r [1/m]; 0 at r = 0
  // The numerators, finite at r = 0, for laws that avoid dividing by r:
  double d = 0.0;        // x cos theta + y sin theta = r b1 [m]
  double n = 0.0;        // y cos theta - x sin theta = r^2 b2 / 2 [m]
};

// The trigonometry is the core's (SinCos, elementary/sincos.h; Atan2, elementary/atan2.h):
// the values the laws' right-hand sides use. Inline so that a law's sample can inline it.
inline Coordinates CalcCoordinates(double x, double y, double theta) {
  Coordinates c;
  double ct = 0.0, st = 0.0;
  SinCos(theta, st, ct);
  const double r2 = x * x + y * y;
  c.r = std::sqrt(r2);
  c.theta_d = 2.0 * Atan2(y, x);
  c.alpha = WrapAngle(theta - c.theta_d);
  c.d = x * ct + y * st;
  c.n = y * ct - x * st;
  if (r2 > 0.0) {
    c.b1 = c.d / c.r;
    c.b2 = 2.0 * c.n / r2;
  }
  return c;
}
// CalcCoordinates(x, y, theta).b1 by the same operations, without theta_d and alpha (no atan2):
// the laws' check after every step (kFailureB1) reads b1 only.
double CalcB1(double x, double y, double theta);

// Input validation of section 5.2: rejects a start at the target (r = 0) and a start with
// |b1| < 1e-9 (heading perpendicular to the line of sight). `field` names the parameter.
Status CheckStart(double x, double y, double theta, const std::string& field);

// Singularity thresholds of section 5.2.
inline constexpr double kStartB1Min = 1e-9;   // rejected start
inline constexpr double kFailureB1 = 1e-12;   // "numerical_failure" during a run

// The pose and input channels both unicycle laws log, in order: x, y, theta, v, w, r, alpha, b1
// (tbg-arm-unicycle.md section 7), and their writer: the one place that knows the order, so a
// law's row cannot disagree with its channel list for this block.
inline constexpr int kPoseAndInputCount = 8;
void AppendPoseAndInputChannels(std::vector<ChannelInfo>& channels);
// Writes the kPoseAndInputCount values of AppendPoseAndInputChannels to out[0..7].
inline void WritePoseAndInputs(double x, double y, double theta, double v, double w,
                               const Coordinates& c, double* out) {
  out[0] = x;
  out[1] = y;
  out[2] = theta;
  out[3] = v;
  out[4] = w;
  out[5] = c.r;
  out[6] = c.alpha;
  out[7] = c.b1;
}

}  // namespace rollout::core::unicycle
