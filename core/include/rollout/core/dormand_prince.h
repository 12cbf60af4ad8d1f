#pragma once
// The continuous loop's integrator (tbg-arm-unicycle.md 6): the Dormand-Prince 5(4) pair with
// first-same-as-last stages, the standard error control and the 4th-order dense output (Hairer,
// Norsett, Wanner, Solving ODE I, II.4-II.6). It is Boost.Odeint's
// make_dense_output(abs, rel, max_dt, runge_kutta_dopri5<State>()) operation for operation (the
// Boost 1.81 headers runge_kutta_dopri5.hpp, controlled_runge_kutta.hpp, dense_output_runge_kutta.hpp
// and default_operations.hpp): the stage sums x + h a1 k1 + h a2 k2 + ... summed left to right with
// each h a_i formed first, the error estimate and its infinity norm, the step-size rule with
// std::pow, the max_dt limit and the retry loop, the interpolant. So it gives the same bits as
// odeint (tests/core/dormand_prince_test.cc holds it against odeint), without odeint's algebra,
// operations and resizing layers. Those cost few instructions once inlined, but the code they
// compile to ran the small unicycle runs ~17 % slower in CPU time (BENCHMARKS.md, Core, fifth
// pass): here the loops run on the state's elements directly, a fixed count for
// std::array<double, N> (unrolled by the compiler), the vector's size for std::vector<double>.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

namespace rollout::core::detail {

// Controlled Dormand-Prince 5(4) stepper with dense output on State = std::array<double, N> or
// std::vector<double> (every buffer of the vector's size, allocated once at construction).
// system(x, dxdt, t) writes x' at (x, t).
template <class State>
class DormandPrince45 {
 public:
  // abs_tol, rel_tol: the error tolerances; max_dt: the largest step (0: none). n: the state size
  // (a std::array's own size).
  DormandPrince45(double abs_tol, double rel_tol, double max_dt, std::size_t n)
      : abs_tol_(abs_tol), rel_tol_(rel_tol), max_dt_(max_dt) {
    if constexpr (std::is_same_v<State, std::vector<double>>) {
      for (State* v : {&x_[0], &x_[1], &d_[0], &d_[1], &xtmp_, &k2_, &k3_, &k4_, &k5_, &k6_, &xerr_}) {
        v->assign(n, 0.0);
      }
    }
  }

  // Restarts at (x0, t0) with the trial step dt0; the derivative there is computed by the next
  // DoStep (odeint's initialize).
  void Initialize(const State& x0, double t0, double dt0) {
    std::copy(x0.begin(), x0.end(), x_[cur_].begin());
    t_ = t0;
    dt_ = dt0;
    deriv_ready_ = false;
  }

  // One accepted step from current_time(): tries, shrinking the step after each rejection, until
  // the error is within tolerance; returns (t_old, t_new). Throws std::runtime_error after 500
  // rejections in a row (odeint's failed_step_checker, with its message).
  template <class System>
  std::pair<double, double> DoStep(System&& system) {
    if (!deriv_ready_) {
      system(x_[cur_], d_[cur_], t_);
      deriv_ready_ = true;
    }
    t_old_ = t_;
    int tries = 0;
    bool accepted = false;
    do {
      accepted = TryStep(system);
      // odeint counts every try, the accepted one too, and fails on the 501st.
      if (tries++ >= kMaxTries) {
        throw std::runtime_error(
            "Max number of iterations exceeded (500). A new step size was not found.");
      }
    } while (!accepted);
    cur_ ^= 1;
    return {t_old_, t_};
  }

