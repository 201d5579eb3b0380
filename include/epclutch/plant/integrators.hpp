// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Integrators of the plant over one step with the valve opening held (zero-order hold):
//! explicit Euler (the thesis's, 6.1.1), classical RK4, and adaptive Dormand-Prince 5(4)
//! (the method of Matlab's ode45, Appendix A) as the reference. All allocation-free.

#include <algorithm>
#include <cmath>

#include "epclutch/plant/model.hpp"

namespace epclutch::plant {

enum class Integrator { Euler, Rk4, Dopri5 };

//! One explicit Euler step (6.1.1): x_k = x_{k-1} + dt f(x_{k-1}, u_{k-1}).
template <class T>
PlantStateT<T> euler_step(const PlantParams& p, const PlantStateT<T>& x, const T& os, const T& oe, double dt) {
  return x + dt * plant_derivative(p, x, os, oe);
}

//! One classical fourth-order Runge-Kutta step.
template <class T>
PlantStateT<T> rk4_step(const PlantParams& p, const PlantStateT<T>& x, const T& os, const T& oe, double dt) {
  const auto k1 = plant_derivative(p, x, os, oe);
  const auto k2 = plant_derivative(p, x + (0.5 * dt) * k1, os, oe);
  const auto k3 = plant_derivative(p, x + (0.5 * dt) * k2, os, oe);
  const auto k4 = plant_derivative(p, x + dt * k3, os, oe);
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

//! Tolerances of the adaptive integrator. The error of component i is measured against
//! abs_tol * scale_i + rel_tol * |x_i|, with scales (stroke, 1 m/s, P_S, P_S, 1).
struct Dopri5Settings {
  double rel_tol = 1e-8;
  double abs_tol = 1e-8;
  int max_substeps = 100000;  //!< per call; more is reported as failure
};

//! Integrates from x over [0, dt] with adaptive Dormand-Prince 5(4) substeps (ode45's method,
//! the 5th-order solution propagated). `h` carries the substep size between calls.
//! Returns false if the substep budget ran out or the error became non-finite.
inline bool dopri5_integrate(const PlantParams& p, PlantState& x, double os, double oe, double dt, double& h,
                             const Dopri5Settings& s = {}) {
  using T = double;
  using std::abs;
  using std::max;
  using std::min;
  using std::pow;
  // Butcher tableau of Dormand & Prince (1980).
  constexpr double a21 = 1.0 / 5.0;
  constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
  constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
  constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0, a54 = -212.0 / 729.0;
  constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0, a64 = 49.0 / 176.0,
                   a65 = -5103.0 / 18656.0;
  constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0, b5 = -2187.0 / 6784.0, b6 = 11.0 / 84.0;
  // e = b - b*, the difference to the embedded 4th-order weights.
  constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0, e5 = -17253.0 / 339200.0,
                   e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
  const double scale[5] = {p.stroke, 1.0, p.flow.supply_pressure, p.flow.supply_pressure, 1.0};

  double t = 0.0;
  if (!(h > 0.0) || h > dt) h = dt;
  for (int n = 0; n < s.max_substeps; ++n) {
    if (t >= dt * (1.0 - 1e-14)) return true;
    const double hh = min(h, dt - t);
    const auto k1 = plant_derivative(p, x, os, oe);
    const auto k2 = plant_derivative(p, x + (hh * a21) * k1, os, oe);
    const auto k3 = plant_derivative(p, x + hh * (a31 * k1 + a32 * k2), os, oe);
    const auto k4 = plant_derivative(p, x + hh * (a41 * k1 + a42 * k2 + a43 * k3), os, oe);
    const auto k5 = plant_derivative(p, x + hh * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4), os, oe);
    const auto k6 = plant_derivative(p, x + hh * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5), os, oe);
    const auto xn = x + hh * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
    const auto k7 = plant_derivative(p, xn, os, oe);
    const auto err = hh * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
    const T ev[5] = {err.y, err.v, err.p_a, err.p_b, err.z};
    const T x0[5] = {x.y, x.v, x.p_a, x.p_b, x.z};
    const T x1[5] = {xn.y, xn.v, xn.p_a, xn.p_b, xn.z};
    double e = 0.0;
    for (int i = 0; i < 5; ++i) {
      const double sc = s.abs_tol * scale[i] + s.rel_tol * max(abs(x0[i]), abs(x1[i]));
      e = max(e, abs(ev[i]) / sc);
    }
    if (!std::isfinite(e)) return false;
    if (e <= 1.0) {
      t += hh;
      x = xn;
    }
    const double factor = e == 0.0 ? 5.0 : min(5.0, max(0.2, 0.9 * pow(e, -0.2)));
    h = hh * factor;
  }
  return false;
}

}  // namespace epclutch::plant
