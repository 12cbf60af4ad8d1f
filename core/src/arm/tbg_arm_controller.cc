#include "rollout/core/arm/tbg_arm_controller.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>

#include "rollout/core/arm/arm_summarizer.h"
#include "rollout/core/arm/tbg_arm_plant.h"
#include "rollout/core/continuous_run.h"
#include "rollout/core/format.h"

namespace rollout::core::arm {
namespace {

// The small products of the law written out: on fixed-capacity (dynamic-size) matrices Eigen
// runs its general matrix-vector kernels, which cost more than the arithmetic at n = 3 or 4.
// y = A x (A: n x n).
void MatrixTimes(const JointMatrix& A, const JointVector& x, JointVector& y) {
  const Eigen::Index n = A.rows();
  y.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) s += A(i, j) * x[j];
    y[i] = s;
  }
}

// B^T v (B: n x 2).
Eigen::Vector2d TransposeTimes(const JointByTask& B, const JointVector& v) {
  double s0 = 0.0, s1 = 0.0;
  for (Eigen::Index i = 0; i < B.rows(); ++i) {
    s0 += B(i, 0) * v[i];
    s1 += B(i, 1) * v[i];
  }
  return {s0, s1};
}

}  // namespace

namespace {

// cond of a 2 x 2 symmetric positive semi-definite matrix from its closed-form eigenvalues.
double Condition2(const Eigen::Matrix2d& A) {
  const double tr = A.trace();
  const double det = A.determinant();
  const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  const double lmax = 0.5 * tr + disc;
  const double lmin = lmax > 0 ? det / lmax : 0.0;
  if (!(lmin > 0)) return std::numeric_limits<double>::infinity();
  return lmax / lmin;
}

}  // namespace

TbgArmController::TbgArmController(PlanarArm arm, TaskSpace task, const TimeBaseGenerator& tbg,
                                   TbgArmSettings settings)
    : arm_(std::move(arm)), task_(task), tbg_(tbg), settings_(std::move(settings)) {
  assert(static_cast<int>(settings_.K3.size()) == arm_.num_links());
  assert(settings_.p > 0);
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
  grad.setZero();
  switch (settings_.subtask) {
    case Subtask::kNone:
      return 0.0;
    case Subtask::kJointTarget: {
      const double dq1 = settings_.q1_target - q[0];
      grad[0] = -dq1;  // dQ2/dq1 = q1 - q1*
      return 0.5 * dq1 * dq1;
    }
    case Subtask::kManipulability:
      return arm_.CalcManipulabilityGradient(kin, grad);
  }
  return 0.0;
}