  // The dense output at t in [previous_time(), current_time()] (HNW II.6, (6.12)-(6.13) with
  // odeint's coefficients): x(t_old + theta dt) = x_old + dt sum_i b_i(theta) k_i.
  void CalcState(double t, State& x) const {
    constexpr double b1 = 35.0 / 384.0;
    constexpr double b3 = 500.0 / 1113.0;
    constexpr double b4 = 125.0 / 192.0;
    constexpr double b5 = -2187.0 / 6784.0;
    constexpr double b6 = 11.0 / 84.0;
    const double dt = t_ - t_old_;
    const double theta = (t - t_old_) / dt;
    const double x1 = 5.0 * (2558722523.0 - 31403016.0 * theta) / 11282082432.0;
    const double x3 = 100.0 * (882725551.0 - 15701508.0 * theta) / 32700410799.0;
    const double x4 = 25.0 * (443332067.0 - 31403016.0 * theta) / 1880347072.0;
    const double x5 = 32805.0 * (23143187.0 - 3489224.0 * theta) / 199316789632.0;
    const double x6 = 55.0 * (29972135.0 - 7076736.0 * theta) / 822651844.0;
    const double x7 = 10.0 * (7414447.0 - 829305.0 * theta) / 29380423.0;
    const double theta_m_1 = theta - 1.0;
    const double theta_sq = theta * theta;
    const double a = theta_sq * (3.0 - 2.0 * theta);
    const double b = theta_sq * theta_m_1;
    const double c = theta_sq * theta_m_1 * theta_m_1;
    const double d = theta * theta_m_1 * theta_m_1;
    const double h1 = dt * (a * b1 - c * x1 + d);
    const double h3 = dt * (a * b3 + c * x3);
    const double h4 = dt * (a * b4 - c * x4);
    const double h5 = dt * (a * b5 + c * x5);
    const double h6 = dt * (a * b6 - c * x6);
    const double h7 = dt * (b + c * x7);
    const State& x_old = x_[cur_ ^ 1];
    const State& k1 = d_[cur_ ^ 1];
    const State& k7 = d_[cur_];
    for (std::size_t i = 0; i < size(); ++i) {
      x[i] = x_old[i] + h1 * k1[i] + h3 * k3_[i] + h4 * k4_[i] + h5 * k5_[i] + h6 * k6_[i] +
             h7 * k7[i];
    }
  }

  const State& current_state() const { return x_[cur_]; }
  double current_time() const { return t_; }
  double previous_time() const { return t_old_; }
  // The trial step of the next DoStep.
  double current_time_step() const { return dt_; }

 private:
  static constexpr int kMaxTries = 500;
  static constexpr int kOrder = 5;       // of the propagated solution
  static constexpr int kErrorOrder = 4;  // of the embedded one
  // 5^-p, the error floor of the step growth: 5^-5 = 0.00032 exactly in decimal, so the literal
  // is the correctly rounded value of odeint's pow(5, -5) (the test checks the library's).
  static constexpr double kErrorFloor = 0.00032;

  std::size_t size() const {
    if constexpr (std::is_same_v<State, std::vector<double>>) {
      return xtmp_.size();
    } else {
      return std::tuple_size_v<State>;
    }
  }

  // One try of the step dt_ from (x_[cur_], t_) into the other buffers (controlled_runge_kutta's
  // fsal try_step): rejected (dt_ shrunk) or accepted (t_ advanced, dt_ grown).
  template <class System>
  bool TryStep(System& system) {
    if (!WithinMaxStep(dt_)) {
      dt_ = max_dt_;
      return false;
    }
    Stages(system, t_, dt_);
    const double err = ErrorNorm(dt_);
    if (err > 1.0) {
      dt_ = DecreasedStep(dt_, err);
      return false;
    }
    t_ += dt_;
    dt_ = IncreasedStep(dt_, err);
    return true;
  }

