// Time base generator (tbg-arm-unicycle.md section 2): the reference table of 2.2, closed forms
// against quadrature, ODE integration and finite differences, and the shape of xi'(t).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <boost/math/quadrature/tanh_sinh.hpp>
#include <boost/numeric/odeint.hpp>

#include "rollout/core/time_base_generator.h"

using rollout::core::GammaMode;
using rollout::core::TbgParams;
using rollout::core::TimeBaseGenerator;

namespace {

TbgParams Params(double t_f, double beta1, double beta2,
                 GammaMode mode = GammaMode::kExact) {
  TbgParams p;
  p.t_f = t_f;
  p.beta1 = beta1;
  p.beta2 = beta2;
  p.eps = 1e-4;  // section 2.2: "Tests must use eps = 1e-4 exactly"
  p.gamma_mode = mode;
  return p;
}

// Row of the section 2.2 table.
struct Row {
  double t_f, beta1, beta2, B, I, gamma_exact, gamma_paper, t_c_paper, xi_half, max_rate, t_max;
};

const std::vector<Row>& Table() {
  static const std::vector<Row> rows = {
      {5, 0.75, 0.75, 7.416298709, 7.016292709, 1.403258542, 1.483259742, 4.730320, 0.4296402,
       0.4961268, 2.357472},
      {1, 0.75, 0.75, 7.416298709, 7.016292709, 7.016292709, 7.416298709, 0.946064, 0.4296402,
       2.4806341, 0.471494},
      {2, 0.75, 0.75, 7.416298709, 7.016292709, 3.508146354, 3.708149355, 1.892128, 0.4296402,
       1.2403170, 0.942989},
      {3, 0.75, 0.75, 7.416298709, 7.016292709, 2.338764236, 2.472099570, 2.838192, 0.4296402,
       0.8268780, 1.414483},
      {1, 0.5, 0.75, 5.244115109, 4.844111108, 4.844111108, 5.244115109, 0.923723, 0.7754386,
       2.0886109, 0.705232},
      {1, 0.75, 0.5, 5.244115109, 5.224114609, 5.224114609, 5.244115109, 0.996186, 0.1691575,
       2.2524550, 0.269498},
      {1, 0.5, 0.5, 3.141592654, 3.121592322, 3.121592322, 3.141592654, 0.993634, 0.4950000,
       1.5607962, 0.496796},
      {5, 0.5, 0.5, 3.141592654, 3.121592322, 0.624318464, 0.628318531, 4.968168, 0.4950000,
       0.3121592, 2.483982},
  };
  return rows;
}

// The table prints 10 significant digits (7 for the last columns): half a unit of the last
// printed digit, relative, with a margin of 2.
constexpr double kTen = 1e-9;
constexpr double kSeven = 2e-6;

// Integrates xi' = f(xi) with a relative error control (section 2.4, pitfall 2: abs tol 1e-300).
double IntegrateXi(const TimeBaseGenerator& tbg, double t_end) {
  namespace odeint = boost::numeric::odeint;
  using State = std::vector<double>;
  State x{tbg.xi0()};
  auto rhs = [&](const State& s, State& ds, double) { ds[0] = tbg.Rate(s[0]); };
  odeint::integrate_adaptive(
      odeint::make_controlled(1e-300, 1e-12, odeint::runge_kutta_dopri5<State>()), rhs, x, 0.0,
      t_end, 1e-6);
  return x[0];
}

}  // namespace

