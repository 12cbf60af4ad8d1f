// The arm presets of tbg-arm-unicycle.md sections 4.5 and 7. Each factory validates its
// parameters (errors name the parameter) and builds a TbgArmPlant under a TbgArmController.
#include "rollout/core/scenarios/builtin_list.h"

#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <boost/math/constants/constants.hpp>

#include "rollout/core/arm/planar_arm.h"
#include "rollout/core/arm/task_space.h"
#include "rollout/core/arm/tbg_arm_controller.h"
#include "rollout/core/arm/tbg_arm_plant.h"
#include "rollout/core/format.h"
#include "rollout/core/time_base_generator.h"

namespace rollout::core::arm {
namespace {

constexpr double kPi = boost::math::constants::pi<double>();

enum class Preset { kNoSubtask, kJointTarget, kManipulability, kPolarCircle };

bool IsPolar(Preset preset) { return preset == Preset::kPolarCircle; }

Subtask SubtaskOf(Preset preset) {
  switch (preset) {
    case Preset::kNoSubtask: return Subtask::kNone;
    case Preset::kJointTarget: return Subtask::kJointTarget;
    case Preset::kManipulability:
    case Preset::kPolarCircle: return Subtask::kManipulability;
  }
  return Subtask::kNone;
}

ParamSpec PositiveVector(std::string name, std::string unit, std::vector<double> def,
                         int min_length, int max_length, std::string description) {
  ParamSpec p = Vector(std::move(name), std::move(unit), std::move(def), 0.0, 1e6, min_length,
                       max_length, std::move(description));
  p.min_exclusive = true;
  return p;
}

ParamSpec OpenUnit(std::string name, double def, std::string description) {
  ParamSpec p = Number(std::move(name), "1", def, 0.0, 1.0, std::move(description));
  p.min_exclusive = true;
  p.max_exclusive = true;
  return p;
}

// Section 4.5 and 7: defaults are the note's values.
std::vector<ParamSpec> Params(Preset preset) {
  const bool polar = IsPolar(preset);
  const int n = polar ? 4 : 3;
  std::vector<double> l, m, lc, I, q0, x_target;
  if (polar) {  // Table II
    l = {0.2, 0.2, 0.2, 0.2};
    m = {1.57, 1.57, 1.57, 1.57};
    lc = {0.1, 0.1, 0.1, 0.1};
    I = {0.8, 0.8, 0.8, 0.8};
    q0 = {0.0, kPi / 6, kPi / 3, kPi / 3};
    x_target = {2 * kPi, 0.2};
  } else {  // Table I
    l = {1.0, 1.5, 0.5};
    m = {0.8, 1.2, 0.4};
    lc = {0.4, 0.6, 0.25};
    I = {0.06666, 0.22500, 0.00833};
    q0 = {kPi, -11 * kPi / 12, -kPi / 3};
    x_target = {0.0, 1.5};
  }
  std::vector<ParamSpec> p = {
      PositiveNumber("t_f", "s", 5.0, 100.0, "requested arrival time (eq. 7)"),
      OpenUnit("beta", 0.75, "TBG exponent, both ends (beta1 = beta2, eq. 6)"),
      PositiveNumber("p", "1", 8.0, 1000.0,
                     "time-scale exponent a = -p xi'/xi (eq. 12); > 2 (1 - beta) / (1 - "
                     "sqrt(max(0, 1 - 4 K1/K2))) (section 3.3)"),
      Number("k_c", "1", 1.0, 0.0, 1e6, "subtask weight, zeta = +-k_c xi^2 (eq. 47)"),
      Number("eps", "1", 1e-4, 1e-8, 0.5, "xi(0) = 1 - eps (section 2.4, pitfall 3: >= 1e-8)"),
      Choice("gamma_mode", "exact", {"exact", "paper"},
             "exact: xi = 0 at t_f; paper: gamma = B / t_f (eq. 8)"),
      Number("g0", "m/s^2", 0.0, -100.0, 100.0, "gravity along -y (0: horizontal plane)"),
      Number("xi_sw", "1", 1e-6, 1e-12, 0.1, "terminal hold when xi <= xi_sw (section 2.5)"),
      PositiveNumber("omega_hold", "rad/s", 20.0, 1000.0, "terminal-hold bandwidth"),
      PositiveVector("l", "m", l, 2, kMaxLinks, "link lengths (one per joint of q0)"),
      PositiveVector("m", "kg", m, 2, kMaxLinks, "link masses"),
      Vector("lc", "m", lc, 0.0, 1e6, 2, kMaxLinks, "centre-of-mass distances from the joints"),
      Vector("I", "kg m^2", I, 0.0, 1e6, 2, kMaxLinks, "link inertias about the centres of mass"),
      Vector("q0", "rad", q0, -100.0, 100.0, 2, kMaxLinks,
             "initial joint angles (relative); its length sets the number of links"),
      Vector("x_target", polar ? "rad, m" : "m", x_target, -100.0, 100.0, 2, 2,
             polar ? "target (phi*, d*) about the pole" : "target end-effector position x*"),
      PositiveVector("K1", "1", {0.25, 0.25}, 2, 2, "task stiffness diagonal (eq. 40)"),
      PositiveVector("K2", "1", {1.0, 1.0}, 2, 2, "task damping diagonal (eq. 40)"),
      PositiveVector("K3", "1", std::vector<double>(static_cast<size_t>(n), 1.0), 2, kMaxLinks,
                     "joint damping diagonal (eq. 48), one per joint"),
      Number("duration", "s", 0.0, 0.0, 1000.0, "length of the run; 0: t_f + 1 s"),
      PositiveNumber("output_dt", "s", 0.01, 1.0, "sample spacing"),
      PositiveNumber("rtol", "1", 1e-10, 1e-2, "relative tolerance of Dormand-Prince 5(4)"),
      PositiveNumber("atol", "1", 1e-10, 1e-2, "absolute tolerance of Dormand-Prince 5(4)"),
      PositiveNumber("max_step", "s", 0.01, 1.0, "integrator step cap (section 6)"),
  };
  if (preset == Preset::kJointTarget) {
    p.push_back(Number("q1_target", "rad", 5 * kPi / 6, -100.0, 100.0,
                       "joint-1 target q1* of Q2 = 1/2 (q1* - q1)^2 (eq. 51)"));
  }
  if (polar) {
    p.push_back(Vector("P", "m", {0.0, 0.4}, -100.0, 100.0, 2, 2, "pole of the polar task"));
  }
  return p;
}

Status SameLength(const ParamSet& ps, const char* name, size_t n) {
  const size_t len = ps.vector(name).size();
  if (len == n) return Status::Ok();
  return Status::Invalid(name, "must have " + std::to_string(n) +
                                   " elements, one per joint of q0 (got " + std::to_string(len) +
                                   ")");
}

Eigen::Vector2d Vec2(const std::vector<double>& v) { return {v[0], v[1]}; }

Result<SimulationModel> Build(Preset preset, const ParamSet& ps) {
  const std::vector<double>& q0v = ps.vector("q0");
  const size_t n = q0v.size();
  for (const char* name : {"l", "m", "lc", "I", "K3"}) {
    if (Status s = SameLength(ps, name, n); !s.ok()) return s;
  }
  LinkTable links{ps.vector("l"), ps.vector("m"), ps.vector("lc"), ps.vector("I")};
  if (Status s = links.Validate(); !s.ok()) return s;

  TbgParams tbg_params;
  tbg_params.t_f = ps.number("t_f");
  tbg_params.beta1 = tbg_params.beta2 = ps.number("beta");
  tbg_params.eps = ps.number("eps");
  tbg_params.gamma_mode = ps.choice("gamma_mode") == "paper" ? GammaMode::kPaper
                                                              : GammaMode::kExact;
  if (Status s = tbg_params.Validate(); !s.ok()) {
    const bool beta = s.field() == "beta1" || s.field() == "beta2";
    return Status::Invalid(beta ? "beta" : s.field(), s.message());
  }
  const TimeBaseGenerator tbg(tbg_params);

  TbgArmSettings settings;
  settings.x_target = Vec2(ps.vector("x_target"));
  settings.K1 = Vec2(ps.vector("K1"));
  settings.K2 = Vec2(ps.vector("K2"));
  settings.K3 = ps.vector("K3");
  settings.p = ps.number("p");
  settings.k_c = ps.number("k_c");
  settings.subtask = SubtaskOf(preset);
  if (ps.has("q1_target")) settings.q1_target = ps.number("q1_target");
  settings.xi_sw = ps.number("xi_sw");
  settings.omega_hold = ps.number("omega_hold");

  // Section 3.3: x -> x* and x' -> 0 at t_f need lambda_slow > 1 - beta1.
  for (int i = 0; i < 2; ++i) {
    const double D = 4.0 * settings.K1[i] / settings.K2[i] - 1.0;
    const double bound = 2.0 * (1.0 - tbg_params.beta1) / (D >= 0 ? 1.0 : 1.0 - std::sqrt(-D));
    if (!(settings.p > bound)) {
      return Status::Invalid("p", "must be > " + FormatNumber(bound, 6) +
                                      " so that the task velocity vanishes at t_f (section "
                                      "3.3; beta = " + FormatNumber(tbg_params.beta1) +
                                      ", K1/K2 = " +
                                      FormatNumber(settings.K1[i] / settings.K2[i]) + ")");
    }
  }

  const TaskSpace task = IsPolar(preset) ? TaskSpace::Polar(Vec2(ps.vector("P")))
                                         : TaskSpace::Cartesian();
  const double g0 = ps.number("g0");
  auto plant = std::make_shared<TbgArmPlant>(PlanarArm(links, g0), tbg);
  auto law = std::make_shared<TbgArmController>(PlanarArm(links, g0), task, tbg, settings);

  const Eigen::VectorXd q0 = Eigen::Map<const Eigen::VectorXd>(q0v.data(), static_cast<Eigen::Index>(n));
  const Eigen::VectorXd qdot0 = Eigen::VectorXd::Zero(q0.size());
  if (IsPolar(preset)) {
    const Eigen::Vector2d pole = Vec2(ps.vector("P"));
    if (!((law->arm().EndEffector(q0) - pole).norm() > 1e-6)) {
      return Status::Invalid("q0", "puts the end effector at the pole P: the polar task is "
                                   "singular there");
    }
    if (!(settings.x_target.y() > 0)) {
      return Status::Invalid("x_target/1", "the target distance from the pole must be > 0 m");
    }
  }
  TbgArmTerms terms;
  if (!law->CalcTbgLaw(q0, qdot0, tbg.xi0(), task.InitialPhi(law->arm().EndEffector(q0)),
                       terms) ||
      terms.condition > settings.max_condition) {
    return Status::Invalid("q0", "is a singular posture for the task (cond(J M^-1 J^T) = " +
                                     FormatNumber(terms.condition, 4) + ")");
  }

  SimulationModel model;
  model.plant = plant;
  model.law = law;
  model.x0 = plant->InitialState(q0, qdot0);
  const double duration = ps.number("duration");
  model.t_end = duration > 0 ? duration : tbg_params.t_f + 1.0;
  model.integration.rel_tol = ps.number("rtol");
  model.integration.abs_tol = ps.number("atol");
  model.integration.max_step = ps.number("max_step");
  model.integration.output_dt = ps.number("output_dt");
  return model;
}

Scenario Make(Preset preset, std::string id, std::string controller, std::string title,
              std::string figures, std::string description) {
  Scenario s;
  s.info.id = std::move(id);
  s.info.system = "arm";
  s.info.controller = std::move(controller);
  s.info.title = std::move(title);
  s.info.figures = std::move(figures);
  s.info.description = std::move(description);
  s.info.params = Params(preset);
  s.build = [preset](const ParamSet& ps) { return Build(preset, ps); };
  return s;
}

}  // namespace

Scenario NoSubtaskScenario() {
  return Make(Preset::kNoSubtask, "arm3.no_subtask", "TbgArmController (Q1: no subtask)",
              "3-link arm, straight-line reach, no subtask", "Figs. 6(a), 7, 8",
              "The end effector moves on a straight line from x0 to x* = (0, 1.5) m with a "
              "bell-shaped speed profile and arrives at exactly t_f (tbg-arm-unicycle.md 4.5).");
}

Scenario JointTargetScenario() {
  return Make(Preset::kJointTarget, "arm3.joint1_target", "TbgArmController (Q2: joint 1 target)",
              "3-link arm, reach while driving joint 1 towards q1*", "Figs. 6(b), 7(a)",
              "Same reach; the null-space law descends Q2 = 1/2 (q1* - q1)^2 with q1* = 5 pi/6 "
              "(tbg-arm-unicycle.md 4.5).");
}

Scenario ManipulabilityScenario() {
  return Make(Preset::kManipulability, "arm3.manipulability",
              "TbgArmController (Q3: manipulability)",
              "3-link arm, reach while maximising manipulability", "Figs. 6(c), 7(b)",
              "Same reach; the null-space law ascends Yoshikawa's manipulability "
              "w = sqrt(det(J J^T)) (tbg-arm-unicycle.md 4.5).");
}

Scenario PolarCircleScenario() {
  return Make(Preset::kPolarCircle, "arm4.polar_circle",
              "TbgArmController (polar task, Q3: manipulability)",
              "4-link arm, one turn round a circle in polar task coordinates", "Fig. 9",
              "Task x = (phi, d) about the pole P = (0, 0.4) m: phi goes from 0 to 2 pi at "
              "d = 0.2 m, so the end effector runs once round the circle while the null-space "
              "law maximises manipulability (tbg-arm-unicycle.md 4.5).");
}

}  // namespace rollout::core::arm
