// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The control-design model of Section 4.1.1, (4.1)-(4.5): x_1 = y, x_2 = v, x_3 = p V(x_1),
//!   x1dot = x2,  M x2dot = -f_l(x1) - D x2 + A x3 / V(x1) - A P_0,  x3dot = R T_0 U_max u,
//! with p_B = P_0 and U_max = rho_0 C P_S. Written over any load model that gives f_l and f_l'
//! (the exponential load (4.2) of Chapter 4, or phi(y)^T theta_hat of Chapter 6).

#include <cmath>

#include "epclutch/physics/load.hpp"
#include "epclutch/signals.hpp"

namespace epclutch::control {

struct ControlModelParams {
  double mass = 10.0;            //!< M [kg] (Table 4.2)
  double area = 12.3e-3;         //!< A = A_A [m^2]
  double ambient_pressure = 1e5; //!< P_0 [Pa]
  double supply_pressure = 9.5e5;//!< P_S [Pa]
  double temperature = 293.0;    //!< T_0 [K]
  double gas_constant = 288.0;   //!< R [J/(kg K)]
  double volume0 = 0.148e-3;     //!< V_0 [m^3]
  double viscous = 2000.0;       //!< D [N s/m]
  double conductance = 26.7e-9;  //!< C [m^4 s/kg]
  double density = 1.185;        //!< rho_0 [kg/m^3]
  physics::LoadModel load{};     //!< f_l of the controller's model

  //! U_max = rho_0 C P_S [kg/s] (4.1.1).
  double umax() const noexcept { return density * conductance * supply_pressure; }
  //! R T_0 U_max: the rate of x_3 with a valve fully open [J/s] (4.4c).
  double rt0_umax() const noexcept { return gas_constant * temperature * umax(); }
  //! V(x_1) = V_0 + A x_1 [m^3], for the controller's scalar.
  template <class T>
  T volume(const T& x1) const noexcept {
    return T(volume0) + T(area) * x1;
  }
};

//! The load and damping the controller works with at one sample: its own model, or the
//! observer's estimates when the StateEstimate carries them (Remark 6.1.1).
struct LoadView {
  const physics::LoadBasis* basis;
  const double* theta;
  double viscous;

  static LoadView of(const ControlModelParams& m, const StateEstimate& x) noexcept {
    if (x.has_load) return {&m.load.basis, x.theta.data(), x.d};
    return {&m.load.basis, m.load.theta.data(), m.viscous};
  }
  static LoadView of(const ControlModelParams& m) noexcept { return {&m.load.basis, m.load.theta.data(), m.viscous}; }
  //! f_l(y) [N].
  template <class T>
  T force(const T& y) const noexcept {
    return physics::load_force(*basis, y, theta);
  }
  //! f_l'(y) [N/m].
  template <class T>
  T slope(const T& y) const noexcept {
    return physics::load_slope(*basis, y, theta);
  }
};

//! x_3* of the steady-state relation (4.5): x_3* = V(x_1*) / A (f_l(x_1*) + A P_0) [J].
template <class T>
T x3_star(const ControlModelParams& m, const LoadView& l, const T& x1s) noexcept {
  return m.volume(x1s) / T(m.area) * (l.force(x1s) + T(m.area * m.ambient_pressure));
}

//! Right-hand side of (4.4) for the state (x1, x2, x3) and input u in [-1, 1].
struct ControlState {
  double x1 = 0.0, x2 = 0.0, x3 = 0.0;
};
inline ControlState control_model_derivative(const ControlModelParams& m, const LoadView& l, const ControlState& x,
                                             double u) noexcept {
  return {x.x2,
          (-l.force(x.x1) - l.viscous * x.x2 + m.area * x.x3 / m.volume(x.x1) - m.area * m.ambient_pressure) / m.mass,
          m.rt0_umax() * u};
}

}  // namespace epclutch::control