TEST_CASE("TBG reference table of section 2.2", "[tbg]") {
  for (const Row& r : Table()) {
    CAPTURE(r.t_f, r.beta1, r.beta2);
    const TimeBaseGenerator exact(Params(r.t_f, r.beta1, r.beta2));
    const TimeBaseGenerator paper(Params(r.t_f, r.beta1, r.beta2, GammaMode::kPaper));
    CHECK(exact.CompleteBeta() == Approx(r.B).epsilon(kTen));
    CHECK(exact.IncompleteBeta(exact.xi0()) == Approx(r.I).epsilon(kTen));
    CHECK(exact.gamma() == Approx(r.gamma_exact).epsilon(kTen));
    CHECK(paper.gamma() == Approx(r.gamma_paper).epsilon(kTen));
    CHECK(exact.t_c() == Approx(r.t_f).epsilon(1e-14));  // exact mode: xi = 0 at t_f
    CHECK(paper.t_c() == Approx(r.t_c_paper).epsilon(kSeven));
    CHECK(exact.XiAt(r.t_f / 2) == Approx(r.xi_half).epsilon(kSeven));
    // Peak of |xi'| at xi* = beta1 / (beta1 + beta2) (section 2.1), its time from t(xi).
    const double xi_star = r.beta1 / (r.beta1 + r.beta2);
    CHECK(std::abs(exact.Rate(xi_star)) == Approx(r.max_rate).epsilon(kSeven));
    CHECK(exact.TimeAt(xi_star) == Approx(r.t_max).epsilon(kSeven));
    // The same peak found by sampling |xi'(t)| on a fine grid (grid spacing t_f / 20000).
    double best = 0.0, t_best = 0.0;
    for (int i = 1; i < 20000; ++i) {
      const double t = r.t_f * i / 20000.0;
      const double v = std::abs(exact.Rate(exact.XiAt(t)));
      if (v > best) { best = v; t_best = t; }
    }
    CHECK(best == Approx(r.max_rate).epsilon(1e-6));  // flat top: error ~ (dt)^2 |xi'''|
    CHECK(std::abs(t_best - r.t_max) <= r.t_f / 20000.0 + 1e-6);
  }
}

TEST_CASE("TBG t_c formula agrees with quadrature of the ODE's time integral", "[tbg]") {
  // t_c = int_0^xi0 dxi / |f(xi)| (eq. 7): tanh-sinh quadrature handles the endpoint singularity.
  boost::math::quadrature::tanh_sinh<double> integrator;
  for (const Row& r : Table()) {
    CAPTURE(r.t_f, r.beta1, r.beta2);
    for (GammaMode mode : {GammaMode::kExact, GammaMode::kPaper}) {
      const TimeBaseGenerator tbg(Params(r.t_f, r.beta1, r.beta2, mode));
      const double t_c = integrator.integrate(
          [&](double xi) { return 1.0 / std::abs(tbg.Rate(xi)); }, 0.0, tbg.xi0());
      CHECK(t_c == Approx(tbg.t_c()).epsilon(1e-10));  // quadrature accurate to ~1e-12
      // eps -> 0: t_c -> B / gamma (eq. 8); symmetric B = Gamma(1-beta)^2 / Gamma(2-2beta).
      if (r.beta1 == r.beta2) {
        const double b = 1.0 - r.beta1;
        CHECK(tbg.CompleteBeta() ==
              Approx(std::tgamma(b) * std::tgamma(b) / std::tgamma(2 * b)).epsilon(1e-13));
      }
    }
  }
}

TEST_CASE("TBG closed-form xi(t) agrees with integrating the ODE", "[tbg]") {
  // Section 6: with eps = 1e-4 the ODE and ibeta_inv agree to 7e-11.
  for (const Row& r : Table()) {
    CAPTURE(r.t_f, r.beta1, r.beta2);
    const TimeBaseGenerator tbg(Params(r.t_f, r.beta1, r.beta2));
    for (double frac : {0.1, 0.3, 0.5, 0.8, 0.95, 0.99}) {
      const double t = frac * r.t_f;
      CAPTURE(t);
      // Absolute: starting the ODE at 1 - eps leaves ~1e-12 relative error in 1 - xi, a time
      // shift that is relative noise in xi only where xi is tiny (pitfall 3). Measured 8.4e-11.
      CHECK(std::abs(IntegrateXi(tbg, t) - tbg.XiAt(t)) < 1.5e-10);
      CHECK(tbg.TimeAt(tbg.XiAt(t)) == Approx(t).epsilon(1e-10));
    }
  }
}

