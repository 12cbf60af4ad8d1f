#pragma once
// The TBG potential-field law for a redundant planar arm (tbg-arm-unicycle.md section 4.3,
// eqs. 25-49 of the paper): a time-scaled task-space law F_c (eq. 40) realised through Khatib's
// dynamically consistent operational-space dynamics, plus a time-scaled null-space law r
// (eq. 48) that descends (or ascends) a subtask potential Q. It ends with the terminal hold of
// section 2.5 once xi <= xi_sw.
//
// The law reads xi from the plant's clock state (tbg_arm_plant.h), so it is a function of the
// state only. ControllerMemory holds the phase, the hold posture q_sw and the previous accepted
// polar angle phi_prev (branch tracking, section 4.1).
#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "rollout/core/arm/arm_types.h"
#include "rollout/core/arm/planar_arm.h"
#include "rollout/core/arm/task_space.h"
#include "rollout/core/controller.h"
#include "rollout/core/time_base_generator.h"

namespace rollout::core::arm {

// Subtask potentials (eqs. 50-52).
enum class Subtask {
  kNone,            // Q1 = 0
  kJointTarget,     // Q2 = 1/2 (q1* - q1)^2, minimised (sign +1)
  kManipulability,  // Q3 = w = sqrt(det(J_p J_p^T)), maximised (sign -1, eq. 53)
};

struct TbgArmSettings {
  Eigen::Vector2d x_target = Eigen::Vector2d(0.0, 1.5);  // x* in task units
  Eigen::Vector2d K1 = Eigen::Vector2d(0.25, 0.25);      // task stiffness diagonal [1]
  Eigen::Vector2d K2 = Eigen::Vector2d(1.0, 1.0);        // task damping diagonal [1]
  std::vector<double> K3;                                // joint damping diagonal (size n) [1]
  double p = 8.0;           // TBG law exponent: a = -p xi'/xi (eq. 12)
  double k_c = 1.0;         // subtask weight: zeta = sign k_c xi^2 (eq. 47)
  Subtask subtask = Subtask::kNone;
  double q1_target = 2.6179938779914944;  // q1* = 5 pi / 6 [rad] (Q2)
  double xi_sw = 1e-6;      // terminal-hold threshold (section 2.5)
  double omega_hold = 20.0; // hold-law bandwidth [rad/s]
  // Numerical failure when cond(J M^-1 J^T) exceeds this (section 4.3).
  double max_condition = 1e12;
};

// Every intermediate of the law at one (q, q', xi), for tests and outputs (N: arm_types.h).
template <int N>
struct TbgArmTermsN {
  double xi = 0.0, a = 0.0, c = 0.0, zeta = 0.0;  // c = a'/a
  ArmKinematicsN<N> kin;                           // at (q, q')
  TaskValuesN<N> task;
  Eigen::Vector2d e = Eigen::Vector2d::Zero();     // x - x*
  Eigen::Vector2d F_c = Eigen::Vector2d::Zero();   // eq. 40
  Eigen::Matrix2d M_x = Eigen::Matrix2d::Zero();   // eq. 25
  double condition = 0.0;                          // cond(J M^-1 J^T)
  JointVectorN<N> grad_Q;                          // dQ/dq
  JointVectorN<N> r, tau_star, tau;                // eqs. 48, 49, 29
  JointVectorN<N> hg;                              // h + g of the controller's arm
  JointMatrixN<N> M;                               // M(q) of the controller's arm
  SmallLdltN<N> M_ldlt;                            // M = L D L^T
  Eigen::Vector2d task_acc = Eigen::Vector2d::Zero();    // F_c - J'q' - J r
  Eigen::Vector2d task_force = Eigen::Vector2d::Zero();  // M_x task_acc
};
using TbgArmTerms = TbgArmTermsN<Eigen::Dynamic>;

struct TbgArmMemory final : ControllerMemory {
  enum class Phase { kTbg, kHold };
  Phase phase = Phase::kTbg;
  bool t_f_reached = false;
  double phi_prev = 0.0;  // last accepted polar angle [rad]
  JointVector q_sw;       // posture at the switch to the hold

  // cond(J M^-1 J^T) as the law's last right-hand side in the specialised run found it, and the
  // joint angles it was found at (J and M depend on q alone). Dormand-Prince's last stage (FSAL)
  // is evaluated at the accepted step's end, which is the state AfterStep checks when no cut
  // falls inside the step, so the check reads the value instead of recomputing the kinematics,
  // M and its factor. The right-hand side finds it by cofactors (CalcMatchedAcceleration), so it
  // is CalcCondition's value to rounding: only its comparison with max_condition reads it. A
  // cache of the run, written from the right-hand side, which sees the memory as const.
  // The end effector there too: the polar task's branch tracking reads it (EndEffector gives
  // the kinematics' bits).
  struct ConditionMemo {
    std::array<double, kMaxLinks> q{};
    double condition = 0.0;
    Eigen::Vector2d p_ee = Eigen::Vector2d::Zero();
    bool valid = false;
  };
  mutable ConditionMemo condition_memo;

