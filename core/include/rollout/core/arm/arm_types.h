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

// Factorisation M = L D L^T of a small symmetric positive-definite matrix (the mass matrix:
// positive definite for every valid link table, it is the kinetic energy's Hessian), L unit
// lower triangular and D diagonal, and solves by forward and back substitution. Written out
// because Eigen's LDLT on fixed-capacity matrices runs its general blocked kernels, ~10x the work
// at n = 3 or 4 (the plant and the law both factorise M at every right-hand side). The square
// root free form: each column costs one division where a Cholesky factor L L^T costs a square
// root and a division, and these sit on the right-hand side's dependent chain. D's reciprocals
// are kept: a solve multiplies by them.
template <int N>
class SmallLdltN {
 public:
  // Returns false (and solves give NaN) if M is not numerically positive definite.
  bool Compute(const JointMatrixN<N>& M) {
    n_ = static_cast<int>(M.rows());
    const int n = size();
    L_.resize(n, n);
    LD_.resize(n, n);
    inv_d_.resize(n);
    ok_ = true;
    for (int j = 0; j < n; ++j) {
      // LD_(i, k) = L(i, k) d_k: d_j = M_jj - sum_k L_jk^2 d_k, L_ij = (M_ij - sum_k L_ik L_jk
      // d_k) / d_j.
      double d = M(j, j);
      for (int k = 0; k < j; ++k) d -= LD_(j, k) * L_(j, k);
      if (!(d > 0.0)) {
        ok_ = false;
        return false;
      }
      const double inv = 1.0 / d;
      inv_d_[j] = inv;
      for (int i = j + 1; i < n; ++i) {
        double s = M(i, j);
        for (int k = 0; k < j; ++k) s -= LD_(i, k) * L_(j, k);
        LD_(i, j) = s;
        L_(i, j) = s * inv;
      }
    }
    return true;
  }
  // B <- L^-1 B, column by column (B has n rows; L has a unit diagonal). With Y = L^-1 B,
  // B^T M^-1 B = Y^T D^-1 Y.
  template <class Mat>
  void ForwardSolveInPlace(Mat& B) const {
    if (!ok_) {
      B.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    const int n = size();
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      for (int i = 1; i < n; ++i) {  // L y = b
        double s = B(i, c);
        for (int k = 0; k < i; ++k) s -= L_(i, k) * B(k, c);
        B(i, c) = s;
      }
    }
  }
  // 1 / d_i.
  double inverse_diagonal(int i) const { return inv_d_[i]; }
  // B <- M^-1 B, column by column (B has n rows): the forward half, D^-1, then the back half
  // (each column on its own, so the halves' order over columns changes no operation).
  template <class Mat>
  void SolveInPlace(Mat& B) const {
    ForwardSolveInPlace(B);
    if (!ok_) return;
    const int n = size();
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      for (int i = 0; i < n; ++i) B(i, c) *= inv_d_[i];
    }
    BackSolveInPlace(B);
  }
  // B <- L^-T B, column by column: the back half of a solve.
  template <class Mat>
  void BackSolveInPlace(Mat& B) const {
    if (!ok_) {
      B.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    const int n = size();
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      for (int i = n - 2; i >= 0; --i) {  // L^T x = y
        double s = B(i, c);
        for (int k = i + 1; k < n; ++k) s -= L_(k, i) * B(k, c);
        B(i, c) = s;
      }
    }
  }

 private:
  // The compile-time size when there is one (the loops unroll), else the factorised matrix's.
  int size() const { return N == Eigen::Dynamic ? n_ : N; }

  JointMatrixN<N> L_;   // below the diagonal (the unit diagonal is not stored)
  JointMatrixN<N> LD_;  // L D below the diagonal
  JointVectorN<N> inv_d_;
  int n_ = 0;
  bool ok_ = false;
};

using SmallLdlt = SmallLdltN<Eigen::Dynamic>;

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