TEST_CASE("TBG derivatives (eqs. 9, 10, a'/a) agree with finite differences", "[tbg]") {
  // Central differences with step h: truncation ~ h^2 f''', rounding ~ 1e-16 / h; h = 1e-5 in xi
  // gives ~1e-9 relative, well inside the 1e-6 tolerance.
  const double h = 1e-5;
  const double p = 2.0;
  for (auto [b1, b2] : {std::pair{0.75, 0.75}, {0.5, 0.75}, {0.75, 0.5}, {0.5, 0.5}, {0.4, 0.9}}) {
    const TimeBaseGenerator tbg(Params(1.0, b1, b2));
    for (double xi : {0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99}) {
      CAPTURE(b1, b2, xi);
      const double d_rate = (tbg.Rate(xi + h) - tbg.Rate(xi - h)) / (2 * h);
      CHECK(tbg.RateDerivative(xi) == Approx(d_rate).epsilon(1e-6));
      // xi'' = d f / dt = f'(xi) f(xi)
      CHECK(tbg.Acceleration(xi) == Approx(d_rate * tbg.Rate(xi)).epsilon(1e-6));
      // xi''' = d xi'' / dt
      const double d_acc = (tbg.Acceleration(xi + h) - tbg.Acceleration(xi - h)) / (2 * h);
      CHECK(tbg.Jerk(xi) == Approx(d_acc * tbg.Rate(xi)).epsilon(1e-6).margin(1e-9));
      // a'/a = (da/dxi) f / a
      const double d_a = (tbg.TimeScale(xi + h, p) - tbg.TimeScale(xi - h, p)) / (2 * h);
      CHECK(tbg.TimeScaleRateRatio(xi) ==
            Approx(d_a * tbg.Rate(xi) / tbg.TimeScale(xi, p)).epsilon(1e-6));
      // a = -p xi'/xi (eq. 12) and s = -p ln xi (eq. 13)
      CHECK(tbg.TimeScale(xi, p) == Approx(-p * tbg.Rate(xi) / xi).epsilon(1e-14));
      CHECK(TimeBaseGenerator::VirtualTime(xi, p) == Approx(-p * std::log(xi)).epsilon(1e-15));
    }
  }
  // Symmetric closed forms of eqs. (9) and (10) as printed.
  const TimeBaseGenerator sym(Params(1.0, 0.75, 0.75));
  const double g = sym.gamma(), b = 0.75;
  for (double xi : {0.05, 0.3, 0.6, 0.95}) {
    const double q = xi * (1 - xi);
    CHECK(sym.Acceleration(xi) ==
          Approx(g * g * b * (1 - 2 * xi) * std::pow(q, 2 * b - 1)).epsilon(1e-13));
    CHECK(sym.Jerk(xi) ==
          Approx(-g * g * g * b * ((2 * b - 1) * (1 - 2 * xi) * (1 - 2 * xi) - 2 * q) *
                 std::pow(q, 3 * b - 2))
              .epsilon(1e-13));
  }
}

TEST_CASE("TBG speed is a single bell with the peak where section 2.2 says", "[tbg]") {
  // Exact mode, t_f = 1, beta = 0.75: peak at 0.471494 s; paper mode: 0.446 s (not t_f / 2).
  for (GammaMode mode : {GammaMode::kExact, GammaMode::kPaper}) {
    const TimeBaseGenerator tbg(Params(1.0, 0.75, 0.75, mode));
    const int n = 10000;
    std::vector<double> speed(n + 1);
    for (int i = 0; i <= n; ++i) speed[i] = std::abs(tbg.Rate(tbg.XiAt(static_cast<double>(i) / n)));
    int maxima = 0, i_max = -1;
    for (int i = 1; i < n; ++i) {
      if (speed[i] > speed[i - 1] && speed[i] >= speed[i + 1]) { ++maxima; i_max = i; }
    }
    CHECK(maxima == 1);
    const double t_peak = static_cast<double>(i_max) / n;
    CHECK(t_peak == Approx(mode == GammaMode::kExact ? 0.471494 : 0.446064).margin(1.0 / n));
    CHECK(speed[n] == 0.0);  // at and after t_c, xi = 0 and xi' = 0
  }
}

