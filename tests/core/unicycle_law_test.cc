// Unicycle coordinates, the two laws at a reference state, the plant and the validation of the
// scenarios (tbg-arm-unicycle.md sections 5.1-5.4, 7).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "rollout/core/scenarios/builtin_list.h"
#include "rollout/core/time_base_generator.h"
#include "rollout/core/unicycle/canudas_de_wit_law.h"
#include "rollout/core/unicycle/coordinates.h"
#include "rollout/core/unicycle/plant.h"
#include "rollout/core/unicycle/tbg_law.h"
#include "unicycle_test_support.h"

using namespace rollout;
using core::unicycle::CalcCoordinates;
using core::unicycle::WrapAngle;
using rollout::test::unicycle::RejectedField;

namespace {
constexpr double kPi = std::numbers::pi;
// The note prints 10 significant digits: half a unit of the last one, relative, times 2.
constexpr double kTenDigits = 1e-9;
}  // namespace

TEST_CASE("unicycle wrap maps angles into -pi .. pi (half-open)", "[unicycle]") {
  CHECK(WrapAngle(kPi) == Approx(-kPi).epsilon(1e-15));
  CHECK(WrapAngle(-kPi) == Approx(-kPi).epsilon(1e-15));
  CHECK(WrapAngle(3 * kPi / 2) == Approx(-kPi / 2).epsilon(1e-15));
  CHECK(WrapAngle(-7.0) == Approx(-7.0 + 2 * kPi).epsilon(1e-15));
  for (double phi = -20; phi < 20; phi += 0.37) {
    const double w = WrapAngle(phi);
    CHECK(w >= -kPi);
    CHECK(w < kPi);
    CHECK(std::remainder(w - phi, 2 * kPi) == Approx(0.0).margin(1e-13));
  }
}

// WrapAngle's inline common cases must give the formula's bits: a sweep across [-4 pi, 4 pi]
// (with -2 pi itself) and the doubles either side of the inline intervals' ends -pi, 3, -9, -3.5.
TEST_CASE("unicycle wrap's inline case gives the formula's bits", "[unicycle]") {
  using core::unicycle::WrapAngleFormula;
  for (int i = -400000; i <= 400000; ++i) {
    const double phi = 4 * kPi * i / 400000.0;
    CHECK(WrapAngle(phi) == WrapAngleFormula(phi));
  }
  CHECK(WrapAngle(-2 * kPi) == WrapAngleFormula(-2 * kPi));
  for (double end : {-kPi, 3.0, -9.0, -3.5}) {
    double up = end, down = end;
    for (int j = 0; j < 100; ++j) {
      CHECK(WrapAngle(up) == WrapAngleFormula(up));
      CHECK(WrapAngle(down) == WrapAngleFormula(down));
      up = std::nextafter(up, INFINITY);
      down = std::nextafter(down, -INFINITY);
    }
  }
  CHECK(std::signbit(WrapAngle(-0.0)) == std::signbit(WrapAngleFormula(-0.0)));
  CHECK(std::isnan(WrapAngle(NAN)));
}

// CalcB1 (the check after every step) must give CalcCoordinates' b1 bit for bit.
TEST_CASE("unicycle b1 alone gives CalcCoordinates' bits", "[unicycle]") {
  for (int i = 0; i < 2000; ++i) {
    const double x = std::sin(0.37 * i) * 5.0, y = std::cos(1.3 * i) * 3.0 - 0.5, th = 0.011 * i - 9;
    CHECK(core::unicycle::CalcB1(x, y, th) == CalcCoordinates(x, y, th).b1);
  }
  CHECK(core::unicycle::CalcB1(0.0, 0.0, 1.0) == 0.0);
}

