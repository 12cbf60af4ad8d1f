#pragma once
// Fixed-capacity Eigen types for the planar arm (tbg-arm-unicycle.md section 4). Their storage
// lives on the stack, so every per-evaluation workspace is preallocated, thread-safe and free of
// heap allocation (STYLE.md 7) while the number of links stays a run-time value.
#include <Eigen/Core>
#include <string>

namespace rollout::core::arm {

inline constexpr int kMaxLinks = 8;  // capacity; a scenario rejects more links than this

using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxLinks, 1>;
using JointMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxLinks, kMaxLinks>;
// A 2 x n task Jacobian (rows: task coordinates, columns: joints).
using TaskJacobian = Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, kMaxLinks>;
// An n x 2 matrix, e.g. M^-1 J^T and the dynamically consistent inverse Jbar.
using JointByTask = Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxLinks, 2>;

// "q" + 1 -> "q1" (1-based channel and state names). Appends rather than using
// operator+(const char*, std::string), which trips GCC 12's -Wrestrict false positive at -O3.
inline std::string IndexedName(const char* prefix, int index) {
  std::string name(prefix);
  name += std::to_string(index);
  return name;
}

}  // namespace rollout::core::arm