TEST_CASE("TBG acceleration is bounded iff beta >= 1/2, jerk iff beta >= 2/3", "[tbg]") {
  for (double beta : {0.5, 0.6, 0.75, 0.9}) {
    const TimeBaseGenerator tbg(Params(1.0, beta, beta));
    const double g2 = tbg.gamma() * tbg.gamma();
    // (9): |xi''| <= gamma^2 beta (xi(1-xi))^(2beta-1) <= gamma^2 beta near both ends.
    for (double xi : {1e-300, 1e-100, 1e-12, 1e-6, 1 - 1e-6, 1 - 1e-12}) {
      CAPTURE(beta, xi);
      CHECK(std::isfinite(tbg.Acceleration(xi)));
      CHECK(std::abs(tbg.Acceleration(xi)) <= g2 * beta * (1 + 1e-12));
    }
    // beta = 1/2: xi''(0) = gamma^2 / 2 exactly; beta > 1/2: xi'' -> 0 at the ends.
    if (beta == 0.5) {
      CHECK(tbg.Acceleration(0.0) == Approx(g2 * 0.5).epsilon(1e-15));
    } else {
      CHECK(tbg.Acceleration(0.0) == 0.0);
    }
  }
  // beta < 1/2: |xi''| grows without bound like xi^(2beta-1) as xi -> 0.
  {
    const TimeBaseGenerator tbg(Params(1.0, 0.4, 0.4));
    double prev = 0.0;
    for (double xi : {1e-2, 1e-4, 1e-8, 1e-16, 1e-32}) {
      const double acc = std::abs(tbg.Acceleration(xi));
      CHECK(acc > prev * 2.5);  // xi^(2 beta - 1): each step (>= x1e-2 in xi) gains >= 100^0.2
      prev = acc;
    }
    CHECK(std::isinf(tbg.Acceleration(0.0)));
  }
  // Jerk (10): bounded at the ends for beta >= 2/3, unbounded for 1/2 <= beta < 2/3.
  CHECK(std::isfinite(TimeBaseGenerator(Params(1.0, 0.75, 0.75)).Jerk(1e-300)));
  CHECK(std::abs(TimeBaseGenerator(Params(1.0, 0.6, 0.6)).Jerk(1e-100)) > 1e10);
}

TEST_CASE("TBG beta = 1/2 has the elementary solution of section 2.2", "[tbg]") {
  const double eps = 1e-4;
  const double theta0 = std::acos(1 - 2 * eps);
  for (double t_f : {1.0, 5.0}) {
    const TimeBaseGenerator tbg(Params(t_f, 0.5, 0.5));
    CHECK(tbg.gamma() == Approx((M_PI - theta0) / t_f).epsilon(1e-13));
    for (double frac : {0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 0.999}) {
      const double t = frac * t_f;
      const double expected = (1 + std::cos(theta0 + tbg.gamma() * t)) / 2;
      CAPTURE(t_f, t);
      // ibeta_inv is accurate to a few ulps relative; 1e-12 absolute covers xi ~ 1e-6 at 0.999.
      CHECK(tbg.XiAt(t) == Approx(expected).epsilon(1e-12).margin(1e-14));
    }
  }
}

