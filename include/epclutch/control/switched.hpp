#pragma once
//! The switched controllers of Chapter 4: local (backstepping CLF, 4.2), global (energy CLF,
//! 4.3) and dual-mode (4.4), with the deadband of 4.5.3. Each sample the input u in {-1, 0, 1}
//! is the one that makes the chosen CLF's time derivative most negative (4.1.2).
//! Allocation-free and exception-free.

#include <cmath>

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
struct Xi {
  double xi1 = 0.0, xi2 = 0.0, xi3 = 0.0;
};

//! phi_2 of (4.13): V(x1)/A (f_l(x1) - D k xi1 + A P_0 - M k xi2) [J].
inline double virtual_control_x3(const ControlModelParams& m, const LoadView& l, const LocalGains& g, double x1, double xi1,
                                 double xi2) noexcept {
  return m.volume(x1) / m.area * (l.force(x1) - l.viscous * g.k * xi1 + m.area * m.ambient_pressure - m.mass * g.k * xi2);
}

//! xi1 = x1 - x1* (4.7), xi2 = x2 + k xi1 (4.10), xi3 = x3 - phi_2 (4.14).
inline Xi backstepping_coordinates(const ControlModelParams& m, const LoadView& l, const LocalGains& g, double x1, double x2,
                                   double x3, double x1s) noexcept {
  Xi xi;
  xi.xi1 = x1 - x1s;
  xi.xi2 = x2 + g.k * xi.xi1;
  xi.xi3 = x3 - virtual_control_x3(m, l, g, x1, xi.xi1, xi.xi2);
  return xi;
}

//! V_1 of (4.16): alpha1/2 xi1^2 + beta1/2 xi2^2 + lambda1/2 xi3^2.
inline double local_lyapunov(const LocalGains& g, const Xi& xi) noexcept {
  return 0.5 * (g.alpha1 * xi.xi1 * xi.xi1 + g.beta1 * xi.xi2 * xi.xi2 + g.lambda1 * xi.xi3 * xi.xi3);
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
inline int local_input(const Xi& xi) noexcept { return xi.xi3 > 0.0 ? -1 : (xi.xi3 < 0.0 ? 1 : 0); }

//! Switching function s of (4.36): lambda2 (x3 - x3*) - alpha2/M ln(V(x1)/V(x1*)) [J].
inline double global_switching_function(const ControlModelParams& m, const LoadView& l, const GlobalGains& g, double x1,
                                        double x3, double x1s) noexcept {
  return g.lambda2 * (x3 - x3_star(m, l, x1s)) - g.alpha2 / m.mass * std::log(m.volume(x1) / m.volume(x1s));
}

//! Global controller (4.37): u2 = -sgn(s).
inline int global_input(double s) noexcept { return s > 0.0 ? -1 : (s < 0.0 ? 1 : 0); }

//! V_2 of (4.28): alpha2 int_0^{x1~} f(y + x1*, x3) dy + alpha2/2 x2^2 + lambda2/2 (x3 - x3*)^2 with
//! f(x1, x3) = (f_l(x1) - A x3 / V(x1) + A P_0) / M (4.23) for any load; the integral by 32-panel
//! 5-point Gauss-Legendre quadrature of the load part and the closed form x3 ln(V(x1)/V(x1*)) of
//! the pressure part. For the analysis and tests, not the real-time path.
double global_lyapunov(const ControlModelParams& m, const LoadView& l, const GlobalGains& g, const ControlState& x,
                       double x1s) noexcept;

enum class SwitchedKind { Local, Global, DualMode };

//! Parameters of a switched controller.
struct SwitchedControllerParams {
  SwitchedKind kind = SwitchedKind::DualMode;
  ControlModelParams model{};
  LocalGains local{};
  GlobalGains global{};
  double epsilon = 9.7e-7;     //!< attraction level of the local region (4.20), dual-mode only
  double deadband = 0.4e-3;    //!< u = 0 while |y - ref| < deadband [m] (4.5.3; 0 = off)
};

//! Local, global or dual-mode (4.41) switched control from a StateEstimate.
class SwitchedController {
 public:
  explicit SwitchedController(const SwitchedControllerParams& p) noexcept : p_(p) {}

  ControlDecision decide(const StateEstimate& x, double ref) const noexcept {
    ControlDecision d;
    if (std::abs(x.y - ref) < p_.deadband) return d;  // steady-state requirement met: valves closed
    const LoadView l = LoadView::of(p_.model, x);
    bool use_local = p_.kind == SwitchedKind::Local;
    Xi xi;
    if (p_.kind != SwitchedKind::Global) {
      xi = backstepping_coordinates(p_.model, l, p_.local, x.y, x.v, x.x3, ref);
      if (p_.kind == SwitchedKind::DualMode) use_local = local_lyapunov(p_.local, xi) <= p_.epsilon;  // (4.41)
    }
    if (use_local) {
      d.u = local_input(xi);
      d.mode = ControlMode::Local;
    } else {
      d.u = global_input(global_switching_function(p_.model, l, p_.global, x.y, x.x3, ref));
      d.mode = ControlMode::Global;
    }
    d.duties = ValveCommand::from_switched(d.u);
    return d;
  }
  const SwitchedControllerParams& params() const noexcept { return p_; }

 private:
  SwitchedControllerParams p_;
};

}  // namespace epclutch::control