bool TbgArmController::CalcTbgLaw(const ConstVecRef& q, const ConstVecRef& qdot,
                                  const TimeBaseGenerator::XiPair& xi_pair, double phi_prev,
                                  TbgArmTerms& terms) const {
  const double xi = xi_pair.xi;
  const int n = arm_.num_links();
  const double p = settings_.p;
  ArmKinematics kin;
  arm_.CalcKinematics(q, qdot, kin);
  task_.Evaluate(kin, qdot, phi_prev, terms.task);
  const TaskJacobian& J = terms.task.J;

  // Time scale a (eq. 12) and a'/a (section 2.3), functions of xi alone.
  terms.xi = xi;
  terms.a = tbg_.TimeScale(xi_pair, p);
  // a'/a = (a/p) [(1 - beta1) + beta2 xi / (1 - xi)], the same as TimeScaleRateRatio(xi) but
  // reusing a's powers (the law runs inside every integrator stage).
  const double beta1 = tbg_.params().beta1, beta2 = tbg_.params().beta2;
  terms.c = terms.a / p * ((1.0 - beta1) + beta2 * xi / xi_pair.one_minus_xi);
  const double a = terms.a, c = terms.c;

  // F_c = -a^2 K2^-1 K1 e - (a K2^-1 - c I) x'  (eq. 40).
  terms.e = terms.task.x - settings_.x_target;
  const Eigen::Array2d K1 = settings_.K1.array(), K2 = settings_.K2.array();
  terms.F_c = (-a * a * (K1 / K2) * terms.e.array() -
               (a / K2 - c) * terms.task.x_dot.array()).matrix();

  // Operational-space quantities (eq. 25 and below), by factorizations.
  JointMatrix M(n, n);
  JointVector& hg = terms.hg;
  hg.resize(n);
  arm_.CalcDynamics(kin, qdot, M, hg);
  SmallCholesky& M_chol = terms.M_chol;
  M_chol.Compute(M);
  JointByTask Minv_Jt = J.transpose();
  M_chol.SolveInPlace(Minv_Jt);
  const Eigen::Matrix2d Lambda_inv = J * Minv_Jt;  // J M^-1 J^T
  terms.condition = Condition2(Lambda_inv);
  // M_x = Lambda_inv^-1 through its Cholesky factor L (lower triangle read, as Eigen's LLT):
  // M_x = L^-T L^-1 written out. Eigen's LLT solve with a 2-column right-hand side runs its
  // general blocked triangular kernels (~20 % of an arm run at n = 3).
  const double l11_sq = Lambda_inv(0, 0);
  const double l11 = std::sqrt(l11_sq);
  const double l21 = Lambda_inv(1, 0) / l11;
  const double l22_sq = Lambda_inv(1, 1) - l21 * l21;
  if (!(l11_sq > 0.0) || !(l22_sq > 0.0) || !std::isfinite(terms.condition)) {
    terms.condition = std::numeric_limits<double>::infinity();
    return false;
  }
  const double l22 = std::sqrt(l22_sq);
  const double i11 = 1.0 / l11, i22 = 1.0 / l22, i21 = -l21 * i11 * i22;  // L^-1
  terms.M_x(0, 0) = i11 * i11 + i21 * i21;
  terms.M_x(1, 0) = terms.M_x(0, 1) = i21 * i22;
  terms.M_x(1, 1) = i22 * i22;
  const JointByTask Jbar = Minv_Jt * terms.M_x;  // dynamically consistent inverse
  // F = M_x F_c + h_x + g_x with h_x + g_x = Jbar^T (h + g) - M_x J'q' (eq. 41).
  terms.F = terms.M_x * (terms.F_c - terms.task.drift) + TransposeTimes(Jbar, hg);

  // Null-space request r (eq. 48) with zeta = sign k_c xi^2 (eqs. 47, 53).
  terms.grad_Q.resize(n);
  CalcSubtask(q, kin, terms.grad_Q);
  const double sign = settings_.subtask == Subtask::kManipulability ? -1.0 : 1.0;
  terms.zeta = sign * settings_.k_c * xi * xi;
  terms.r.resize(n);
  for (int i = 0; i < n; ++i) {
    const double k3 = settings_.K3[static_cast<size_t>(i)];
    terms.r[i] = -(a / k3 - c) * qdot[i] - a * a * terms.zeta * terms.grad_Q[i] / k3;
  }
  // tau* = M r + h + g (eq. 49); tau = J^T F + G tau*, G = I - J^T Jbar^T (eq. 29).
  MatrixTimes(M, terms.r, terms.tau_star);
  terms.tau_star += hg;
  const Eigen::Vector2d Jbar_t_tau_star = TransposeTimes(Jbar, terms.tau_star);
  terms.tau = terms.tau_star;
  terms.tau.noalias() += J.transpose() * (terms.F - Jbar_t_tau_star);
  return true;
}

double TbgArmController::CalcCondition(const ConstVecRef& q, double phi_prev) const {
  const int n = arm_.num_links();
  const JointVector zero = JointVector::Zero(n);
  ArmKinematics kin;
  arm_.CalcKinematics(q, zero, kin);
  TaskValues task;
  task_.Evaluate(kin, zero, phi_prev, task);
  JointMatrix M(n, n);
  JointVector hg(n);
  arm_.CalcDynamics(kin, zero, M, hg);
  SmallCholesky M_chol;
  M_chol.Compute(M);
  JointByTask Minv_Jt = task.J.transpose();
  M_chol.SolveInPlace(Minv_Jt);
  const Eigen::Matrix2d Lambda_inv = task.J * Minv_Jt;
  return Condition2(Lambda_inv);
}

