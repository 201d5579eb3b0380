// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Valve and restriction flows, thesis Section 3.4: (3.11), (3.17)-(3.21); Appendix A (A.10)-(A.13).

#include <algorithm>

#include "epclutch/physics/pressure_ratio.hpp"

namespace epclutch::physics {

//! Constants of the flows into and out of the two chambers. The ambient (= exhaust) pressure P_0
//! is a chamber constant (ChamberParams) and is passed in, so that it has one home. S: the
//! scalar of the density, the supply pressure and the conductances, double but in the
//! identification; the pressure-ratio function's B and b and the duties' thresholds select its
//! branches and stay double.
template <class S = double>
struct FlowParamsT {
  S density{1.185};                     //!< rho_0, air density at reference conditions [kg/m^3]
  S supply_pressure{9.5e5};             //!< P_S [Pa]
  S conductance_supply{17e-9};          //!< C_s [m^4 s/kg]
  S conductance_exhaust{23e-9};         //!< C_e [m^4 s/kg]
  S conductance_restriction{5e-8};      //!< C_r, outlet restriction of chamber B [m^4 s/kg]
  double b_supply = 0.0;                //!< B_vs of (A.10) [-]; 0 gives (3.16)
  double b_exhaust = 0.0;               //!< B_ve of (A.10) [-]
  double b_in = 0.0;                    //!< B_in of (A.12) [-]
  double b_out = 0.0;                   //!< B_out of (A.13) [-]
  double critical_ratio = kCriticalPressureRatio;  //!< B_0 of (3.14) [-]
  double duty_start_supply = 0.0;       //!< R_0,s of (3.19): duty where the supply valve starts to open [-]
  double duty_full_supply = 1.0;        //!< R_1,s of (3.19): duty where it is fully open [-]
  double duty_start_exhaust = 0.0;      //!< R_0,e of (3.20) [-]
  double duty_full_exhaust = 1.0;       //!< R_1,e of (3.20) [-]
};
using FlowParams = FlowParamsT<>;

//! Mean valve opening from a PWM duty, (3.19)/(3.20): sat_[0,1]((u - R0) / (R1 - R0)).
//! Duties 0 and 1 give openings 0 and 1 whenever 0 <= R0 < R1 <= 1 (on/off is the special case).
template <class T>
T mean_valve_opening(const T& duty, double r0, double r1) {
  const T x = (duty - T(r0)) / T(r1 - r0);
  if (x <= T(0.0)) return T(0.0);
  if (x >= T(1.0)) return T(1.0);
  return x;
}

//! Orifice flow (3.11): w = rho_0 C omega(r, B) p_h with r = p_l / p_h.
template <class T, class S>
EPCLUTCH_INLINE T orifice_flow(const S& density, const S& conductance, const T& p_low, const T& p_high, double b, double b0) {
  return T(density * conductance) * omega(p_low / p_high, b, b0) * p_high;
}

//! Net valve flow into chamber A (3.18), with the B-valued pressure-ratio function of (A.10):
//! w_v = rho_0 C_s omega(p_A/P_S) P_S y_s - rho_0 C_e omega(P_0/p_A) p_A y_e,
//! where y_s, y_e are the mean openings of (3.19)/(3.20) [kg/s].
template <class T, class S, class P>
EPCLUTCH_INLINE T valve_flow(const FlowParamsT<S>& f, const P& ambient_pressure, const T& p_a, const T& opening_supply, const T& opening_exhaust) {
  const T ps = T(f.supply_pressure);
  const T p0 = T(ambient_pressure);
  T w(0.0);
  // a closed valve contributes nothing: skip its orifice function (the common case on/off)
  if (opening_supply != T(0.0)) {
    w += orifice_flow(f.density, f.conductance_supply, p_a, ps, f.b_supply, f.critical_ratio) * opening_supply;
  }
  if (opening_exhaust != T(0.0)) {
    w -= orifice_flow(f.density, f.conductance_exhaust, p0, p_a, f.b_exhaust, f.critical_ratio) * opening_exhaust;
  }
  return w;
}

//! Net flow into chamber B through its fixed outlet restriction (3.21), C_r in both directions
//! (THESIS-NOTES.md: the printed C_e in the outflow is a typo), B-valued as (A.12)/(A.13):
//! w_r = rho_0 C_r omega(p_B/P_0, B_in) P_0 - rho_0 C_r omega(P_0/p_B, B_out) p_B [kg/s].
template <class T, class S, class P>
EPCLUTCH_INLINE T restriction_flow(const FlowParamsT<S>& f, const P& ambient_pressure, const T& p_b) {
  const T p0 = T(ambient_pressure);
  // omega vanishes for r >= 1: only the flow down the pressure difference is non-zero
  if (p_b < p0) return orifice_flow(f.density, f.conductance_restriction, p_b, p0, f.b_in, f.critical_ratio);
  if (p0 < p_b) return -orifice_flow(f.density, f.conductance_restriction, p0, p_b, f.b_out, f.critical_ratio);
  return T(0.0);
}

}  // namespace epclutch::physics
