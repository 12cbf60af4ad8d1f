#pragma once
// Shared fixtures of the arm tests: the link tables of tbg-arm-unicycle.md section 4.5.
#include <cmath>

#include "rollout/core/arm/planar_arm.h"

namespace rollout::test::arm {

inline constexpr double kPi = 3.14159265358979323846;

// Table I (3-link arm).
inline core::arm::LinkTable ThreeLinkTable() {
  return {{1.0, 1.5, 0.5}, {0.8, 1.2, 0.4}, {0.4, 0.6, 0.25}, {0.06666, 0.22500, 0.00833}};
}

// Table II (4-link arm).
inline core::arm::LinkTable FourLinkTable() {
  return {{0.2, 0.2, 0.2, 0.2}, {1.57, 1.57, 1.57, 1.57}, {0.1, 0.1, 0.1, 0.1},
          {0.8, 0.8, 0.8, 0.8}};
}

}  // namespace rollout::test::arm
