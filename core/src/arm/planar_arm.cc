#include "rollout/core/arm/planar_arm.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <string>
#include <utility>

#include "rollout/core/elementary/sincos.h"
#include "rollout/core/format.h"

namespace rollout::core::arm {
namespace {

// Planar cross product a x b = a_x b_y - a_y b_x and the rotation by +90 degrees (section 4.2).
double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
Eigen::Vector2d Perp(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

Status CheckTable(const std::vector<double>& v, const char* name, int n, bool positive) {
  if (static_cast<int>(v.size()) != n) {
    return Status::Invalid(name, "must have " + std::to_string(n) +
                                     " elements, one per link (got " + std::to_string(v.size()) +
                                     ")");
  }
  for (int i = 0; i < n; ++i) {
    const double x = v[static_cast<size_t>(i)];
    if (!std::isfinite(x) || (positive ? !(x > 0) : !(x >= 0))) {
      return Status::Invalid(std::string(name) + "/" + std::to_string(i),
                             positive ? "must be > 0" : "must be >= 0");
    }
  }
  return Status::Ok();
}

}  // namespace

Status LinkTable::Validate() const {
  const int n = num_links();
  if (n < 2 || n > kMaxLinks) {
    return Status::Invalid("l", "the arm needs 2 to " + std::to_string(kMaxLinks) +
                                    " links (got " + std::to_string(n) + ")");
  }
  if (Status s = CheckTable(l, "l", n, true); !s.ok()) return s;
  if (Status s = CheckTable(m, "m", n, true); !s.ok()) return s;
  if (Status s = CheckTable(lc, "lc", n, false); !s.ok()) return s;
  if (Status s = CheckTable(I, "I", n, false); !s.ok()) return s;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    if (lc[k] > l[k]) {
      return Status::Invalid("lc/" + std::to_string(i),
                             "must not exceed the link length l/" + std::to_string(i) + " = " +
                                 FormatNumber(l[k]) + " m");
    }
  }
  return Status::Ok();
}

PlanarArm::PlanarArm(LinkTable links, double g0)
    : links_(std::move(links)), n_(links_.num_links()), g0_(g0) {
  assert(links_.Validate().ok());
  // The mass matrix's composite constants (MassFromTrigOf below).
  double outboard_mass = 0.0;  // S_{j+1}
  for (int j = n_ - 1; j >= 0; --j) {
    const auto k = static_cast<size_t>(j);
    mass_a_[k] = links_.m[k] * links_.lc[k] + outboard_mass * links_.l[k];
    mass_b_[k] = links_.m[k] * links_.lc[k] * links_.lc[k] + links_.I[k] +
                 outboard_mass * links_.l[k] * links_.l[k];
    outboard_mass += links_.m[k];
  }
}

void PlanarArm::CalcKinematics(const ConstVecRef& q, const ConstVecRef& qdot,
                               ArmKinematics& kin) const {
  assert(q.size() == n_ && qdot.size() == n_);
  CalcKinematics<Eigen::Dynamic>(q.data(), qdot.data(), kin);
}

template <int N>
void PlanarArm::CalcKinematics(const double* q, const double* qdot, ArmKinematicsN<N>& kin) const {
  assert(N == Eigen::Dynamic || N == n_);
  const int n = link_count<N>();
  kin.cos_th.resize(n);
  kin.sin_th.resize(n);
  kin.th_dot.resize(n);
  kin.tail.resize(2, n);
  kin.J.resize(2, n);
  std::array<double, kLinkCapacity<N>> th;
  double th_sum = 0.0;
  for (int i = 0; i < n; ++i) th[static_cast<size_t>(i)] = th_sum += q[i];
  SinCosArray(th.data(), n, kin.sin_th.data(), kin.cos_th.data());
  double th_dot = 0.0;
  kin.Jdot_qdot.setZero();
  for (int i = 0; i < n; ++i) {
    th_dot += qdot[i];
    kin.th_dot[i] = th_dot;
    const double li = links_.l[static_cast<size_t>(i)];
    kin.Jdot_qdot -= li * th_dot * th_dot * Eigen::Vector2d(kin.cos_th[i], kin.sin_th[i]);
  }
  Eigen::Vector2d tail = Eigen::Vector2d::Zero();
  for (int i = n - 1; i >= 0; --i) {
    tail += links_.l[static_cast<size_t>(i)] * Eigen::Vector2d(kin.cos_th[i], kin.sin_th[i]);
    kin.tail.col(i) = tail;
    kin.J.col(i) = Perp(tail);  // J_j = sum_{k >= j} l_k u_perp(th_k)
  }
  kin.p_ee = tail;
}

Eigen::Vector2d PlanarArm::EndEffector(const ConstVecRef& q) const {
  assert(q.size() == n_);
  std::array<double, kMaxLinks> th, s, c;
  double th_sum = 0.0;
  for (int i = 0; i < n_; ++i) th[static_cast<size_t>(i)] = th_sum += q[i];
  SinCosArray(th.data(), n_, s.data(), c.data());
  // Summed from the last link inwards, as CalcKinematics' tail: the same bits as its p_ee.
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  for (int i = n_ - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    p += links_.l[k] * Eigen::Vector2d(c[k], s[k]);
  }
  return p;
}

void PlanarArm::CalcJacobianDerivative(const ArmKinematics& kin, int k, TaskJacobian& dJ) const {
  assert(k >= 0 && k < n_);
  dJ.resize(2, n_);
  for (int j = 0; j < n_; ++j) dJ.col(j) = -kin.tail.col(j > k ? j : k);
}

template <int N>
void PlanarArm::CalcTrig(const double* q, JointVectorN<N>& cos_th,
                         JointVectorN<N>& sin_th) const {
  const int n = link_count<N>();
  cos_th.resize(n);
  sin_th.resize(n);
  std::array<double, kLinkCapacity<N>> th;
  double th_sum = 0.0;
  for (int i = 0; i < n; ++i) th[static_cast<size_t>(i)] = th_sum += q[i];
  SinCosArray(th.data(), n, sin_th.data(), cos_th.data());
}

void PlanarArm::Rnea(const JointVector& cos_th, const JointVector& sin_th,
                     const ConstVecRef& qdot, const ConstVecRef& qddot, double gravity,
                     VecRef tau) const {
  assert(qdot.size() == n_ && qddot.size() == n_ && tau.size() == n_);
  std::array<Eigen::Vector2d, kMaxLinks> a_c, r_c, r_l;
  std::array<double, kMaxLinks> alpha{};
  // Forward pass: the base accelerates upward at g0, which models gravity along -y.
  Eigen::Vector2d a_joint(0.0, gravity);
  double omega = 0.0, alpha_i = 0.0;
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<size_t>(i);
    omega += qdot[i];
    alpha_i += qddot[i];
    const Eigen::Vector2d u(cos_th[i], sin_th[i]);
    r_c[k] = links_.lc[k] * u;
    r_l[k] = links_.l[k] * u;
    alpha[k] = alpha_i;
    a_c[k] = a_joint + alpha_i * Perp(r_c[k]) - omega * omega * r_c[k];
    a_joint += alpha_i * Perp(r_l[k]) - omega * omega * r_l[k];
  }
  // Backward pass: force f_i and moment n_i (about joint i) that link i-1 exerts on link i.
  Eigen::Vector2d f_next = Eigen::Vector2d::Zero();
  double n_next = 0.0;
  for (int i = n_ - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    const Eigen::Vector2d inertial = links_.m[k] * a_c[k];
    const double n_i =
        links_.I[k] * alpha[k] + Cross(r_c[k], inertial) + Cross(r_l[k], f_next) + n_next;
    f_next += inertial;
    n_next = n_i;
    tau[i] = n_i;
  }
}

