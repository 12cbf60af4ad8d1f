// Unicycle scenario schemas and factories (tbg-arm-unicycle.md sections 5.5 and 7).
//
// Parameter conventions shared by the TBG scenarios:
//  * `beta` sets both exponents of the symmetric TBG; `beta1` / `beta2` (default 0 = "same as
//    beta") override it individually. The more specific parameter wins: {beta = 0.5,
//    beta1 = 0.75} gives (beta1, beta2) = (0.75, 0.5).
//  * `p` must satisfy the velocity condition p > 2 (1 - beta1) (section 3.3).
//  * `xi_sw` = 0 means the note's default: 1e-12, or 1e-14 when p < 2 (section 2.5).
//  * `output_dt` = 0 means t_f / 200; `duration` = 0 means 1.2 t_f (the hold after t_f shows).
//  * The initial pose is one vector `x0` = (x [m], y [m], theta [rad]); circle_start builds it
//    from `radius`, `start_angle_deg` and `theta0` instead.
// Integration (section 6): Dormand-Prince with abs = rel = 1e-10, max step t_f / 200 and a first
// step of 1e-10 s (the near-singular starts have a microsecond-scale speed spike, section 5.3).
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "rollout/core/format.h"
#include "rollout/core/scenarios/builtin_list.h"
#include "rollout/core/time_base_generator.h"
#include "rollout/core/unicycle/canudas_de_wit_law.h"
#include "rollout/core/unicycle/coordinates.h"
#include "rollout/core/unicycle/plant.h"
#include "rollout/core/unicycle/tbg_law.h"

