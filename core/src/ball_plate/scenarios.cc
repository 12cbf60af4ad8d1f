// Ball-plate scenario schemas and factories (ball-plate.md section 13).
#include "rollout/core/ball_plate/scenarios.h"

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "rollout/core/ball_plate/chart.h"
#include "rollout/core/ball_plate/coordinate_change.h"
#include "rollout/core/ball_plate/orientation_control.h"
#include "rollout/core/ball_plate/plant.h"
#include "rollout/core/ball_plate/position_control.h"
#include "rollout/core/ball_plate/simultaneous_control.h"
#include "rollout/core/format.h"

namespace rollout::core::ball_plate {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMaxRk4Step = 1e-3;  // section 1.3
constexpr double kMaxPeriods = 1e7;

enum class Kind { kPosition, kOrientation, kSimultaneous };

// The verified values of one preset (sections 4, 5, 6.4, 9).
struct Preset {
  std::string id, title, figures, description;
  Kind kind = Kind::kPosition;
  double xb0 = 0, yb0 = 0, xp0 = 0, yp0 = 0, phi0 = 0, u0 = 0, v0 = 0, psi0 = 0;
  double rho_n = 0.05, rho_true = 0.05, l = 0.05;
  std::vector<double> Q, R;
  double alpha = 0, L = 5, Th = 5, Ts = 1e-3;
  double eps_stop = 1e-3;
  double max_cycles = 30, n_min = 2;
  double T_avg = 0.2, noise_std = 0, seed = 0;
  double duration = 40, output_dt = 0.01;
};

const char* TauUnit(Kind k) { return k == Kind::kOrientation ? "m" : "rad"; }

ScenarioInfo MakeInfo(const Preset& p) {
  // (Strings are move-assigned from std::string temporaries in the presets below: GCC 12 at -O3
  // reports a false -Wrestrict on assigning a short literal to a copied string, PR 105329.)
  ScenarioInfo info;
  info.id = p.id;
  info.system = "ball_plate";
  info.controller = p.kind == Kind::kPosition      ? "TimeStateController (position)"
                    : p.kind == Kind::kOrientation ? "TimeStateController (orientation)"
                                                   : "TimeStateController (simultaneous)";
  info.title = p.title;
  info.figures = p.figures;
  info.description = p.description;
  const std::string tu = TauUnit(p.kind);
  auto& v = info.params;
  v.push_back(Number("xb0", "m", p.xb0, -1, 1, "initial ball centre x"));
  v.push_back(Number("yb0", "m", p.yb0, -1, 1, "initial ball centre y"));
  v.push_back(Number("xp0", "m", p.xp0, -1, 1, "initial plate centre x"));
  v.push_back(Number("yp0", "m", p.yp0, -1, 1, "initial plate centre y"));
  v.push_back(Number("phi0", "rad", p.phi0, -2 * kPi, 2 * kPi, "initial plate angle"));
  ParamSpec u0 = Number("u0", "rad", p.u0, -kPi / 2, kPi / 2,
                        "initial latitude of the contact point (chart singular at the poles)");
  u0.min_exclusive = u0.max_exclusive = true;
  v.push_back(u0);
  v.push_back(Number("v0", "rad", p.v0, -kPi, kPi, "initial west longitude of the contact point"));
  v.push_back(Number("psi0", "rad", p.psi0, -kPi, kPi, "initial meridian angle psi"));
  v.push_back(PositiveNumber("rho_n", "m", p.rho_n, 1, "controller's nominal ball radius"));
  v.push_back(PositiveNumber("rho_true", "m", p.rho_true, 1, "plant's true ball radius"));
  if (p.kind == Kind::kSimultaneous) {
    v.push_back(PositiveNumber("l", "m", p.l, 1, "virtual-centre offset from the plate centre"));
  }
  const int n = static_cast<int>(p.Q.size()), m = static_cast<int>(p.R.size());
  v.push_back(Vector("Q", "1", p.Q, 0, 1e9, n, n,
                     "diagonal of the LQ state weight on xi (section " +
                         std::string(p.kind == Kind::kPosition      ? "4"
                                     : p.kind == Kind::kOrientation ? "5"
                                                                    : "6.4") +
                         "), in the units of xi"));
  ParamSpec R = Vector("R", "1", p.R, 0, 1e9, m, m, "diagonal of the LQ input weight on mu");
  R.min_exclusive = true;
  v.push_back(R);
  v.push_back(Number("alpha", "1/" + tu, p.alpha, 0, 1e3,
                     "prescribed degree of stability per unit of tau (0 = plain LQ)"));
  v.push_back(PositiveNumber("L", tu, p.L, 100, "time-scale amplitude"));
  v.push_back(PositiveNumber("Th", "s", p.Th, 1e3, "duration of each forward/backward phase"));
  ParamSpec Ts = Number("Ts", "s", p.Ts, 1e-4, 1, "control period (zero-order hold)");
  v.push_back(Ts);
  v.push_back(PositiveNumber("eps_stop", "1", p.eps_stop, 1, "stop threshold on max(e_c, e_u)"));
  v.push_back(Integer("max_cycles", p.max_cycles, 1, 1e5, "stop after this many cycles"));
  v.push_back(Integer("n_min", p.n_min, 1, 1e5, "minimum cycles between coordinate changes"));
  v.push_back(PositiveNumber("T_avg", "s", p.T_avg, 1e3,
                             "regression window at the end of each backward phase"));
  v.push_back(Number("noise_std", "1", p.noise_std, 0, 1,
                     "std of the Gaussian measurement noise on the 8 controller-frame "
                     "coordinates (m for positions, rad for angles)"));
  v.push_back(Integer("seed", p.seed, 0, 9007199254740992.0, "seed of the measurement noise"));
  v.push_back(PositiveNumber("duration", "s", p.duration, 1e5,
                             "end of the run unless the supervisor stops earlier"));
  v.push_back(Number("output_dt", "s", p.output_dt, 0, 100,
                     "spacing of logged samples, a multiple of Ts (0 = every period)"));
  return info;
}

bool IsMultiple(double value, double step) {
  const double r = value / step;
  return std::round(r) >= 1 && std::abs(r - std::round(r)) <= 1e-9 * r;
}

Eigen::MatrixXd Diagonal(const std::vector<double>& d) {
  return Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size()))
      .asDiagonal();
}