TEST_CASE("unicycle coordinates and both laws at the reference state of section 5.4",
          "[unicycle]") {
  const double x = 3, y = -2, th = 0.4;
  const core::unicycle::Coordinates c = CalcCoordinates(x, y, th);
  CHECK(c.r == Approx(3.605551275).epsilon(kTenDigits));
  CHECK(c.alpha == Approx(1.576005207).epsilon(kTenDigits));
  CHECK(c.b1 == Approx(0.550358640).epsilon(kTenDigits));
  CHECK(c.b2 == Approx(-0.463134925).epsilon(kTenDigits));
  CHECK(c.theta_d == Approx(-1.176005207).epsilon(kTenDigits));
  // b1 = cos(theta - psi), b2 = -2 sin(theta - psi) / r (eqs. 65, 66).
  const double psi = std::atan2(y, x);
  CHECK(c.b1 == Approx(std::cos(th - psi)).epsilon(1e-14));
  CHECK(c.b2 == Approx(-2 * std::sin(th - psi) / c.r).epsilon(1e-14));

  // TBG law (72) with xi = 0.5, t_f = 1, beta = 0.75, p = 2.
  const core::TimeBaseGenerator tbg(core::TbgParams{});
  const double a = tbg.TimeScale(0.5, 2.0);
  CHECK(a == Approx(9.922536307).epsilon(kTenDigits));
  double v = 0, w = 0;
  core::unicycle::UnicycleTbgLaw::Law(x, y, th, a, v, w);
  CHECK(v == Approx(-32.502636298).epsilon(kTenDigits));
  CHECK(w == Approx(-22.872090479).epsilon(kTenDigits));
  // Closed loop: r' = b1 v = -(a/2) r and alpha' = b2 v + w = -(a/2) alpha (eqs. 63, 64).
  CHECK(c.b1 * v == Approx(-0.5 * a * c.r).epsilon(1e-14));
  CHECK(c.b2 * v + w == Approx(-0.5 * a * c.alpha).epsilon(1e-13));

  // Canudas de Wit law, k1 = k2 = 7.2.
  const core::unicycle::ArcLength arc = core::unicycle::CalcArcLength(x, y, th);
  CHECK(arc.a_arc == Approx(3.822016923).epsilon(kTenDigits));
  CHECK(arc.b1c == Approx(0.405794029).epsilon(kTenDigits));
  const core::unicycle::CanudasDeWitLaw canudas(7.2, 7.2, 1.0);
  canudas.Law(x, y, th, v, w);
  CHECK(v == Approx(-11.166851851).epsilon(kTenDigits));
  CHECK(w == Approx(-16.518996590).epsilon(kTenDigits));
  // a_arc' = -k1 b1c^2 a_arc: b1c is the gradient of a_arc along the heading (finite
  // differences of a_arc along (cos theta, sin theta), step 1e-6 m, error ~1e-12).
  const double h = 1e-6;
  const double da = (core::unicycle::CalcArcLength(x + h * std::cos(th), y + h * std::sin(th), th).a_arc -
                     core::unicycle::CalcArcLength(x - h * std::cos(th), y - h * std::sin(th), th).a_arc) /
                    (2 * h);
  CHECK(da == Approx(arc.b1c).epsilon(1e-8));
}

TEST_CASE("unicycle arc factor series agree with the closed forms", "[unicycle]") {
  // At |phi/2| = 1e-4 the series' truncation is (phi/2)^4 * 7/360 ~ 2e-18: both sides agree.
  for (double phi : {1.999e-4, -1.999e-4, 2.001e-4, 0.3, -2.5, 6.0}) {
    CAPTURE(phi);
    const double hh = phi / 2;
    CHECK(core::unicycle::ArcFactor(phi) == Approx(hh / std::sin(hh)).epsilon(1e-13));
    const double h = 1e-6;  // central difference of g: truncation ~1e-13, rounding ~1e-10
    CHECK(core::unicycle::ArcFactorDerivative(phi) ==
          Approx((core::unicycle::ArcFactor(phi + h) - core::unicycle::ArcFactor(phi - h)) / (2 * h))
              .epsilon(1e-7).margin(1e-9));
  }
  CHECK(core::unicycle::ArcFactor(0.0) == 1.0);
  CHECK(core::unicycle::ArcFactorDerivative(0.0) == 0.0);
}