  // What the outputs need of the kinematics (CalcOutputs), as CalcInput found it in the TBG
  // phase, and the state (q, q') it belongs to: the loop asks for the input and then for the
  // outputs at the same state at every sample, so the outputs reuse the law's kinematics (the
  // same functions on the same state and phi_prev, so the same bits). Keyed bitwise on (q, q')
  // and phi_prev.
  struct SampleMemo {
    std::array<double, 2 * kMaxLinks> state{};
    double phi_prev = 0.0;                                  // the branch reference used
    Eigen::Vector2d p_ee = Eigen::Vector2d::Zero();         // end effector [m]
    Eigen::Vector2d task = Eigen::Vector2d::Zero();         // task coordinates x
    Eigen::Vector2d ee_velocity = Eigen::Vector2d::Zero();  // J_p q' [m/s]
    double manipulability = 0.0;                            // Q3
    bool valid = false;
  };
  mutable SampleMemo sample_memo;
};

class TbgArmController final : public FeedbackLaw {
 public:
  // `arm` is the controller's nominal model. Preconditions: settings.K3.size() == n, p > 0.
  TbgArmController(PlanarArm arm, TaskSpace task, const TimeBaseGenerator& tbg,
                   TbgArmSettings settings);

  const PlanarArm& arm() const { return arm_; }
  const TaskSpace& task() const { return task_; }
  const TimeBaseGenerator& tbg() const { return tbg_; }
  const TbgArmSettings& settings() const { return settings_; }

  // The TBG law (section 4.3) at (q, q', xi) with branch reference phi_prev. Returns false if
  // J M^-1 J^T could not be factorised (terms.condition is then infinite).
  bool CalcTbgLaw(const ConstVecRef& q, const ConstVecRef& qdot,
                  const TimeBaseGenerator::XiPair& xi, double phi_prev, TbgArmTerms& terms) const;
  // Same with 1 - xi formed from xi (tests, moderate xi).
  bool CalcTbgLaw(const ConstVecRef& q, const ConstVecRef& qdot, double xi, double phi_prev,
                  TbgArmTerms& terms) const {
    return CalcTbgLaw(q, qdot, TimeBaseGenerator::XiPair{xi, 1.0 - xi}, phi_prev, terms);
  }
  // The law on N links (q, q': n values), the products over the links written as loops so that
  // N = 3, 4 (fixed-size, unrolled) and Eigen::Dynamic give the same bits. Defined for those N.
  template <int N>
  bool CalcTbgLaw(const double* q, const double* qdot, const TimeBaseGenerator::XiPair& xi,
                  double phi_prev, TbgArmTermsN<N>& terms) const;
  // The same with the time scale a = tbg().TimeScale(xi, p) given (eq. 12).
  template <int N>
  bool CalcTbgLawAtScale(const double* q, const double* qdot, const TimeBaseGenerator::XiPair& xi,
                         double a, double phi_prev, TbgArmTermsN<N>& terms) const;
  // The law in three parts. CalcRequests: everything but the operational-space inversion and
  // the torques (kinematics, task, a, c, F_c, M, r and the task acceleration F_c - J'q' - J r).
  template <int N>
  void CalcRequests(const double* q, const double* qdot, const TimeBaseGenerator::XiPair& xi,
                    double a, double phi_prev, TbgArmTermsN<N>& terms) const;
  // M's factors, J M^-1 J^T, its condition, M_x and the task force f = M_x task_acc (eq. 25);
  // false when J M^-1 J^T cannot be inverted.
  template <int N>
  static bool CalcTaskForce(TbgArmTermsN<N>& terms);
  // h + g, tau* and tau (eqs. 49, 29) from the task force.
  template <int N>
  void CalcTorques(const double* qdot, TbgArmTermsN<N>& terms) const;
  // The plant's q'' under the law when the plant is the law's arm (N = 3, 4), from
  // CalcRequests' terms, and cond(J M^-1 J^T): M and h + g cancel, q'' = r + M^-1 J^T f, by
  // cofactors (symmetric_adjugate.h). False where CalcTaskForce would fail; the generic loop's
  // q'' to rounding.
  template <int N>
  static bool CalcMatchedAcceleration(const TbgArmTermsN<N>& terms, JointVectorN<N>& qddot,
                                      double& condition);
  // cond(J M^-1 J^T) at q (infinite if it cannot be factorised): the numerical-failure test.
  double CalcCondition(const ConstVecRef& q, double phi_prev) const;
  // Hold law (section 2.5): tau = h + g + M (-2 w q' - w^2 (q - q_sw)).
  void CalcHoldLaw(const ConstVecRef& q, const ConstVecRef& qdot, const ConstVecRef& q_sw,
                   VecRef tau) const;
  // The same on N links; M and h + g at q are left in M and hg for the plant.
  template <int N>
  void CalcHoldLaw(const double* q, const double* qdot, const JointVector& q_sw,
                   JointVectorN<N>& tau, JointMatrixN<N>& M, JointVectorN<N>& hg) const;
  // The hold law's reference acceleration q''_ref = -2 w q' - w^2 (q - q_sw) (section 2.5).
  template <int N>
  void CalcHoldAcceleration(const double* q, const double* qdot, const JointVector& q_sw,
                            JointVectorN<N>& qddot_ref) const;
  // Q and dQ/dq of the configured subtask (Q2 is not wrapped).
  double CalcSubtask(const ConstVecRef& q, const ArmKinematics& kin, VecRef grad) const;
  template <int N>
  double CalcSubtask(const double* q, const ArmKinematicsN<N>& kin, JointVectorN<N>& grad) const;

