// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Pressure-ratio functions of the orifice flow, thesis Section 3.4, (3.12)-(3.16);
//! Appendix A (A.6)-(A.9) with the same functions (psi there is omega here).
//! Templated on the scalar so that ceres::Jet flows through (identification floor).

#include <cmath>
#include <type_traits>

//! Small hot functions the compiler must inline into the plant step (GCC/Clang).
#if defined(__GNUC__)
#define EPCLUTCH_INLINE inline __attribute__((always_inline))
#else
#define EPCLUTCH_INLINE inline
#endif

namespace epclutch::physics {

//! Isentropic critical pressure ratio of air B0 (3.14). Appendix A prints 0.582, a digit
//! swap (THESIS-NOTES.md); 0.528 is used everywhere.
inline constexpr double kCriticalPressureRatio = 0.528;

//! Below this argument the derivative of sqrt_bounded_slope is held at its value here.
inline constexpr double kSqrtSlopeFloor = 1e-4;

//! sqrt(x) for the pressure-ratio functions. For doubles exactly std::sqrt. For forward-mode
//! derivative types (members a and v, as ceres::Jet) the value is exact and the derivative
//! v / (2 sqrt(max(x, kSqrtSlopeFloor))) is bounded: d sqrt(1 - r^2)/dr is infinite as the
//! pressures equalise (r -> 1), where the explicit-Euler sensitivities of the simulation
//! multiply by 1 + h df/dp << -1 every step and explode although the continuous-time
//! sensitivities decay. The identification's Jacobian uses this; the plant never sees it.
template <class T>
EPCLUTCH_INLINE T sqrt_bounded_slope(const T& x) {
  using std::sqrt;
  if constexpr (requires { x.a; x.v; }) {
    T out;
    out.a = sqrt(x.a);
    using A = std::decay_t<decltype(x.a)>;  // double for ceres::Jet, float for a float derivative
    out.v = x.v * (A(0.5) / sqrt(x.a > A(kSqrtSlopeFloor) ? x.a : A(kSqrtSlopeFloor)));
    return out;
  } else {
    return sqrt(x);
  }
}

//! Omega_0(r) of (3.13) and the simplified pressure-ratio function (3.16):
//! sqrt(1 - r^2) for r in [0, 1], 0 for r > 1. r = p_low / p_high >= 0.
template <class T>
EPCLUTCH_INLINE T omega0(const T& r) {
  using std::sqrt;
  if (r >= T(1.0)) return T(0.0);
  if (r <= T(0.0)) return T(1.0);
  return sqrt_bounded_slope(T(1.0) - r * r);
}

//! The isentropic shape of (3.14): 1 on [0, B0], sqrt(1 - ((r - B0)/(1 - B0))^2) on (B0, 1), 0 for r >= 1.
template <class T>
EPCLUTCH_INLINE T isentropic_shape(const T& r, double b0) {
  using std::sqrt;
  if (r >= T(1.0)) return T(0.0);
  if (r <= T(b0)) return T(1.0);
  const T s = (r - T(b0)) / T(1.0 - b0);
  return sqrt_bounded_slope(T(1.0) - s * s);
}

//! Omega_1(r, +1) of (3.14): -Omega_0 + {1 on [0, B0]; sqrt(1 - ((r - B0)/(1 - B0))^2) on (B0, 1]; 0 for r > 1}.
template <class T>
T omega1_isentropic(const T& r, double b0 = kCriticalPressureRatio) {
  return isentropic_shape(r, b0) - omega0(r);
}

//! Omega_1(r, -1) of (3.15): Omega_0 - {1 - r on [0, 1]; 0 for r > 1} (incompressible laminar flow).
template <class T>
T omega1_laminar(const T& r) {
  const T laminar = r >= T(1.0) ? T(0.0) : (r <= T(0.0) ? T(1.0) : T(1.0) - r);
  return omega0(r) - laminar;
}

//! General pressure-ratio function omega(r, B) = Omega_0(r) + B Omega_1(r, sgn B), B in [-1, 1] (3.12).
//! B = 0 gives (3.16) exactly; B > 0 blends towards isentropic flow, B < 0 towards laminar flow.
template <class T>
EPCLUTCH_INLINE T omega(const T& r, double b, double b0 = kCriticalPressureRatio) {
  if (r >= T(1.0)) return T(0.0);  // no flow against the pressure difference, for every B
  const T o0 = omega0(r);
  if (b == 0.0) return o0;
  if (b > 0.0) return o0 + T(b) * (isentropic_shape(r, b0) - o0);
  const T laminar = r <= T(0.0) ? T(1.0) : T(1.0) - r;
  return o0 + T(b) * (o0 - laminar);
}

}  // namespace epclutch::physics