TEST_CASE("TBG a(0) values of section 2.3 and behaviour at and after t_f", "[tbg]") {
  // Arm presets: t_f = 5, p = 8, beta = 0.75; unicycle: t_f = 1, p = 2.
  const TimeBaseGenerator arm(Params(5.0, 0.75, 0.75));
  const TimeBaseGenerator uni(Params(1.0, 0.75, 0.75));
  CHECK(arm.TimeScale(arm.xi0(), 8.0) == Approx(0.01122635).epsilon(1e-6));  // 7 digits printed
  CHECK(uni.TimeScale(uni.xi0(), 2.0) == Approx(0.01403294).epsilon(1e-6));
  CHECK(TimeBaseGenerator::VirtualTime(uni.xi0(), 2.0) == Approx(2e-4).epsilon(1e-4));  // ~ p eps
  // xi is clamped: a negative trial value behaves as 0, never NaN (pitfall 1).
  CHECK(uni.Rate(-1e-3) == 0.0);
  CHECK(uni.XiAt(1.0) == 0.0);
  CHECK(uni.XiAt(1.5) == 0.0);
  CHECK(uni.XiAt(-1.0) == uni.xi0());
  const TimeBaseGenerator paper(Params(1.0, 0.75, 0.75, GammaMode::kPaper));
  CHECK(paper.XiAt(0.95) == 0.0);  // t_c = 0.946064 < 0.95
  CHECK(paper.XiAt(0.94) > 0.0);
  // Near t_f, xi ~ ((1 - beta1) gamma tau)^(1/(1 - beta1)) (section 2.3).
  const double tau = 1e-4;
  CHECK(uni.XiAt(1.0 - tau) ==
        Approx(std::pow(0.25 * uni.gamma() * tau, 4.0)).epsilon(1e-3));  // O(xi^(1-beta1)) term
  // Terminal-hold time t_sw = t_f - I(xi_sw) / gamma (section 2.5): arms, xi_sw = 1e-6.
  CHECK(arm.TimeAt(1e-6) == Approx(4.909859).epsilon(2e-7));
  // One-sided clock z = xi^(1 - beta1): z' = (dz/dxi) xi', a from z equals eq. (12).
  for (double xi : {1e-14, 1e-6, 0.3, 0.9, 1 - 1e-4}) {
    CAPTURE(xi);
    const double z = uni.ClockFromXi(xi);
    CHECK(uni.XiFromClock(z) == Approx(xi).epsilon(1e-14));
    // Near xi = 1, 1 - xi from the rounded z carries ~4e-16 / (1 - xi) relative error.
    CHECK(uni.ClockRate(z) == Approx(0.25 * std::pow(xi, -0.75) * uni.Rate(xi)).epsilon(1e-10));
    CHECK(uni.TimeScaleFromClock(z, 2.0) == Approx(uni.TimeScale(xi, 2.0)).epsilon(1e-10));
  }
  CHECK(uni.XiFromClock(-1e-3) == 0.0);
  CHECK(std::isinf(uni.TimeScaleFromClock(0.0, 2.0)));
  // Two-sided clock: z1 = xi^(1-beta1), z2 = (1-xi)^(1-beta2), rates from the chain rule.
  for (double xi : {1e-14, 1e-6, 0.3, 0.7, 0.9, 1 - 1e-4}) {
    CAPTURE(xi);
    const TimeBaseGenerator::Clock clock{std::pow(xi, 0.25), std::pow(1 - xi, 0.25)};
    const TimeBaseGenerator::XiPair pair = uni.XiFromClock(clock);
    CHECK(pair.xi == Approx(xi).epsilon(1e-14));
    CHECK(pair.one_minus_xi == Approx(1 - xi).epsilon(1e-12));  // 1 - 1e-4 itself is rounded
    const TimeBaseGenerator::Clock rate = uni.ClockRate(pair);
    CHECK(rate.z1 == Approx(0.25 * std::pow(xi, -0.75) * uni.Rate(xi)).epsilon(1e-12));
    CHECK(rate.z2 == Approx(-0.25 * std::pow(1 - xi, -0.75) * uni.Rate(xi)).epsilon(1e-11));
    CHECK(uni.TimeScale(pair, 2.0) == Approx(uni.TimeScale(xi, 2.0)).epsilon(1e-11));
  }
  CHECK(uni.XiFromClock({-1e-3, 1.0}).xi == 0.0);  // z1 below 0 after t_c means xi = 0
  CHECK(std::isinf(uni.TimeScale(TimeBaseGenerator::XiPair{0.0, 1.0}, 2.0)));
  // Integrating the clock under the simulator's settings (abs = rel = 1e-10, step cap t_f/200)
  // keeps the schedule: the time shift (xi - xi_closed) / xi' is at most ~1e-12 s (measured
  // 1.6e-13), and xi is resolved relatively down to xi ~ 1e-11.
  {
    namespace odeint = boost::numeric::odeint;
    using State = std::vector<double>;
    const TimeBaseGenerator::Clock c0 = uni.InitialClock();
    CHECK(c0.z2 == Approx(0.1).epsilon(1e-14));  // eps^(1 - beta2) = 1e-4^0.25
    for (double t_end : {0.1, 0.5, 0.9, 0.999}) {
      State z{c0.z1, c0.z2};
      auto rhs = [&](const State& s, State& ds, double) {
        const TimeBaseGenerator::Clock r = uni.ClockRate(uni.XiFromClock({s[0], s[1]}));
        ds[0] = r.z1;
        ds[1] = r.z2;
      };
      odeint::integrate_const(
          odeint::make_dense_output(1e-10, 1e-10, 0.005, odeint::runge_kutta_dopri5<State>()), rhs,
          z, 0.0, t_end, t_end / 10);
      const double xi = uni.XiFromClock({z[0], z[1]}).xi;
      CAPTURE(t_end);
      CHECK(std::abs((xi - uni.XiAt(t_end)) / uni.Rate(xi)) < 1e-12);
      CHECK(xi == Approx(uni.XiAt(t_end)).epsilon(1e-9));
    }
  }
  // Complement form c' = gamma (1-c)^beta1 c^beta2 equals -f(xi).
  CHECK(uni.ComplementRate(0.3) == Approx(-uni.Rate(0.7)).epsilon(1e-15));
}