Result<SimulationModel> Build(Kind kind, const ParamSet& ps) {
  TimeStateConfig c;
  c.Ts = ps.number("Ts");
  c.Th = ps.number("Th");
  c.L = ps.number("L");
  c.rho_n = ps.number("rho_n");
  c.T_avg = ps.number("T_avg");
  c.eps_stop = ps.number("eps_stop");
  c.max_cycles = ps.integer("max_cycles");
  c.n_min = ps.integer("n_min");
  c.noise_std = ps.number("noise_std");
  const double duration = ps.number("duration");
  const double output_dt = ps.number("output_dt");

  if (!IsMultiple(c.Th, c.Ts)) {
    return Status::Invalid("Th", "must be a multiple of Ts = " + FormatNumber(c.Ts) + " s");
  }
  if (c.T_avg < 2 * c.Ts * (1 - 1e-9) || c.T_avg > c.Th * (1 + 1e-9)) {
    return Status::Invalid("T_avg", "must be in [2 Ts, Th] = [" + FormatNumber(2 * c.Ts) + ", " +
                                        FormatNumber(c.Th) + "] s");
  }
  if (output_dt != 0 && !IsMultiple(output_dt, c.Ts)) {
    return Status::Invalid("output_dt",
                           "must be 0 or a multiple of Ts = " + FormatNumber(c.Ts) + " s");
  }
  if (duration / c.Ts > kMaxPeriods) {
    return Status::Invalid("duration", "must be at most " + FormatNumber(kMaxPeriods) +
                                           " control periods (" +
                                           FormatNumber(kMaxPeriods * c.Ts) + " s)");
  }

  const Eigen::Vector2d b0(ps.number("xb0"), ps.number("yb0"));
  const Eigen::Vector2d p0(ps.number("xp0"), ps.number("yp0"));
  const double phi0 = ps.number("phi0");
  const Chart chart0{ps.number("u0"), ps.number("v0"), ps.number("psi0")};

  // The first forward phase runs tau from its initial value up to L (section 3).
  if (kind == Kind::kOrientation) {
    c.change_at_start = chart0.v != 0.0;
    const double A0 = c.change_at_start ? Lemma4Angle(chart0.u, chart0.v) : 0.0;
    const double tau0 = (Rot(A0) * b0).y();
    if (!(tau0 < c.L)) {
      return Status::Invalid("yb0", "the initial time scale yb_c = " + FormatNumber(tau0) +
                                        " m must be below L = " + FormatNumber(c.L) + " m");
    }
  } else if (!(phi0 < c.L)) {
    return Status::Invalid("phi0", "must be below L = " + FormatNumber(c.L) + " rad");
  }

  const Eigen::MatrixXd Q = Diagonal(ps.vector("Q"));
  const Eigen::MatrixXd R = Diagonal(ps.vector("R"));
  const double alpha = ps.number("alpha");
  std::shared_ptr<const TimeStateController> controller;
  Status design;
  auto take = [&](auto result) {
    if (result.ok()) {
      controller = *result;
    } else {
      design = result.status();
    }
  };
  switch (kind) {
    case Kind::kPosition: take(PositionController::Create(c, Q, R, alpha)); break;
    case Kind::kOrientation: take(OrientationController::Create(c, Q, R, alpha)); break;
    case Kind::kSimultaneous:
      take(SimultaneousController::Create(c, ps.number("l"), Q, R, alpha));
      break;
  }
  if (!design.ok()) {
    const std::string field = design.field().empty() ? "Q" : design.field();
    return Status::Invalid(field, "LQ design (Q, R, alpha) failed: " + design.message());
  }

  SimulationModel model;
  model.plant = std::make_shared<BallPlatePlant>(ps.number("rho_true"));
  model.sampled = controller;
  model.x0 = BallPlatePlant::MakeState(b0, p0, phi0, RFromChart(chart0));
  model.t_end = duration;
  model.integration.fixed_step = c.Ts / std::ceil(c.Ts / kMaxRk4Step - 1e-9);
  model.integration.output_dt = output_dt;
  model.seed = static_cast<std::uint64_t>(ps.number("seed"));
  return model;
}

