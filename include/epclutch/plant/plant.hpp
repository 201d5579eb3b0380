// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The simulated actuator: model (6.1), integrator, end stops and the numerical guard.

#include <cmath>
#include "epclutch/plant/integrators.hpp"
#include "epclutch/plant/model.hpp"
#include "epclutch/signals.hpp"

namespace epclutch::plant {

struct IntegratorSettings {
  Integrator kind = Integrator::Euler;  //!< method
  double step = 1e-4;                   //!< plant step [s] (0.1 ms, 6.1.1)
  Dopri5Settings dopri5{};              //!< tolerances of the adaptive method
};

//! Checks a state for NaN/Inf and pressures outside (0, 1.2 P_S]. Inline: the plant runs it after
//! every step (ten times a sample).
inline Status check_state(double supply_pressure, const PlantState& x) noexcept {
  if (!std::isfinite(x.y) || !std::isfinite(x.v) || !std::isfinite(x.p_a) || !std::isfinite(x.p_b) || !std::isfinite(x.z)) {
    return Status::NonFinite;
  }
  const double p_max = 1.2 * supply_pressure;
  if (!(x.p_a > 0.0) || !(x.p_b > 0.0) || x.p_a > p_max || x.p_b > p_max) return Status::PressureOutOfRange;
  return Status::Ok;
}
inline Status check_state(const PlantParams& p, const PlantState& x) noexcept { return check_state(p.flow.supply_pressure, x); }

class Plant {
 public:
  Plant(const PlantParams& p, const IntegratorSettings& s) noexcept : p_(p), s_(s), x_(initial_state(p)) {}

  void reset(const PlantState& x) noexcept {
    x_ = x;
    h_ = 0.0;
  }
  //! Advances one step with the given duties (those reaching the valves, after the delays),
  //! converted to mean openings by (3.19)/(3.20). Returns the state check.
  Status step(const ValveCommand& duties) noexcept;

  const PlantState& state() const noexcept { return x_; }
  //! The supply pressure P_S from now on (fault injection: the supply falling) [Pa].
  void set_supply_pressure(double p) noexcept { p_.flow.supply_pressure = p; }
  const PlantParams& params() const noexcept { return p_; }
  const IntegratorSettings& settings() const noexcept { return s_; }

 private:
  PlantParams p_;
  IntegratorSettings s_;
  PlantState x_;
  double h_ = 0.0;  // substep carried by the adaptive method
};

}  // namespace epclutch::plant