TEST_CASE("TBG parameters are validated with the field named", "[tbg]") {
  auto field = [](TbgParams p) { return p.Validate().field(); };
  TbgParams p = Params(1.0, 0.75, 0.75);
  CHECK(p.Validate().ok());
  for (double bad : {0.0, -1.0, std::nan("")}) {
    TbgParams q = p; q.t_f = bad; CHECK(field(q) == "t_f");
  }
  for (double bad : {0.0, 1.0, -0.1, 1.5}) {
    TbgParams q = p; q.beta1 = bad; CHECK(field(q) == "beta1");
    TbgParams r = p; r.beta2 = bad; CHECK(field(r) == "beta2");
  }
  for (double bad : {0.0, 0.5, -1e-4}) {
    TbgParams q = p; q.eps = bad; CHECK(field(q) == "eps");
  }
}

// The smooth clock's inversion (a tabulated start, then Newton) and the fixed powers behind it
// (power.h), for exponents with the square-root path (multiples of 1/4) and without.
TEST_CASE("core: smooth clock inverts to full precision for any exponents", "[tbg]") {
  for (double b1 : {0.25, 0.5, 0.6, 0.75, 0.9}) {
    for (double b2 : {0.25, 0.5, 0.75, 0.85}) {
      const TimeBaseGenerator tbg(Params(1.0, b1, b2));
      double worst = 0.0;
      for (int i = 0; i <= 400; ++i) {
        // xi from 1e-12 to 1 - 1e-9, log-spaced at both ends.
        const double s = i / 400.0;
        const double xi = s < 0.5 ? std::pow(10.0, -12.0 + 22.0 * s) : 1.0 - std::pow(10.0, -9.0 + 16.0 * (1.0 - s));
        const double w = tbg.SmoothClockFromXi(xi);
        const TimeBaseGenerator::XiPair back = tbg.XiFromSmoothClock(w);
        // The small one of xi and 1 - xi is the one carried: xi relatively (w ~ xi^(1-beta1)),
        // 1 - xi through 2 - w ~ (1-xi)^(1-beta2), i.e. to an ulp of 2 divided by
        // (1 - beta2) (1-xi)^(1-beta2) (the condition of the reading, not of the inversion).
        const double m2 = 1.0 - b2;
        const double rel =
            xi <= 0.5 ? std::abs(back.xi - xi) / xi
                      : std::abs(back.one_minus_xi - (1.0 - xi)) / (1.0 - xi) /
                            (4.5e-16 / (m2 * std::pow(1.0 - xi, m2)) / 1e-13 + 1.0);
        worst = std::max(worst, rel);
      }
      INFO("beta1 = " << b1 << ", beta2 = " << b2);
      CHECK(worst < 1e-13);
    }
  }
  const TimeBaseGenerator tbg(Params(1.0, 0.75, 0.75));
  CHECK(tbg.XiFromSmoothClock(0.0).xi == 0.0);
  CHECK(tbg.XiFromSmoothClock(-1e-3).xi == 0.0);
  CHECK(tbg.XiFromSmoothClock(2.0).xi == 1.0);
}

TEST_CASE("core: fixed powers agree with std::pow to a few ulp", "[tbg]") {
  for (double e : {-1.25, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0, 2.0, 4.0, 4.0 / 3.0, 0.6}) {
    const rollout::core::Power power(e);
    for (double x : {0.0, 1e-300, 1e-12, 0.3, 0.5, 0.999999, 1.0, 7.5}) {
      const double expect = std::pow(x, e);
      INFO("x = " << x << ", e = " << e);
      if (std::isinf(expect)) {
        CHECK(std::isinf(power(x)));
      } else {
        CHECK(std::abs(power(x) - expect) <= 4e-16 * std::abs(expect));
      }
    }
  }
  for (double m : {0.25, 0.5, 0.75, 0.6}) {
    const rollout::core::OneMinusPower one_minus(m);
    for (double x : {0.0, 1e-300, 1e-14, 1e-6, 0.3, 0.5, 0.9}) {
      const double expect = -std::expm1(m * std::log1p(-x));
      INFO("x = " << x << ", m = " << m);
      CHECK(std::abs(one_minus(x) - expect) <= 6e-16 * expect);
    }
  }
}

namespace {

// The compile-time powers must give Power's bits exactly: the specialised runs use them and
// tests/core/specialized_run_test.cc compares those runs with the generic loop bit for bit.
template <int Q>
bool QuarterPowerMatches(double x) {
  const double a = rollout::core::QuarterPower<Q>(x);
  const double b = rollout::core::Power(Q / 4.0)(x);
  return a == b || (std::isnan(a) && std::isnan(b));
}

template <int M>
bool OneMinusQuarterPowerMatches(double x) {
  return rollout::core::OneMinusQuarterPower<M>(x) == rollout::core::OneMinusPower(M / 4.0)(x);
}

}  // namespace