Scenario MakeScenario(const Preset& p) {
  const Kind kind = p.kind;
  return Scenario{MakeInfo(p), [kind](const ParamSet& ps) { return Build(kind, ps); }};
}

Preset SimultaneousPreset() {
  Preset p;
  p.kind = Kind::kSimultaneous;
  p.xb0 = 0.04;
  p.yb0 = -0.03;
  p.xp0 = -0.02;
  p.yp0 = 0.03;
  p.u0 = 0.3;
  p.v0 = 0.2;
  p.psi0 = -0.3;
  p.Q = {400, 400, 400, 400, 1, 1};  // diag(1/l^2 x4, 1, 1)
  p.R = {400, 400};                  // (1/l^2) I2
  p.alpha = 0.5;
  p.L = 5;
  p.Th = 2.5;
  return p;
}

}  // namespace

Scenario PositionScenario() {
  Preset p;
  p.id = std::string("ball_plate.position");
  p.title = std::string("Ball-plate: position control");
  p.figures = std::string("Figs. 4-6");
  p.description = std::string(
      "Time-state control with tau = phi drives the ball and plate centres to the origin and "
      "the plate angle to 0 (ball-plate.md section 4); converged after 2 cycles (20 s).");
  p.kind = Kind::kPosition;
  p.xb0 = 0.10;
  p.yb0 = -0.05;
  p.xp0 = -0.05;
  p.yp0 = 0.10;
  p.Q = {1, 1, 1, 1};
  p.R = {0.03, 0.03};
  p.alpha = 0;
  p.L = 5;
  p.Th = 5;
  return MakeScenario(p);
}

Scenario OrientationScenario() {
  Preset p;
  p.id = std::string("ball_plate.orientation");
  p.title = std::string("Ball-plate: orientation control");
  p.figures = std::string("Figs. 8-14");
  p.description = std::string(
      "The plate only translates; tau = yb drives the ball attitude to u = v = psi = 0 with one "
      "Lemma-4 coordinate change at 20 s, converged at 30 s (ball-plate.md section 5). A "
      "non-zero v0 adds one change at t = 0.");
  p.kind = Kind::kOrientation;
  p.u0 = 0.5;
  p.psi0 = 0.5;
  p.Q = {1, 1, 400};  // diag(1, 1, 1/rho_n^2)
  p.R = {0.1};
  p.alpha = 5;
  p.L = 0.25;
  p.Th = 5;
  return MakeScenario(p);
}

Scenario SimultaneousScenario() {
  Preset p = SimultaneousPreset();
  p.id = std::string("ball_plate.simultaneous");
  p.title = std::string("Ball-plate: simultaneous control of position and orientation");
  p.figures = std::string("Figs. 18-27");
  p.description = std::string(
      "All 8 states with a virtual centre and the unified time scale tau = phi; coordinate "
      "changes at 10 s and 20 s, converged at 25 s (ball-plate.md section 6).");
  return MakeScenario(p);
}

Scenario SimultaneousRadiusErrorScenario() {
  Preset p = SimultaneousPreset();
  p.id = std::string("ball_plate.simultaneous_radius_error");
  p.title = std::string("Ball-plate: simultaneous control, ball radius +50 %");
  p.figures = std::string("Sec. VI-D (no figure)");
  p.description = std::string(
      "The simultaneous controller (nominal radius 0.05 m) on a 0.075 m ball without noise: "
      "changes at 10 s and 20 s, stop at 25 s (ball-plate.md section 9).");
  p.rho_true = 0.075;
  p.max_cycles = 16;
  p.duration = 100;
  return MakeScenario(p);
}

Scenario SimultaneousPerturbedScenario() {
  Preset p = SimultaneousPreset();
  p.id = std::string("ball_plate.simultaneous_perturbed");
  p.title = std::string("Ball-plate: simultaneous control, radius +50 % and measurement noise");
  p.figures = std::string("Figs. 28-33");
  p.description = std::string(
      "Radius 0.075 m against the nominal 0.05 m and Gaussian noise of std 0.002 on the 8 "
      "measured coordinates; converges into a noise band and ends at max_cycles = 16 (80 s) "
      "(ball-plate.md section 9).");
  p.rho_true = 0.075;
  p.noise_std = 0.002;
  p.max_cycles = 16;
  p.duration = 100;
  return MakeScenario(p);
}

}  // namespace rollout::core::ball_plate