namespace {

// M(q) from the link angles' cos/sin into any n x n matrix (n = cos_th.size()):
// M e_k = RNEA(q, 0, e_k; g0 = 0) (section 4.2) in closed form. With q' = 0 and g0 = 0 the
// passes reduce to the composite-rigid-body sum
//   M_ij = sum_{k >= max(i, j)} [ m_k (c_k - p_i) . (c_k - p_j) + I_k ],
// p_i the position of joint i and c_k the centre of mass of link k. With c_k - p_i =
// (c_k - p_j) + (p_j - p_i) for i <= j this is M_ij = D_j + (p_j - p_i) . F_j, where the
// composite inertia D_j = M_jj and first moment F_j = sum_{k >= j} m_k (c_k - p_j) of links j..n
// about joint j follow from link j + 1's backwards (u_j the unit vector of link j):
//   F_j = a_j u_j + F_{j+1},   D_j = b_j + D_{j+1} + 2 l_j u_j . F_{j+1},
// a_j = m_j lc_j + S_{j+1} l_j and b_j = m_j lc_j^2 + I_j + S_{j+1} l_j^2 constants of the arm
// (S_{j+1} the mass of links j+1..n). O(n^2) work instead of O(n^3); the dynamics test checks it
// against the RNEA columns.
template <int N, class Mat>
void MassFromTrigOf(const LinkTable& links, const double* mass_a, const double* mass_b,
                    const JointVectorN<N>& cos_th, const JointVectorN<N>& sin_th, Mat& M) {
  const int n = N == Eigen::Dynamic ? static_cast<int>(cos_th.size()) : N;
  std::array<Eigen::Vector2d, kLinkCapacity<N>> p, F;
  Eigen::Vector2d joint = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    p[k] = joint;
    joint += links.l[k] * Eigen::Vector2d(cos_th[i], sin_th[i]);
  }
  Eigen::Vector2d F_next = Eigen::Vector2d::Zero();
  double D_next = 0.0;
  for (int j = n - 1; j >= 0; --j) {
    const auto k = static_cast<size_t>(j);
    const Eigen::Vector2d u(cos_th[j], sin_th[j]);
    const double D = mass_b[k] + D_next + 2.0 * links.l[k] * u.dot(F_next);
    F[k] = mass_a[k] * u + F_next;
    M(j, j) = D;
    for (int i = 0; i < j; ++i) {
      const double Mij = D + (p[k] - p[static_cast<size_t>(i)]).dot(F[k]);
      M(i, j) = Mij;
      M(j, i) = Mij;
    }
    F_next = F[k];
    D_next = D;
  }
}

}  // namespace

