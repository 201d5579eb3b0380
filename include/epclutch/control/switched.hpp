// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The switched controllers of Chapter 4: local (backstepping CLF, 4.2), global (energy CLF,
//! 4.3) and dual-mode (4.4), with the deadband of 4.5.3. Each sample the input u in {-1, 0, 1}
//! is the one that makes the chosen CLF's time derivative most negative (4.1.2).
//! Allocation-free and exception-free.

#include <cmath>
#include <string_view>

#include "epclutch/control/control_model.hpp"

namespace epclutch::control {

//! Tuning of the local controller (Table 4.3).
struct LocalGains {
  double k = 382.0;        //!< virtual-control gain k of step 1 [1/s]
  double alpha1 = 400.0;   //!< alpha_1 of U_1 (4.9)
  double beta1 = 400.0 / (382.0 * 382.0);  //!< beta_1 of U_2 (4.12); the design needs alpha_1 = beta_1 k^2
  double lambda1 = 0.01;   //!< lambda_1 of V_1 (4.16)
  double b = 10.0;         //!< b of (4.18) [1/s] (only in the attraction analysis)
};

//! Tuning of the global controller (Table 4.3).
struct GlobalGains {
  double alpha2 = 3.839;   //!< alpha_2 of V_2 (4.28)
  double lambda2 = 1.0;    //!< lambda_2 of V_2 (4.28)
};

//! The backstepping coordinates (4.7), (4.10), (4.14).
//! In the controller's scalar T (double, or float for a single-precision ECU).
template <class T>
struct BasicXi {
  T xi1 = 0, xi2 = 0, xi3 = 0;
};
using Xi = BasicXi<double>;

//! phi_2 of (4.13): V(x1)/A (f_l(x1) - D k xi1 + A P_0 - M k xi2) [J].
template <class T>
T virtual_control_x3(const ControlModelParams& m, const LoadView& l, const LocalGains& g, const T& x1, const T& xi1,
                     const T& xi2) noexcept {
  return m.volume(x1) / T(m.area) *
         (l.force(x1) - T(l.viscous * g.k) * xi1 + T(m.area * m.ambient_pressure) - T(m.mass * g.k) * xi2);
}

//! xi1 = x1 - x1* (4.7), xi2 = x2 + k xi1 (4.10), xi3 = x3 - phi_2 (4.14).
template <class T>
BasicXi<T> backstepping_coordinates(const ControlModelParams& m, const LoadView& l, const LocalGains& g, const T& x1, const T& x2,
                                    const T& x3, const T& x1s) noexcept {
  BasicXi<T> xi;
  xi.xi1 = x1 - x1s;
  xi.xi2 = x2 + T(g.k) * xi.xi1;
  xi.xi3 = x3 - virtual_control_x3(m, l, g, x1, xi.xi1, xi.xi2);
  return xi;
}

//! V_1 of (4.16): alpha1/2 xi1^2 + beta1/2 xi2^2 + lambda1/2 xi3^2.
template <class T>
T local_lyapunov(const LocalGains& g, const BasicXi<T>& xi) noexcept {
  return T(0.5) * (T(g.alpha1) * xi.xi1 * xi.xi1 + T(g.beta1) * xi.xi2 * xi.xi2 + T(g.lambda1) * xi.xi3 * xi.xi3);
}

//! d phi_2 / dt along (4.15), the bracket of (4.15c) with f_l' in place of K_l L_l e^{-L_l x} - M_l:
//! (xi2 - k xi1) (f_l - D k xi1 + A P_0 - M k xi2) + V/A ((xi2 - k xi1) f_l' + D k^2 xi1
//! - M k (A xi3 / (M V) - k^2 xi1)) [J/s].
inline double virtual_control_rate(const ControlModelParams& m, const LoadView& l, const LocalGains& g, double x1,
                                   const Xi& xi) noexcept {
  const double k = g.k, v = m.volume(x1), x2 = xi.xi2 - k * xi.xi1;
  const double bracket = l.force(x1) - l.viscous * k * xi.xi1 + m.area * m.ambient_pressure - m.mass * k * xi.xi2;
  return x2 * bracket + v / m.area *
                            (x2 * l.slope(x1) + l.viscous * k * k * xi.xi1 -
                             m.mass * k * (m.area * xi.xi3 / (m.mass * v) - k * k * xi.xi1));
}

//! a(xi) of Proposition 4.2.2: the flow R T_0 U_max u of the unrestricted backstepping input
//! (4.18) (with the corrected - D k xi1, THESIS-NOTES.md):
//! a = -beta1 A xi2 / (M lambda1 V) + dphi_2/dt - b xi3 [J/s]. Omega_1 = {|a| <= R T_0 U_max} (4.21).
inline double backstepping_flow(const ControlModelParams& m, const LoadView& l, const LocalGains& g, double x1,
                                const Xi& xi) noexcept {
  return -g.beta1 * m.area * xi.xi2 / (m.mass * g.lambda1 * m.volume(x1)) + virtual_control_rate(m, l, g, x1, xi) -
         g.b * xi.xi3;
}

//! Local controller (4.19, corrected sign, THESIS-NOTES.md): u1 = -sgn(xi3).
template <class T>
int local_input(const BasicXi<T>& xi) noexcept {
  return xi.xi3 > T(0) ? -1 : (xi.xi3 < T(0) ? 1 : 0);
}

//! Switching function s of (4.36): lambda2 (x3 - x3*) - alpha2/M ln(V(x1)/V(x1*)) [J].
template <class T>
T global_switching_function(const ControlModelParams& m, const LoadView& l, const GlobalGains& g, const T& x1, const T& x3,
                            const T& x1s) noexcept {
  using std::log;
  return T(g.lambda2) * (x3 - x3_star(m, l, x1s)) - T(g.alpha2 / m.mass) * log(m.volume(x1) / m.volume(x1s));
}

//! Global controller (4.37): u2 = -sgn(s).
template <class T>
int global_input(const T& s) noexcept {
  return s > T(0) ? -1 : (s < T(0) ? 1 : 0);
}

//! V_2 of (4.28): alpha2 int_0^{x1~} f(y + x1*, x3) dy + alpha2/2 x2^2 + lambda2/2 (x3 - x3*)^2 with
//! f(x1, x3) = (f_l(x1) - A x3 / V(x1) + A P_0) / M (4.23) for any load; the integral by 32-panel
//! 5-point Gauss-Legendre quadrature of the load part and the closed form x3 ln(V(x1)/V(x1*)) of
//! the pressure part. For the analysis and tests, not the real-time path.
double global_lyapunov(const ControlModelParams& m, const LoadView& l, const GlobalGains& g, const ControlState& x,
                       double x1s) noexcept;

//! The switched design of Chapter 4 (a Table 4.3 preset over a control model): what the three
//! switched kinds are made of, and what the stability analysis (analysis.hpp) reads.
struct SwitchedControllerParams {
  ControlModelParams model{};
  LocalGains local{};
  GlobalGains global{};
  double epsilon = 9.7e-7;     //!< attraction level of the local region (4.20), dual-mode only
  double deadband = 0.4e-3;    //!< u = 0 while |y - ref| < deadband [m] (4.5.3; 0 = off)
};

//! The deadband of 4.5.3: the steady-state requirement is met, the valves stay closed.
template <class T>
bool in_deadband(const StateEstimate& x, double ref, double deadband) noexcept {
  using std::abs;
  return abs(T(x.y) - T(ref)) < T(deadband);
}

//! The decision of a switched law: u in {-1, 0, 1} and its duties (Table 3.1).
inline ControlDecision switched_decision(int u, ControlMode mode) noexcept {
  ControlDecision d;
  d.u = u;
  d.mode = mode;
  d.duties = ValveCommand::from_switched(u);
  return d;
}

template <class T>
class BasicLocalController;
template <class T>
class BasicGlobalController;
template <class T>
class BasicDualModeController;

//! The local controller of 4.2 with its deadband.
struct LocalControllerParams {
  static constexpr std::string_view kName = "local";
  static constexpr std::array<ModeName, 2> kModes = {kModeOff, kModeLocal};
  template <class T>
  using Kind = BasicLocalController<T>;
  ControlModelParams model{};
  LocalGains local{};
  double deadband = 0.4e-3;  //!< [m] (4.5.3)
  static LocalControllerParams of(const SwitchedControllerParams& s) noexcept { return {s.model, s.local, s.deadband}; }
};

//! The global controller of 4.3 with its deadband.
struct GlobalControllerParams {
  static constexpr std::string_view kName = "global";
  static constexpr std::array<ModeName, 2> kModes = {kModeOff, kModeGlobal};
  template <class T>
  using Kind = BasicGlobalController<T>;
  ControlModelParams model{};
  GlobalGains global{};
  double deadband = 0.4e-3;  //!< [m] (4.5.3)
  static GlobalControllerParams of(const SwitchedControllerParams& s) noexcept { return {s.model, s.global, s.deadband}; }
};

//! The dual-mode controller of 4.4: the whole switched design.
struct DualModeControllerParams : SwitchedControllerParams {
  static constexpr std::string_view kName = "dual-mode";
  static constexpr std::array<ModeName, 3> kModes = {kModeOff, kModeLocal, kModeGlobal};
  template <class T>
  using Kind = BasicDualModeController<T>;
  static DualModeControllerParams of(const SwitchedControllerParams& s) noexcept { return {s}; }
};

//! The controllers below decide on the state estimate (Remark 6.1.1); their arithmetic is in T
//! (double, or float for a single-precision ECU): the parameters stay double and are converted
//! where used, the estimate arrives as double and is converted once.

//! Local controller (4.19): u1 = -sgn(xi3) of the backstepping coordinates.
template <class T>
class BasicLocalController {
 public:
  using Params = LocalControllerParams;
  static constexpr bool kUsesState = true;
  explicit BasicLocalController(const Params& p) noexcept : p_(p) {}
  ControlDecision decide(const ControlInput& in) const noexcept {
    const StateEstimate& x = in.estimate;
    if (in_deadband<T>(x, in.reference, p_.deadband)) return {};
    const LoadView l = LoadView::of(p_.model, x);
    const BasicXi<T> xi = backstepping_coordinates(p_.model, l, p_.local, T(x.y), T(x.v), T(x.x3), T(in.reference));
    return switched_decision(local_input(xi), ControlMode::Local);
  }
  bool switched_input() const noexcept { return true; }
  const Params& params() const noexcept { return p_; }