  // The six stages after k1 = d_[cur_], the 5th-order solution into x_[cur_ ^ 1] with its
  // derivative (the next step's k1) into d_[cur_ ^ 1], and the error estimate into xerr_.
  template <class System>
  void Stages(System& system, double t, double dt) {
    constexpr double a2 = 1.0 / 5.0;
    constexpr double a3 = 3.0 / 10.0;
    constexpr double a4 = 4.0 / 5.0;
    constexpr double a5 = 8.0 / 9.0;
    constexpr double b21 = 1.0 / 5.0;
    constexpr double b31 = 3.0 / 40.0;
    constexpr double b32 = 9.0 / 40.0;
    constexpr double b41 = 44.0 / 45.0;
    constexpr double b42 = -56.0 / 15.0;
    constexpr double b43 = 32.0 / 9.0;
    constexpr double b51 = 19372.0 / 6561.0;
    constexpr double b52 = -25360.0 / 2187.0;
    constexpr double b53 = 64448.0 / 6561.0;
    constexpr double b54 = -212.0 / 729.0;
    constexpr double b61 = 9017.0 / 3168.0;
    constexpr double b62 = -355.0 / 33.0;
    constexpr double b63 = 46732.0 / 5247.0;
    constexpr double b64 = 49.0 / 176.0;
    constexpr double b65 = -5103.0 / 18656.0;
    constexpr double c1 = 35.0 / 384.0;
    constexpr double c3 = 500.0 / 1113.0;
    constexpr double c4 = 125.0 / 192.0;
    constexpr double c5 = -2187.0 / 6784.0;
    constexpr double c6 = 11.0 / 84.0;
    constexpr double dc1 = c1 - 5179.0 / 57600.0;
    constexpr double dc3 = c3 - 7571.0 / 16695.0;
    constexpr double dc4 = c4 - 393.0 / 640.0;
    constexpr double dc5 = c5 - -92097.0 / 339200.0;
    constexpr double dc6 = c6 - 187.0 / 2100.0;
    constexpr double dc7 = -1.0 / 40.0;
    const std::size_t n = size();
    const State& x = x_[cur_];
    const State& k1 = d_[cur_];
    State& out = x_[cur_ ^ 1];
    State& k7 = d_[cur_ ^ 1];
    {
      const double h1 = dt * b21;
      for (std::size_t i = 0; i < n; ++i) xtmp_[i] = x[i] + h1 * k1[i];
    }
    system(xtmp_, k2_, t + dt * a2);
    {
      const double h1 = dt * b31, h2 = dt * b32;
      for (std::size_t i = 0; i < n; ++i) xtmp_[i] = x[i] + h1 * k1[i] + h2 * k2_[i];
    }
    system(xtmp_, k3_, t + dt * a3);
    {
      const double h1 = dt * b41, h2 = dt * b42, h3 = dt * b43;
      for (std::size_t i = 0; i < n; ++i) {
        xtmp_[i] = x[i] + h1 * k1[i] + h2 * k2_[i] + h3 * k3_[i];
      }
    }
    system(xtmp_, k4_, t + dt * a4);
    {
      const double h1 = dt * b51, h2 = dt * b52, h3 = dt * b53, h4 = dt * b54;
      for (std::size_t i = 0; i < n; ++i) {
        xtmp_[i] = x[i] + h1 * k1[i] + h2 * k2_[i] + h3 * k3_[i] + h4 * k4_[i];
      }
    }
    system(xtmp_, k5_, t + dt * a5);
    {
      const double h1 = dt * b61, h2 = dt * b62, h3 = dt * b63, h4 = dt * b64, h5 = dt * b65;
      for (std::size_t i = 0; i < n; ++i) {
        xtmp_[i] = x[i] + h1 * k1[i] + h2 * k2_[i] + h3 * k3_[i] + h4 * k4_[i] + h5 * k5_[i];
      }
    }
    system(xtmp_, k6_, t + dt);
    {
      const double h1 = dt * c1, h3 = dt * c3, h4 = dt * c4, h5 = dt * c5, h6 = dt * c6;
      for (std::size_t i = 0; i < n; ++i) {
        out[i] = x[i] + h1 * k1[i] + h3 * k3_[i] + h4 * k4_[i] + h5 * k5_[i] + h6 * k6_[i];
      }
    }
    system(out, k7, t + dt);
    {
      const double e1 = dt * dc1, e3 = dt * dc3, e4 = dt * dc4, e5 = dt * dc5, e6 = dt * dc6,
                   e7 = dt * dc7;
      for (std::size_t i = 0; i < n; ++i) {
        xerr_[i] = e1 * k1[i] + e3 * k3_[i] + e4 * k4_[i] + e5 * k5_[i] + e6 * k6_[i] + e7 * k7[i];
      }
    }
  }

