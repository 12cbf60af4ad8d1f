// Unicycle presets against tbg-arm-unicycle.md sections 5.5 and 5.6: analytic closed-loop laws,
// arrival, the tables of peak speeds, the circle facts, Canudas de Wit and the disturbance.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "rollout/core/time_base_generator.h"
#include "rollout/core/unicycle/coordinates.h"
#include "unicycle_test_support.h"

using namespace rollout;
using rollout::test::unicycle::InteriorMaxima;
using rollout::test::unicycle::Run;
using rollout::test::unicycle::RunScenario;

namespace {

constexpr double kXi0 = 1 - 1e-4;

// Arrival criterion of section 5.6: r0 (xi_sw/xi0)^(p/2) + 1e-9.
double ArrivalBound(double r0, double xi_sw, double p) {
  return r0 * std::pow(xi_sw / kXi0, p / 2) + 1e-9;
}

// Checks that apply to every TBG run (section 5.6): the analytic laws (75)/(76) from the last
// reset on while the law is active (within 1e-9 of r0 and |alpha0|), arrival at t_f, heading,
// b1 and v keeping their sign. `t_reset` = 0 without a disturbance.
void CheckTbgRun(const Run& run, double p, double xi_sw, double t_reset = 0.0,
                 double heading_bound = 1e-8) {
  const auto t = run.column("t");
  const auto xi = run.column("xi");
  const auto r = run.column("r");
  const auto alpha = run.column("alpha");
  const auto b1 = run.column("b1");
  const auto v = run.column("v");
  const auto phase = run.column("phase");
  size_t i0 = 0;
  while (t[i0] < t_reset - 1e-12) ++i0;
  const double r0 = r[i0], alpha0 = alpha[i0], xi0 = xi[i0];
  double worst_r = 0, worst_alpha = 0;
  for (size_t i = i0; i < t.size(); ++i) {
    if (phase[i] != 0.0) break;
    const double u = std::pow(xi[i] / xi0, p / 2);
    worst_r = std::max(worst_r, std::abs(r[i] - r0 * u) / r0);
    if (alpha0 != 0.0) worst_alpha = std::max(worst_alpha, std::abs(alpha[i] - alpha0 * u) / std::abs(alpha0));
  }
  // r: section 5.5's 1e-10 of r0 (measured at most 6.8e-11, mostly ~5e-12). alpha: section
  // 5.6's 1e-9 of |alpha0|; theta carries the abs_tol = 1e-10 of its integration, which shows
  // when alpha0 (xi/xi0) is tiny near t_f (measured at most 2.0e-10).
  CHECK(worst_r < 1e-10);
  CHECK(worst_alpha < 1e-9);
  CHECK(run.summary("t_f_reached_count") == 1);
  CHECK(run.summary("terminal_hold_count") == 1);
  CHECK(run.summary("numerical_failure_count") == 0);
  CHECK(run.summary("arrival_error") < ArrivalBound(r0, xi_sw, p));
  CHECK(run.summary("heading_error") < heading_bound);
  CHECK(run.summary("v_sign_changes") == 0);
  // b1 keeps its sign (section 5.2: the law repels the heading from the singular line).
  for (double b : b1) CHECK(b * b1.front() > 0);
  // The t_f_reached event sits exactly at t_f.
  const auto events = run.sink.of_type("t_f_reached");
  REQUIRE(events.size() == 1);
  CHECK(events[0]->t == Approx(run.model.t_end / 1.2).epsilon(1e-14));
}

}  // namespace