namespace rollout::core::unicycle {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kPoseLimit = 1e3;    // |x0|, |y0| [m]
constexpr double kDurationMargin = 1.2;
constexpr double kSamplesPerTf = 200;  // output_dt and max step t_f / 200 (section 6)
constexpr double kFirstStep = 1e-10;
constexpr double kNearSingularShift = 1e-3;  // the paper's near-singular starts (section 5.5)

IntegrationOptions Integration(double t_f, double output_dt) {
  IntegrationOptions o;
  o.abs_tol = 1e-10;
  o.rel_tol = 1e-10;
  o.max_step = t_f / kSamplesPerTf;
  o.first_step = kFirstStep;
  o.output_dt = output_dt > 0.0 ? output_dt : t_f / kSamplesPerTf;
  return o;
}

double Duration(const ParamSet& ps, double t_f) {
  const double d = ps.number("duration");
  return d > 0.0 ? d : kDurationMargin * t_f;
}

ParamSpec PoseParam(std::vector<double> def) {
  return Vector("x0", "m, m, rad", std::move(def), -kPoseLimit, kPoseLimit, 3, 3,
                "initial pose (x [m], y [m], theta [rad])");
}

void AddRunParams(std::vector<ParamSpec>& v, const std::string& t_f_doc) {
  // t_f >= 1 ms: the max step is t_f / 200 (section 6), which underflows to 0 for a tiny t_f
  // (5e-324) and would then be refused under another name (max_step).
  v.push_back(Number("t_f", "s", 1.0, 1e-3, 100.0, t_f_doc));
  ParamSpec out = Number("output_dt", "s", 0.0, 0.0, 10.0, "sample spacing; 0 = t_f / 200");
  v.push_back(out);
  v.push_back(Number("duration", "s", 0.0, 0.0, 1e4, "simulated time; 0 = 1.2 t_f"));
}

std::vector<ParamSpec> TbgParamSpecs() {
  std::vector<ParamSpec> v;
  AddRunParams(v, "planned arrival time of the TBG (eqs. 7, 8)");
  ParamSpec beta = Number("beta", "1", 0.75, 0.0, 1.0,
                          "TBG exponent, sets beta1 and beta2 (eq. 6) unless they are given");
  beta.min_exclusive = beta.max_exclusive = true;
  v.push_back(beta);
  ParamSpec beta1 = Number("beta1", "1", 0.0, 0.0, 1.0,
                           "end exponent of the generalised TBG (eq. 83); 0 = beta");
  beta1.max_exclusive = true;
  v.push_back(beta1);
  ParamSpec beta2 = Number("beta2", "1", 0.0, 0.0, 1.0,
                           "start exponent of the generalised TBG (eq. 83); 0 = beta");
  beta2.max_exclusive = true;
  v.push_back(beta2);
  v.push_back(PositiveNumber("p", "1", 2.0, 100.0,
                             "time-scale exponent: r = r0 (xi/xi0)^(p/2); p > 2 (1 - beta1)"));
  ParamSpec eps = Number("eps", "1", 1e-4, 0.0, 0.5, "xi(0) = 1 - eps");
  eps.min_exclusive = eps.max_exclusive = true;
  v.push_back(eps);
  v.push_back(Choice("gamma_mode", "exact", {"exact", "paper"},
                     "exact: xi reaches 0 at t_f; paper: gamma = B / t_f (eq. 8)"));
  ParamSpec xi_sw = Number("xi_sw", "1", 0.0, 0.0, 0.5,
                           "terminal hold at xi = xi_sw; 0 = 1e-12 (1e-14 when p < 2)");
  xi_sw.max_exclusive = true;
  v.push_back(xi_sw);
  return v;
}

// Reads and cross-validates the TBG parameters; errors name the field.
struct TbgSetup {
  TbgParams params;
  double p = 2.0;
  double xi_sw = 1e-12;
};

Result<TbgSetup> ReadTbg(const ParamSet& ps) {
  TbgSetup s;
  const double beta = ps.number("beta");
  s.params.t_f = ps.number("t_f");
  s.params.beta1 = ps.number("beta1") > 0.0 ? ps.number("beta1") : beta;
  s.params.beta2 = ps.number("beta2") > 0.0 ? ps.number("beta2") : beta;
  s.params.eps = ps.number("eps");
  s.params.gamma_mode = ps.choice("gamma_mode") == "paper" ? GammaMode::kPaper : GammaMode::kExact;
  if (Status st = s.params.Validate(); !st.ok()) return st;
  s.p = ps.number("p");
  const double p_min = 2.0 * (1.0 - s.params.beta1);
  if (!(s.p > p_min)) {
    return Status::Invalid("p", "must be > 2 (1 - beta1) = " + FormatNumber(p_min) +
                                    " so that v -> 0 at t_f (section 3.3)");
  }
  const double xi_sw = ps.number("xi_sw");
  s.xi_sw = xi_sw > 0.0 ? xi_sw : (s.p < 2.0 ? 1e-14 : 1e-12);
  if (!(s.xi_sw < 1.0 - s.params.eps)) {
    return Status::Invalid("xi_sw", "must be < xi0 = 1 - eps");
  }
  return s;
}

Result<SimulationModel> BuildTbgModel(const ParamSet& ps, double x0, double y0, double theta0,
                                      const std::string& start_field) {
  Result<TbgSetup> setup = ReadTbg(ps);
  if (!setup.ok()) return setup.status();
  if (Status st = CheckStart(x0, y0, theta0, start_field); !st.ok()) return st;
  const TimeBaseGenerator tbg(setup->params);
  auto plant = std::make_shared<UnicyclePlant>(tbg);
  SimulationModel m;
  m.law = std::make_shared<UnicycleTbgLaw>(tbg, setup->p, setup->xi_sw);
  m.x0 = plant->InitialState(x0, y0, theta0);
  m.plant = plant;
  m.t_end = Duration(ps, setup->params.t_f);
  m.integration = Integration(setup->params.t_f, ps.number("output_dt"));
  return m;
}

ScenarioInfo Info(std::string id, std::string controller, std::string title, std::string figures,
                  std::string description, std::vector<ParamSpec> params) {
  ScenarioInfo info;
  info.id = std::move(id);
  info.system = "unicycle";
  info.controller = std::move(controller);
  info.title = std::move(title);
  info.figures = std::move(figures);
  info.description = std::move(description);
  info.params = std::move(params);
  return info;
}

const char* kTbgController = "UnicycleTbgLaw (eq. 72)";

Result<SimulationModel> BuildFromPose(const ParamSet& ps) {
  const std::vector<double>& x0 = ps.vector("x0");
  return BuildTbgModel(ps, x0[0], x0[1], x0[2], "x0");
}

// cos and sin of an angle in degrees, exact at multiples of 90 degrees.
void CosSinDeg(double deg, double& c, double& s) {
  const double q = deg / 90.0;
  if (q == std::round(q)) {
    const int k = ((static_cast<int>(std::round(q)) % 4) + 4) % 4;
    const double cs[4] = {1, 0, -1, 0};
    c = cs[k];
    s = cs[(k + 3) % 4];
    return;
  }
  c = std::cos(deg * kPi / 180.0);
  s = std::sin(deg * kPi / 180.0);
}

std::vector<double> TbgShapePose() { return {5.0 * std::sqrt(2.0), 5.0 * std::sqrt(2.0), kPi / 2}; }

}  // namespace

