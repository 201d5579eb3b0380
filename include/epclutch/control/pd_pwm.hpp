// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The production baseline (1.2, 2.2): a PD position controller on the measured position only,
//! driving the supply or the exhaust valve with a PWM duty. The effort
//!   e = k_p (ref - y) - k_d dy_f/dt,   dy_f/dt: the measured position differentiated and
//!   low-passed (first order, time constant tau_d)
//! opens the supply valve for e > 0 and the exhaust valve for e < 0 with the duty
//! R_0 + (R_1 - R_0) min(|e|, 1), the inverse of the mean-opening map (3.19)/(3.20), so that the
//! mean valve opening is proportional to |e|. Inside the deadband both valves are closed.
//! Derivative on the measurement, not the error, so reference steps give no derivative kick.

#include <algorithm>
#include <cmath>
#include <string_view>

#include "epclutch/signals.hpp"

namespace epclutch::control {

class PdPwmController;

struct PdPwmParams {
  static constexpr std::string_view kName = "pd-pwm";
  static constexpr std::array<ModeName, 2> kModes = {kModeOff, ModeName{ControlMode::PdPwm, "pd-pwm"}};
  template <class T>
  using Kind = PdPwmController;  //!< double only: the production baseline
  double kp = 1000.0;            //!< proportional gain: full opening at 1 mm error [1/m]
  double kd = 10.0;              //!< derivative gain [s/m]
  double derivative_tau = 5e-3;  //!< low-pass time constant of the derivative [s]
  double deadband = 0.2e-3;      //!< both valves closed while |ref - y| < deadband [m]
  double duty_start = 0.07;      //!< R_0 of the valves (3.19)/(3.20) [-]
  double duty_full = 0.93;       //!< R_1 [-]
  double sample_period = 1e-3;   //!< controller period [s]
};

class PdPwmController {
 public:
  using Params = PdPwmParams;
  static constexpr bool kUsesState = false;  //!< the measured position only
  explicit PdPwmController(const PdPwmParams& p) noexcept : p_(p) {}

  //! One sample: the last finite position reading and the reference.
  ControlDecision decide(const ControlInput& in) noexcept { return decide(in.y_measured, in.reference); }
  bool switched_input() const noexcept { return false; }

  //! One sample with the measured position y [m] and the reference [m].
  ControlDecision decide(double y, double ref) noexcept {
    if (!started_) {
      y_prev_ = y;
      started_ = true;
    }
    const double raw = (y - y_prev_) / p_.sample_period;
    y_prev_ = y;
    rate_ += p_.sample_period / (p_.derivative_tau + p_.sample_period) * (raw - rate_);
    ControlDecision d;
    d.mode = ControlMode::PdPwm;
    const double err = ref - y;
    if (std::abs(err) < p_.deadband) {
      d.mode = ControlMode::Off;
      return d;
    }
    const double effort = p_.kp * err - p_.kd * rate_;
    const double duty = p_.duty_start + (p_.duty_full - p_.duty_start) * std::min(std::abs(effort), 1.0);
    if (effort > 0.0) d.duties.supply = duty;
    if (effort < 0.0) d.duties.exhaust = duty;
    return d;
  }
  const PdPwmParams& params() const noexcept { return p_; }

 private:
  PdPwmParams p_;
  bool started_ = false;
  double y_prev_ = 0.0;
  double rate_ = 0.0;
};

}  // namespace epclutch::control
