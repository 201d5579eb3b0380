// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Chamber geometry and gas, thesis Sections 3.1, 3.3 and 5.1.1: volumes, pressure force (3.2),
//! mass/pressure conversion (5.3)/(5.4).

namespace epclutch::physics {

//! S: the parameters' scalar, double but in the identification (a ceres::Jet: the derivatives of
//! the simulated log by the fitted parameters).
template <class S = double>
struct ChamberParamsT {
  S area_a{12.3e-3};        //!< A_A, piston area in chamber A [m^2]
  S area_b{11.848e-3};      //!< A_B, piston area in chamber B [m^2]
  S area_rod{4.52e-4};      //!< A_0 = A_A - A_B, piston rod area [m^2]
  S volume_a0{0.148e-3};    //!< V_A,0, volume of chamber A at y = 0 [m^3]
  S volume_b0{0.012};       //!< V_B,0, volume of chamber B at y = 0 [m^3]
  S ambient_pressure{1e5};  //!< P_0 [Pa]
  S gas_constant{288.0};    //!< R of air [J/(kg K)]
  S temperature{293.0};     //!< T_0 [K]
};
using ChamberParams = ChamberParamsT<>;

//! V_A(y) = V_A,0 + A_A y (3.3) [m^3].
template <class T, class S>
T volume_a(const ChamberParamsT<S>& c, const T& y) {
  return T(c.volume_a0) + T(c.area_a) * y;
}

//! V_B(y) = V_B,0 - A_B y [m^3]: 3.3 prints a plus, a typo (THESIS-NOTES.md); 5.1.1 has the minus.
template <class T, class S>
T volume_b(const ChamberParamsT<S>& c, const T& y) {
  return T(c.volume_b0) - T(c.area_b) * y;
}

//! Pressure force (3.2): f_p = A_A p_A - A_B p_B - A_0 P_0 [N].
template <class T, class S>
T pressure_force(const ChamberParamsT<S>& c, const T& p_a, const T& p_b) {
  return T(c.area_a) * p_a - T(c.area_b) * p_b - T(c.area_rod * c.ambient_pressure);
}

//! Pressure from air mass (5.3)/(5.4): p = R T_0 m / V [Pa].
template <class T, class S>
T pressure_from_mass(const ChamberParamsT<S>& c, const T& mass, const T& volume) {
  return T(c.gas_constant * c.temperature) * mass / volume;
}

//! Air mass from pressure, inverse of (5.3)/(5.4): m = p V / (R T_0) [kg].
template <class T, class S>
T mass_from_pressure(const ChamberParamsT<S>& c, const T& pressure, const T& volume) {
  return pressure * volume / T(c.gas_constant * c.temperature);
}

}  // namespace epclutch::physics
