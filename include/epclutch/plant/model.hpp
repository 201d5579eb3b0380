// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The 5-state actuator model of Section 6.1.1 (6.1) / Appendix A (A.22)-(A.23), one function of
//! (parameters, state, valve opening). States y, v, p_A, p_B, z; z is the normalized pre-sliding
//! deflection of (5.1), |z| <= 1 (the full LuGre model of (3.7)/(A.3) in these units).

#include <cmath>

#include "epclutch/physics/chamber.hpp"
#include "epclutch/physics/friction.hpp"
#include "epclutch/physics/load.hpp"
#include "epclutch/physics/valve_flow.hpp"

namespace epclutch::plant {

//! Every constant of the true system (the "plant"). S: the scalar of the mass, the chamber's,
//! the flows' and the friction's constants: double, but in the identification a ceres::Jet (the
//! simulated log differentiated by any of them); the load's weights are the fit's own argument.
template <class S = double>
struct PlantParamsT {
  S mass{10.0};                           //!< M, piston mass [kg]
  physics::ChamberParamsT<S> chamber{};   //!< areas, volumes, gas constants
  physics::FlowParamsT<S> flow{};         //!< valve and restriction flows
  physics::FrictionParamsT<S> friction{}; //!< LuGre friction
  physics::LoadModel load{};              //!< clutch load f_l(y) = phi(y)^T theta
  double stroke = 0.025;                  //!< end stop position (the other one is y = 0) [m]
  double initial_position = 0.0;          //!< y(0) [m]
};
using PlantParams = PlantParamsT<>;

//! The state x = (y, v, p_A, p_B, z).
template <class T>
struct PlantStateT {
  T y{};    //!< piston position [m]
  T v{};    //!< piston velocity [m/s]
  T p_a{};  //!< pressure in chamber A [Pa]
  T p_b{};  //!< pressure in chamber B [Pa]
  T z{};    //!< normalized pre-sliding deflection [-]
};
using PlantState = PlantStateT<double>;

template <class T>
PlantStateT<T> operator+(const PlantStateT<T>& a, const PlantStateT<T>& b) {
  return {a.y + b.y, a.v + b.v, a.p_a + b.p_a, a.p_b + b.p_b, a.z + b.z};
}
template <class T, class S>
PlantStateT<T> operator*(const S& s, const PlantStateT<T>& a) {
  const T k = T(s);
  return {k * a.y, k * a.v, k * a.p_a, k * a.p_b, k * a.z};
}

//! Equilibrium start of (A.24): y = initial_position, v = 0, p_A = p_B = P_0, z = 0.
inline PlantState initial_state(const PlantParams& p) {
  return {p.initial_position, 0.0, p.chamber.ambient_pressure, p.chamber.ambient_pressure, 0.0};
}

//! Right-hand side of (6.1a)-(6.1e) / (A.22)-(A.23), for mean valve openings y_u,s and y_u,e
//! in [0, 1] (from duties by (3.19)/(3.20)):
//!   ydot = v
//!   M vdot = A_A p_A - A_B p_B - A_0 P_0 - f_l(y) - f_f(v, z)                  (6.1b), (3.2)
//!   p_A dot = -A_A v / V_A(y) p_A + R T_0 / V_A(y) w_v(p_A, u)                    (6.1c), (3.18)
//!   p_B dot = +A_B v / V_B(y) p_B + R T_0 / V_B(y) w_r(p_B)                       (6.1d), (3.21)
//!   (F/K_z) zdot = v - |v| z                                                    (6.1e), (5.1)
//! with f_f = F z + D v (+ D_z (F/K_z) zdot for the full LuGre model of Appendix A), for load
//! the load force f_l(y) evaluated by the caller (the identification evaluates it for ceres::Jet).
template <class T, class S>
EPCLUTCH_INLINE PlantStateT<T> plant_derivative_with_force(const PlantParamsT<S>& p, const PlantStateT<T>& x, const T& opening_supply,
                                                           const T& opening_exhaust, const T& f_load) {
  const auto& c = p.chamber;
  const T va = physics::volume_a(c, x.y);
  const T vb = physics::volume_b(c, x.y);
  const T rt = T(c.gas_constant * c.temperature);
  const T f_friction = physics::normalized_friction_force(p.friction, x.v, x.z);
  const T f_pressure = physics::pressure_force(c, x.p_a, x.p_b);
  const T w_v = physics::valve_flow(p.flow, c.ambient_pressure, x.p_a, opening_supply, opening_exhaust);
  const T w_r = physics::restriction_flow(p.flow, c.ambient_pressure, x.p_b);
  PlantStateT<T> d;
  d.y = x.v;
  d.v = (f_pressure - f_load - f_friction) / T(p.mass);
  d.p_a = (-T(c.area_a) * x.v * x.p_a + rt * w_v) / va;
  d.p_b = (T(c.area_b) * x.v * x.p_b + rt * w_r) / vb;
  d.z = physics::normalized_deflection_rate(p.friction, x.v, x.z);
  return d;
}

//! (6.1) for load weights theta of any scalar type.
template <class T, class W>
PlantStateT<T> plant_derivative_with_load(const PlantParams& p, const PlantStateT<T>& x, const T& opening_supply,
                                          const T& opening_exhaust, const W* theta) {
  return plant_derivative_with_force(p, x, opening_supply, opening_exhaust, physics::load_force(p.load.basis, x.y, theta));
}

//! (6.1) with the plant's own load weights.
template <class T>
PlantStateT<T> plant_derivative(const PlantParams& p, const PlantStateT<T>& x, const T& opening_supply,
                                const T& opening_exhaust) {
  return plant_derivative_with_load(p, x, opening_supply, opening_exhaust, p.load.theta.data());
}

//! End stops at y = 0 and y = stroke (THESIS-NOTES.md; region O of 4.1.1): the position is
//! clamped and a velocity into the stop is set to zero (an inelastic stop).
template <class T>
void apply_end_stops(PlantStateT<T>& x, double stroke) {
  if (x.y <= T(0.0)) {
    x.y = T(0.0);
    if (x.v < T(0.0)) x.v = T(0.0);
  } else if (x.y >= T(stroke)) {
    x.y = T(stroke);
    if (x.v > T(0.0)) x.v = T(0.0);
  }
}

}  // namespace epclutch::plant
