#pragma once
//! Pressure-ratio functions of the orifice flow, thesis Section 3.4, (3.12)-(3.16);
//! Appendix A (A.6)-(A.9) with the same functions (psi there is omega here).
//! Templated on the scalar so that ceres::Jet flows through (identification floor).

#include <cmath>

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

//! Omega_0(r) of (3.13) and the simplified pressure-ratio function (3.16):
//! sqrt(1 - r^2) for r in [0, 1], 0 for r > 1. r = p_low / p_high >= 0.
template <class T>
EPCLUTCH_INLINE T omega0(const T& r) {
  using std::sqrt;
  if (r >= T(1.0)) return T(0.0);
  if (r <= T(0.0)) return T(1.0);
  return sqrt(T(1.0) - r * r);
}

//! Omega_1(r, +1) of (3.14): -Omega_0 + {1 on [0, B0]; sqrt(1 - ((r - B0)/(1 - B0))^2) on (B0, 1]; 0 for r > 1}.
template <class T>
T omega1_isentropic(const T& r, double b0 = kCriticalPressureRatio) {
  using std::sqrt;
  T shape;
  if (r >= T(1.0)) {
    shape = T(0.0);
  } else if (r <= T(b0)) {
    shape = T(1.0);
  } else {
    const T s = (r - T(b0)) / T(1.0 - b0);
    shape = sqrt(T(1.0) - s * s);
  }
  return shape - omega0(r);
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
  if (b == 0.0) return omega0(r);
  if (b > 0.0) return omega0(r) + T(b) * omega1_isentropic(r, b0);
  return omega0(r) + T(b) * omega1_laminar(r);
}

}  // namespace epclutch::physics