TEST_CASE("unicycle plant realises eq. (54) and integrates the TBG clock", "[unicycle]") {
  const core::TimeBaseGenerator tbg(core::TbgParams{});
  const core::unicycle::UnicyclePlant plant(tbg);
  REQUIRE(plant.num_states() == 4);
  Eigen::VectorXd x = plant.InitialState(1.0, 2.0, 0.3);
  // w(xi0) = xi0^0.25 + 1 - eps^0.25
  CHECK(x[3] == Approx(std::pow(1 - 1e-4, 0.25) + 1 - 0.1).epsilon(1e-15));
  Eigen::Vector2d u(2.0, -0.5);
  Eigen::VectorXd xdot(4);
  plant.CalcDerivatives(0.0, x, u, xdot);
  CHECK(xdot[0] == Approx(2.0 * std::cos(0.3)).epsilon(1e-15));
  CHECK(xdot[1] == Approx(2.0 * std::sin(0.3)).epsilon(1e-15));
  CHECK(xdot[2] == -0.5);
  // w' = (dw/dxi) xi' at xi0
  const double xi0 = 1 - 1e-4;
  CHECK(xdot[3] == Approx((0.25 * std::pow(xi0, -0.75) + 0.25 * std::pow(1e-4, -0.75)) *
                          tbg.Rate(xi0)).epsilon(1e-10));
  CHECK(plant.SetNamed(x, "x", 8.0).ok());
  CHECK(x[0] == 8.0);
  CHECK(plant.SetNamed(x, "tbg_clock", 0.5).field() == "tbg_clock");  // the clock is no pose
  CHECK(plant.settable_names() == std::vector<std::string>{"x", "y", "theta"});
  CHECK(core::unicycle::UnicyclePlant().num_states() == 3);
}

TEST_CASE("unicycle TBG law flags b1 ~ 0 as a numerical failure", "[unicycle]") {
  const core::TimeBaseGenerator tbg(core::TbgParams{});
  const core::unicycle::UnicyclePlant plant(tbg);
  const core::unicycle::UnicycleTbgLaw law(tbg, 2.0, 1e-12);
  Eigen::VectorXd x = plant.InitialState(10.0, 0.0, kPi / 2);  // b1 = cos(pi/2) = 6e-17
  auto mem = law.MakeMemory(x);
  std::vector<core::Event> events;
  CHECK_FALSE(law.AfterStep(0.0, 0.1, x, *mem, events).empty());
  x = plant.InitialState(10.0, 1e-3, kPi / 2);  // b1 = 1e-4: near-singular but valid
  CHECK(law.AfterStep(0.0, 0.1, x, *mem, events).empty());
}

