#pragma once
// Fixed-capacity Eigen types for the planar arm (tbg-arm-unicycle.md section 4). Their storage
// lives on the stack, so every per-evaluation workspace is preallocated, thread-safe and free of
// heap allocation (STYLE.md 7) while the number of links stays a run-time value.
#include <Eigen/Core>
#include <cmath>
#include <limits>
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

// Cholesky factorisation M = L L^T of a small symmetric positive-definite matrix (the mass
// matrix: positive definite for every valid link table, it is the kinetic energy's Hessian) and
// solves by forward and back substitution. Written out because Eigen's LDLT on fixed-capacity
// matrices runs its general blocked kernels, ~10x the work at n = 3 or 4 (the plant and the law
// both factorise M at every right-hand side).
class SmallCholesky {
 public:
  // Returns false (and solves give NaN) if M is not numerically positive definite.
  bool Compute(const JointMatrix& M) {
    n_ = static_cast<int>(M.rows());
    L_.resize(n_, n_);
    ok_ = true;
    for (int j = 0; j < n_; ++j) {
      double d = M(j, j);
      for (int k = 0; k < j; ++k) d -= L_(j, k) * L_(j, k);
      if (!(d > 0.0)) {
        ok_ = false;
        return false;
      }
      const double ljj = std::sqrt(d);
      L_(j, j) = ljj;
      for (int i = j + 1; i < n_; ++i) {
        double s = M(i, j);
        for (int k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k);
        L_(i, j) = s / ljj;
      }
    }
    return true;
  }
  // B <- M^-1 B, column by column (B has n rows).
  template <class Mat>
  void SolveInPlace(Mat& B) const {
    if (!ok_) {
      B.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      for (int i = 0; i < n_; ++i) {  // L y = b
        double s = B(i, c);
        for (int k = 0; k < i; ++k) s -= L_(i, k) * B(k, c);
        B(i, c) = s / L_(i, i);
      }
      for (int i = n_ - 1; i >= 0; --i) {  // L^T x = y
        double s = B(i, c);
        for (int k = i + 1; k < n_; ++k) s -= L_(k, i) * B(k, c);
        B(i, c) = s / L_(i, i);
      }
    }
  }

 private:
  JointMatrix L_;
  int n_ = 0;
  bool ok_ = false;
};

// "q" + 1 -> "q1" (1-based channel and state names). Appends rather than using
// operator+(const char*, std::string), which trips GCC 12's -Wrestrict false positive at -O3.
inline std::string IndexedName(const char* prefix, int index) {
  std::string name(prefix);
  name += std::to_string(index);
  return name;
}

}  // namespace rollout::core::arm