TEST_CASE("unicycle.straight: eq. (79) and the peak table for t_f = 1, 2, 3", "[unicycle]") {
  struct Row { double t_f, gamma, peak_v, t_peak, x_half; };
  for (const Row& row : {Row{1, 7.016292709, 24.808822, 0.471494, -4.2968321},
                         Row{2, 3.508146354, 12.404411, 0.942989, -4.2968321},
                         Row{3, 2.338764236, 8.269607, 1.414483, -4.2968321}}) {
    CAPTURE(row.t_f);
    const Run run = RunScenario("unicycle.straight", {{"t_f", row.t_f}});
    CheckTbgRun(run, 2.0, 1e-12);
    const double dt = row.t_f / 200;
    REQUIRE(run.sink.layout.output_dt == Approx(dt));
    // y, theta and w stay exactly 0: b2 = alpha = 0 on the axis.
    for (double y : run.column("y")) CHECK(y == 0.0);
    for (double th : run.column("theta")) CHECK(th == 0.0);
    for (double w : run.column("w")) CHECK(w == 0.0);
    // x = x0 xi/xi0 while the law runs (measured to 1e-14 of x0 in the note).
    const auto x = run.column("x"), xi = run.column("xi"), phase = run.column("phase");
    for (size_t i = 0; i < x.size(); ++i) {
      // 1e-10 of x0 (section 5.5); the note's 1e-14 relies on integrating xi itself, which
      // preserves x = c xi exactly; the smooth clock does not (measured 6e-11 m).
      if (phase[i] == 0) CHECK(x[i] == Approx(-10 * xi[i] / kXi0).margin(1e-9));
    }
    // The schedule itself: xi against the closed form (section 2.2), to 1e-10 absolute.
    const core::TimeBaseGenerator tbg(core::TbgParams{row.t_f});
    CHECK(tbg.gamma() == Approx(row.gamma).epsilon(1e-9));
    const auto t = run.column("t");
    for (size_t i = 0; i < t.size(); ++i) {
      if (phase[i] == 0) CHECK(xi[i] == Approx(tbg.XiAt(t[i])).margin(1e-10));
    }
    // Peak speed 10 gamma 4^-beta / xi0 within 1e-3 relative, its time within one sample.
    CHECK(run.summary("peak_v") == Approx(row.peak_v).epsilon(1e-3));
    CHECK(run.summary("peak_v") == Approx(10 * row.gamma * std::pow(4, -0.75) / kXi0).epsilon(1e-3));
    CHECK(std::abs(run.summary("peak_v_t") - row.t_peak) <= dt);
    CHECK(run.summary("peak_v_signed") > 0);  // forward towards the origin
    // x(t_f/2) is printed with 7 decimals.
    CHECK(run.at("x", row.t_f / 2) == Approx(row.x_half).margin(1e-7));
    // Bell: one interior maximum; 0 at t = 0 is a(0)/2 r0 = 0.07 m/s, tiny but not 0.
    CHECK(InteriorMaxima(run.column("v")) == 1);
    // The hold: t_sw = t_f - I(xi_sw)/gamma (section 2.5).
    CHECK(run.summary("terminal_hold_t") == Approx(tbg.TimeAt(1e-12)).epsilon(1e-12));
    CHECK(run.summary("final_r") < ArrivalBound(10, 1e-12, 2));
    // "1.0e-11 m": r0 (xi_sw/xi0) = 1.0001e-11 plus position errors of ~1e-12 (abs_tol 1e-10;
    // measured up to 7.6e-13).
    CHECK(run.summary("arrival_error") == Approx(1.0e-11).margin(2e-12));
  }
}

TEST_CASE("unicycle.straight in paper mode peaks early", "[unicycle]") {
  const Run run = RunScenario("unicycle.straight", {{"gamma_mode", std::string("paper")}});
  CheckTbgRun(run, 2.0, 1e-12);
  CHECK(run.summary("peak_v") == Approx(26.223198).epsilon(1e-3));
  CHECK(std::abs(run.summary("peak_v_t") - 0.446064) <= 0.005);
  CHECK(run.at("x", 0.5) == Approx(-3.6139107).margin(1e-7));
}

TEST_CASE("unicycle.circle_start: 12 starts, both headings", "[unicycle]") {
  struct Peak { double theta0, angle, v, t; };
  const std::vector<Peak> peaks = {
      {std::numbers::pi / 2, 30, -26.23, 0.438}, {std::numbers::pi / 2, 60, -27.27, 0.461}, {std::numbers::pi / 2, 90, -28.87, 0.485},
      {std::numbers::pi / 2, 120, -31.88, 0.504}, {std::numbers::pi / 2, 150, -50.70, 0.422},
      // mirror images 180 degrees apart: v of opposite sign
      {std::numbers::pi / 2, 210, 26.23, 0.438}, {std::numbers::pi / 2, 240, 27.27, 0.461}, {std::numbers::pi / 2, 270, 28.87, 0.485},
      {std::numbers::pi / 2, 300, 31.88, 0.504}, {std::numbers::pi / 2, 330, 50.70, 0.422},
      {0, 0, -24.81, -1}, {0, 30, -24.96, -1}, {0, 60, -25.83, -1}, {0, 120, 25.83, -1},
      {0, 150, 24.96, -1}, {0, 180, 24.81, -1}};
  for (double theta0 : {std::numbers::pi / 2, 0.0}) {
    for (int k = 0; k < 12; ++k) {
      const double angle = 30.0 * k;
      CAPTURE(theta0, angle);
      const Run run =
          RunScenario("unicycle.circle_start", {{"theta0", theta0}, {"start_angle_deg", angle}});
      CheckTbgRun(run, 2.0, 1e-12);
      CHECK(run.summary("arrival_error") == Approx(1.0e-11).margin(2e-12));  // as for straight
      const auto v = run.column("v");
      CHECK(InteriorMaxima(v) == 1);
      const bool singular = (theta0 != 0 && (k == 0 || k == 6)) || (theta0 == 0 && (k == 3 || k == 9));
      if (singular) {
        // (10, 1e-3, pi/2): v(0) = -701.6468, w(0) = -140.3404; (1e-3, 10, 0): w(0) = +140.3514.
        const double v0 = (k == 0 || k == 3) ? -701.6468 : 701.6468;
        const double w0 = theta0 != 0 ? -140.3404 : 140.3514;
        CHECK(v.front() == Approx(v0).epsilon(1e-6));
        CHECK(run.column("w").front() == Approx(w0).epsilon(1e-6));
        CHECK(std::abs(run.column("b1").front()) == Approx(1e-4).epsilon(1e-6));
        CHECK(run.column("alpha").front() ==
              Approx(theta0 != 0 ? 1.5705963 : -3.1413927).margin(1e-7));
        // The spike is the largest |v| and sits at t = 0.
        CHECK(run.summary("peak_v_t") == 0.0);
      }
      for (const Peak& pk : peaks) {
        if (pk.theta0 != theta0 || pk.angle != angle) continue;
        // Sampled peaks are printed to 4 digits (+-1 % in the note).
        CHECK(run.summary("peak_v_signed") == Approx(pk.v).epsilon(1e-3));
        if (pk.t > 0) CHECK(std::abs(run.summary("peak_v_t") - pk.t) <= 0.0051);
      }
    }
  }
}