void TbgArmController::CalcHoldLaw(const ConstVecRef& q, const ConstVecRef& qdot,
                                   const ConstVecRef& q_sw, VecRef tau) const {
  const int n = arm_.num_links();
  const double w = settings_.omega_hold;
  JointMatrix M(n, n);
  JointVector hg(n);
  arm_.CalcDynamics(q, qdot, M, hg);
  JointVector qddot_ref = -2.0 * w * qdot - w * w * (q - q_sw);
  tau = hg;
  tau.noalias() += M * qddot_ref;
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

void TbgArmController::CalcOutputs(double /*t*/, const ConstVecRef& x, const ConstVecRef& u,
                                   const ControllerMemory& memory, VecRef out) const {
  const auto& mem = static_cast<const TbgArmMemory&>(memory);
  const int n = arm_.num_links();
  const double p = settings_.p;
  const bool hold = mem.phase == TbgArmMemory::Phase::kHold;
  const JointVector q = x.head(n);
  const JointVector qdot = x.segment(n, n);
  const double xi = XiOf(x).xi;
  ArmKinematics kin;
  arm_.CalcKinematics(q, qdot, kin);
  const Eigen::Vector2d task = task_.Position(kin.p_ee, mem.phi_prev);
  Eigen::Index k = 0;
  out[k++] = xi;
  out[k++] = tbg_.Rate(xi);
  out[k++] = hold ? 0.0 : tbg_.TimeScale(xi, p);
  out[k++] = TimeBaseGenerator::VirtualTime(hold ? settings_.xi_sw : xi, p);
  for (int i = 0; i < n; ++i) out[k++] = q[i];
  for (int i = 0; i < n; ++i) out[k++] = qdot[i];
  for (int i = 0; i < n; ++i) out[k++] = u[i];
  out[k++] = kin.p_ee.x();
  out[k++] = kin.p_ee.y();
  out[k++] = task.x();
  out[k++] = task.y();
  out[k++] = (kin.J * qdot).norm();
  out[k++] = qdot.squaredNorm();
  const double dq1 = settings_.q1_target - q[0];
  out[k++] = 0.5 * dq1 * dq1;
  out[k++] = PlanarArm::Manipulability(kin);
  out[k++] = hold ? 1.0 : 0.0;
  assert(k == out.size());
}

std::unique_ptr<Summarizer> TbgArmController::MakeSummarizer() const {
  return std::make_unique<ArmSummarizer>(channels(), arm_.num_links(), tbg_.params().t_f);
}

void TbgArmController::CalcInput(double /*t*/, const ConstVecRef& x,
                                 const ControllerMemory& memory, VecRef u) const {
  const auto& mem = static_cast<const TbgArmMemory&>(memory);
  const int n = arm_.num_links();
  const JointVector q = x.head(n);
  const JointVector qdot = x.segment(n, n);
  if (mem.phase == TbgArmMemory::Phase::kHold) {
    CalcHoldLaw(q, qdot, mem.q_sw, u);
    return;
  }
  TbgArmTerms terms;
  if (!CalcTbgLaw(q, qdot, XiForLaw(x), mem.phi_prev, terms)) {
    u.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  u = terms.tau;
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
  switch (arm_.num_links()) {
    case 3: return &TbgArmController::RunSpecialized<3>;
    case 4: return &TbgArmController::RunSpecialized<4>;
    default: return nullptr;
  }
}

template <int N>
SimStatus TbgArmController::RunSpecialized(const SimulationModel& model, Sink& sink,
                                           RunControl* control) {
  const auto& law = static_cast<const TbgArmController&>(*model.law);
  const auto& plant = static_cast<const TbgArmPlant&>(*model.plant);
  constexpr int kStates = 2 * N + 2;
  using State = std::array<double, kStates>;
  // CalcInput and TbgArmPlant::CalcDerivatives, sharing what both compute from the same state
  // with the same arm and TBG: xi from the clock, M(q), h + g and the Cholesky factor of M.
  auto closed_loop = [&](const State& s, State& ds, double t, const ControllerMemory& memory) {
    const auto& mem = static_cast<const TbgArmMemory&>(memory);
    const Eigen::Map<const Eigen::VectorXd> x(s.data(), kStates);
    Eigen::Map<Eigen::VectorXd> xdot(ds.data(), kStates);
    TbgArmTerms terms;
    if (mem.phase == TbgArmMemory::Phase::kTbg) {
      const JointVector q = x.head(N);
      const JointVector qdot = x.segment(N, N);
      const TimeBaseGenerator::XiPair xi = plant.XiOf(x);
      TimeBaseGenerator::XiPair xi_law = xi;  // XiForLaw
      xi_law.xi = std::max(xi_law.xi, 1e-3 * law.settings_.xi_sw);
      if (law.CalcTbgLaw(q, qdot, xi_law, mem.phi_prev, terms)) {
        JointVector qddot = terms.tau;
        qddot -= terms.hg;
        terms.M_chol.SolveInPlace(qddot);
        xdot.head(N) = qdot;
        xdot.segment(N, N) = qddot;
        const TimeBaseGenerator::Clock rate = plant.tbg().ClockRate(xi);
        xdot[2 * N] = rate.z1;
        xdot[2 * N + 1] = rate.z2;
        return;
      }
    }
    // The hold law and a failed law (NaN torques) take the plant's own path.
    JointVector tau(N);
    law.TbgArmController::CalcInput(t, x, memory, tau);
    plant.TbgArmPlant::CalcDerivatives(t, x, tau, xdot);
  };
  return detail::SimulateContinuousWith<State>(model, sink, control, closed_loop);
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
  if (task_.kind() == TaskKind::kPolar) {
    mem.phi_prev = task_.PolarAngle(arm_.EndEffector(q), mem.phi_prev);
  }
  if (mem.phase != TbgArmMemory::Phase::kTbg) return {};
  const double condition = CalcCondition(q, mem.phi_prev);
  if (!(condition <= settings_.max_condition)) {
    return "cond(J M^-1 J^T) = " + FormatNumber(condition, 4) + " exceeds " +
           FormatNumber(settings_.max_condition, 4) + " at t = " + FormatNumber(t) +
           " s: singular task Jacobian";
  }
  return {};
}

}  // namespace rollout::core::arm