TEST_CASE("unicycle scenarios reject bad parameters naming the field", "[unicycle]") {
  for (const char* id : {"unicycle.straight", "unicycle.circle_start", "unicycle.tbg_shape",
                         "unicycle.disturbance"}) {
    CAPTURE(id);
    CHECK(RejectedField(id, {{"beta", 1.0}}) == "beta");
    CHECK(RejectedField(id, {{"beta", 0.0}}) == "beta");
    CHECK(RejectedField(id, {{"beta1", 1.0}}) == "beta1");
    CHECK(RejectedField(id, {{"beta2", -0.1}}) == "beta2");
    CHECK(RejectedField(id, {{"t_f", 0.0}}) == "t_f");
    CHECK(RejectedField(id, {{"t_f", -1.0}}) == "t_f");
    CHECK(RejectedField(id, {{"eps", 0.5}}) == "eps");
    // velocity condition p > 2 (1 - beta1) (section 3.3): 0.5 for beta1 = 0.75, 1 for 0.5
    CHECK(RejectedField(id, {{"p", 0.5}}) == "p");
    CHECK(RejectedField(id, {{"p", 0.9}, {"beta1", 0.5}}) == "p");
    CHECK(RejectedField(id, {{"p", 0.51}}) == "<accepted>");
    CHECK(RejectedField(id, {{"xi_sw", 0.5}}) == "xi_sw");
    CHECK(RejectedField(id, {{"gamma_mode", std::string("fast")}}) == "gamma_mode");
  }
  // Singular starts (section 5.2): heading perpendicular to the line of sight, or at the target.
  for (const char* id : {"unicycle.straight", "unicycle.tbg_shape", "unicycle.disturbance"}) {
    CAPTURE(id);
    CHECK(RejectedField(id, {{"x0", std::vector<double>{10, 0, kPi / 2}}}) == "x0");
    CHECK(RejectedField(id, {{"x0", std::vector<double>{0, 0, 0}}}) == "x0");
    CHECK(RejectedField(id, {{"x0", std::vector<double>{10, 1e-3, kPi / 2}}}) == "<accepted>");
    CHECK(RejectedField(id, {{"x0", std::vector<double>{1, 2}}}) == "x0");
  }
  CHECK(RejectedField("unicycle.disturbance", {{"disturb_t", 5.0}}) == "disturb_t");
  CHECK(RejectedField("unicycle.canudas_de_wit", {{"k1", 0.0}}) == "k1");
  CHECK(RejectedField("unicycle.canudas_de_wit", {{"x0", std::vector<double>{-3, 0, 0}}}) == "x0");
  CHECK(RejectedField("unicycle.canudas_de_wit", {{"x0", std::vector<double>{0, 0, 0}}}) == "x0");
  CHECK(RejectedField("unicycle.straight", {{"beta3", 0.5}}) == "beta3");
}

TEST_CASE("unicycle beta precedence: beta1 / beta2 override beta", "[unicycle]") {
  auto gamma_of = [](const std::map<std::string, core::ParamValue>& o) {
    core::Result<core::SimulationModel> m = core::BuildScenario("unicycle.tbg_shape", o);
    REQUIRE(m.ok());
    const auto& law = dynamic_cast<const core::unicycle::UnicycleTbgLaw&>(*m->law);
    return std::pair{law.tbg().params().beta1, law.tbg().params().beta2};
  };
  CHECK(gamma_of({}) == std::pair{0.75, 0.75});
  CHECK(gamma_of({{"beta", 0.5}}) == std::pair{0.5, 0.5});
  CHECK(gamma_of({{"beta1", 0.5}}) == std::pair{0.5, 0.75});
  CHECK(gamma_of({{"beta", 0.5}, {"beta1", 0.75}}) == std::pair{0.75, 0.5});
}

TEST_CASE("unicycle circle starts replace singular points by the paper's", "[unicycle]") {
  double x = 0, y = 0;
  core::unicycle::CircleStart(10, 0, kPi / 2, x, y);
  CHECK(x == 10.0);
  CHECK(y == Approx(1e-3).epsilon(1e-12));
  core::unicycle::CircleStart(10, 180, kPi / 2, x, y);
  CHECK(x == -10.0);
  CHECK(y == Approx(-1e-3).epsilon(1e-12));
  core::unicycle::CircleStart(10, 90, 0, x, y);
  CHECK(x == 1e-3);
  CHECK(y == 10.0);
  core::unicycle::CircleStart(10, 270, 0, x, y);
  CHECK(x == -1e-3);
  CHECK(y == -10.0);
  core::unicycle::CircleStart(10, 30, kPi / 2, x, y);  // regular: unchanged
  CHECK(x == Approx(10 * std::cos(kPi / 6)).epsilon(1e-15));
  CHECK(y == Approx(5.0).epsilon(1e-15));
}