void PlanarArm::MassFromTrig(const JointVector& cos_th, const JointVector& sin_th,
                             Eigen::Ref<Eigen::MatrixXd> M) const {
  assert(M.rows() == n_ && M.cols() == n_);
  MassFromTrigOf<Eigen::Dynamic>(links_, mass_a_.data(), mass_b_.data(), cos_th, sin_th, M);
}

template <int N>
void PlanarArm::CalcDynamics(const JointVectorN<N>& cos_th, const JointVectorN<N>& sin_th,
                             const double* qdot, JointMatrixN<N>& M,
                             JointVectorN<N>& h_plus_g) const {
  CalcMass<N>(cos_th, sin_th, M);
  CalcBias<N>(cos_th, sin_th, qdot, h_plus_g);
}

template <int N>
void PlanarArm::CalcMass(const JointVectorN<N>& cos_th, const JointVectorN<N>& sin_th,
                         JointMatrixN<N>& M) const {
  const int n = link_count<N>();
  M.resize(n, n);
  MassFromTrigOf<N>(links_, mass_a_.data(), mass_b_.data(), cos_th, sin_th, M);
}

template <int N>
void PlanarArm::CalcBias(const JointVectorN<N>& cos_th, const JointVectorN<N>& sin_th,
                         const double* qdot, JointVectorN<N>& h_plus_g) const {
  const int n = link_count<N>();
  // h + g = RNEA(q, q', 0; g0) (Rnea below with its angular accelerations at zero).
  h_plus_g.resize(n);
  std::array<Eigen::Vector2d, kLinkCapacity<N>> a_c, r_c, r_l;
  Eigen::Vector2d a_joint(0.0, g0_);
  double omega = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    omega += qdot[i];
    const Eigen::Vector2d u(cos_th[i], sin_th[i]);
    r_c[k] = links_.lc[k] * u;
    r_l[k] = links_.l[k] * u;
    a_c[k] = a_joint - omega * omega * r_c[k];
    a_joint -= omega * omega * r_l[k];
  }
  Eigen::Vector2d f_next = Eigen::Vector2d::Zero();
  double n_next = 0.0;
  for (int i = n - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    const Eigen::Vector2d inertial = links_.m[k] * a_c[k];
    const double n_i = Cross(r_c[k], inertial) + Cross(r_l[k], f_next) + n_next;
    f_next += inertial;
    n_next = n_i;
    h_plus_g[i] = n_i;
  }
}

