#pragma once
// The adjugate and determinant of a symmetric 3 x 3 or 4 x 4 matrix (the arm's mass matrix), by
// cofactors: M^-1 = adj(M) / det(M). Every entry is a sum of products of M's entries computed
// side by side, with no division or square root, where a factorisation takes one division (and
// a Cholesky factor also a square root) per column, each waiting for the last: the arm's
// specialised right-hand side puts M^-1 on its dependent chain (tbg_arm_controller.cc).
#include "rollout/core/arm/arm_types.h"

namespace rollout::core::arm {

// adj(M) (the transposed cofactor matrix, symmetric to rounding) into `adj`; returns det(M).
template <int N>
double SymmetricAdjugate(const JointMatrixN<N>& M, JointMatrixN<N>& adj);

template <>
inline double SymmetricAdjugate<3>(const JointMatrixN<3>& M, JointMatrixN<3>& adj) {
  const double m00 = M(0, 0), m01 = M(0, 1), m02 = M(0, 2);
  const double m11 = M(1, 1), m12 = M(1, 2), m22 = M(2, 2);
  adj(0, 0) = m11 * m22 - m12 * m12;
  adj(0, 1) = adj(1, 0) = m02 * m12 - m01 * m22;
  adj(0, 2) = adj(2, 0) = m01 * m12 - m02 * m11;
  adj(1, 1) = m00 * m22 - m02 * m02;
  adj(1, 2) = adj(2, 1) = m01 * m02 - m00 * m12;
  adj(2, 2) = m00 * m11 - m01 * m01;
  return m00 * adj(0, 0) + m01 * adj(1, 0) + m02 * adj(2, 0);
}

template <>
inline double SymmetricAdjugate<4>(const JointMatrixN<4>& M, JointMatrixN<4>& adj) {
  // Laplace expansion along the first two rows: s = the 2 x 2 minors of rows 0, 1, c = those of
  // rows 2, 3 (columns (0,1) (0,2) (0,3) (1,2) (1,3) (2,3) for s0..s5; c5..c0 the complements).
  const double a00 = M(0, 0), a01 = M(0, 1), a02 = M(0, 2), a03 = M(0, 3);
  const double a11 = M(1, 1), a12 = M(1, 2), a13 = M(1, 3);
  const double a22 = M(2, 2), a23 = M(2, 3), a33 = M(3, 3);
  const double a10 = a01, a20 = a02, a30 = a03, a21 = a12, a31 = a13, a32 = a23;
  const double s0 = a00 * a11 - a10 * a01, s1 = a00 * a12 - a10 * a02;
  const double s2 = a00 * a13 - a10 * a03, s3 = a01 * a12 - a11 * a02;
  const double s4 = a01 * a13 - a11 * a03, s5 = a02 * a13 - a12 * a03;
  const double c5 = a22 * a33 - a32 * a23, c4 = a21 * a33 - a31 * a23;
  const double c3 = a21 * a32 - a31 * a22, c2 = a20 * a33 - a30 * a23;
  const double c1 = a20 * a32 - a30 * a22, c0 = a20 * a31 - a30 * a21;
  adj(0, 0) = a11 * c5 - a12 * c4 + a13 * c3;
  adj(1, 0) = adj(0, 1) = -a10 * c5 + a12 * c2 - a13 * c1;
  adj(2, 0) = adj(0, 2) = a10 * c4 - a11 * c2 + a13 * c0;
  adj(3, 0) = adj(0, 3) = -a10 * c3 + a11 * c1 - a12 * c0;
  adj(1, 1) = a00 * c5 - a02 * c2 + a03 * c1;
  adj(2, 1) = adj(1, 2) = -a00 * c4 + a01 * c2 - a03 * c0;
  adj(3, 1) = adj(1, 3) = a00 * c3 - a01 * c1 + a02 * c0;
  adj(2, 2) = a30 * s4 - a31 * s2 + a33 * s0;
  adj(3, 2) = adj(2, 3) = -a30 * s3 + a31 * s1 - a32 * s0;
  adj(3, 3) = a20 * s3 - a21 * s1 + a22 * s0;
  return s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
}

}  // namespace rollout::core::arm
