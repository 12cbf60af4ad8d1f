#include "rollout/core/arm/tbg_arm_controller.h"

#include <Eigen/LU>
#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "rollout/core/arm/arm_summarizer.h"
#include "rollout/core/arm/symmetric_adjugate.h"
#include "rollout/core/arm/tbg_arm_plant.h"
#include "rollout/core/continuous_run.h"
#include "rollout/core/format.h"

namespace rollout::core::arm {
namespace {

// The products over the links written as loops, in one order for every N (arm_types.h): with
// fixed-size types Eigen would pick other kernels (and so other roundings) than with
// fixed-capacity ones, and on fixed-capacity matrices it runs its general kernels, which cost more
// than the arithmetic at n = 3 or 4.
// y = A x (A: n x n).
template <int N>
void MatrixTimes(const JointMatrixN<N>& A, const JointVectorN<N>& x, JointVectorN<N>& y) {
  const Eigen::Index n = A.rows();
  y.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) s += A(i, j) * x[j];
    y[i] = s;
  }
}

// J M^-1 J^T = Y^T D^-1 Y with Y = L^-1 J^T (M = L D L^T; J: 2 x n): one forward substitution
// per task row and three dot products, exactly symmetric.
template <int N>
Eigen::Matrix2d TaskInverseInertia(const SmallLdltN<N>& M_ldlt, const TaskJacobianN<N>& J) {
  JointByTaskN<N> Y = J.transpose();
  M_ldlt.ForwardSolveInPlace(Y);
  double a00 = 0.0, a01 = 0.0, a11 = 0.0;
  for (Eigen::Index k = 0; k < Y.rows(); ++k) {
    const double inv_d = M_ldlt.inverse_diagonal(static_cast<int>(k));
    const double z0 = Y(k, 0) * inv_d, z1 = Y(k, 1) * inv_d;
    a00 += Y(k, 0) * z0;
    a01 += Y(k, 0) * z1;
    a11 += Y(k, 1) * z1;
  }
  Eigen::Matrix2d A;
  A << a00, a01, a01, a11;
  return A;
}

}  // namespace

namespace {

// cond of a 2 x 2 symmetric positive semi-definite matrix from its closed-form eigenvalues.
double Condition2(const Eigen::Matrix2d& A) {
  const double tr = A.trace();
  const double det = A.determinant();
  const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  const double lmax = 0.5 * tr + disc;
  // lmax / lmin with lmin = det / lmax: one division.
  if (!(lmax > 0) || !(det > 0)) return std::numeric_limits<double>::infinity();
  return lmax * lmax / det;
}

}  // namespace

