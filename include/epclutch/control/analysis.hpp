// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Stability analysis of Chapter 4 (`epclutch analyze`): the attraction level epsilon of the
//! local controller (Remark 4.2.3, (4.20)/(4.21)), the alpha_2/lambda_2 bound (4.32) with the
//! limit of Remark 4.3.2, and the M_l bound (4.27). Off-line code: not for the real-time path.

#include "epclutch/control/switched.hpp"

namespace epclutch::control {

//! epsilon = the largest level c with {V_1(xi) <= c} inside Omega_1 = {|a(xi)| <= R T_0 U_max},
//! worst case over references x_1* in [x1s_min, x1s_max].
//!
//! Method: V_1 = |eta|^2 / 2 in the scaled coordinates eta_i = sqrt(w_i) xi_i (w = alpha_1,
//! beta_1, lambda_1), so the sub-level set lies in the (star-shaped about 0) region Omega_1 iff
//! along every ray eta = rho d the first crossing rho*(d, x_1*) of |a| = R T_0 U_max is at
//! rho >= sqrt(2c). Hence epsilon = min over (d, x_1*) of rho*^2 / 2: a constrained minimisation
//! of V_1 on the boundary of Omega_1. rho* is found by a geometric march (factor 1.02) and
//! bisection to 1e-13 relative; the minimum over the sphere and x_1* by multistart (a
//! Fibonacci sphere of directions at 26 references) followed by Nelder-Mead on
//! (polar angle, azimuth, x_1*) from the 8 best starts. The starts and the refinements run on
//! `threads` threads (0: the machine's, at most 8), each in its own place: the same result, bit
//! for bit, on any number.
struct AttractionLevel {
  double epsilon = 0.0;      //!< the attraction level [J^2-scaled units of V_1]
  double x1s_worst = 0.0;    //!< the reference where it is smallest [m]
  Xi xi_worst{};             //!< the boundary point of Omega_1 that limits it
  long evaluations = 0;      //!< evaluations of a(xi)
};
AttractionLevel attraction_level(const SwitchedControllerParams& p, double x1s_min = 0.0, double x1s_max = 0.025, int threads = 0);
//! When this analysis was compiled (__DATE__ __TIME__ of analysis.cpp, recompiled whenever it or
//! the control model it evaluates changes): part of the key of remembered results.
const char* analysis_build();

//! The right-hand side of (4.32) at (x1, x1*): M/(2A) |P(x1) - P(x1*)| / |ln(V(x1)/V(x1*))|,
//! P(x) = V(x) (f_l(x) + A P_0), with the limit V P'/A (M/(2A)) at x1 = x1* (Remark 4.3.2;
//! P' = A (f_l + A P_0) + V f_l', the thesis's limit omits the -M_l of f_l').
double alpha_ratio_limit(const ControlModelParams& m, double x1, double x1s) noexcept;

//! The upper bound on alpha_2/lambda_2: the minimum of alpha_ratio_limit over [0, x_max]^2
//! (a 201 x 201 grid, refined by Nelder-Mead from the best grid point).
struct AlphaRatioBound {
  double bound = 0.0;
  double x1 = 0.0, x1s = 0.0;  //!< where the minimum is [m]
};
AlphaRatioBound alpha_ratio_bound(const ControlModelParams& m, double x_max = 0.025);

//! The M_l bound (4.27) of the exponential load, evaluated as printed at x_max, and the
//! tightest value of the underlying condition P'(x) > 0 over (0, x_max].
struct MlBound {
  double at_x_max = 0.0;  //!< (4.27) [N/m]
  double worst = 0.0;     //!< min over x in (0, x_max] of the same expression at x [N/m]
};
MlBound ml_bound(const ControlModelParams& m, double x_max = 0.025);

}  // namespace epclutch::control
