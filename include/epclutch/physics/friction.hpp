// SPDX-License-Identifier: Apache-2.0
#pragma once
//! LuGre friction, thesis Section 3.2 (3.7)/(3.8), Appendix A (A.2)/(A.3), and its normalized
//! form of Section 5.1.1 (5.1)/(5.2).

#include <cmath>

namespace epclutch::physics {

//! Parameters of the LuGre model with constant dry friction f_d = F_C (S: the parameters'
//! scalar, double but in the identification).
template <class S = double>
struct FrictionParamsT {
  S viscous{2500.0};            //!< D (D_v in Appendix A), viscous damping [N s/m]
  S coulomb{400.0};             //!< F = F_C = f_d, Coulomb (dry) friction [N]
  S stiffness{1e6};             //!< K_z, asperity (deflection) stiffness [N/m]
  S deflection_damping{0.0};    //!< D_z of (3.8)/(A.2), deflection damping [N s/m]; 0 in Chapters 5 and 6
};
using FrictionParams = FrictionParamsT<>;

//! Pre-sliding deflection rate (3.7)/(A.3): zdot = v - K_z / F_C |v| z, with z the deflection [m].
template <class T, class S>
T lugre_deflection_rate(const FrictionParamsT<S>& p, const T& v, const T& z) {
  using std::abs;
  return v - T(p.stiffness / p.coulomb) * abs(v) * z;
}

//! Friction force (3.8)/(A.2): f_f = K_z z + D_z zdot + D v [N], z the deflection [m].
template <class T, class S>
T lugre_friction_force(const FrictionParamsT<S>& p, const T& v, const T& z) {
  return T(p.stiffness) * z + T(p.deflection_damping) * lugre_deflection_rate(p, v, z) + T(p.viscous) * v;
}

//! Normalized deflection rate (5.1): (F/K_z) zdot = v - |v| z, z = K_z z_defl / F dimensionless, |z| <= 1.
template <class T, class S>
T normalized_deflection_rate(const FrictionParamsT<S>& p, const T& v, const T& z) {
  using std::abs;
  return T(p.stiffness) * (v - abs(v) * z) / T(p.coulomb);
}

//! Normalized friction force (5.2) f_f = F z + D v, extended by the deflection damping of (3.8)
//! written in normalized units, D_z (F/K_z) zdot, so that the full LuGre model of Appendix A and
//! the model of Chapters 5 and 6 (D_z = 0) are one function. Equal to lugre_friction_force under
//! z_defl = (F/K_z) z (checked by a test).
template <class T, class S>
T normalized_friction_force(const FrictionParamsT<S>& p, const T& v, const T& z) {
  T f = T(p.coulomb) * z + T(p.viscous) * v;
  if (p.deflection_damping != S(0.0)) {
    f += T(p.deflection_damping * p.coulomb / p.stiffness) * normalized_deflection_rate(p, v, z);
  }
  return f;
}

}  // namespace epclutch::physics
