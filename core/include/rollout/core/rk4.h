#pragma once
// One classical Runge-Kutta 4 step, the fixed-step integrator of sampled runs (ball-plate.md 1.3),
// written out so that a plant can run it on fixed-size vectors with its derivatives inlined
// (Plant::AdvanceRk4). The arithmetic is Boost.Odeint's runge_kutta4 operation for operation
// (stages x + dt/2 k1, x + dt/2 k2, x + dt k3; x + dt/6 k1 + dt/3 k2 + dt/3 k3 + dt/6 k4 summed left
// to right), so every vector type gives the same bits as the odeint stepper did.
#include <Eigen/Core>

namespace rollout::core {

// x <- x + RK4 step of size dt from t for x' = f(x, t); `f(s, sdot, t)` is called with s = x and
// s = tmp. k1..k4 and tmp are work vectors of x's size.
template <class X, class Vec, class Deriv>
void Rk4Step(Deriv&& f, double t, double dt, X& x, Vec& k1, Vec& k2, Vec& k3, Vec& k4,
             Vec& tmp) {
  const Eigen::Index n = x.size();
  const double dh = dt / 2.0;
  const double th = t + dh;
  f(x, k1, t);
  for (Eigen::Index i = 0; i < n; ++i) tmp[i] = x[i] + dh * k1[i];
  f(tmp, k2, th);
  for (Eigen::Index i = 0; i < n; ++i) tmp[i] = x[i] + dh * k2[i];
  f(tmp, k3, th);
  for (Eigen::Index i = 0; i < n; ++i) tmp[i] = x[i] + dt * k3[i];
  f(tmp, k4, t + dt);
  const double dt6 = dt / 6.0;
  const double dt3 = dt / 3.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    x[i] = x[i] + dt6 * k1[i] + dt3 * k2[i] + dt3 * k3[i] + dt6 * k4[i];
  }
}

}  // namespace rollout::core