  // Controller.
  // xi, xi_dot, a, s, q1..qn, dq1..dqn, tau1..taun, ee_x, ee_y, task1, task2, ee_speed,
  // qdot_sq, Q2, Q3, phase (section 7).
  std::vector<ChannelInfo> channels() const override;
  std::unique_ptr<ControllerMemory> MakeMemory(const ConstVecRef& x0) const override;
  void CalcOutputs(double t, const ConstVecRef& x, const ConstVecRef& u,
                   const ControllerMemory& memory, VecRef out) const override;
  std::unique_ptr<Summarizer> MakeSummarizer() const override;

  // FeedbackLaw.
  void CalcInput(double t, const ConstVecRef& x, const ControllerMemory& memory,
                 VecRef u) const override;
  // TBG phase: xi - xi_sw. Hold phase before t_f: t_f - t ("t_f_reached"). Then never.
  double SwitchingFunction(double t, const ConstVecRef& x,
                           const ControllerMemory& memory) const override;
  void OnSwitch(double t, const ConstVecRef& x, ControllerMemory& memory,
                std::vector<Event>& events) const override;
  // Tracks phi_prev; reports a numerical failure when cond(J M^-1 J^T) > max_condition.
  std::string AfterStep(double t_prev, double t, const ConstVecRef& x, ControllerMemory& memory,
                        std::vector<Event>& events) const override;
  // With a TbgArmPlant of the same arm and TBG (3 or 4 links): the run on a fixed-size state whose
  // right-hand side is the closed loop's acceleration with the matched model's M and h + g
  // cancelled (q'' = r + M^-1 J^T f in the TBG phase, the reference acceleration in the hold),
  // so it forms neither the torques nor h + g; the generic loop's results to rounding. Its
  // samples' input and channels are CalcInput's and CalcOutputs' bits.
  SpecializedRun specialized_run(const Plant& plant) const override;

 private:
  template <int N>
  double CalcConditionOf(const double* q, double phi_prev) const;
  // The outputs' kinematic values at x (q, q') from the kinematics there (`task`: x at phi_prev).
  template <int N>
  static void FillSampleValues(const ArmKinematicsN<N>& kin, const double* qdot,
                               const Eigen::Vector2d& task, TbgArmMemory::SampleMemo& values);
  TbgArmMemory::SampleMemo CalcSampleValues(const ConstVecRef& x, double phi_prev) const;
  // The channels (CalcOutputs) at x with input u, xi there and the kinematic values `here`.
  void WriteOutputs(const ConstVecRef& x, const ConstVecRef& u, const TbgArmMemory& mem,
                    double xi, const TbgArmMemory::SampleMemo& here, VecRef out) const;
  // A sample of the specialised run: CalcInput's u then CalcOutputs' channels at x, their bits,
  // from one evaluation of the law (P: the TBG's powers, as in RunSpecialized).
  template <int N, class P>
  void Sample(const P& powers, const ConstVecRef& x, const ControllerMemory& memory, VecRef u,
              VecRef out) const;
  // P: the TBG's powers (time_base_generator.h), QuarterPowers for the presets' exponents.
  template <int N, class P>
  static SimStatus RunSpecialized(const SimulationModel& model, Sink& sink, RunControl* control);
  // xi from the plant's clock state (tbg_arm_plant.h); XiForLaw keeps a trial stage that looks
  // past the switch away from xi = 0, where a is infinite (section 2.4, pitfall 4).
  TimeBaseGenerator::XiPair XiOf(const ConstVecRef& x) const;
  TimeBaseGenerator::XiPair XiForLaw(const ConstVecRef& x) const;
  PlanarArm arm_;
  TaskSpace task_;
  TimeBaseGenerator tbg_;
  TbgArmSettings settings_;
  // K1 / K2, 1 / K2, 1 / K3 and 1 / p (eqs. 40, 48 and a'/a), formed once: the law multiplies
  // by them at every right-hand side instead of dividing.
  Eigen::Array2d k1_over_k2_, inv_k2_;
  double inv_p_ = 0.0;
  std::array<double, kMaxLinks> inv_k3_{};
};

}  // namespace rollout::core::arm