// Start on the circle of radius R at angle phi with heading theta0. A start with |b1| < 1e-9 is
// replaced by the paper's near-singular start (section 5.5): moved 1 mm along the heading for
// start angles in [0, 180) degrees and against it for [180, 360), which gives (10, 1e-3) and
// (-10, -1e-3) for theta0 = pi/2 and (1e-3, 10), (-1e-3, -10) for theta0 = 0, with b1 = 1e-4.
void CircleStart(double radius, double angle_deg, double theta0, double& x, double& y) {
  double c = 0, s = 0;
  CosSinDeg(angle_deg, c, s);
  x = radius * c;
  y = radius * s;
  if (std::abs(CalcCoordinates(x, y, theta0).b1) < kStartB1Min) {
    double ch = 0, sh = 0;
    CosSinDeg(theta0 * 180.0 / kPi, ch, sh);
    const double sign = std::fmod(std::fmod(angle_deg, 360.0) + 360.0, 360.0) < 180.0 ? 1.0 : -1.0;
    x += sign * kNearSingularShift * ch;
    y += sign * kNearSingularShift * sh;
  }
}

Scenario StraightScenario() {
  std::vector<ParamSpec> params = TbgParamSpecs();
  params.push_back(PoseParam({-10.0, 0.0, 0.0}));
  return {Info("unicycle.straight", kTbgController, "Straight-line approach to the target",
               "Figs. 12-13",
               "Starts on the x axis heading along it: y, theta and w stay exactly 0 and "
               "x = x0 (xi/xi0)^(p/2) (eq. 79); the speed is the TBG's bell. The paper shows "
               "t_f = 1, 2 and 3 s.",
               std::move(params)),
          BuildFromPose};
}

Scenario CircleStartScenario() {
  std::vector<ParamSpec> params = TbgParamSpecs();
  params.push_back(Number("start_angle_deg", "deg", 30.0, 0.0, 360.0,
                          "polar angle of the start on the circle"));
  params.back().max_exclusive = true;
  params.push_back(Number("theta0", "rad", kPi / 2, -2 * kPi, 2 * kPi,
                          "initial heading (pi/2 in Fig. 14, 0 in Fig. 15)"));
  params.push_back(PositiveNumber("radius", "m", 10.0, kPoseLimit, "radius of the start circle"));
  return {Info("unicycle.circle_start", kTbgController, "Starts on a 10 m circle", "Figs. 14-15",
               "Starts 30 degrees apart on a 10 m circle with heading pi/2 or 0. Singular starts "
               "(heading perpendicular to the line of sight) are replaced by the paper's "
               "near-singular ones, 1 mm away, which begin with a brief |v| = 701.6 m/s spike.",
               std::move(params)),
          [](const ParamSet& ps) -> Result<SimulationModel> {
            double x = 0, y = 0;
            CircleStart(ps.number("radius"), ps.number("start_angle_deg"), ps.number("theta0"), x,
                        y);
            return BuildTbgModel(ps, x, y, ps.number("theta0"), "start_angle_deg");
          }};
}