void PlanarArm::InverseDynamics(const ConstVecRef& q, const ConstVecRef& qdot,
                                const ConstVecRef& qddot, double gravity, VecRef tau) const {
  assert(q.size() == n_);
  JointVector c, s;
  CalcTrig<Eigen::Dynamic>(q.data(), c, s);
  Rnea(c, s, qdot, qddot, gravity, tau);
}

void PlanarArm::CalcMassMatrix(const ConstVecRef& q, Eigen::Ref<Eigen::MatrixXd> M) const {
  JointVector c, s;
  CalcTrig<Eigen::Dynamic>(q.data(), c, s);
  MassFromTrig(c, s, M);
}

void PlanarArm::CalcDynamics(const ConstVecRef& q, const ConstVecRef& qdot,
                             Eigen::Ref<Eigen::MatrixXd> M, VecRef h_plus_g) const {
  assert(q.size() == n_ && qdot.size() == n_);
  JointVector c, s;
  CalcTrig<Eigen::Dynamic>(q.data(), c, s);
  JointMatrix M_n;
  JointVector hg;
  CalcDynamics<Eigen::Dynamic>(c, s, qdot.data(), M_n, hg);
  M = M_n;
  h_plus_g = hg;
}

void PlanarArm::CalcDynamics(const ArmKinematics& kin, const ConstVecRef& qdot,
                             Eigen::Ref<Eigen::MatrixXd> M, VecRef h_plus_g) const {
  assert(qdot.size() == n_);
  JointMatrix M_n;
  JointVector hg;
  CalcDynamics<Eigen::Dynamic>(kin.cos_th, kin.sin_th, qdot.data(), M_n, hg);
  M = M_n;
  h_plus_g = hg;
}

void PlanarArm::CalcBiasForces(const ConstVecRef& q, const ConstVecRef& qdot,
                               VecRef h_plus_g) const {
  const JointVector zero = JointVector::Zero(n_);
  InverseDynamics(q, qdot, zero, g0_, h_plus_g);
}

void PlanarArm::CalcCoriolis(const ConstVecRef& q, const ConstVecRef& qdot, VecRef h) const {
  const JointVector zero = JointVector::Zero(n_);
  InverseDynamics(q, qdot, zero, 0.0, h);
}

void PlanarArm::CalcGravity(const ConstVecRef& q, VecRef g) const {
  const JointVector zero = JointVector::Zero(n_);
  InverseDynamics(q, zero, zero, g0_, g);
}

double PlanarArm::Energy(const ConstVecRef& q, const ConstVecRef& qdot) const {
  // T = sum 1/2 m_i |c_i'|^2 + 1/2 I_i th_i'^2, U = sum m_i g0 c_i,y (section 4.2).
  Eigen::Vector2d joint = Eigen::Vector2d::Zero(), joint_dot = Eigen::Vector2d::Zero();
  double th = 0.0, omega = 0.0, energy = 0.0;
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<size_t>(i);
    th += q[i];
    omega += qdot[i];
    const Eigen::Vector2d u(std::cos(th), std::sin(th));
    const Eigen::Vector2d c = joint + links_.lc[k] * u;
    const Eigen::Vector2d c_dot = joint_dot + omega * links_.lc[k] * Perp(u);
    energy += 0.5 * links_.m[k] * c_dot.squaredNorm() + 0.5 * links_.I[k] * omega * omega +
              links_.m[k] * g0_ * c.y();
    joint += links_.l[k] * u;
    joint_dot += omega * links_.l[k] * Perp(u);
  }
  return energy;
}

namespace {

// J J^T as a loop over the links: the same operations for a fixed and a dynamic N.
template <int N>
Eigen::Matrix2d Gram(const TaskJacobianN<N>& J) {
  double a = 0.0, b = 0.0, c = 0.0;
  for (Eigen::Index j = 0; j < J.cols(); ++j) {
    a += J(0, j) * J(0, j);
    b += J(0, j) * J(1, j);
    c += J(1, j) * J(1, j);
  }
  Eigen::Matrix2d G;
  G << a, b, b, c;
  return G;
}

}  // namespace

double PlanarArm::Manipulability(const ArmKinematics& kin) {
  return Manipulability<Eigen::Dynamic>(kin);
}