 private:
  Params p_;
};

//! Global controller (4.37): u2 = -sgn(s) of the switching function (4.36).
template <class T>
class BasicGlobalController {
 public:
  using Params = GlobalControllerParams;
  static constexpr bool kUsesState = true;
  explicit BasicGlobalController(const Params& p) noexcept : p_(p) {}
  ControlDecision decide(const ControlInput& in) const noexcept {
    const StateEstimate& x = in.estimate;
    if (in_deadband<T>(x, in.reference, p_.deadband)) return {};
    const LoadView l = LoadView::of(p_.model, x);
    return switched_decision(global_input(global_switching_function(p_.model, l, p_.global, T(x.y), T(x.x3), T(in.reference))),
                                ControlMode::Global);
  }
  bool switched_input() const noexcept { return true; }
  const Params& params() const noexcept { return p_; }

 private:
  Params p_;
};

//! Dual-mode controller (4.41): the local law inside V_1 <= epsilon, the global one outside.
template <class T>
class BasicDualModeController {
 public:
  using Params = DualModeControllerParams;
  static constexpr bool kUsesState = true;
  explicit BasicDualModeController(const Params& p) noexcept : p_(p) {}
  ControlDecision decide(const ControlInput& in) const noexcept {
    const StateEstimate& x = in.estimate;
    if (in_deadband<T>(x, in.reference, p_.deadband)) return {};
    const LoadView l = LoadView::of(p_.model, x);
    const T y = T(x.y), r = T(in.reference), x3 = T(x.x3);
    const BasicXi<T> xi = backstepping_coordinates(p_.model, l, p_.local, y, T(x.v), x3, r);
    if (local_lyapunov(p_.local, xi) <= T(p_.epsilon)) return switched_decision(local_input(xi), ControlMode::Local);
    return switched_decision(global_input(global_switching_function(p_.model, l, p_.global, y, x3, r)), ControlMode::Global);
  }
  bool switched_input() const noexcept { return true; }
  const Params& params() const noexcept { return p_; }

 private:
  Params p_;
};

using LocalController = BasicLocalController<double>;
using GlobalController = BasicGlobalController<double>;
using DualModeController = BasicDualModeController<double>;
using DualModeControllerF = BasicDualModeController<float>;

}  // namespace epclutch::control