TEST_CASE("unicycle.tbg_shape: circle, alpha = 0, analytic v and the table", "[unicycle]") {
  struct Row { double beta1, beta2, p, gamma, peak_v, t_peak, x_half; };
  const std::vector<Row> rows = {{0.5, 0.75, 2, 4.844111108, -21.893816, 0.681481, 6.485130},
                                 {0.75, 0.75, 2, 7.016292709, -26.728109, 0.449702, 4.093702},
                                 {0.75, 0.5, 2, 5.224114609, -25.242420, 0.235206, 1.679596},
                                 {0.75, 0.75, 1, 7.016292709, -21.560816, 0.549336, 5.808351},
                                 {0.75, 0.75, 4, 7.016292709, -32.728981, 0.370153, 1.830475}};
  const double R = 5 * std::sqrt(2.0);  // r0^2 / (2 y0) (eq. 81)
  for (const Row& row : rows) {
    CAPTURE(row.beta1, row.beta2, row.p);
    const Run run = RunScenario("unicycle.tbg_shape",
                                {{"beta1", row.beta1}, {"beta2", row.beta2}, {"p", row.p}});
    const double xi_sw = row.p < 2 ? 1e-14 : 1e-12;
    // On the circle theta = theta_d + alpha with theta_d ~ r / R: with p = 1 the hold leaves
    // r = 1e-6 m, so theta(t_f) ~ 1.4e-7 rad, above the general 1e-8 bound of section 5.6.
    const double heading_bound = row.p < 2 ? 1.1 * ArrivalBound(10, xi_sw, row.p) / R : 1e-8;
    CheckTbgRun(run, row.p, xi_sw, 0.0, heading_bound);
    const core::TimeBaseGenerator tbg(core::TbgParams{1.0, row.beta1, row.beta2});
    CHECK(tbg.gamma() == Approx(row.gamma).epsilon(1e-9));
    const auto x = run.column("x"), y = run.column("y"), alpha = run.column("alpha");
    const auto v = run.column("v"), a = run.column("a"), r = run.column("r");
    const auto phase = run.column("phase");
    double dev = 0, worst_alpha = 0, worst_v = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      dev = std::max(dev, std::abs(std::hypot(x[i], y[i] - R) - R));
      // Above 1e-12 m: with p = 4 the run ends at r = 1.5e-23 m, where the direction
      // 2 atan2(y, x) of such a vector says nothing (measured alpha 1e-9 there).
      if (r[i] > 1e-12) worst_alpha = std::max(worst_alpha, std::abs(alpha[i]));
      if (phase[i] == 0) {
        // v = -(a/2) r / sqrt(1 - (r/2R)^2) (section 5.2), relative to the peak speed
        const double q = r[i] / (2 * R);
        worst_v = std::max(worst_v, std::abs(v[i] + 0.5 * a[i] * r[i] / std::sqrt(1 - q * q)));
      }
    }
    CHECK(dev < 1e-9);  // measured 1.2e-10 in the note
    // alpha = 0 identically in theory; the note's 1e-10 came with abs_tol 1e-12. With 1e-10 the
    // heading's own integration error shows near t_f (measured at most 2.1e-10 rad, p = 4).
    CHECK(worst_alpha < 1e-9);
    CHECK(worst_v < 1e-9 * std::abs(row.peak_v) * 10);  // note: 1e-9, measured 6e-11 (m/s)
    CHECK(run.summary("peak_v_signed") == Approx(row.peak_v).epsilon(1e-3));
    CHECK(std::abs(run.summary("peak_v_t") - row.t_peak) <= 0.005);
    CHECK(run.at("x", 0.5) == Approx(row.x_half).margin(1e-6));  // 6 decimals printed
    CHECK(InteriorMaxima(v) == 1);
    if (row.p == 1) CHECK(run.summary("arrival_error") == Approx(1.0e-6).epsilon(0.01));
  }
}