TEST_CASE("core: compile-time quarter powers give the run-time Power's bits", "[tbg]") {
  for (double x : {0.0, 1e-300, 1e-12, 0.3, 0.5, 0.999999, 1.0, 7.5}) {
    INFO("x = " << x);
    CHECK(QuarterPowerMatches<-5>(x));
    CHECK(QuarterPowerMatches<-2>(x));
    CHECK(QuarterPowerMatches<-1>(x));
    CHECK(QuarterPowerMatches<1>(x));
    CHECK(QuarterPowerMatches<2>(x));
    CHECK(QuarterPowerMatches<3>(x));
    CHECK(QuarterPowerMatches<8>(x));
    CHECK(QuarterPowerMatches<16>(x));
  }
  for (double x : {0.0, 1e-300, 1e-14, 1e-6, 0.3, 0.5, 0.9}) {
    INFO("x = " << x);
    CHECK(OneMinusQuarterPowerMatches<1>(x));
    CHECK(OneMinusQuarterPowerMatches<2>(x));
    CHECK(OneMinusQuarterPowerMatches<3>(x));
  }
  // The generator's functions with QuarterPowers<3, 3> equal its own (RuntimePowers) ones.
  const TimeBaseGenerator tbg(Params(1.0, 0.75, 0.75));
  REQUIRE(tbg.HasQuarterExponents<3, 3>());
  const TimeBaseGenerator::QuarterPowers<3, 3> pw(tbg);
  for (int i = 0; i <= 200; ++i) {
    const double w = -0.01 + 2.02 * i / 200.0;
    const TimeBaseGenerator::XiPair a = tbg.XiFromSmoothClock(w);
    const TimeBaseGenerator::XiPair b = tbg.XiFromSmoothClockWith(pw, w);
    INFO("w = " << w);
    CHECK(a.xi == b.xi);
    CHECK(a.one_minus_xi == b.one_minus_xi);
    CHECK(tbg.SmoothClockRate(a) == tbg.SmoothClockRateWith(pw, a));
    CHECK(tbg.TimeScale(a, 3.0) == tbg.TimeScaleWith(pw, a, 3.0));
    const TimeBaseGenerator::Clock clock{0.5 * w, 1.0 - 0.5 * w};
    const TimeBaseGenerator::XiPair c = tbg.XiFromClock(clock);
    const TimeBaseGenerator::XiPair d = tbg.XiFromClockWith(pw, clock);
    CHECK(c.xi == d.xi);
    CHECK(c.one_minus_xi == d.one_minus_xi);
    CHECK(tbg.ClockRate(c).z1 == tbg.ClockRateWith(pw, c).z1);
    CHECK(tbg.ClockRate(c).z2 == tbg.ClockRateWith(pw, c).z2);
  }
}

