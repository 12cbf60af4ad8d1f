#pragma once
// Fixed-capacity Eigen types for the planar arm (tbg-arm-unicycle.md section 4). Their storage
// lives on the stack, so every per-evaluation workspace is preallocated, thread-safe and free of
// heap allocation (STYLE.md 7) while the number of links stays a run-time value.
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

namespace rollout::core::arm {

inline constexpr int kMaxLinks = 8;  // capacity; a scenario rejects more links than this

// The arm's vectors and matrices for N links: N = 3 or 4 gives fixed-size Eigen types (the loops
// over the links are then unrolled at compile time: the specialised runs, tbg_arm_controller.h),
// N = Eigen::Dynamic the fixed-capacity ones for any number of links. Code templated on N runs the
// same operations in the same order for both, so a fixed-size evaluation gives the same bits as
// the dynamic-size one.
template <int N>
inline constexpr int kLinkCapacity = N == Eigen::Dynamic ? kMaxLinks : N;
template <int N>
using JointVectorN = Eigen::Matrix<double, N, 1, 0, kLinkCapacity<N>, 1>;
template <int N>
using JointMatrixN = Eigen::Matrix<double, N, N, 0, kLinkCapacity<N>, kLinkCapacity<N>>;
// A 2 x n task Jacobian (rows: task coordinates, columns: joints).
template <int N>
using TaskJacobianN = Eigen::Matrix<double, 2, N, 0, 2, kLinkCapacity<N>>;
// An n x 2 matrix, e.g. M^-1 J^T and the dynamically consistent inverse Jbar.
template <int N>
using JointByTaskN = Eigen::Matrix<double, N, 2, 0, kLinkCapacity<N>, 2>;

using JointVector = JointVectorN<Eigen::Dynamic>;
using JointMatrix = JointMatrixN<Eigen::Dynamic>;
using TaskJacobian = TaskJacobianN<Eigen::Dynamic>;
using JointByTask = JointByTaskN<Eigen::Dynamic>;

// Cholesky factorisation M = L L^T of a small symmetric positive-definite matrix (the mass
// matrix: positive definite for every valid link table, it is the kinetic energy's Hessian) and
// solves by forward and back substitution. Written out because Eigen's LDLT on fixed-capacity
// matrices runs its general blocked kernels, ~10x the work at n = 3 or 4 (the plant and the law
// both factorise M at every right-hand side). The reciprocals of L's diagonal are kept: a solve
// multiplies by them (one division per row at the factorisation instead of two per solved
// column).
template <int N>
class SmallCholeskyN {
 public:
  // Returns false (and solves give NaN) if M is not numerically positive definite.
  bool Compute(const JointMatrixN<N>& M) {
    n_ = static_cast<int>(M.rows());
    const int n = size();
    L_.resize(n, n);
    inv_diag_.resize(n);
    ok_ = true;
    for (int j = 0; j < n; ++j) {
      double d = M(j, j);
      for (int k = 0; k < j; ++k) d -= L_(j, k) * L_(j, k);
      if (!(d > 0.0)) {
        ok_ = false;
        return false;
      }
      const double ljj = std::sqrt(d);
      L_(j, j) = ljj;
      const double inv = 1.0 / ljj;
      inv_diag_[j] = inv;
      for (int i = j + 1; i < n; ++i) {
        double s = M(i, j);
        for (int k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k);
        L_(i, j) = s * inv;
      }
    }
    return true;
  }
  // B <- L^-1 B, column by column (B has n rows): the forward half of a solve. With
  // Y = L^-1 B, B^T M^-1 B = Y^T Y.
  template <class Mat>
  void ForwardSolveInPlace(Mat& B) const {
    if (!ok_) {
      B.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    const int n = size();
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      for (int i = 0; i < n; ++i) {  // L y = b
        double s = B(i, c);
        for (int k = 0; k < i; ++k) s -= L_(i, k) * B(k, c);
        B(i, c) = s * inv_diag_[i];
      }
    }
  }
  // B <- M^-1 B, column by column (B has n rows): the forward half, then L^T x = y (each column
  // on its own, so the halves' order over columns changes no operation).
  template <class Mat>
  void SolveInPlace(Mat& B) const {
    ForwardSolveInPlace(B);
    if (!ok_) return;
    const int n = size();
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      for (int i = n - 1; i >= 0; --i) {  // L^T x = y
        double s = B(i, c);
        for (int k = i + 1; k < n; ++k) s -= L_(k, i) * B(k, c);
        B(i, c) = s * inv_diag_[i];
      }
    }
  }

 private:
  // The compile-time size when there is one (the loops unroll), else the factorised matrix's.
  int size() const { return N == Eigen::Dynamic ? n_ : N; }

  JointMatrixN<N> L_;
  JointVectorN<N> inv_diag_;
  int n_ = 0;
  bool ok_ = false;
};

using SmallCholesky = SmallCholeskyN<Eigen::Dynamic>;

// The dispatch on the link count: f(std::integral_constant<int, N>) with N = 3, 4 (fixed-size
// evaluation, the loops unrolled) or Eigen::Dynamic for any other count. Code templated on N
// gives the same bits for every N.
template <class F>
decltype(auto) WithLinkCount(int n, F&& f) {
  switch (n) {
    case 3: return f(std::integral_constant<int, 3>{});
    case 4: return f(std::integral_constant<int, 4>{});
    default: return f(std::integral_constant<int, Eigen::Dynamic>{});
  }
}

// "q" + 1 -> "q1" (1-based channel and state names). Appends rather than using
// operator+(const char*, std::string), which trips GCC 12's -Wrestrict false positive at -O3.
inline std::string IndexedName(const char* prefix, int index) {
  std::string name(prefix);
  name += std::to_string(index);
  return name;
}

}  // namespace rollout::core::arm