Scenario TbgShapeScenario() {
  std::vector<ParamSpec> params = TbgParamSpecs();
  params.push_back(PoseParam(TbgShapePose()));
  return {Info("unicycle.tbg_shape", kTbgController, "TBG shape: exponents and p", "Figs. 16-18",
               "Reverses along the circle of radius 7.07 m through the start and the target "
               "(alpha = 0): the path is fixed, only the timing changes with beta1, beta2 and p.",
               std::move(params)),
          BuildFromPose};
}

Scenario DisturbanceScenario() {
  std::vector<ParamSpec> params = TbgParamSpecs();
  params.push_back(PoseParam(TbgShapePose()));
  params.push_back(Number("disturb_t", "s", 0.5, 0.0, 1e4, "time of the position jump"));
  params.push_back(Number("disturb_x", "m", 8.0, -kPoseLimit, kPoseLimit,
                          "x is set to this value at disturb_t"));
  return {Info("unicycle.disturbance", kTbgController, "Position disturbance at t = 0.5 s",
               "Fig. 19",
               "The tbg_shape run with x set to 8 m at 0.5 s: the law restarts from the new "
               "state with the remaining TBG time and still arrives at t_f.",
               std::move(params)),
          [](const ParamSet& ps) -> Result<SimulationModel> {
            Result<SimulationModel> m = BuildFromPose(ps);
            if (!m.ok()) return m;
            const double t_d = ps.number("disturb_t");
            if (t_d > m->t_end) {
              return Status::Invalid("disturb_t", "must be <= the duration " +
                                                      FormatNumber(m->t_end) + " s");
            }
            m->resets.push_back({t_d, {{"x", ps.number("disturb_x")}}});
            return m;
          }};
}

Scenario CanudasDeWitScenario() {
  std::vector<ParamSpec> params;
  AddRunParams(params, "comparison time at which the arrival figures are taken");
  params.push_back(PositiveNumber("k1", "1/s", 7.2, 1e3, "arc-length gain (section 5.4)"));
  params.push_back(PositiveNumber("k2", "1/s", 7.2, 1e3, "heading-error gain (section 5.4)"));
  params.push_back(PoseParam(TbgShapePose()));
  return {Info("unicycle.canudas_de_wit", "CanudasDeWitLaw (section 5.4)",
               "Canudas de Wit-Sordalen comparison law", "Fig. 17 (comparison)",
               "The tbg_shape start under the exponentially stable law of Canudas de Wit and "
               "Sordalen (1992): same circle, but a_arc = a_arc0 exp(-k1 t) has not reached 0 at "
               "1 s.",
               std::move(params)),
          [](const ParamSet& ps) -> Result<SimulationModel> {
            const std::vector<double>& x0 = ps.vector("x0");
            const Coordinates c = CalcCoordinates(x0[0], x0[1], x0[2]);
            if (!(c.r > 0.0)) return Status::Invalid("x0", "the start is at the target (r = 0)");
            if (x0[1] == 0.0 && x0[0] < 0.0) {
              return Status::Invalid("x0", "on the negative x axis, where a_arc is singular");
            }
            const double t_f = ps.number("t_f");
            SimulationModel m;
            auto plant = std::make_shared<UnicyclePlant>();
            m.law = std::make_shared<CanudasDeWitLaw>(ps.number("k1"), ps.number("k2"), t_f);
            m.x0 = plant->InitialState(x0[0], x0[1], x0[2]);
            m.plant = plant;
            m.t_end = Duration(ps, t_f);
            m.integration = Integration(t_f, ps.number("output_dt"));
            return m;
          }};
}

}  // namespace rollout::core::unicycle