// The table reader of the smooth clock for beta1 = beta2 = 3/4 (QuarterSmoothClock) against
// the closed-form relations it must satisfy and against the Newton inversion.
TEST_CASE("core: quarter smooth clock reads the clock to the last bits without Newton", "[tbg]") {
  const TimeBaseGenerator tbg(Params(1.3, 0.75, 0.75));
  REQUIRE(tbg.HasQuarterExponents<3, 3>());
  const TimeBaseGenerator::QuarterSmoothClock clock(tbg);
  double worst_u = 0.0, worst_v = 0.0, worst_small = 0.0, worst_a = 0.0, worst_rate = 0.0;
  double worst_identity = 0.0, worst_xi_rate = 0.0;
  const int n = 200000;
  for (int i = 0; i <= n; ++i) {
    // w over (0, 2), log-spaced towards both ends (xi down to ~1e-40, 1 - xi down to ~1e-40).
    const double s = (i + 0.5) / (n + 1.0);
    const double w = s < 0.5 ? std::pow(10.0, -10.0 + 10.0 * 2.0 * s)
                             : 2.0 - std::pow(10.0, -10.0 + 10.0 * 2.0 * (1.0 - s));
    if (!(w > 0.0 && w < 2.0)) continue;
    const TimeBaseGenerator::SmoothClockReading r = clock.Read(w);
    const TimeBaseGenerator::XiPair newton = tbg.XiFromSmoothClock(w);
    INFO("w = " << w);
    // u = xi^(1/4), v = (1 - xi)^(1/4) (the powers of Newton's xi, a few ulp of the truth).
    worst_u = std::max(worst_u, std::abs(r.u - std::pow(newton.xi, 0.25)) / r.u);
    worst_v = std::max(worst_v, std::abs(r.v - std::pow(newton.one_minus_xi, 0.25)) / r.v);
    // The one of xi, 1 - xi that the clock carries (the small one), relatively.
    const bool end = w <= 1.0;
    const double small = end ? r.xi.xi : r.xi.one_minus_xi;
    const double small_newton = end ? newton.xi : newton.one_minus_xi;
    worst_small = std::max(worst_small, std::abs(small - small_newton) / small_newton);
    // Closed form: w = u + 1 - v and u^4 + v^4 = 1 (to the rounding of the sums).
    worst_identity = std::max(worst_identity, std::abs(r.u + 1.0 - r.v - w) / std::max(w, 2.0 - w));
    worst_identity = std::max(worst_identity,
                              std::abs(std::pow(r.u, 4.0) + std::pow(r.v, 4.0) - 1.0));
    const double a = clock.TimeScale(r, 3.0), a_newton = tbg.TimeScale(newton, 3.0);
    worst_a = std::max(worst_a, std::abs(a - a_newton) / a_newton);
    const double rate = clock.Rate(r), rate_newton = tbg.SmoothClockRate(newton);
    worst_rate = std::max(worst_rate, std::abs(rate - rate_newton) / std::abs(rate_newton));
    // xi' = -gamma xi^(3/4) (1 - xi)^(3/4) from u and v, against the powers of Newton's pair.
    const double xi_rate_newton = -tbg.gamma() * std::pow(newton.xi, 0.75) *
                                  std::pow(newton.one_minus_xi, 0.75);
    worst_xi_rate = std::max(worst_xi_rate, std::abs(clock.XiRate(r) - xi_rate_newton) /
                                                std::abs(xi_rate_newton));
    // The generator's own functions run this reader for these exponents.
    const TimeBaseGenerator::SmoothClockReading g = tbg.ReadSmoothClock(w);
    CHECK(g.u == r.u);
    CHECK(g.v == r.v);
    CHECK(g.xi.xi == r.xi.xi);
    CHECK(tbg.SmoothClockTimeScale(g, 3.0) == a);
    CHECK(tbg.SmoothClockRateAt(g) == rate);
    CHECK(tbg.SmoothClockXiRate(g) == clock.XiRate(r));
  }
  // Bounds: the table's d is within 6e-17 of q relative (scripts/gen_quarter_clock_table.py),
  // q and 1 - d are each one more rounding, and std::pow / Newton add a few ulp of their own;
  // xi = u^4 multiplies a relative error by 4, a = p gamma v^3 / u by up to 4 (3 + 1).
  CHECK(worst_u < 4e-16);
  CHECK(worst_v < 4e-16);
  CHECK(worst_small < 1.5e-15);
  CHECK(worst_identity < 5e-16);
  CHECK(worst_a < 1.5e-15);
  CHECK(worst_rate < 1e-15);
  CHECK(worst_xi_rate < 3e-15);  // u^3 v^3: six roundings of u, v within 4e-16 each, times 3
  // Outside (0, 2) the readings of the ends, as XiFromSmoothClock.
  CHECK(clock.Read(0.0).xi.xi == 0.0);
  CHECK(clock.Read(-1e-3).u == 0.0);
  CHECK(std::isinf(clock.TimeScale(clock.Read(-1e-3), 3.0)));
  CHECK(clock.Read(2.0).xi.xi == 1.0);
  CHECK(clock.Read(2.5).v == 0.0);
  // Other exponents keep Newton (the same bits as XiFromSmoothClock, TimeScale, SmoothClockRate).
  const TimeBaseGenerator other(Params(1.0, 0.6, 0.75));
  for (double w : {1e-6, 0.3, 1.0, 1.7, 1.999}) {
    const TimeBaseGenerator::SmoothClockReading r = other.ReadSmoothClock(w);
    const TimeBaseGenerator::XiPair xi = other.XiFromSmoothClock(w);
    CHECK(r.xi.xi == xi.xi);
    CHECK(other.SmoothClockTimeScale(r, 3.0) == other.TimeScale(xi, 3.0));
    CHECK(other.SmoothClockRateAt(r) == other.SmoothClockRate(xi));
    CHECK(other.SmoothClockXiRate(r) == other.Rate(xi.xi));
  }
}