template <int N>
double PlanarArm::Manipulability(const ArmKinematicsN<N>& kin) {
  const Eigen::Matrix2d JJt = Gram<N>(kin.J);
  return std::sqrt(std::max(0.0, JJt.determinant()));
}

double PlanarArm::CalcManipulabilityGradient(const ArmKinematics& kin, VecRef grad) const {
  assert(grad.size() == n_);
  JointVector g;
  const double w = CalcManipulabilityGradient<Eigen::Dynamic>(kin, g);
  grad = g;
  return w;
}

template <int N>
double PlanarArm::CalcManipulabilityGradient(const ArmKinematicsN<N>& kin,
                                             JointVectorN<N>& grad) const {
  const int n = link_count<N>();
  grad.resize(n);
  const Eigen::Matrix2d JJt = Gram<N>(kin.J);
  const double w = std::sqrt(std::max(0.0, JJt.determinant()));
  if (w < 1e-9) {
    grad.setZero();
    return w;
  }
  // dw/dq_k = w trace(J^T A dJ_k) = w sum_ij (A J)_ij (dJ_k)_ij with A = (J J^T)^-1 symmetric;
  // column j of dJ_k is -tail_max(j, k) (section 4.1). The products over the links are loops:
  // the same operations whether N is fixed or not.
  const Eigen::Matrix2d A = JJt.inverse();  // 2 x 2 SPD, w >= 1e-9: the closed form is exact
  TaskJacobianN<N> AJ(2, n);
  for (int j = 0; j < n; ++j) {
    AJ(0, j) = A(0, 0) * kin.J(0, j) + A(0, 1) * kin.J(1, j);
    AJ(1, j) = A(1, 0) * kin.J(0, j) + A(1, 1) * kin.J(1, j);
  }
  // Split at j = k: sum_{j <= k} AJ_j . tail_k + sum_{j > k} AJ_j . tail_j, a prefix sum of the
  // columns of AJ and a suffix sum of the dot products: O(n) instead of O(n^2).
  std::array<double, kLinkCapacity<N>> suffix;  // suffix[k] = sum_{j > k} AJ_j . tail_j
  double tail_sum = 0.0;
  for (int j = n - 1; j >= 0; --j) {
    suffix[static_cast<size_t>(j)] = tail_sum;
    tail_sum += AJ(0, j) * kin.tail(0, j) + AJ(1, j) * kin.tail(1, j);
  }
  double prefix0 = 0.0, prefix1 = 0.0;  // sum_{j <= k} AJ_j
  for (int k = 0; k < n; ++k) {
    prefix0 += AJ(0, k);
    prefix1 += AJ(1, k);
    const double trace = -((prefix0 * kin.tail(0, k) + prefix1 * kin.tail(1, k)) +
                           suffix[static_cast<size_t>(k)]);
    grad[k] = w * trace;
  }
  return w;
}

// The link counts with specialised runs, and any count.
#define ROLLOUT_ARM_INSTANTIATE(N)                                                             \
  template void PlanarArm::CalcKinematics<N>(const double*, const double*, ArmKinematicsN<N>&)  \
      const;                                                                                   \
  template void PlanarArm::CalcDynamics<N>(const JointVectorN<N>&, const JointVectorN<N>&,     \
                                           const double*, JointMatrixN<N>&, JointVectorN<N>&)  \
      const;                                                                                   \
  template void PlanarArm::CalcMass<N>(const JointVectorN<N>&, const JointVectorN<N>&,         \
                                       JointMatrixN<N>&) const;                                \
  template void PlanarArm::CalcBias<N>(const JointVectorN<N>&, const JointVectorN<N>&,         \
                                       const double*, JointVectorN<N>&) const;                 \
  template void PlanarArm::CalcTrig<N>(const double*, JointVectorN<N>&, JointVectorN<N>&)       \
      const;                                                                                   \
  template double PlanarArm::CalcManipulabilityGradient<N>(const ArmKinematicsN<N>&,            \
                                                           JointVectorN<N>&) const;          \
  template double PlanarArm::Manipulability<N>(const ArmKinematicsN<N>&);
ROLLOUT_ARM_INSTANTIATE(3)
ROLLOUT_ARM_INSTANTIATE(4)
ROLLOUT_ARM_INSTANTIATE(Eigen::Dynamic)
#undef ROLLOUT_ARM_INSTANTIATE

}  // namespace rollout::core::arm