  // max_i |err_i| / (abs_tol + rel_tol (|x_i| + |dt| |x'_i|)) at the step's start
  // (default_error_checker with a_x = a_dxdt = 1). std::max(m, e) keeps m when e is NaN, as
  // odeint's norm does.
  double ErrorNorm(double dt) const {
    const State& x = x_[cur_];
    const State& dxdt = d_[cur_];
    const double adt = std::abs(dt);
    double m = 0.0;
    for (std::size_t i = 0; i < size(); ++i) {
      const double e =
          std::abs(xerr_[i]) / (abs_tol_ + rel_tol_ * (std::abs(x[i]) + adt * std::abs(dxdt[i])));
      m = std::max(m, std::abs(e));
    }
    return m;
  }

  // dt <= max_dt up to one epsilon, in the step's direction (odeint's less_eq_with_sign).
  bool WithinMaxStep(double dt) const {
    if (max_dt_ == 0.0) return true;
    constexpr double eps = std::numeric_limits<double>::epsilon();
    return dt > 0.0 ? dt - max_dt_ <= eps : max_dt_ - dt <= eps;
  }

  // The smaller of dt and max_dt in magnitude, in dt's direction (odeint's min_abs).
  double LimitedStep(double dt) const {
    if (max_dt_ == 0.0) return dt;
    return dt > 0.0 ? std::min(dt, max_dt_) : std::max(dt, max_dt_);
  }

  // After a rejection: dt * max(0.9 err^(-1/(q-1)), 1/5) with q the error order.
  double DecreasedStep(double dt, double err) const {
    dt *= std::max(9.0 / 10.0 * std::pow(err, -1.0 / (kErrorOrder - 1)), 1.0 / 5.0);
    return LimitedStep(dt);
  }

  // After an acceptance with err < 1/2: dt * 0.9 err^(-1/p), err floored at 5^-p (a growth of
  // at most 4.5) with p the order; otherwise dt unchanged. At the floor (a smooth stretch, often
  // the max_dt-limited steps) the factor is the constant max_growth_, not a std::pow per step.
  double IncreasedStep(double dt, double err) const {
    if (err < 0.5) {
      if (kErrorFloor < err) {
        dt *= 9.0 / 10.0 * std::pow(err, -1.0 / kOrder);
      } else {
        dt *= max_growth_;
      }
      dt = LimitedStep(dt);
    }
    return dt;
  }

  // 0.9 (5^-p)^(-1/p): the growth factor at the error floor, from the same std::pow call at run
  // time (the volatile keeps the compiler from folding it with a differently rounded constant).
  static double GrowthAtErrorFloor() {
    volatile double floor = kErrorFloor;
    return 9.0 / 10.0 * std::pow(floor, -1.0 / kOrder);
  }

  double abs_tol_;
  double rel_tol_;
  double max_dt_;
  double max_growth_ = GrowthAtErrorFloor();
  // The step's two ends: x_[cur_], d_[cur_] at t_; x_[cur_ ^ 1], d_[cur_ ^ 1] at t_old_ after a
  // step (the next step's output before it).
  std::array<State, 2> x_{};
  std::array<State, 2> d_{};
  State xtmp_{}, k2_{}, k3_{}, k4_{}, k5_{}, k6_{}, xerr_{};
  int cur_ = 0;
  double t_ = 0.0;
  double t_old_ = 0.0;
  double dt_ = 0.0;
  bool deriv_ready_ = false;
};

}  // namespace rollout::core::detail