namespace {

// The memos' keys (tbg_arm_controller.h) as plain loops over a few doubles: std::copy and
// std::memcmp of a run-time length compile to library calls, in the right-hand side and at
// every sample.
void CopyMemoKey(const double* src, int count, double* dst) {
  for (int i = 0; i < count; ++i) dst[i] = src[i];
}

// Bitwise equality (-0.0 and 0.0 are different keys).
bool SameMemoKey(const double* a, const double* b, int count) {
  for (int i = 0; i < count; ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

}  // namespace

TbgArmController::TbgArmController(PlanarArm arm, TaskSpace task, const TimeBaseGenerator& tbg,
                                   TbgArmSettings settings)
    : arm_(std::move(arm)), task_(task), tbg_(tbg), settings_(std::move(settings)) {
  assert(static_cast<int>(settings_.K3.size()) == arm_.num_links());
  assert(settings_.p > 0);
  k1_over_k2_ = settings_.K1.array() / settings_.K2.array();
  inv_k2_ = settings_.K2.array().inverse();
  inv_p_ = 1.0 / settings_.p;
  for (size_t i = 0; i < settings_.K3.size(); ++i) inv_k3_[i] = 1.0 / settings_.K3[i];
}

TimeBaseGenerator::XiPair TbgArmController::XiOf(const ConstVecRef& x) const {
  const int k = 2 * arm_.num_links();
  return tbg_.XiFromClock({x[k], x[k + 1]});
}

TimeBaseGenerator::XiPair TbgArmController::XiForLaw(const ConstVecRef& x) const {
  TimeBaseGenerator::XiPair xi = XiOf(x);
  xi.xi = std::max(xi.xi, 1e-3 * settings_.xi_sw);
  return xi;
}

double TbgArmController::CalcSubtask(const ConstVecRef& q, const ArmKinematics& kin,
                                     VecRef grad) const {
  assert(q.size() == arm_.num_links() && grad.size() == q.size());
  JointVector g;
  const double Q = CalcSubtask<Eigen::Dynamic>(q.data(), kin, g);
  grad = g;
  return Q;
}

template <int N>
double TbgArmController::CalcSubtask(const double* q, const ArmKinematicsN<N>& kin,
                                     JointVectorN<N>& grad) const {
  grad.setZero(kin.cos_th.size());
  switch (settings_.subtask) {
    case Subtask::kNone:
      return 0.0;
    case Subtask::kJointTarget: {
      const double dq1 = settings_.q1_target - q[0];
      grad[0] = -dq1;  // dQ2/dq1 = q1 - q1*
      return 0.5 * dq1 * dq1;
    }
    case Subtask::kManipulability:
      return arm_.CalcManipulabilityGradient<N>(kin, grad);
  }
  return 0.0;
}

bool TbgArmController::CalcTbgLaw(const ConstVecRef& q, const ConstVecRef& qdot,
                                  const TimeBaseGenerator::XiPair& xi_pair, double phi_prev,
                                  TbgArmTerms& terms) const {
  assert(q.size() == arm_.num_links() && qdot.size() == q.size());
  return CalcTbgLaw<Eigen::Dynamic>(q.data(), qdot.data(), xi_pair, phi_prev, terms);
}

template <int N>
bool TbgArmController::CalcTbgLaw(const double* q, const double* qdot,
                                  const TimeBaseGenerator::XiPair& xi_pair, double phi_prev,
                                  TbgArmTermsN<N>& terms) const {
  return CalcTbgLawAtScale<N>(q, qdot, xi_pair, tbg_.TimeScale(xi_pair, settings_.p), phi_prev,
                              terms);
}

// Flattened: the kinematics, task map, dynamics, factorisation and SinCos are inlined into one
// body. Out of line, every double live across their calls was spilled (the x86-64 calling
// convention saves no xmm register); inlining changes no floating-point operation.
template <int N>
[[gnu::flatten]] bool TbgArmController::CalcTbgLawAtScale(
    const double* q, const double* qdot, const TimeBaseGenerator::XiPair& xi_pair, double a_xi,
    double phi_prev, TbgArmTermsN<N>& terms) const {
  CalcRequests<N>(q, qdot, xi_pair, a_xi, phi_prev, terms);
  if (!CalcTaskForce<N>(terms)) return false;
  CalcTorques<N>(qdot, terms);
  return true;
}

template <int N>
void TbgArmController::CalcTorques(const double* qdot, TbgArmTermsN<N>& terms) const {
  // tau* = M r + h + g (eq. 49); tau = J^T F + G tau*, G = I - J^T Jbar^T (eq. 29), i.e.
  // tau = tau* + J^T (F - Jbar^T tau*), with F = M_x (F_c - J'q') + Jbar^T (h + g) (eq. 41)
  // and Jbar = M^-1 J^T M_x the dynamically consistent inverse. Jbar^T M = M_x J, so
  // F - Jbar^T tau* = M_x (F_c - J'q' - J r) = f (CalcTaskForce): neither Jbar nor M^-1 J^T is
  // formed.
  const int n = static_cast<int>(terms.r.size());
  const TaskJacobianN<N>& J = terms.task.J;
  arm_.CalcBias<N>(terms.kin.cos_th, terms.kin.sin_th, qdot, terms.hg);
  MatrixTimes<N>(terms.M, terms.r, terms.tau_star);
  terms.tau_star += terms.hg;
  const Eigen::Vector2d& g = terms.task_force;
  terms.tau.resize(n);
  for (int i = 0; i < n; ++i) terms.tau[i] = terms.tau_star[i] + (J(0, i) * g[0] + J(1, i) * g[1]);
}

template <int N>
[[gnu::flatten]] void TbgArmController::CalcRequests(
    const double* q, const double* qdot, const TimeBaseGenerator::XiPair& xi_pair, double a_xi,
    double phi_prev, TbgArmTermsN<N>& terms) const {
  const double xi = xi_pair.xi;
  const int n = N == Eigen::Dynamic ? arm_.num_links() : N;
  assert(n == arm_.num_links());
  ArmKinematicsN<N>& kin = terms.kin;
  arm_.CalcKinematics<N>(q, qdot, kin);
  task_.Evaluate<N>(kin, qdot, phi_prev, terms.task);
  const TaskJacobianN<N>& J = terms.task.J;

  // Time scale a (eq. 12) and a'/a (section 2.3), functions of xi alone.
  terms.xi = xi;
  terms.a = a_xi;
  // a'/a = (a/p) [(1 - beta1) + beta2 xi / (1 - xi)], the same as TimeScaleRateRatio(xi) but
  // reusing a's powers (the law runs inside every integrator stage).
  const double beta1 = tbg_.params().beta1, beta2 = tbg_.params().beta2;
  terms.c = terms.a * inv_p_ * ((1.0 - beta1) + beta2 * xi / xi_pair.one_minus_xi);
  const double a = terms.a, c = terms.c;

  // F_c = -a^2 K2^-1 K1 e - (a K2^-1 - c I) x'  (eq. 40).
  terms.e = terms.task.x - settings_.x_target;
  terms.F_c = (-a * a * k1_over_k2_ * terms.e.array() -
               (a * inv_k2_ - c) * terms.task.x_dot.array()).matrix();

  arm_.CalcMass<N>(kin.cos_th, kin.sin_th, terms.M);

  // Null-space request r (eq. 48) with zeta = sign k_c xi^2 (eqs. 47, 53).
  CalcSubtask<N>(q, kin, terms.grad_Q);
  const double sign = settings_.subtask == Subtask::kManipulability ? -1.0 : 1.0;
  terms.zeta = sign * settings_.k_c * xi * xi;
  terms.r.resize(n);
  for (int i = 0; i < n; ++i) {
    const double inv_k3 = inv_k3_[static_cast<size_t>(i)];
    terms.r[i] = -(a * inv_k3 - c) * qdot[i] - a * a * terms.zeta * terms.grad_Q[i] * inv_k3;
  }
  // The task acceleration the task force must produce, F_c - J'q' - J r (CalcTaskForce).
  double Jr0 = 0.0, Jr1 = 0.0;
  for (int i = 0; i < n; ++i) {
    Jr0 += J(0, i) * terms.r[i];
    Jr1 += J(1, i) * terms.r[i];
  }
  terms.task_acc = terms.F_c - terms.task.drift - Eigen::Vector2d(Jr0, Jr1);
}

template <int N>
[[gnu::flatten]] bool TbgArmController::CalcTaskForce(TbgArmTermsN<N>& terms) {
  // Operational-space quantities (eq. 25 and below), by factorizations.
  SmallLdltN<N>& M_ldlt = terms.M_ldlt;
  M_ldlt.Compute(terms.M);
  const Eigen::Matrix2d Lambda_inv = TaskInverseInertia<N>(M_ldlt, terms.task.J);  // J M^-1 J^T
  terms.condition = Condition2(Lambda_inv);
  // M_x = Lambda_inv^-1 = adj(Lambda_inv) / det (eq. 25; 2 x 2 symmetric positive definite
  // when the task Jacobian has full rank): one division (a Cholesky factor of Lambda_inv would
  // take two square roots and three).
  const double det = Lambda_inv.determinant();
  if (!(Lambda_inv(0, 0) > 0.0) || !(det > 0.0) || !std::isfinite(terms.condition)) {
    terms.condition = std::numeric_limits<double>::infinity();
    return false;
  }
  const double inv_det = 1.0 / det;
  terms.M_x(0, 0) = Lambda_inv(1, 1) * inv_det;
  terms.M_x(1, 0) = terms.M_x(0, 1) = -Lambda_inv(0, 1) * inv_det;
  terms.M_x(1, 1) = Lambda_inv(0, 0) * inv_det;
  // The task force of eq. 29's decomposition, F - Jbar^T tau* = M_x (F_c - J'q' - J r)
  // (CalcTorques).
  terms.task_force = terms.M_x * terms.task_acc;
  return true;
}

template <int N>
bool TbgArmController::CalcMatchedAcceleration(const TbgArmTermsN<N>& terms,
                                               JointVectorN<N>& qddot, double& condition) {
  // q'' = M^-1 (tau - h - g) with tau = M r + h + g + J^T f (CalcTorques): q'' = r + M^-1 J^T f,
  // f = M_x task_acc, M_x = (J M^-1 J^T)^-1 (eq. 25). With M^-1 = adj(M) / det(M), X = adj(M) J^T
  // and P = J X = det(M) J M^-1 J^T: M_x = det(M) adj(P) / det(P), so
  // q'' = r + X adj(P) task_acc / det(P), with one division, off the products' chain.
  const TaskJacobianN<N>& J = terms.task.J;
  JointMatrixN<N> adj;
  const double det_M = SymmetricAdjugate<N>(terms.M, adj);
  JointByTaskN<N> X;
  for (int i = 0; i < N; ++i) {
    double x0 = 0.0, x1 = 0.0;
    for (int j = 0; j < N; ++j) {
      x0 += adj(i, j) * J(0, j);
      x1 += adj(i, j) * J(1, j);
    }
    X(i, 0) = x0;
    X(i, 1) = x1;
  }
  double p00 = 0.0, p01 = 0.0, p11 = 0.0;
  for (int i = 0; i < N; ++i) {
    p00 += J(0, i) * X(i, 0);
    p01 += J(0, i) * X(i, 1);
    p11 += J(1, i) * X(i, 1);
  }
  Eigen::Matrix2d P;
  P << p00, p01, p01, p11;
  condition = Condition2(P);  // cond(J M^-1 J^T): P is it times det(M) > 0
  const double det_P = p00 * p11 - p01 * p01;
  if (!(det_M > 0.0) || !(p00 > 0.0) || !(det_P > 0.0) || !std::isfinite(condition)) {
    return false;
  }
  const double inv_det_P = 1.0 / det_P;
  const Eigen::Vector2d& t = terms.task_acc;
  const double v0 = p11 * t[0] - p01 * t[1], v1 = p00 * t[1] - p01 * t[0];
  for (int i = 0; i < N; ++i) qddot[i] = terms.r[i] + (X(i, 0) * v0 + X(i, 1) * v1) * inv_det_P;
  return true;
}

double TbgArmController::CalcCondition(const ConstVecRef& q, double phi_prev) const {
  assert(q.size() == arm_.num_links());
  return WithLinkCount(arm_.num_links(), [&](auto links) {
    return CalcConditionOf<decltype(links)::value>(q.data(), phi_prev);
  });
}

template <int N>
double TbgArmController::CalcConditionOf(const double* q, double phi_prev) const {
  const int n = N == Eigen::Dynamic ? arm_.num_links() : N;
  const JointVectorN<N> zero = JointVectorN<N>::Zero(n);
  ArmKinematicsN<N> kin;
  arm_.CalcKinematics<N>(q, zero.data(), kin);
  TaskValuesN<N> task;
  task_.Evaluate<N>(kin, zero.data(), phi_prev, task);
  JointMatrixN<N> M;
  arm_.CalcMass<N>(kin.cos_th, kin.sin_th, M);
  SmallLdltN<N> M_ldlt;
  M_ldlt.Compute(M);
  return Condition2(TaskInverseInertia<N>(M_ldlt, task.J));
}

void TbgArmController::CalcHoldLaw(const ConstVecRef& q, const ConstVecRef& qdot,
                                   const ConstVecRef& q_sw, VecRef tau) const {
  [[maybe_unused]] const int n = arm_.num_links();
  assert(q.size() == n && qdot.size() == n && q_sw.size() == n && tau.size() == n);
  const JointVector q_sw_n = q_sw;
  JointVector tau_n, hg;
  JointMatrix M;
  CalcHoldLaw<Eigen::Dynamic>(q.data(), qdot.data(), q_sw_n, tau_n, M, hg);
  tau = tau_n;
}

// Flattened as CalcTbgLawAtScale.
template <int N>
[[gnu::flatten]] void TbgArmController::CalcHoldLaw(const double* q, const double* qdot,
                                                    const JointVector& q_sw, JointVectorN<N>& tau,
                                                    JointMatrixN<N>& M,
                                                    JointVectorN<N>& hg) const {
  JointVectorN<N> c, s;
  arm_.CalcTrig<N>(q, c, s);
  arm_.CalcDynamics<N>(c, s, qdot, M, hg);
  JointVectorN<N> qddot_ref;
  CalcHoldAcceleration<N>(q, qdot, q_sw, qddot_ref);
  MatrixTimes<N>(M, qddot_ref, tau);
  tau += hg;
}

template <int N>
void TbgArmController::CalcHoldAcceleration(const double* q, const double* qdot,
                                            const JointVector& q_sw,
                                            JointVectorN<N>& qddot_ref) const {
  const int n = N == Eigen::Dynamic ? arm_.num_links() : N;
  const double w = settings_.omega_hold;
  qddot_ref.resize(n);
  for (int i = 0; i < n; ++i) qddot_ref[i] = -2.0 * w * qdot[i] - w * w * (q[i] - q_sw[i]);
}

std::vector<ChannelInfo> TbgArmController::channels() const {
  const int n = arm_.num_links();
  const bool polar = task_.kind() == TaskKind::kPolar;
  std::vector<ChannelInfo> ch = {
      {"xi", "1", "TBG variable xi (eq. 6)"},
      {"xi_dot", "1/s", "xi' = f(xi)"},
      {"a", "1/s", "time scale a = -p xi'/xi (eq. 12); 0 during the terminal hold"},
      {"s", "1", "virtual time s = -p ln xi (eq. 13); frozen during the terminal hold"},
  };
  for (int i = 1; i <= n; ++i) {
    ch.push_back({IndexedName("q", i), "rad", IndexedName("joint angle ", i)});
  }
  for (int i = 1; i <= n; ++i) {
    ch.push_back({IndexedName("dq", i), "rad/s", IndexedName("joint rate ", i)});
  }
  for (int i = 1; i <= n; ++i) {
    ch.push_back({IndexedName("tau", i), "N m", IndexedName("joint torque ", i)});
  }
  ch.push_back({"ee_x", "m", "end-effector x"});
  ch.push_back({"ee_y", "m", "end-effector y"});
  ch.push_back({"task1", polar ? "rad" : "m",
                polar ? "task angle phi about the pole (continuous)" : "task x (Cartesian)"});
  ch.push_back({"task2", "m", polar ? "task distance d from the pole" : "task y (Cartesian)"});
  ch.push_back({"ee_speed", "m/s", "end-effector speed |J_p q'|"});
  ch.push_back({"qdot_sq", "rad^2/s^2", "sum of squared joint rates"});
  ch.push_back({"Q2", "rad^2", "joint-1 potential 1/2 (q1* - q1)^2 (eq. 51)"});
  ch.push_back({"Q3", "m^2", "manipulability sqrt(det(J_p J_p^T)) (eq. 52)"});
  ch.push_back({"phase", "1", "0: TBG law, 1: terminal hold"});
  return ch;
}

std::unique_ptr<ControllerMemory> TbgArmController::MakeMemory(const ConstVecRef& x0) const {
  const int n = arm_.num_links();
  auto mem = std::make_unique<TbgArmMemory>();
  mem->q_sw = x0.head(n);
  mem->phi_prev = task_.InitialPhi(arm_.EndEffector(x0.head(n)));
  return mem;
}

template <int N>
void TbgArmController::FillSampleValues(const ArmKinematicsN<N>& kin, const double* qdot,
                                        const Eigen::Vector2d& task,
                                        TbgArmMemory::SampleMemo& values) {
  double ve_x = 0.0, ve_y = 0.0;  // J_p q', the loop of TaskSpace::Evaluate
  for (Eigen::Index j = 0; j < kin.J.cols(); ++j) {
    ve_x += kin.J(0, j) * qdot[j];
    ve_y += kin.J(1, j) * qdot[j];
  }
  values.p_ee = kin.p_ee;
  values.task = task;
  values.ee_velocity = Eigen::Vector2d(ve_x, ve_y);
  values.manipulability = PlanarArm::Manipulability<N>(kin);
}

TbgArmMemory::SampleMemo TbgArmController::CalcSampleValues(const ConstVecRef& x,
                                                            double phi_prev) const {
  const int n = arm_.num_links();
  TbgArmMemory::SampleMemo values;
  // The kinematics on fixed-size N-link matrices for N = 3, 4 (arm_types.h), as in the law.
  WithLinkCount(n, [&](auto links) {
    constexpr int N = decltype(links)::value;
    ArmKinematicsN<N> kin;
    arm_.CalcKinematics<N>(x.data(), x.data() + n, kin);
    FillSampleValues<N>(kin, x.data() + n, task_.Position(kin.p_ee, phi_prev), values);
  });
  return values;
}

void TbgArmController::CalcOutputs(double /*t*/, const ConstVecRef& x, const ConstVecRef& u,
                                   const ControllerMemory& memory, VecRef out) const {
  const auto& mem = static_cast<const TbgArmMemory&>(memory);
  const int n = arm_.num_links();
  const TbgArmMemory::SampleMemo& memo = mem.sample_memo;
  const bool memo_hit = memo.valid && SameMemoKey(&memo.phi_prev, &mem.phi_prev, 1) &&
                        SameMemoKey(x.data(), memo.state.data(), 2 * n);
  TbgArmMemory::SampleMemo computed;
  if (!memo_hit) computed = CalcSampleValues(x, mem.phi_prev);
  WriteOutputs(x, u, mem, XiOf(x).xi, memo_hit ? memo : computed, out);
}

void TbgArmController::WriteOutputs(const ConstVecRef& x, const ConstVecRef& u,
                                    const TbgArmMemory& mem, double xi,
                                    const TbgArmMemory::SampleMemo& here, VecRef out) const {
  const int n = arm_.num_links();
  const double p = settings_.p;
  const bool hold = mem.phase == TbgArmMemory::Phase::kHold;
  const JointVector qdot = x.segment(n, n);
  Eigen::Index k = 0;
  out[k++] = xi;
  out[k++] = tbg_.Rate(xi);
  out[k++] = hold ? 0.0 : tbg_.TimeScale(xi, p);
  out[k++] = TimeBaseGenerator::VirtualTime(hold ? settings_.xi_sw : xi, p);
  for (int i = 0; i < n; ++i) out[k++] = x[i];
  for (int i = 0; i < n; ++i) out[k++] = qdot[i];
  for (int i = 0; i < n; ++i) out[k++] = u[i];
  out[k++] = here.p_ee.x();
  out[k++] = here.p_ee.y();
  out[k++] = here.task.x();
  out[k++] = here.task.y();
  out[k++] = here.ee_velocity.norm();
  out[k++] = qdot.squaredNorm();
  const double dq1 = settings_.q1_target - x[0];
  out[k++] = 0.5 * dq1 * dq1;
  out[k++] = here.manipulability;
  out[k++] = hold ? 1.0 : 0.0;
  assert(k == out.size());
}

template <int N, class P>
void TbgArmController::Sample(const P& powers, const ConstVecRef& x,
                              const ControllerMemory& memory, VecRef u, VecRef out) const {
  // CalcInput then CalcOutputs from one reading of the clock and one evaluation of the law: the
  // outputs' kinematic values are the law's (CalcInput's memo holds the same), xi is XiOf's (the
  // powers P give the generator's own bits), so the channels are CalcOutputs' bits.
  const auto& mem = static_cast<const TbgArmMemory&>(memory);
  const double* q = x.data();
  const double* qdot = x.data() + N;
  const TimeBaseGenerator::XiPair xi = tbg_.XiFromClockWith(powers, {x[2 * N], x[2 * N + 1]});
  TbgArmMemory::SampleMemo values;
  if (mem.phase == TbgArmMemory::Phase::kHold) {
    JointVectorN<N> tau, hg;
    JointMatrixN<N> M;
    CalcHoldLaw<N>(q, qdot, mem.q_sw, tau, M, hg);
    u = tau;
    ArmKinematicsN<N> kin;
    arm_.CalcKinematics<N>(q, qdot, kin);
    FillSampleValues<N>(kin, qdot, task_.Position(kin.p_ee, mem.phi_prev), values);
  } else {
    TimeBaseGenerator::XiPair xi_law = xi;  // XiForLaw
    xi_law.xi = std::max(xi_law.xi, 1e-3 * settings_.xi_sw);
    TbgArmTermsN<N> terms;
    const double a = tbg_.TimeScaleWith(powers, xi_law, settings_.p);
    if (!CalcTbgLawAtScale<N>(q, qdot, xi_law, a, mem.phi_prev, terms)) {
      // A failed law (NaN torques, so a diverged sample) as the generic path gives it.
      TbgArmController::CalcInput(0.0, x, memory, u);
      TbgArmController::CalcOutputs(0.0, x, u, memory, out);
      return;
    }
    u = terms.tau;
    FillSampleValues<N>(terms.kin, qdot, terms.task.x, values);
  }
  WriteOutputs(x, u, mem, xi.xi, values, out);
}

std::unique_ptr<Summarizer> TbgArmController::MakeSummarizer() const {
  return std::make_unique<ArmSummarizer>(channels(), arm_.num_links(), tbg_.params().t_f);
}

void TbgArmController::CalcInput(double /*t*/, const ConstVecRef& x,
                                 const ControllerMemory& memory, VecRef u) const {
  const auto& mem = static_cast<const TbgArmMemory&>(memory);
  const int n = arm_.num_links();
  WithLinkCount(n, [&](auto links) {
    constexpr int N = decltype(links)::value;
    const double* q = x.data();
    const double* qdot = x.data() + n;
    if (mem.phase == TbgArmMemory::Phase::kHold) {
      JointVectorN<N> tau, hg;
      JointMatrixN<N> M;
      CalcHoldLaw<N>(q, qdot, mem.q_sw, tau, M, hg);
      u = tau;
      return;
    }
    TbgArmTermsN<N> terms;
    if (!CalcTbgLaw<N>(q, qdot, XiForLaw(x), mem.phi_prev, terms)) {
      u.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    u = terms.tau;
    TbgArmMemory::SampleMemo& memo = mem.sample_memo;
    CopyMemoKey(x.data(), 2 * n, memo.state.data());
    memo.phi_prev = mem.phi_prev;
    FillSampleValues<N>(terms.kin, qdot, terms.task.x, memo);
    memo.valid = true;
  });
}

namespace {

bool SameTbg(const TbgParams& a, const TbgParams& b) {
  return a.t_f == b.t_f && a.beta1 == b.beta1 && a.beta2 == b.beta2 && a.eps == b.eps &&
         a.gamma_mode == b.gamma_mode;
}

bool SameArm(const PlanarArm& a, const PlanarArm& b) {
  return a.g0() == b.g0() && a.links().l == b.links().l && a.links().m == b.links().m &&
         a.links().lc == b.links().lc && a.links().I == b.links().I;
}

}  // namespace

SpecializedRun TbgArmController::specialized_run(const Plant& plant) const {
  const auto* arm_plant = dynamic_cast<const TbgArmPlant*>(&plant);
  if (arm_plant == nullptr || !SameArm(arm_plant->arm(), arm_) ||
      !SameTbg(arm_plant->tbg().params(), tbg_.params())) {
    return nullptr;
  }
  // beta = 0.75 (every preset): the TBG's powers with their exponents known at compile time
  // (the same operations as the generator's own functions, so the same bits).
  using Quarter = TimeBaseGenerator::QuarterPowers<3, 3>;
  using Runtime = TimeBaseGenerator::RuntimePowers;
  const bool quarter = tbg_.HasQuarterExponents<3, 3>();
  switch (arm_.num_links()) {
    case 3:
      return quarter ? &TbgArmController::RunSpecialized<3, Quarter>
                     : &TbgArmController::RunSpecialized<3, Runtime>;
    case 4:
      return quarter ? &TbgArmController::RunSpecialized<4, Quarter>
                     : &TbgArmController::RunSpecialized<4, Runtime>;
    default: return nullptr;
  }
}

template <int N, class P>
SimStatus TbgArmController::RunSpecialized(const SimulationModel& model, Sink& sink,
                                           RunControl* control) {
  const auto& law = static_cast<const TbgArmController&>(*model.law);
  const auto& plant = static_cast<const TbgArmPlant&>(*model.plant);
  const P law_powers(law.tbg_), plant_powers(plant.tbg());
  constexpr int kStates = 2 * N + 2;
  using State = std::array<double, kStates>;
  // CalcInput then TbgArmPlant::CalcDerivatives with the same arm and TBG, in one: xi from the
  // clock once, and the law's terms up to its task force, from which the plant's acceleration
  // follows without the torques (below). The law and the factorisation run on fixed-size N-link
  // matrices, as the generic path's CalcInput and CalcDerivatives do for N = 3, 4.
  auto closed_loop = [&](const State& s, State& ds, double t, const ControllerMemory& memory) {
    const auto& mem = static_cast<const TbgArmMemory&>(memory);
    const double* q = s.data();
    const double* qdot = s.data() + N;
    const TimeBaseGenerator::XiPair xi =
        plant.tbg().XiFromClockWith(plant_powers, {s[2 * N], s[2 * N + 1]});
    JointVectorN<N> qddot;
    bool done = false;
    if (mem.phase == TbgArmMemory::Phase::kTbg) {
      TimeBaseGenerator::XiPair xi_law = xi;  // XiForLaw
      xi_law.xi = std::max(xi_law.xi, 1e-3 * law.settings_.xi_sw);
      TbgArmTermsN<N> terms;
      const double a = law.tbg_.TimeScaleWith(law_powers, xi_law, law.settings_.p);
      law.CalcRequests<N>(q, qdot, xi_law, a, mem.phi_prev, terms);
      double condition = 0.0;
      if (CalcMatchedAcceleration<N>(terms, qddot, condition)) {
        TbgArmMemory::ConditionMemo& memo = mem.condition_memo;
        CopyMemoKey(q, N, memo.q.data());
        memo.condition = condition;
        memo.p_ee = terms.kin.p_ee;
        memo.valid = true;
        done = true;
      }
    } else {
      // q'' = M^-1 (tau - h - g) with tau = M q''_ref + h + g (CalcHoldLaw): the hold law's
      // reference acceleration, M and h + g being the law's (the same arm).
      law.CalcHoldAcceleration<N>(q, qdot, mem.q_sw, qddot);
      done = true;
    }
    if (done) {
      for (int i = 0; i < N; ++i) {
        ds[static_cast<size_t>(i)] = qdot[i];
        ds[static_cast<size_t>(N + i)] = qddot[i];
      }
      const TimeBaseGenerator::Clock rate = plant.tbg().ClockRateWith(plant_powers, xi);
      ds[2 * N] = rate.z1;
      ds[2 * N + 1] = rate.z2;
      return;
    }
    // A failed law (NaN torques) takes the generic path.
    const Eigen::Map<const Eigen::VectorXd> x(s.data(), kStates);
    Eigen::Map<Eigen::VectorXd> xdot(ds.data(), kStates);
    JointVector tau(N);
    law.TbgArmController::CalcInput(t, x, memory, tau);
    plant.TbgArmPlant::CalcDerivatives(t, x, tau, xdot);
  };
  // A sample's input and channels from one evaluation of the law, flattened as the right-hand
  // side is.
  auto sample = [&law, &law_powers](double /*t*/, const ConstVecRef& x,
                                    const ControllerMemory& memory, VecRef u,
                                    VecRef channels) __attribute__((flatten)) {
    law.Sample<N>(law_powers, x, memory, u, channels);
  };
  return detail::SimulateContinuousWith<State>(model, sink, control, closed_loop, sample);
}

double TbgArmController::SwitchingFunction(double t, const ConstVecRef& x,
                                           const ControllerMemory& memory) const {
  const auto& mem = static_cast<const TbgArmMemory&>(memory);
  const double to_t_f = tbg_.params().t_f - t;
  if (mem.phase == TbgArmMemory::Phase::kTbg) {
    return std::min(XiOf(x).xi - settings_.xi_sw, mem.t_f_reached ? 1.0 : to_t_f);
  }
  return mem.t_f_reached ? 1.0 : to_t_f;
}

void TbgArmController::OnSwitch(double t, const ConstVecRef& x, ControllerMemory& memory,
                                std::vector<Event>& events) const {
  auto& mem = static_cast<TbgArmMemory&>(memory);
  const int n = arm_.num_links();
  const double xi = XiOf(x).xi;
  if (mem.phase == TbgArmMemory::Phase::kTbg && xi <= settings_.xi_sw) {
    mem.phase = TbgArmMemory::Phase::kHold;
    mem.q_sw = x.head(n);
    events.push_back({t, "terminal_hold",
                      "xi <= xi_sw = " + FormatNumber(settings_.xi_sw) +
                          ": hold the posture with omega = " +
                          FormatNumber(settings_.omega_hold) + " rad/s",
                      {{"xi", xi}, {"qdot_norm", x.segment(n, n).norm()}}});
  }
  if (!mem.t_f_reached && t >= tbg_.params().t_f) {
    mem.t_f_reached = true;
    const Eigen::Vector2d task = task_.Position(arm_.EndEffector(x.head(n)), mem.phi_prev);
    const double err = (task - settings_.x_target).norm();
    events.push_back({t, "t_f_reached", "arrival error |x - x*| = " + FormatNumber(err),
                      {{"arrival_error", err}, {"task1", task.x()}, {"task2", task.y()}}});
  }
}

std::string TbgArmController::AfterStep(double /*t_prev*/, double t, const ConstVecRef& x,
                                        ControllerMemory& memory,
                                        std::vector<Event>& /*events*/) const {
  auto& mem = static_cast<TbgArmMemory&>(memory);
  const int n = arm_.num_links();
  const JointVector q = x.head(n);
  const TbgArmMemory::ConditionMemo& memo = mem.condition_memo;
  const bool memo_hit = memo.valid && SameMemoKey(q.data(), memo.q.data(), n);
  if (task_.kind() == TaskKind::kPolar) {
    const Eigen::Vector2d p_ee = memo_hit ? memo.p_ee : arm_.EndEffector(q);
    mem.phi_prev = task_.PolarAngle(p_ee, mem.phi_prev);
  }
  if (mem.phase != TbgArmMemory::Phase::kTbg) return {};
  const double condition = memo_hit ? memo.condition : CalcCondition(q, mem.phi_prev);
  if (!(condition <= settings_.max_condition)) {
    return "cond(J M^-1 J^T) = " + FormatNumber(condition, 4) + " exceeds " +
           FormatNumber(settings_.max_condition, 4) + " at t = " + FormatNumber(t) +
           " s: singular task Jacobian";
  }
  return {};
}

template bool TbgArmController::CalcTbgLaw<Eigen::Dynamic>(const double*, const double*,
                                                           const TimeBaseGenerator::XiPair&,
                                                           double, TbgArmTerms&) const;
template bool TbgArmController::CalcTbgLaw<3>(const double*, const double*,
                                              const TimeBaseGenerator::XiPair&, double,
                                              TbgArmTermsN<3>&) const;
template bool TbgArmController::CalcTbgLaw<4>(const double*, const double*,
                                              const TimeBaseGenerator::XiPair&, double,
                                              TbgArmTermsN<4>&) const;

template void TbgArmController::CalcRequests<3>(const double*, const double*,
                                                const TimeBaseGenerator::XiPair&, double, double,
                                                TbgArmTermsN<3>&) const;
template void TbgArmController::CalcRequests<4>(const double*, const double*,
                                                const TimeBaseGenerator::XiPair&, double, double,
                                                TbgArmTermsN<4>&) const;
template bool TbgArmController::CalcMatchedAcceleration<3>(const TbgArmTermsN<3>&,
                                                           JointVectorN<3>&, double&);
template bool TbgArmController::CalcMatchedAcceleration<4>(const TbgArmTermsN<4>&,
                                                           JointVectorN<4>&, double&);

}  // namespace rollout::core::arm