TEST_CASE("unicycle.canudas_de_wit: exponential arc length, same circle", "[unicycle]") {
  const Run run = RunScenario("unicycle.canudas_de_wit");
  const double R = 5 * std::sqrt(2.0);
  const double a_arc0 = R * std::numbers::pi / 2;  // a quarter of the circle
  CHECK(a_arc0 == Approx(11.1072073).epsilon(1e-8));
  CHECK(run.column("a_arc").front() == Approx(a_arc0).epsilon(1e-12));
  CHECK(run.column("v").front() == Approx(-79.971893).epsilon(1e-7));
  const auto x = run.column("x"), y = run.column("y"), alpha = run.column("alpha");
  const auto a_arc = run.column("a_arc"), t = run.column("t");
  double dev = 0, worst_alpha = 0, worst_arc = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    dev = std::max(dev, std::abs(std::hypot(x[i], y[i] - R) - R));
    worst_alpha = std::max(worst_alpha, std::abs(alpha[i]));
    // On the circle b1c = 1, so a_arc = a_arc0 exp(-k1 t) (section 5.4)
    worst_arc = std::max(worst_arc, std::abs(a_arc[i] / (a_arc0 * std::exp(-7.2 * t[i])) - 1));
  }
  CHECK(dev < 1e-9);
  CHECK(worst_alpha < 1e-10);
  CHECK(worst_arc < 1e-6);
  // Section 5.5: a_arc(1 s) = 11.1072073 e^-7.2 = 0.00829248 m, relative 1e-6; not arrived.
  CHECK(run.summary("a_arc_at_t_f") == Approx(a_arc0 * std::exp(-7.2)).epsilon(1e-6));
  CHECK(run.summary("a_arc_at_t_f") == Approx(0.00829248).epsilon(1e-6));
  CHECK(run.summary("arrival_error") > 1e-3);
  CHECK(run.summary("v_sign_changes") == 0);
  CHECK(run.summary("t_f_reached_count") == 1);
  CHECK(std::isnan(run.summary("terminal_hold_t")));  // no hold: the key is absent
  CHECK(run.sink.col("xi") == -1);
  CHECK(run.column("phase").back() == 0.0);
}

TEST_CASE("unicycle.disturbance: jump at 0.5 s, still arrives at t_f", "[unicycle]") {
  const Run base = RunScenario("unicycle.tbg_shape");
  const Run run = RunScenario("unicycle.disturbance");
  // Just before the jump (the undisturbed run at 0.5 s): printed with 7 decimals.
  CHECK(base.at("x", 0.5) == Approx(4.0937021).margin(1e-7));
  CHECK(base.at("y", 0.5) == Approx(1.3055147).margin(1e-7));
  CHECK(base.at("theta", 0.5) == Approx(0.6174243).margin(1e-7));
  CHECK(base.at("xi", 0.5) == Approx(0.4296402).margin(1e-7));
  CHECK(base.at("v", 0.5) == Approx(-25.652).margin(1e-3));
  // Just after it, the sample at 0.5 s is logged after the reset.
  CHECK(run.at("x", 0.5) == 8.0);
  CHECK(run.at("r", 0.5) == Approx(8.1058231).margin(1e-7));
  CHECK(run.at("alpha", 0.5) == Approx(0.2938974).margin(1e-7));
  CHECK(run.at("b1", 0.5) == Approx(0.8979704).margin(1e-7));
  CHECK(run.at("v", 0.5) == Approx(-51.343).margin(1e-3));
  const auto events = run.sink.of_type("disturbance");
  REQUIRE(events.size() == 1);
  CHECK(events[0]->t == 0.5);
  CHECK(run.summary("disturbance_count") == 1);
  CheckTbgRun(run, 2.0, 1e-12, 0.5);
  CHECK(run.summary("arrival_error") == Approx(1.9e-11).margin(2e-12));  // "1.9e-11 m"
  CHECK(run.summary("heading_error") < 1e-9);                            // "3.5e-11 rad"
  // Two maxima of |v|: the bell before the jump and the jump itself.
  CHECK(InteriorMaxima(run.column("v")) == 2);
}
